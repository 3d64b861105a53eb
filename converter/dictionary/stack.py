"""Stacked dictionaries: several layers looked up in order, the first that has a gloss wins.

The stack's skeleton is its top layer's; a lower layer on another skeleton has its clips retargeted
onto it (converter/retarget.py, on the VRM roles both share), clip by clip when first used. Layers
that share no roles with the top cannot be stacked: DictionaryError at stacking time.
Each entry of the stack carries `extra["dictionary"]`: the name of the layer it came from.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..gloss import GlossRef
from ..motion import Motion
from ..skeleton import Skeleton
from .base import Dictionary, Entry
from .store import DictionaryError


def same_skeleton(a: Skeleton, b: Skeleton) -> bool:
    return a is b or (a.names == b.names and np.array_equal(a.parents, b.parents)
                      and np.allclose(a.offsets, b.offsets)
                      and np.allclose(a.rest_rotations, b.rest_rotations))


def stack_dictionaries(layers: Sequence[Dictionary]) -> Dictionary:
    """One Dictionary over `layers` (first match wins); a single layer is returned as it is."""
    if not layers:
        raise DictionaryError("no dictionary to stack")
    if len(layers) == 1:
        return layers[0]
    from ..retarget import retarget, shared_roles

    top = layers[0].skeleton
    owner: dict[GlossRef, Dictionary] = {}
    entries: list[Entry] = []
    for layer in layers:
        if not same_skeleton(layer.skeleton, top) and not shared_roles(layer.skeleton, top):
            raise DictionaryError(
                f"dictionary {layer.name!r} (skeleton {layer.skeleton.name!r}) cannot be stacked under "
                f"{layers[0].name!r} (skeleton {top.name!r}): the skeletons share no joint roles to "
                "retarget by; give its rig a profile (mms-player dictionary import --rig-profile)")
        for e in layer.entries():
            if e.gloss not in owner:
                owner[e.gloss] = layer
                entries.append(replace(e, extra={**e.extra, "dictionary": layer.name}))

    def load(entry: Entry) -> Motion:
        layer = owner[entry.gloss]
        clip = layer.clip(entry.gloss)
        return clip if same_skeleton(layer.skeleton, top) else retarget(clip, top)

    names = [d.name for d in layers]
    meta = {**layers[0].meta, "layers": names,
            "synthetic": all(bool(d.meta.get("synthetic", False)) for d in layers)}
    return Dictionary(top, entries, load, name=" > ".join(names), meta=meta)
