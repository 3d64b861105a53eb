"""What the animation passes share: an animation's channels with their samplers and what they target."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..document import Accessor, Document


@dataclass(frozen=True, eq=False)
class Channel:
    channel: dict  # the channel's JSON
    sampler: dict  # its sampler's JSON
    path: str  # "rotation" | "translation" | "scale" | "weights"
    node: int

    @property
    def input(self) -> Accessor | int:
        return self.sampler["input"]

    @property
    def output(self) -> Accessor | int:
        return self.sampler["output"]

    def added(self) -> bool:
        """Both accessors were added in memory, so a pass may change them."""
        return isinstance(self.input, Accessor) and isinstance(self.output, Accessor)


def channels(animation: dict) -> Iterator[Channel]:
    samplers = animation.get("samplers", [])
    for ch in animation.get("channels", []):
        target = ch.get("target", {})
        if target.get("node") is not None:
            yield Channel(ch, samplers[ch["sampler"]], target.get("path", ""), int(target["node"]))


def rest_value(doc: Document, node: int, path: str) -> np.ndarray:
    """What a node holds when no channel moves it: its own TRS, or its (mesh's) morph weights."""
    n = doc.json["nodes"][node]
    if path == "rotation":
        return np.asarray(n.get("rotation", [0.0, 0.0, 0.0, 1.0]), float)
    if path == "translation":
        return np.asarray(n.get("translation", [0.0, 0.0, 0.0]), float)
    if path == "scale":
        return np.asarray(n.get("scale", [1.0, 1.0, 1.0]), float)
    mesh = doc.json["meshes"][n["mesh"]] if n.get("mesh") is not None else {}
    weights = n.get("weights", mesh.get("weights"))
    if weights is None:  # glTF's default: every target at 0
        weights = [0.0] * len((mesh.get("primitives") or [{}])[0].get("targets", []))
    return np.asarray(weights, float)
