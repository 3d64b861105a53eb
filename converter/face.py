"""The 52 ARKit blendshape names, in Apple's order: the columns of every face-weight array."""

ARKIT_BLENDSHAPES: tuple[str, ...] = (
    "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft",
    "eyeSquintLeft", "eyeWideLeft",
    "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
    "eyeSquintRight", "eyeWideRight",
    "jawForward", "jawLeft", "jawRight", "jawOpen",
    "mouthClose", "mouthFunnel", "mouthPucker", "mouthLeft", "mouthRight",
    "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft", "mouthFrownRight",
    "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
    "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper",
    "mouthPressLeft", "mouthPressRight", "mouthLowerDownLeft", "mouthLowerDownRight",
    "mouthUpperUpLeft", "mouthUpperUpRight",
    "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight",
    "cheekPuff", "cheekSquintLeft", "cheekSquintRight",
    "noseSneerLeft", "noseSneerRight", "tongueOut",
)
assert len(ARKIT_BLENDSHAPES) == 52
FACE_INDEX: dict[str, int] = {n: i for i, n in enumerate(ARKIT_BLENDSHAPES)}


def mirror_face_columns() -> list[int]:
    """Column permutation that swaps Left and Right shapes (for a left-handed signer)."""
    def other(n: str) -> str:
        if n.endswith("Left"):
            return n[:-4] + "Right"
        if n.endswith("Right"):
            return n[:-5] + "Left"
        if n == "jawLeft":
            return "jawRight"
        if n == "jawRight":
            return "jawLeft"
        return n
    out = []
    for n in ARKIT_BLENDSHAPES:
        m = other(n)
        if m == n and n in ("mouthLeft", "mouthRight"):
            m = "mouthRight" if n == "mouthLeft" else "mouthLeft"
        out.append(FACE_INDEX[m])
    return out
