"""Pass: a channel whose node stays at rest is dropped, one that holds still is keyed once.

"Still" means every key within `tolerance` (per path, in the values' own units) of the first key; "at
rest" means still and the first key within the tolerance of what the node holds without animation
(its TRS, or its mesh's morph weights; a rotation q and -q are the same). Only paths in `drop` may be
dropped: the others are only collapsed to one key. A collapsed channel's input becomes a one-key time
accessor, shared with any equal one the document already has (else added right after the input). An
animation keeps at least one channel (glTF requires one): if every channel would go, the first stays,
keyed once. Channels on data read from a file, and CUBICSPLINE ones, are left alone.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

import numpy as np

from ..document import Accessor, Document, make_accessor
from ..spec import FLOAT
from .channels import Channel, channels, rest_value

# One step of a normalized short for rotations (what quantise_rotations then keeps), a micrometre for
# translations and scales, and exact equality for weights (judged once quantised to bytes).
STILL: Mapping[str, float] = {"rotation": 1.0 / 32767, "translation": 1e-6, "scale": 1e-6, "weights": 0.0}


def _keys(ch: Channel) -> np.ndarray:
    """The output as (keys, values per key); float64 output is read in place (not copied)."""
    n = ch.input.count
    out = ch.output
    values = out.array if out.component_type == FLOAT and out.array.dtype == np.float64 else out.values()
    return values.reshape(n, -1)


def _still(ch: Channel, tol: float) -> bool:
    k = _keys(ch)
    if not len(k):
        return True
    # Most channels move: a few keys spread over the channel usually show it at a fraction of the cost
    # (a sample's largest offset is at most the whole's, so the answer is the same).
    if len(k) > 64 and np.abs(k[:: len(k) // 16] - k[:1]).max() > tol:
        return False
    return bool(np.abs(k - k[:1]).max() <= tol)


def _at_rest(doc: Document, ch: Channel, tol: float) -> bool:
    first = _keys(ch)[0]
    rest = rest_value(doc, ch.node, ch.path)
    if rest.shape != first.shape:
        return False
    off = np.abs(first - rest).max()
    if ch.path == "rotation":
        off = min(off, np.abs(first + rest).max())
    return bool(off <= tol)


def _one_key_input(doc: Document, times: Accessor) -> Accessor:
    first = times.array[:1]
    for a in doc.added_accessors():
        if (a.count == 1 and a.bounds and a.type == times.type and a.component_type == times.component_type
                and np.array_equal(a.array, first)):
            return a
    one = make_accessor(first, bounds=True, type=times.type, component_type=times.component_type)
    doc.insert_after(times, one)
    return one


def _collapse(doc: Document, ch: Channel) -> Accessor:
    """Key the channel once; returns the output it no longer uses."""
    old = ch.output
    per_key = old.count // ch.input.count
    new = make_accessor(old.array[:per_key], normalized=old.normalized, bounds=old.bounds, target=old.target,
                        type=old.type, component_type=old.component_type)
    doc.insert_after(old, new)
    ch.sampler["output"] = new
    ch.sampler["input"] = _one_key_input(doc, ch.input)
    return old


def prune_still_channels(doc: Document, animation: dict, tolerance: Mapping[str, float] = STILL,
                         drop: Collection[str] = ("rotation", "weights")) -> None:
    """Prune `animation` (one of doc.json["animations"]) in place; see the module docstring."""
    kept: list[Channel] = []
    unused: list[Accessor] = []
    candidates = list(channels(animation))
    for ch in candidates:
        tol = tolerance.get(ch.path)
        if (tol is None or not ch.added() or ch.sampler.get("interpolation", "LINEAR") == "CUBICSPLINE"
                or ch.input.count < 1 or not _still(ch, tol)):
            kept.append(ch)
            continue
        if ch.path in drop and _at_rest(doc, ch, tol):
            unused += [ch.output, ch.input]
            continue
        if ch.input.count > 1:
            unused += [_collapse(doc, ch), ch.input]
        kept.append(ch)
    if not kept and candidates:  # every channel was at rest: keep the first, keyed once
        first = candidates[0]
        if first.input.count > 1:
            unused.append(_collapse(doc, first))
        kept.append(first)
    keep = {id(ch.channel) for ch in kept}
    samplers = animation.get("samplers", [])
    out_channels, out_samplers = [], []
    for c in animation.get("channels", []):
        if c.get("target", {}).get("node") is not None and id(c) not in keep:
            continue
        sampler = samplers[c["sampler"]]
        if not any(s is sampler for s in out_samplers):
            out_samplers.append(sampler)
        c["sampler"] = next(i for i, s in enumerate(out_samplers) if s is sampler)
        out_channels.append(c)
    animation["channels"], animation["samplers"] = out_channels, out_samplers
    doc.drop_unreferenced(unused)
