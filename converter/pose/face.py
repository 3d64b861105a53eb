"""Head orientation and a few ARKit face weights from MediaPipe face-mesh points (2D suffices).

Every measure is taken relative to the clip's most neutral frame (the frame whose measures are
closest to the clip's medians), so a signer's resting face is the avatar's neutral face. Head: roll
from the eye line, yaw from the nose's sideways offset within the face outline, pitch from the
nose's height between eyes and chin. Weights (0..1, clipped): jawOpen (inner-lip gap), eyeBlink
L/R (lid gap / eye width), browInnerUp and browDown L/R (brow height above the eye), mouthSmile L/R
(corner rise and mouth width), mouthPucker (mouth narrowing), cheekPuff (cheek width).
"""

from __future__ import annotations

import numpy as np

from ..face import FACE_INDEX
from . import landmarks as lm

HEAD_LIMIT = np.radians((25.0, 40.0, 25.0))  # pitch, yaw, roll: what a signer's head does


def _dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a - b, axis=-1)


def face_measures(points: np.ndarray) -> dict[str, np.ndarray]:
    """Scale-free measures (T,) of face points (T, 478, 2), in face heights."""
    p = points
    height = _dist(p[:, lm.FOREHEAD], p[:, lm.CHIN]) + 1e-9
    m: dict[str, np.ndarray] = {}
    for side in ("left", "right"):
        outer, inner, up, low = lm.EYE[side]
        width = _dist(p[:, outer], p[:, inner]) + 1e-9
        m[f"eye_{side}"] = _dist(p[:, up], p[:, low]) / width
        eye_y = 0.5 * (p[:, up, 1] + p[:, low, 1])
        m[f"brow_{side}"] = (eye_y - p[:, lm.BROW_MID[side], 1]) / height
        m[f"brow_inner_{side}"] = (eye_y - p[:, lm.BROW_INNER[side], 1]) / height
        centre_y = 0.5 * (p[:, lm.LIP_INNER_UPPER, 1] + p[:, lm.LIP_INNER_LOWER, 1])
        m[f"corner_{side}"] = (centre_y - p[:, lm.MOUTH_CORNER[side], 1]) / height
    m["jaw"] = _dist(p[:, lm.LIP_INNER_UPPER], p[:, lm.LIP_INNER_LOWER]) / height
    m["mouth_width"] = _dist(p[:, lm.MOUTH_CORNER["left"]], p[:, lm.MOUTH_CORNER["right"]]) / height
    m["cheeks"] = _dist(p[:, lm.CHEEK["left"]], p[:, lm.CHEEK["right"]]) / height
    eyes = 0.5 * (p[:, lm.EYE["left"][0]] + p[:, lm.EYE["right"][0]])
    d = p[:, lm.EYE["left"][0]] - p[:, lm.EYE["right"][0]]
    m["roll"] = np.arctan2(d[:, 1], d[:, 0])
    left, right = p[:, lm.CHEEK_EDGE["left"], 0], p[:, lm.CHEEK_EDGE["right"], 0]
    m["yaw"] = (p[:, lm.NOSE_TIP, 0] - 0.5 * (left + right)) / np.maximum(left - right, 1e-9)
    m["pitch"] = (p[:, lm.NOSE_TIP, 1] - eyes[:, 1]) / np.maximum(p[:, lm.CHIN, 1] - eyes[:, 1], 1e-9)
    return m


def neutral_frame(m: dict[str, np.ndarray]) -> int:
    """The frame whose measures are nearest the clip's medians (in units of each measure's spread)."""
    dev = [np.abs(v - np.median(v)) / (np.std(v) + 1e-6) for v in m.values()]
    return int(np.argmin(np.sum(dev, axis=0)))


def solve_face(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face points (T, 478, 2) image pixels -> head angles (T, 3) radians (pitch down +, yaw to the
    signer's left +, roll towards the signer's left shoulder +) and ARKit weights (T, 52)."""
    m = face_measures(points)
    k = neutral_frame(m)
    d = {name: v - v[k] for name, v in m.items()}
    T = points.shape[0]
    face = np.zeros((T, len(FACE_INDEX)))

    def put(name: str, value: np.ndarray) -> None:
        face[:, FACE_INDEX[name]] = np.clip(value, 0.0, 1.0)

    put("jawOpen", d["jaw"] / 0.12)
    put("mouthPucker", -d["mouth_width"] / 0.08)
    put("cheekPuff", d["cheeks"] / 0.06)
    brows = []
    for side, arkit in (("left", "Left"), ("right", "Right")):
        put(f"eyeBlink{arkit}", -d[f"eye_{side}"] / max(m[f"eye_{side}"][k], 1e-6) * 1.3)
        put(f"browDown{arkit}", -d[f"brow_{side}"] / 0.025)
        put(f"mouthSmile{arkit}", d[f"corner_{side}"] / 0.04 + d["mouth_width"] / 0.1)
        brows.append(d[f"brow_inner_{side}"])
    put("browInnerUp", np.mean(brows, axis=0) / 0.03)
    # Facing us, a tilt towards the signer's left shoulder lowers their left eye (image right): the
    # eye line turns clockwise in the image (y down), a positive image angle.
    head = np.stack([d["pitch"] * 1.6, np.arcsin(np.clip(2 * d["yaw"], -1, 1)), d["roll"]], axis=-1)
    return np.clip(head, -HEAD_LIMIT, HEAD_LIMIT), face
