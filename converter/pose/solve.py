"""MediaPipe Holistic landmarks (a `.pose` file) -> a Motion on an avatar skeleton.

The pieces, each its own module: `hand` fits the avatar's hand (bone lengths, joint ranges) to the
21 hand points by reprojection; `arm` places the wrist where the video shows it relative to the
shoulders and chooses depth and elbow swivel; `face` gives head angles and ARKit weights. This module
cleans the landmarks first (lost frames filled from their neighbours; never NaN, never a snap to
rest), smooths the solved angles (One Euro), resamples to the requested frame rate and assembles
joint rotations. Joints the file says nothing about keep the base pose (the dictionary's rest pose).

Depth: the fingerspelling lexicon's z is flattened to a constant, and MediaPipe's own hand z is
noisy. A component is treated as 2D when its z spread is under 2 % of its x/y spread; otherwise its
hand z enters the hand fit with a low weight (hand.DEPTH_WEIGHT) and its world z places the wrist.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..motion import Motion
from ..quat import quat_inv, quat_mul, twist_angle
from ..realize.resample import sample_many
from ..skeleton import Skeleton
from . import landmarks as lm
from .arm import image_to_world, solve_arm
from .face import solve_face
from .filter import fill_gaps, median3, one_euro, rate_limit, rate_limit_rotation
from .format import PoseFile
from .hand import HandFit, HandModel, fit_hand

MIN_TRACKED = 0.3  # a hand counts as signing when tracked in this share of frames at least
FLAT_DEPTH = 0.02
HEAD_SHARE_NECK = 0.4  # of a head turn, the neck's part
WRIST_BEND = np.radians(88.0)  # largest swing of the hand off the forearm (flexion, deviation)
FOREARM_TWIST = np.radians(110.0)  # largest pronation/supination from the rig's rest
# One Euro settings for solved angles at recording rate: jitter of a still hand goes, a letter's
# transition (~0.2 s) keeps its timing (cutoff rises with speed).
FILTER_MIN_CUTOFF, FILTER_BETA = 5.0, 1.0
# Finger joint parameters change at most this fast (rad/s): fast voluntary finger flexion peaks at
# about 1000-2000 deg/s (17-35 rad/s); blurred entry frames of a recording would otherwise flick.
FINGER_RATE = 16.0
# The hand's world rotation and the forearm's twist change at most this fast (rad/s, about 1400 deg/s):
# above what the held letters and their movements need (their fidelity is unchanged by it), below the
# spins a fit shows on the blurred frames where the hand enters the picture (up to 90 rad/s).
HAND_RATE = 25.0


class PoseSolveError(ValueError):
    """A file whose landmarks cannot drive the avatar; the message names the file."""


@dataclass(frozen=True)
class SolveOptions:
    fps: float = 60.0
    # The recording's dominant hand: "left" mirrors it onto the avatar's right hand; "auto" takes
    # the hand tracked in more frames of each file.
    signer_hand: str = "right"


def _is_flat(values: np.ndarray, known: np.ndarray) -> bool:
    v = values[known]
    if v.size == 0:
        return True
    spread_xy = np.ptp(v[..., :2].reshape(-1, 2), axis=0).max()
    return bool(np.ptp(v[..., 2]) < FLAT_DEPTH * max(spread_xy, 1e-9))


@dataclass
class _Prepared:
    """One file's cleaned landmarks in the avatar's front-view frame (mirrored when asked)."""

    pose: PoseFile
    T: int
    hands: dict[str, np.ndarray]  # side -> (T, 21, 2) pixels (x already mirrored)
    hand_conf: dict[str, np.ndarray]  # side -> (T, 21)
    hand_depth: dict[str, np.ndarray | None]
    body: np.ndarray  # (T, 33, 2)
    body_conf: np.ndarray  # (T, 33)
    world_depth: np.ndarray | None  # (T, 33) metres towards the camera, or None when flat
    world_width: float  # the signer's shoulder width in world landmarks (metres)
    face: np.ndarray | None  # (T, 478, 2) not mirrored
    mirror: bool


def _tracked_frames(pose: PoseFile, side: str) -> int:
    comp = pose.component(lm.HANDS[side])
    if comp is None or comp.data.shape[1] != lm.HAND_POINTS:
        return 0
    return int(((comp.confidence > 0).sum(axis=1) >= 15).sum())


def _signing_hand(pose: PoseFile, choice: str) -> str:
    """"right" or "left"; "auto" picks the hand tracked in more frames (right when equal)."""
    if choice != "auto":
        return choice
    return "left" if _tracked_frames(pose, "left") > _tracked_frames(pose, "right") else "right"


def _prepare(pose: PoseFile, options: SolveOptions) -> _Prepared:
    where = pose.path
    mirror = _signing_hand(pose, options.signer_hand) == "left"
    sx = -1.0 if mirror else 1.0
    body_c = pose.component(lm.POSE)
    if body_c is None:
        raise PoseSolveError(f"{where}: no {lm.POSE} component (MediaPipe Holistic body points)")
    if body_c.data.shape[1] < 25 or body_c.data.shape[2] < 2:
        raise PoseSolveError(f"{where}: {lm.POSE} has {body_c.data.shape[1]} points, expected 33")
    hands_present = {side: pose.component(name) for side, name in lm.HANDS.items()}
    if all(h is None for h in hands_present.values()):
        raise PoseSolveError(f"{where}: no hand components ({', '.join(lm.HANDS.values())}): "
                             "a sign needs the hand points")
    T = pose.frames
    body = body_c.data[..., :2] * [sx, 1.0]
    body_conf = body_c.confidence.copy()
    if mirror:  # the signer's left becomes the avatar's right
        swap = np.arange(body.shape[1])
        for a, b in ((11, 12), (13, 14), (15, 16), (17, 18), (19, 20), (21, 22), (23, 24)):
            swap[a], swap[b] = b, a
        body, body_conf = body[:, swap], body_conf[:, swap]
    for side in ("left", "right"):  # the shoulders scale and place everything
        idx = lm.SHOULDER[side]
        known = body_conf[:, idx] > 0
        if not known.any():
            raise PoseSolveError(f"{where}: the {side} shoulder is never tracked")
        body[:, idx] = fill_gaps(body[:, idx], known)
    hands, conf, depth = {}, {}, {}
    for side, comp in hands_present.items():
        target = ("left" if side == "right" else "right") if mirror else side
        if comp is None or comp.data.shape[1] != lm.HAND_POINTS:
            continue
        known = (comp.confidence > 0).sum(axis=1) >= 15  # a frame with most of the hand seen
        if known.mean() < MIN_TRACKED and target != "right":
            continue
        if not known.any():
            continue
        pts = fill_gaps(comp.data[..., :2] * [sx, 1.0], known)
        hands[target] = pts
        conf[target] = np.where(known[:, None], np.clip(comp.confidence, 0, 1), 0.25)
        has_z = comp.data.shape[2] >= 3 and not _is_flat(comp.data, known)
        depth[target] = fill_gaps(-comp.data[..., 2], known) if has_z else None
    if "right" not in hands:
        name = lm.HANDS["left" if mirror else "right"]
        raise PoseSolveError(f"{where}: the signing hand ({name}) is never tracked (all confidences 0)")
    world = pose.component(lm.WORLD)
    world_depth, world_width = None, 0.0
    if world is not None and world.data.shape[2] >= 3 and not _is_flat(world.data, world.confidence > 0.5):
        world_depth = -world.data[..., 2]
        world_width = float(np.median(np.linalg.norm(world.data[:, 11] - world.data[:, 12], axis=-1)))
        if mirror:
            world_depth = world_depth[:, swap]
    face_c = pose.component(lm.FACE)
    face = None
    if face_c is not None and face_c.data.shape[1] >= 468:
        known = (face_c.confidence > 0).mean(axis=1) > 0.5
        if known.any():
            face = fill_gaps(face_c.data[..., :2], known)
    return _Prepared(pose, T, hands, conf, depth, body, body_conf, world_depth, world_width, face, mirror)


def _filter_hand(fit: HandFit, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed finger parameters and hand orientations (as quaternions, one hemisphere)."""
    P = rate_limit(one_euro(median3(fit.params), fps, FILTER_MIN_CUTOFF, FILTER_BETA), fps, FINGER_RATE)
    q = Rotation.from_matrix(fit.orientation).as_quat()
    flip = np.concatenate([[1.0], np.sign(np.sum(q[1:] * q[:-1], axis=1))])
    q = q * np.cumprod(flip)[:, None]  # continuous sign
    q = one_euro(q, fps, FILTER_MIN_CUTOFF, FILTER_BETA)
    return P, rate_limit_rotation(q / np.linalg.norm(q, axis=1, keepdims=True), fps, HAND_RATE)


def solve_poses(poses: Sequence[PoseFile], skeleton: Skeleton, base: np.ndarray | None = None,
                options: SolveOptions | None = None) -> list[Motion]:
    """Motions on `skeleton` for several files; their hands are fitted in one batch (fast).
    `base` (J, 4): the local rotations of joints the files do not drive (default: the skeleton's rest).
    PoseSolveError naming the file when one cannot be used."""
    options = options or SolveOptions()
    prepared = [_prepare(p, options) for p in poses]
    arms = [{side: _solve_arm(p, skeleton, side) for side in p.hands} for p in prepared]
    models = {side: HandModel.from_skeleton(skeleton, side) for side in ("left", "right")}
    fits: dict[tuple[int, str], tuple[np.ndarray, np.ndarray]] = {}
    for side, model in models.items():
        items = [(k, p) for k, p in enumerate(prepared) if side in p.hands]
        if not items:
            continue
        lens = [p.T for _, p in items]
        starts = np.concatenate([[0], np.cumsum(lens)[:-1]])
        segments = [(int(a), int(a + n)) for a, n in zip(starts, lens, strict=True)]
        depths = [p.hand_depth[side] for _, p in items]
        depth = None if any(d is None for d in depths) else np.concatenate(depths)
        forearm = Rotation.from_quat(np.concatenate([arms[k][side].lower for k, _ in items])).as_matrix()
        hand_j = skeleton.role_index(side + "Hand")
        fit = fit_hand(model, np.concatenate([p.hands[side] for _, p in items]),
                       np.concatenate([p.hand_conf[side] for _, p in items]), depth, segments,
                       forearm=forearm, forearm_axis=skeleton.offsets[hand_j] / np.linalg.norm(
                           skeleton.offsets[hand_j]))
        for (k, p), (a, b) in zip(items, segments, strict=True):
            one = HandFit(fit.params[a:b], fit.orientation[a:b], fit.scale[a:b], fit.cost[a:b])
            fits[(k, side)] = _filter_hand(one, p.pose.fps)
    return [_assemble(p, skeleton, models, {s: fits[(k, s)] for s in p.hands}, arms[k], base, options)
            for k, p in enumerate(prepared)]


def solve_pose(pose: PoseFile, skeleton: Skeleton, base: np.ndarray | None = None,
               options: SolveOptions | None = None) -> Motion:
    return solve_poses([pose], skeleton, base, options)[0]


def _quat_about(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return Rotation.from_rotvec(np.asarray(angle)[:, None] * axis).as_quat()


def _body_frame(p: _Prepared, sk: Skeleton) -> tuple[np.ndarray, float, np.ndarray, float]:
    """Shoulder midpoint per frame (pixels, smoothed), metres per pixel, the avatar's shoulder
    midpoint and shoulder width (world)."""
    _, rest = sk.rest_world()
    ls, rs = lm.SHOULDER["left"], lm.SHOULDER["right"]
    shoulder_px = one_euro(0.5 * (p.body[:, ls] + p.body[:, rs]), p.pose.fps, 1.0, 0.3)
    width_px = np.linalg.norm(p.body[:, ls] - p.body[:, rs], axis=-1)
    left, right = rest[sk.role_index("leftUpperArm")], rest[sk.role_index("rightUpperArm")]
    width = float(np.linalg.norm(left - right))
    return shoulder_px, width / float(np.median(width_px)), 0.5 * (left + right), width


def _solve_arm(p: _Prepared, sk: Skeleton, side: str):
    """The arm of one signing hand: wrist where the hand's wrist point is, elbow towards its point."""
    T, fps = p.T, p.pose.fps
    shoulder_px, m_per_px, mid_world, width = _body_frame(p, sk)
    el_i, wr_i = lm.ELBOW[side], lm.WRIST[side]
    seen = p.body_conf[:, el_i] > 0.05
    if seen.any():
        elbow_xy = image_to_world(fill_gaps(p.body[:, el_i], seen), shoulder_px, m_per_px, mid_world)
    else:
        _, rest = sk.rest_world()
        elbow_xy = np.broadcast_to(rest[sk.role_index(side + "LowerArm")][:2], (T, 2)).copy()
    wrist_xy = one_euro(image_to_world(p.hands[side][:, 0], shoulder_px, m_per_px, mid_world), fps, 3.0, 2.0)
    depth = None
    if p.world_depth is not None:  # metres of the signer, scaled to the avatar's shoulders
        sh = p.world_depth[:, lm.SHOULDER[side]]
        scale = width / max(p.world_width, 1e-9)
        depth = ((p.world_depth[:, el_i] - sh) * scale, (p.world_depth[:, wr_i] - sh) * scale)
    return solve_arm(sk, side, elbow_xy, wrist_xy, np.clip(p.body_conf[:, el_i], 0.05, 1.0), fps, depth)


def _assemble(p: _Prepared, sk: Skeleton, models: dict[str, HandModel],
              hands: dict[str, tuple[np.ndarray, np.ndarray]], arms: dict, base: np.ndarray | None,
              options: SolveOptions) -> Motion:
    T, fps = p.T, p.pose.fps
    rot = np.broadcast_to(sk.rest_rotations if base is None else base, (T, sk.joint_count, 4)).copy()
    ls, rs = lm.SHOULDER["left"], lm.SHOULDER["right"]
    # spine: the shoulder line's roll relative to the clip's median, shared by three joints
    d = p.body[:, ls] - p.body[:, rs]
    roll = np.arctan2(d[:, 1], d[:, 0])
    roll = np.clip(one_euro(roll - np.median(roll), fps, 1.0, 0.3), -np.radians(10), np.radians(10))
    for role in ("spine", "chest", "upperChest"):
        if sk.has_role(role):
            j = sk.role_index(role)
            rot[:, j] = quat_mul(rot[:, j], _quat_about(np.array([0.0, 0.0, 1.0]), -roll / 3))
    # head and face
    face = np.zeros((T, 52))
    if p.face is not None:
        head, face = solve_face(p.face)
        head = one_euro(head, fps, 1.0, 0.3)
        if p.mirror:
            head = head * [1.0, -1.0, -1.0]
            face = _swap_face_sides(face)
        # yaw about +Y (towards the signer's left), then pitch about +X (chin down), then roll
        # about -Z (the head's top towards the signer's left shoulder)
        turn = Rotation.from_euler("YXZ", head[:, [1, 0, 2]] * [1.0, 1.0, -1.0]).as_rotvec()
        for role, share in (("neck", HEAD_SHARE_NECK), ("head", 1 - HEAD_SHARE_NECK)):
            if sk.has_role(role):
                j = sk.role_index(role)
                rot[:, j] = quat_mul(rot[:, j], Rotation.from_rotvec(turn * share).as_quat())
        face = one_euro(face, fps, 2.0, 0.5).clip(0.0, 1.0)
    world_q, _ = sk.fk(rot)
    for side, (params, hand_q) in hands.items():
        model = models[side]
        arm = arms[side]
        up_j, lo_j, hand_j = (sk.role_index(side + r) for r in ("UpperArm", "LowerArm", "Hand"))
        parent = world_q[:, sk.parents[up_j]]
        # The wrist kept in its range (swing <= WRIST_BEND, twist <= FOREARM_TWIST; a frame the fit
        # got wrong bends no further), and half the twist given to the elbow joint, as a forearm does.
        axis = sk.offsets[hand_j] / np.linalg.norm(sk.offsets[hand_j])
        hand_local = quat_mul(quat_inv(arm.lower), hand_q)
        raw = twist_angle(hand_local, axis)
        # unwrapped along the clip (a twist near half a turn does not flip sides from frame to frame)
        twist = np.unwrap(raw)
        twist = twist - 2 * np.pi * np.round(np.median(twist) / (2 * np.pi))
        twist = np.clip(rate_limit(twist, fps, HAND_RATE), -FOREARM_TWIST, FOREARM_TWIST)
        swing = Rotation.from_quat(quat_mul(hand_local, _quat_about(axis, -raw)))
        sv = swing.as_rotvec()
        size = np.linalg.norm(sv, axis=1, keepdims=True)
        sv = sv * np.minimum(1.0, WRIST_BEND / np.maximum(size, 1e-9))
        hand_local = quat_mul(Rotation.from_rotvec(sv).as_quat(), _quat_about(axis, twist))
        lower = quat_mul(arm.lower, _quat_about(axis, 0.5 * twist))
        rot[:, up_j] = quat_mul(quat_inv(parent), arm.upper)
        rot[:, lo_j] = quat_mul(quat_inv(arm.upper), lower)
        rot[:, hand_j] = quat_mul(_quat_about(axis, -0.5 * twist), hand_local)
        R = Rotation.from_matrix(model.joint_rotations(params).reshape(-1, 3, 3)).as_quat().reshape(T, 15, 4)
        for k, role in enumerate(model.roles[1:]):
            if sk.has_role(role):
                rot[:, sk.role_index(role)] = R[:, k]
    rot /= np.linalg.norm(rot, axis=-1, keepdims=True)
    motion = Motion(skeleton=sk, fps=fps, rotations=rot,
                    root_translation=np.broadcast_to(sk.offsets[0], (T, 3)).copy(), face=face)
    return resample(motion, options.fps)


def _swap_face_sides(face: np.ndarray) -> np.ndarray:
    from ..face import ARKIT_BLENDSHAPES, FACE_INDEX

    out = face.copy()
    for name in ARKIT_BLENDSHAPES:
        if name.endswith("Left"):
            other = name[:-4] + "Right"
            a, b = FACE_INDEX[name], FACE_INDEX[other]
            out[:, a], out[:, b] = face[:, b], face[:, a]
    return out


def resample(motion: Motion, fps: float) -> Motion:
    """The motion at another frame rate over the same duration (rotations by slerp)."""
    if abs(motion.fps - fps) < 1e-9 or motion.frames < 2:
        return motion
    frames = int(round(motion.duration * fps)) + 1
    pos = np.arange(frames) / fps * motion.fps
    rot, root, face = sample_many([motion], np.zeros(frames, dtype=np.int64), pos)
    return Motion(skeleton=motion.skeleton, fps=fps, rotations=rot, root_translation=root, face=face)
