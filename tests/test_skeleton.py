"""Forward kinematics and the skeleton's serialisation."""

import numpy as np
from scipy.spatial.transform import Rotation

from converter.skeleton import Skeleton


def chain() -> Skeleton:
    return Skeleton(
        names=("root", "a", "b", "c"),
        parents=np.array([-1, 0, 1, 1]),
        offsets=np.array([[0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 0, 1]], float),
        rest_rotations=np.tile([0, 0, 0, 1.0], (4, 1)),
        roles={"hips": "root"},
    )


def test_fk_rotates_children_about_parent():
    s = chain()
    rot = s.rest_pose(2)
    rot[1, 1] = Rotation.from_euler("z", 90, degrees=True).as_quat()
    wq, wp = s.fk(rot)
    np.testing.assert_allclose(wp[0], [[0, 1, 0], [0, 2, 0], [1, 2, 0], [0, 2, 1]], atol=1e-12)
    # joint a turned 90 deg about z: b's offset +x becomes +y
    np.testing.assert_allclose(wp[1, 2], [0, 3, 0], atol=1e-12)
    np.testing.assert_allclose(wp[1, 3], [0, 2, 1], atol=1e-12)
    np.testing.assert_allclose(s.local_from_world(wq), rot, atol=1e-12)


def test_roundtrip_dict(tmp_path):
    s = chain()
    s.save(tmp_path / "s.json")
    t = Skeleton.load(tmp_path / "s.json")
    assert t.names == s.names and t.roles == s.roles
    np.testing.assert_allclose(t.rest_world()[1], s.rest_world()[1])
    assert list(s.descendants(1)) == [1, 2, 3]
