"""MediaPipe Holistic landmark names and the indices the solver uses (as pose-format names them)."""

from __future__ import annotations

POSE = "POSE_LANDMARKS"
FACE = "FACE_LANDMARKS"
WORLD = "POSE_WORLD_LANDMARKS"
HANDS = {"left": "LEFT_HAND_LANDMARKS", "right": "RIGHT_HAND_LANDMARKS"}  # the signer's own sides

# Pose landmarks (33): the signer's sides.
SHOULDER = {"left": 11, "right": 12}
ELBOW = {"left": 13, "right": 14}
WRIST = {"left": 15, "right": 16}
HIP = {"left": 23, "right": 24}

# Face mesh (468 + 10 iris points): the signer's sides.
EYE = {  # outer corner, inner corner, upper lid, lower lid
    "right": (33, 133, 159, 145),
    "left": (263, 362, 386, 374),
}
BROW_INNER = {"right": 107, "left": 336}
BROW_MID = {"right": 105, "left": 334}
MOUTH_CORNER = {"right": 61, "left": 291}
LIP_INNER_UPPER, LIP_INNER_LOWER = 13, 14
FOREHEAD, CHIN, NOSE_TIP = 10, 152, 1
CHEEK_EDGE = {"right": 234, "left": 454}
CHEEK = {"right": 50, "left": 280}

HAND_POINTS = 21
HAND_WRIST, HAND_MIDDLE_MCP = 0, 9
