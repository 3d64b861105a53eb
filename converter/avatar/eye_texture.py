"""A procedural eye texture (sclera, brown iris, pupil) and the planar UVs that centre it on each eye.

The base mesh's eye UVs point into MakeHuman's texture atlas, which the wheel does not ship; a small
generated image on a front projection gives a crisp iris on the low-poly eyeballs instead.
"""

from __future__ import annotations

import numpy as np

IRIS_RADIUS = 0.23  # in UV units on a [0, 1] square spanning the eyeball (iris ~ 0.46 x eye radius)
PUPIL_RADIUS = 0.085


def eye_uvs(positions: np.ndarray, centres: np.ndarray, radius: float) -> np.ndarray:
    """(V, 2) UVs of eyeball vertices: a projection along +Z (the gaze at rest) around each eye's centre.

    `centres` (V, 3) is the centre of the eyeball each vertex belongs to.
    """
    d = (np.asarray(positions) - centres) / (2.0 * radius)
    return np.stack([0.5 + d[:, 0], 0.5 - d[:, 1]], axis=1)


def eye_image(size: int = 128) -> np.ndarray:
    """(size, size, 3) sRGB uint8: off-white sclera, a radially streaked brown iris, a dark limbal ring."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size - 0.5
    r = np.hypot(x, y)
    angle = np.arctan2(y, x)
    sclera = np.array([236, 232, 226], dtype=np.float64)
    inner = np.array([122, 84, 48], dtype=np.float64)
    outer = np.array([70, 46, 28], dtype=np.float64)
    t = np.clip((r - PUPIL_RADIUS) / (IRIS_RADIUS - PUPIL_RADIUS), 0.0, 1.0)[..., None]
    streaks = (0.88 + 0.12 * np.sin(angle * 37.0) * np.sin(angle * 11.0 + 1.3))[..., None]
    iris = (inner * (1 - t) + outer * t) * streaks
    limbus = np.clip((r - (IRIS_RADIUS - 0.03)) / 0.03, 0.0, 1.0)[..., None]
    iris = iris * (1 - 0.45 * limbus)
    # Soft edges (about one texel) so the iris does not alias.
    edge = 1.5 / size
    in_iris = np.clip((IRIS_RADIUS - r) / edge + 0.5, 0.0, 1.0)[..., None]
    in_pupil = np.clip((PUPIL_RADIUS - r) / edge + 0.5, 0.0, 1.0)[..., None]
    pupil = np.array([14, 10, 8], dtype=np.float64)
    img = sclera * (1 - in_iris) + iris * in_iris
    img = img * (1 - in_pupil) + pupil * in_pupil
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
