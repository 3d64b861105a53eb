"""Analytic two-bone IK and bone aiming, batched over frames (pure functions, numpy + scipy).

API
---
`solve_two_bone(root, target, upper_length, lower_length, pole, ...) -> TwoBoneSolution`
    root (T, 3)     world position of the chain's root (the shoulder joint).
    target (T, 3)   wanted world position of the chain's end (the wrist).
    upper_length, lower_length   bone lengths (metres): scalars or (T,).
    pole (T, 3) or (3,)   swivel hint: a *point* the elbow should bend towards, e.g. the recorded
                    elbow position (keeps the recorded swivel). `pole_is_direction=True` reads it as
                    a direction from the root instead (e.g. "down and back" for authoring).
    fallback_pole   direction used where the hint is (nearly) on the root-target line; blended in
                    smoothly so the swivel never jumps. Default: world -Y (elbow down).
    max_extension   fraction of full reach the chain may use (< 1: never locks straight).
    soft_start      fraction of full reach where the soft clamp begins: targets beyond it are
                    pulled in along a C1-smooth exponential curve that approaches, never passes,
                    `max_extension` (no pop, no hyper-extension).
    Returns `TwoBoneSolution`: `elbow` (T, 3), `wrist` (T, 3) (the reached target), `upper_dir`,
    `lower_dir` (T, 3) unit bone directions, `bend_dir` (T, 3) unit direction of the elbow away
    from the root-target line, `reached` (T,) bool (False where the target was clamped), and
    `.rotations(rest_upper_dir, rest_lower_dir, rest_bend_dir) -> (upper, lower)` world rotations
    (scipy Rotation, T each) carrying a rest chain (its bone directions and the side its elbow
    bends to) onto the solution.
    Continuity: the elbow lies in the plane through the root-target line and the hint, on the
    hint's side, so a continuous hint gives a continuous swivel: the elbow never flips.

`swing(from_dirs, to_dirs) -> Rotation`: minimal rotations carrying unit vectors onto others.

`aim_chain(skeleton, chain, directions, reference_world) -> (local, world)`
    Local rotations (T, n, 4) for a parent-to-child joint chain so that each joint's bone (towards
    its first child in the chain, or its child's rest offset) points along `directions` (T, n, 3),
    each reached by the minimal swing from the bone's direction in `reference_world` (T, J, 4, the
    world rotations of the pose being edited, e.g. the recorded one): the reference's twist about
    the bone is kept. With the reference's own directions it returns the reference exactly.
    `world` (T, n, 4) are the new world rotations of the chain joints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .quat import cross, norm, quat_mul, quat_rotate
from .skeleton import Skeleton

_EPS = 1e-9


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, _EPS)


def _perp(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Component of v perpendicular to the unit `axis`."""
    return v - np.sum(v * axis, axis=-1, keepdims=True) * axis


def _any_perp(axis: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to each unit `axis` (for degenerate cases only)."""
    helper = np.where(np.abs(axis[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    return _unit(np.cross(axis, helper))


def _frames(a: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Orthonormal matrices with columns (a, n, a x n) from unit a and unit n perpendicular to a."""
    return np.stack([a, n, np.cross(a, n)], axis=-1)


def swing(from_dirs: np.ndarray, to_dirs: np.ndarray) -> Rotation:
    """Minimal rotations carrying the directions `from_dirs` onto `to_dirs` (..., 3), flattened."""
    a = _unit(np.asarray(from_dirs, dtype=float)).reshape(-1, 3)
    b = _unit(np.asarray(to_dirs, dtype=float)).reshape(-1, 3)
    a, b = np.broadcast_arrays(a, b)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis, axis=-1)
    c = np.sum(a * b, axis=-1)
    angle = np.arctan2(s, c)
    axis = axis / np.maximum(s, 1e-300)[:, None]
    flat = s < 1e-12
    if flat.any():  # (anti)parallel: any axis perpendicular to a is minimal
        axis[flat] = _any_perp(a[flat])
    return Rotation.from_rotvec(axis * angle[:, None])


def swing_q(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """`swing` as xyzw arrays (..., 4) for directions a, b (..., 3) (the hot paths avoid Rotation)."""
    a = a / norm(a)
    b = b / norm(b)
    axis = cross(a, b)
    s = norm(axis)
    c = np.einsum("...i,...i->...", a, b)[..., None]
    half = 0.5 * np.arctan2(s, c)
    if np.any((s < 1e-12) & (c < 0)):  # antiparallel: the general routine picks an axis
        return swing(a, b).as_quat().reshape(a.shape[:-1] + (4,))
    return np.concatenate([axis / np.maximum(s, 1e-300) * np.sin(half), np.cos(half)], axis=-1)


@dataclass(frozen=True)
class TwoBoneSolution:
    root: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    upper_dir: np.ndarray
    lower_dir: np.ndarray
    bend_dir: np.ndarray
    reached: np.ndarray

    @property
    def plane_normal(self) -> np.ndarray:
        """Unit normal of the arm plane (root-target line x bend direction)."""
        return _unit(np.cross(_unit(self.wrist - self.root), self.bend_dir))

    def rotations(
        self, rest_upper_dir: np.ndarray, rest_lower_dir: np.ndarray, rest_bend_dir: np.ndarray
    ) -> tuple[Rotation, Rotation]:
        """World rotations of the upper and lower bones carrying a rest chain onto the solution.

        The rest chain is given by its bone directions and the direction its elbow bends towards
        (any vector not along the upper bone; only its component across the arm matters).
        """
        ru, rl = _unit(np.asarray(rest_upper_dir, float)), _unit(np.asarray(rest_lower_dir, float))
        rb = np.asarray(rest_bend_dir, float)
        n0 = _unit(np.cross(ru, rb))  # rest plane normal (rest chain may be straight)
        n = self.plane_normal
        T = len(self.elbow)
        m_rest_u = np.broadcast_to(_frames(ru, _unit(_perp(n0, ru))), (T, 3, 3))
        m_rest_l = np.broadcast_to(_frames(rl, _unit(_perp(n0, rl))), (T, 3, 3))
        m_u = _frames(self.upper_dir, _unit(_perp(n, self.upper_dir)))
        m_l = _frames(self.lower_dir, _unit(_perp(n, self.lower_dir)))
        upper = Rotation.from_matrix(m_u @ np.swapaxes(m_rest_u, -1, -2))
        lower = Rotation.from_matrix(m_l @ np.swapaxes(m_rest_l, -1, -2))
        return upper, lower

    def carry(
        self,
        upper_world: np.ndarray,
        lower_world: np.ndarray,
        recorded_upper_dir: np.ndarray,
        recorded_lower_dir: np.ndarray,
        hinge_bend: tuple[float, float] = (0.05, 0.17),
    ) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (T, 4) of the two bones carried from a recorded pose onto the solution,
        the elbow kept a hinge: each bone turns so that its direction and the recorded arm plane
        (upper x lower) reach the solution's, so the lower bone's rotation relative to the upper
        changes only about the recorded hinge axis (flexion), and the upper bone's twist follows the
        new swivel. Where the recorded arm was (nearly) straight its plane is undefined: between the
        `hinge_bend` sines of its bend angle the turn fades to the minimal swing (twist kept)."""
        ru, rl = _unit(np.asarray(recorded_upper_dir, float)), _unit(np.asarray(recorded_lower_dir, float))
        rec_n = cross(ru, rl)
        bent = np.linalg.norm(rec_n, axis=-1)
        w = _smoothstep((bent - hinge_bend[0]) / (hinge_bend[1] - hinge_bend[0]))
        rec_n = rec_n / np.maximum(bent, 1e-12)[:, None]
        new_n = _unit(cross(self.upper_dir, self.lower_dir))  # the same sense as rec_n
        out = []
        for rec_dir, new_dir, world in ((ru, self.upper_dir, upper_world), (rl, self.lower_dir, lower_world)):
            sw = swing_q(rec_dir, new_dir)
            turned = quat_rotate(sw, rec_n)
            half = 0.5 * w * signed_angle(turned, new_n, new_dir)
            twist = np.concatenate([new_dir * np.sin(half)[:, None], np.cos(half)[:, None]], axis=-1)
            out.append(quat_mul(quat_mul(twist, sw), np.asarray(world, float)))
        return out[0], out[1]


def soft_reach(
    distance: np.ndarray, reach: np.ndarray, soft_start: float, max_extension: float
) -> np.ndarray:
    """Distances pulled smoothly inside `max_extension * reach` (identity below `soft_start * reach`)."""
    d = np.asarray(distance, float)
    start = soft_start * reach
    room = (max_extension - soft_start) * reach
    over = np.maximum(d - start, 0.0)
    # start + room * (1 - exp(-over / room)): slope 1 at `start`, tends to start + room, never beyond.
    return np.where(d > start, start + room * -np.expm1(-over / np.maximum(room, _EPS)), d)


def _chain(root, target, upper_length, lower_length, soft_start: float, max_extension: float):
    """Inputs of a two-bone solve broadcast to T frames and checked: root, target (T, 3), the bone
    lengths (T,), the root-target vectors and their lengths."""
    root = np.atleast_2d(np.asarray(root, float))
    target = np.atleast_2d(np.asarray(target, float))
    T = max(len(root), len(target))
    root = np.broadcast_to(root, (T, 3))
    target = np.broadcast_to(target, (T, 3))
    l1 = np.broadcast_to(np.asarray(upper_length, float), (T,))
    l2 = np.broadcast_to(np.asarray(lower_length, float), (T,))
    if not (np.all(l1 > 0) and np.all(l2 > 0)):
        raise ValueError("bone lengths must be positive")
    if not 0 < soft_start < max_extension <= 1:
        raise ValueError("need 0 < soft_start < max_extension <= 1")
    to_target = target - root
    return root, target, l1, l2, to_target, np.linalg.norm(to_target, axis=-1)


def _reachable(dist, l1, l2, soft_start: float, max_extension: float):
    """Root-wrist distances the chain takes (soft clamp at full reach, at least the folded arm's)
    and where that is the asked one."""
    reach = l1 + l2
    d = soft_reach(dist, reach, soft_start, max_extension)
    d = np.maximum(d, np.abs(l1 - l2) + 1e-6 * reach)  # folded arm: the closest reachable distance
    return d, np.abs(d - dist) < 1e-12


def _bend_direction(hint: np.ndarray, axis: np.ndarray, fallback: np.ndarray,
                    floor: np.ndarray) -> np.ndarray:
    """Unit direction across the unit `axis` towards `hint`, blended towards `fallback` where the hint
    (nearly) lies along the axis, so that it stays continuous when the hint crosses the axis."""
    across = _perp(hint, axis)
    size = np.linalg.norm(across, axis=-1)
    scale = 0.05 * np.maximum(np.linalg.norm(hint, axis=-1), floor)
    w = np.clip(size / scale, 0.0, 1.0)[:, None]
    w = w * w * (3 - 2 * w)  # smoothstep
    fb = _perp(fallback, axis)
    lost = np.linalg.norm(fb, axis=-1) < 1e-6
    fb = _unit(fb)
    if lost.any():  # the fallback itself lies along the arm
        fb[lost] = _any_perp(axis[lost])
    return _unit(w * _unit(across) + (1 - w) * fb)


def _elbow_circle(l1: np.ndarray, l2: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the elbow circle lies for a root-wrist distance d: its centre's distance along the axis
    from the root, and its radius (law of cosines)."""
    a = (l1**2 - l2**2 + d**2) / (2 * d)
    return a, np.sqrt(np.maximum(l1**2 - a**2, 0.0))


def solve_two_bone(
    root: np.ndarray,
    target: np.ndarray,
    upper_length: float | np.ndarray,
    lower_length: float | np.ndarray,
    pole: np.ndarray,
    *,
    pole_is_direction: bool = False,
    fallback_pole: np.ndarray | Sequence[float] = (0.0, -1.0, 0.0),
    max_extension: float = 0.999,
    soft_start: float = 0.97,
) -> TwoBoneSolution:
    """Analytic two-bone IK (law of cosines), batched over frames. See the module docstring."""
    root, target, l1, l2, to_target, dist = _chain(root, target, upper_length, lower_length,
                                                  soft_start, max_extension)
    T = len(root)
    pole = np.broadcast_to(np.asarray(pole, float), (T, 3))
    hint = pole if pole_is_direction else pole - root
    fallback = np.broadcast_to(_unit(np.asarray(fallback_pole, float)), (T, 3))
    # Where the target sits on the root, aim along the hint so the chain still has an axis.
    axis = np.where((dist > 1e-9)[:, None], to_target / np.maximum(dist, 1e-300)[:, None], _unit(hint))

    reach = l1 + l2
    d, reached = _reachable(dist, l1, l2, soft_start, max_extension)

    bend = _bend_direction(hint, axis, fallback, 0.05 * reach)
    a, h = _elbow_circle(l1, l2, d)
    elbow = root + a[:, None] * axis + h[:, None] * bend
    wrist = root + d[:, None] * axis
    return TwoBoneSolution(
        root=np.asarray(root),
        elbow=elbow,
        wrist=wrist,
        upper_dir=_unit(elbow - root),
        lower_dir=_unit(wrist - elbow),
        bend_dir=bend,
        reached=reached,
    )


def aim_chain(
    skeleton: Skeleton,
    chain: Sequence[int],
    directions: np.ndarray,
    reference_world: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Local (T, n, 4) and world (T, n, 4) rotations aiming each chain bone along `directions`.

    `chain` lists joint indices parent to child (each one's parent is the previous, except the
    first); bone i points to chain[i + 1], the last one to its first child in the skeleton.
    """
    chain = list(chain)
    ref = np.asarray(reference_world, float)
    dirs = np.asarray(directions, float)
    T = ref.shape[0]
    for i in range(1, len(chain)):
        if skeleton.parents[chain[i]] != chain[i - 1]:
            raise ValueError("aim_chain needs a parent-to-child chain")
    bones = []
    for i, j in enumerate(chain):
        if i + 1 < len(chain):
            bones.append(skeleton.offsets[chain[i + 1]])
        else:
            kids = skeleton.children(j)
            if len(kids) == 0:
                raise ValueError(f"joint {skeleton.names[j]} has no child to define its bone")
            bones.append(skeleton.offsets[kids[0]])
    bones = np.asarray(bones)  # (n, 3) bone vectors in each joint's own frame
    ref_rot = Rotation.from_quat(ref[:, chain].reshape(-1, 4))
    cur = ref_rot.apply(np.tile(bones, (T, 1)))
    new_world = swing(cur, dirs.reshape(-1, 3)) * ref_rot
    world_q = new_world.as_quat().reshape(T, len(chain), 4)
    parent0 = skeleton.parents[chain[0]]
    first = ref[:, parent0 : parent0 + 1] if parent0 >= 0 else np.tile([0.0, 0, 0, 1], (T, 1, 1))
    parents_w = np.concatenate([first, world_q[:, :-1]], axis=1)
    local = (Rotation.from_quat(parents_w.reshape(-1, 4)).inv() * new_world).as_quat()
    return local.reshape(T, len(chain), 4), world_q


# -- elbow swivel ------------------------------------------------------------------------------------
# The swivel is the elbow's rotation about the root-wrist axis. Angles here are measured from the
# *natural* bend direction (`natural_bend`), positive counter-clockwise about the axis (root -> wrist).


def transport(v: np.ndarray, a_from: np.ndarray, a_to: np.ndarray) -> np.ndarray:
    """v (..., 3) turned by the minimal rotation carrying the unit axis `a_from` onto `a_to` (parallel
    transport: a direction across the first axis stays across the second with the least turn)."""
    c = cross(a_from, a_to)
    k = 1.0 + np.sum(a_from * a_to, axis=-1, keepdims=True)
    cv = cross(c, v)
    return v + cv + cross(c, cv) / np.maximum(k, 1e-9)


def signed_angle(u: np.ndarray, v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Angle (...,) from u to v about the unit `axis`, in (-pi, pi] (u, v taken across the axis)."""
    return np.arctan2(np.sum(axis * cross(u, v), axis=-1), np.sum(u * v, axis=-1))


def natural_bend(root: np.ndarray, target: np.ndarray, pole: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Unit bend directions (T, 3) of the natural elbow: the point of the elbow circle furthest along
    the direction `pole` (T, 3) or (3,), e.g. down and out of the body; towards `fallback` where
    the arm points along the pole (blended in smoothly, as in `solve_two_bone`)."""
    axis = _unit(np.asarray(target, float) - np.asarray(root, float))
    T = len(axis)
    pole = np.broadcast_to(np.asarray(pole, float), (T, 3))
    fallback = np.broadcast_to(_unit(np.asarray(fallback, float)), (T, 3))
    return _bend_direction(pole, axis, fallback, np.ones(T))


def swivel_of(root: np.ndarray, wrist: np.ndarray, elbow: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Swivel angles (T,) of elbows about their root-wrist axes, from the bend direction `reference`."""
    axis = _unit(wrist - root)
    return signed_angle(_unit(_perp(reference, axis)), _unit(_perp(elbow - root, axis)), axis)


@dataclass(frozen=True)
class HalfSpace:
    """Where the elbow may go: dot(p - point, normal) <= allowance (per frame). For example the body's
    back plane with `normal` pointing backwards and allowance 0: the elbow stays in front of it."""

    point: np.ndarray  # (T, 3) or (3,)
    normal: np.ndarray  # (T, 3) or (3,), unit
    allowance: np.ndarray | float = 0.0  # (T,) or scalar, metres
    soft: float = 0.02  # m: the limit is approached along a C1 curve starting this far before it


@dataclass(frozen=True)
class SwivelSolution(TwoBoneSolution):
    swivel: np.ndarray = None  # (T,) radians from the natural bend direction
    kept: np.ndarray = None  # (T,) 0..1: how much of the recorded swivel was kept
    limited: np.ndarray = None  # (T,) bool: the half-space moved the elbow


LIMIT_EASE = 3  # frames: half-width of the easing around limited swivels


def _unwrap(angle: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """np.unwrap along each run of equal `seg` (every run starts from its own first angle). Each run
    is summed on its own: a run's swivel does not depend, even in its rounding, on the runs before
    it in the batch (converter/realize/pieces.py computes runs apart and compares)."""
    step = np.diff(angle)
    step = (step + np.pi) % (2 * np.pi) - np.pi
    cut = np.flatnonzero(seg[1:] != seg[:-1]) + 1
    out = np.empty_like(angle, dtype=float)
    for a, b in zip(np.r_[0, cut], np.r_[cut, len(angle)], strict=True):  # a loop over runs, not frames
        out[a] = angle[a]
        out[a + 1 : b] = angle[a] + np.cumsum(step[a : b - 1])
    return out


def _smooth(x: np.ndarray, seg: np.ndarray, half: int) -> np.ndarray:
    """x averaged with a triangular kernel of half-width `half` frames, within each run of `seg`."""
    n = len(x)
    acc, weight = np.zeros(n), np.zeros(n)
    for k in range(-half, half + 1):
        w = half + 1 - abs(k)
        lo, hi = max(0, -k), min(n, n - k)
        if hi <= lo:
            continue
        same = seg[lo:hi] == seg[lo + k : hi + k]
        acc[lo:hi] += w * same * x[lo + k : hi + k]
        weight[lo:hi] += w * same
    return acc / np.maximum(weight, 1e-12)


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def solve_two_bone_swivel(
    root: np.ndarray,
    target: np.ndarray,
    upper_length: float,
    lower_length: float,
    *,
    recorded_elbow: np.ndarray,
    recorded_wrist: np.ndarray,
    pole: np.ndarray,
    fallback_pole: np.ndarray,
    keep_out: HalfSpace | None = None,
    keep_bend: tuple[float, float] = (0.03, 0.12),
    keep_near: float = 0.1,
    follow_natural: float = 1.0,
    segments: np.ndarray | None = None,
    max_extension: float = 0.999,
    soft_start: float = 0.97,
) -> SwivelSolution:
    """Two-bone IK that chooses the swivel like a person (batched over consecutive frames).

    1. The recorded swivel is kept: the recorded bend direction (the elbow of `recorded_elbow` across
       the root-`recorded_wrist` axis) is carried to the new axis by the minimal rotation between the
       axes, then turned on by as much as the natural bend direction (`natural_bend` with `pole`,
       `fallback_pole`) turns between the two axes (`follow_natural`, 1: the recording's offset from
       the natural swivel is kept; faded out where the pole lies nearly along either axis and the
       natural direction is ill-defined). The recorded pose comes back exactly when the target is
       the recorded wrist.
    2. Where the recorded arm was (nearly) straight its swivel says nothing: between the recorded
       bend strengths `keep_bend` (sine of the angle between the upper bone and the root-wrist line)
       the offset fades to 0 (the natural swivel), the more so the further the wrist moves (fully from
       `keep_near` metres on; 0: by the bend alone): a small move keeps the recorded swivel, no move
       gives the recorded arm.
    3. `keep_out`: the elbow stays inside a half-space (e.g. in front of the back plane); an elbow
       beyond it turns towards the natural swivel just far enough (softly, `HalfSpace.soft`), or to
       the least-deep swivel where even the natural one is beyond.
    The frames are consecutive, or runs of consecutive frames numbered by `segments` (T,): the swivel
    is unwrapped along each run (no flips from one frame to the next), and where the half-space
    moves faster than the elbow can follow it from the side it was on (a fast move), the swivel is
    eased over a few frames (LIMIT_EASE) around the frames it limits. The reach is clamped as in
    `solve_two_bone`. Returns a `SwivelSolution` (a `TwoBoneSolution` with the swivel).
    """
    root, target, l1, l2, to_target, dist = _chain(root, target, upper_length, lower_length,
                                                  soft_start, max_extension)
    T = len(root)
    rec_elbow = np.broadcast_to(np.asarray(recorded_elbow, float), (T, 3))
    rec_wrist = np.broadcast_to(np.asarray(recorded_wrist, float), (T, 3))
    rec_axis = _unit(rec_wrist - root)
    axis = np.where((dist > 1e-9)[:, None], to_target / np.maximum(dist, 1e-300)[:, None], rec_axis)
    d, reached = _reachable(dist, l1, l2, soft_start, max_extension)
    along, radius = _elbow_circle(l1, l2, d)
    centre = root + along[:, None] * axis

    fallback = np.broadcast_to(_unit(np.asarray(fallback_pole, float)), (T, 3))
    nat = _bend_direction(np.broadcast_to(np.asarray(pole, float), (T, 3)), axis, fallback, np.ones(T))
    side = cross(axis, nat)  # swivel +90 degrees
    rec_across = _perp(rec_elbow - root, rec_axis)
    strength = np.linalg.norm(rec_across, axis=-1) / l1
    # The recorded swivel carried to the new axis: by the minimal rotation between the axes (always
    # well defined), turned further by however much the natural swivel turns between the two axes
    # (the offset from the natural one is kept) where the natural direction is well defined at both.
    pole = np.broadcast_to(np.asarray(pole, float), (T, 3))
    rec_nat = _bend_direction(pole, rec_axis, fallback, np.ones(T))
    rec_bend = _bend_direction(rec_across, rec_axis, rec_nat, np.full(T, 0.05))
    carried = signed_angle(nat, _unit(_perp(transport(rec_bend, rec_axis, axis), axis)), axis)
    offset = signed_angle(rec_nat, rec_bend, rec_axis)
    size = np.linalg.norm(pole, axis=-1)
    defined = np.minimum(np.linalg.norm(_perp(pole, rec_axis), axis=-1),
                         np.linalg.norm(_perp(pole, axis), axis=-1))
    follow = follow_natural * _smoothstep(defined / (0.35 * size))
    turn = (offset - carried + np.pi) % (2 * np.pi) - np.pi
    seg = np.zeros(T, dtype=np.int64) if segments is None else np.asarray(segments)
    recorded = _unwrap(carried + follow * turn, seg)
    # the recorded swivel stays where the recorded arm was bent or the wrist hardly moves
    moved = _smoothstep(np.linalg.norm(target - rec_wrist, axis=-1) / keep_near) if keep_near > 0 else 1.0
    keep = 1 - moved * (1 - _smoothstep((strength - keep_bend[0]) / (keep_bend[1] - keep_bend[0])))
    phi = keep * recorded

    limited = np.zeros(T, dtype=bool)
    if keep_out is not None:
        phi, limited = _limit_swivel(phi, centre, radius, nat, side, keep_out, T)
        if limited.any():  # where the limit switches sides of the natural swivel, ease the turn
            near = _smooth(limited.astype(float), seg, LIMIT_EASE)
            phi = phi + np.minimum(1.0, 3.0 * near) * (_smooth(phi, seg, LIMIT_EASE) - phi)
    bend = np.cos(phi)[:, None] * nat + np.sin(phi)[:, None] * side
    elbow = centre + radius[:, None] * bend
    wrist = root + d[:, None] * axis
    return SwivelSolution(
        root=np.asarray(root), elbow=elbow, wrist=wrist, upper_dir=_unit(elbow - root),
        lower_dir=_unit(wrist - elbow), bend_dir=bend, reached=reached, swivel=phi, kept=keep,
        limited=limited,
    )


def _limit_swivel(phi, centre, radius, nat, side, keep_out: HalfSpace, T):
    """Turn swivels whose elbow lies beyond the half-space towards 0 (the natural one) until the elbow
    is back at its (softened) limit; see `solve_two_bone_swivel`."""
    normal = np.broadcast_to(np.asarray(keep_out.normal, float), (T, 3))
    point = np.broadcast_to(np.asarray(keep_out.point, float), (T, 3))
    allow = np.broadcast_to(np.asarray(keep_out.allowance, float), (T,))
    # depth(phi) = c0 + radius (P cos phi + Q sin phi) = c0 + amp cos(phi - deepest)
    c0 = np.sum((centre - point) * normal, axis=-1)
    P, Q = radius * np.sum(nat * normal, axis=-1), radius * np.sum(side * normal, axis=-1)
    amp = np.hypot(P, Q)
    deepest = np.arctan2(Q, P)
    depth = c0 + P * np.cos(phi) + Q * np.sin(phi)
    # the limit, approached softly: depths below allow - soft stay, beyond tend to allow
    m = keep_out.soft
    start = allow - m
    wanted = np.where(depth > start, start + m * -np.expm1(-(depth - start) / m), depth)
    over = depth > wanted + 1e-12
    if not over.any():
        return phi, over
    kappa = (wanted - c0) / np.maximum(amp, 1e-12)
    half = np.arccos(np.clip(kappa, -1.0, 1.0))
    ends = np.stack([deepest + half, deepest - half], axis=-1)  # where depth == wanted

    def near(x, ref):  # x shifted by whole turns to lie nearest ref
        return x + 2 * np.pi * np.round((ref - x) / (2 * np.pi))

    nat_ok = c0 + P <= wanted  # the natural swivel (0) is within the limit
    # natural within: the end between phi and 0 that comes first when turning from phi towards 0
    e = near(ends, phi[:, None])
    lo, hi = np.minimum(phi, 0.0)[:, None], np.maximum(phi, 0.0)[:, None]
    between = (e >= lo - 1e-12) & (e <= hi + 1e-12)
    dist_phi = np.where(between, np.abs(e - phi[:, None]), np.inf)
    first = np.take_along_axis(e, np.argmin(dist_phi, axis=-1)[:, None], axis=-1)[:, 0]
    # natural beyond as well: the end nearest the natural swivel; no end at all: the least deep swivel
    e0 = near(ends, np.zeros_like(ends))
    nearest = np.take_along_axis(e0, np.argmin(np.abs(e0), axis=-1)[:, None], axis=-1)[:, 0]
    nearest = near(nearest, phi)
    front = near(deepest + np.pi, phi)
    fixed = np.where(nat_ok & np.isfinite(dist_phi.min(axis=-1)), first,
                     np.where(kappa >= -1.0, nearest, front))
    return np.where(over, fixed, phi), over
