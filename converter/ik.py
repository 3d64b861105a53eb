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
    dist = np.linalg.norm(to_target, axis=-1)
    pole = np.broadcast_to(np.asarray(pole, float), (T, 3))
    hint = pole if pole_is_direction else pole - root
    fallback = np.broadcast_to(_unit(np.asarray(fallback_pole, float)), (T, 3))
    # Where the target sits on the root, aim along the hint so the chain still has an axis.
    axis = np.where((dist > 1e-9)[:, None], to_target / np.maximum(dist, 1e-300)[:, None], _unit(hint))

    reach = l1 + l2
    d = soft_reach(dist, reach, soft_start, max_extension)
    d = np.maximum(d, np.abs(l1 - l2) + 1e-6 * reach)  # folded arm: the closest reachable distance
    reached = np.abs(d - dist) < 1e-12

    # Swivel: the hint's component across the arm; blend towards the fallback as it vanishes, so the
    # bend direction stays continuous when the hint crosses the root-target line.
    across = _perp(hint, axis)
    size = np.linalg.norm(across, axis=-1)
    scale = 0.05 * np.maximum(np.linalg.norm(hint, axis=-1), 0.05 * reach)
    w = np.clip(size / scale, 0.0, 1.0)[:, None]
    w = w * w * (3 - 2 * w)  # smoothstep
    fb = _perp(fallback, axis)
    lost = np.linalg.norm(fb, axis=-1) < 1e-6
    fb = _unit(fb)
    if lost.any():  # the fallback itself lies along the arm
        fb[lost] = _any_perp(axis[lost])
    bend = _unit(w * _unit(across) + (1 - w) * fb)

    a = (l1**2 - l2**2 + d**2) / (2 * d)  # along the axis, from the root
    h = np.sqrt(np.maximum(l1**2 - a**2, 0.0))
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
