"""Transitions vs upstream: in every shared reference case, the jump in angular velocity at the joins
between rows is at most bench_transitions.GOAL (0.25) times upstream's, measured by the bench itself."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_bench
from scipy.spatial.transform import Rotation

from converter.realize.smoothness import angular_velocity
from converter.realize.transitions import MAX_EDGE, blend_windows, fill_gaps


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_transitions")


def test_every_reference_case_is_within_the_goal(shared_dir, bench):
    rows = bench.measure(shared_dir)
    assert rows, "no reference cases found"
    assert all(r["joins"] > 0 and r["upstream"] > 0 for r in rows)
    over = [f"{r['case']}: {r['ratio']:.3f}" for r in rows if not r["ratio"] <= bench.GOAL]
    assert not over, f"ours above {bench.GOAL}x upstream's jump: {over}"


def test_a_short_gap_widens_into_both_clips_and_keeps_them_outside_the_window():
    fps, J = 60.0, 3
    rng = np.random.default_rng(7)
    # two clips turning steadily, 30 frames each, 1 rad apart, with a 0.1 s gap between them
    turn = np.cumsum(np.full((30, J, 3), 0.01), axis=0)
    before = Rotation.from_rotvec(turn.reshape(-1, 3)).as_quat().reshape(30, J, 4)
    offset = Rotation.from_rotvec(np.tile(rng.normal(0, 1, (J, 3)) * 0.6, (30, 1)))  # about 1 rad
    after = (offset * Rotation.from_rotvec(turn.reshape(-1, 3))).as_quat().reshape(30, J, 4)
    gap = 5
    rot = np.concatenate([before, np.zeros((gap, J, 4)), after])
    root, face = np.zeros((len(rot), 3)), np.zeros((len(rot), 52))
    ends, starts = np.array([29]), np.array([29 + gap + 1])
    lead, trail = blend_windows(rot, ends, starts, np.array([0]), np.array([len(rot) - 1]), fps)
    assert 0 < lead[0] <= MAX_EDGE * fps and 0 < trail[0] <= MAX_EDGE * fps
    original = rot.copy()
    fill_gaps(rot, root, face, ends, starts, np.array([True]), np.array([True]), fps, lead, trail)
    a, b = int(ends[0] - lead[0]), int(starts[0] + trail[0])
    np.testing.assert_array_equal(rot[: a + 1], original[: a + 1])  # the recorded frames outside
    np.testing.assert_array_equal(rot[b:], original[b:])
    w = angular_velocity(rot, fps)
    for k in (a, b):  # velocity continuous at both edges of the window: no step bigger than the clip's own
        assert np.abs(w[k] - w[k - 1]).max() < 0.1
    # and the blend asks for far less than crossing 1 rad in 0.1 s would
    acc = np.linalg.norm(np.diff(w, axis=0), axis=-1).max() * fps
    w_narrow = original.copy()
    fill_gaps(w_narrow, root, face, ends, starts, np.array([True]), np.array([True]), fps)
    acc_narrow = np.linalg.norm(np.diff(angular_velocity(w_narrow, fps), axis=0), axis=-1).max() * fps
    assert acc < 0.2 * acc_narrow
