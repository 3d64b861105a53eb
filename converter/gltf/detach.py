"""`detach(doc)`: a read file's data as data added in memory, so passes can change all of it.

Passes only touch what was added in memory (`Accessor`, `Image`); a file read back (e.g. the
committed avatar) holds none. `detach` gives a document with the same JSON tree in which every
accessor of the file is an `Accessor` (dense values as stored, sparse ones kept sparse, bounds where
the file had them, its view's target) and every image an `Image`; the file's buffers and views are
gone. Written as it is, it holds the same values (compressed views come out decompressed).
"""

from __future__ import annotations

import copy

from . import meshopt
from .accessors import read_accessor
from .document import Accessor, Document, GltfError, Image


def _image(doc: Document, index: int, image: dict) -> Image:
    view = image.get("bufferView")
    if view is None or "mimeType" not in image:
        raise GltfError(f"image {index} is not stored in the file's buffer (a uri): it cannot be detached")
    v = doc.json["bufferViews"][view]
    start, length = v.get("byteOffset", 0), v["byteLength"]
    return Image(bytes(doc.buffers[v.get("buffer", 0)][start:start + length]), image["mimeType"])


def _accessor(doc: Document, index: int) -> Accessor:
    js = doc.json["accessors"][index]
    view = js.get("bufferView")
    target = doc.json["bufferViews"][view].get("target") if view is not None else None
    return Accessor(read_accessor(doc, index), js["componentType"], js["type"],
                    normalized=bool(js.get("normalized")), bounds="min" in js, target=target,
                    sparse="sparse" in js or view is None)


def detach(doc: Document) -> Document:
    """See the module docstring. Accessors keep their order (so their indices when written)."""
    js = copy.deepcopy(doc.json)
    accessors = [_accessor(doc, i) for i in range(len(doc.json["accessors"]))]
    images = [_image(doc, i, im) for i, im in enumerate(doc.json.get("images", []))]

    def acc(ref):
        return accessors[ref] if isinstance(ref, int) else ref

    for mesh in js.get("meshes", []):
        for prim in mesh.get("primitives", []):
            prim["attributes"] = {k: acc(v) for k, v in prim.get("attributes", {}).items()}
            if "indices" in prim:
                prim["indices"] = acc(prim["indices"])
            if "targets" in prim:
                prim["targets"] = [{k: acc(v) for k, v in t.items()} for t in prim["targets"]]
    for skin in js.get("skins", []):
        if "inverseBindMatrices" in skin:
            skin["inverseBindMatrices"] = acc(skin["inverseBindMatrices"])
    for animation in js.get("animations", []):
        for sampler in animation.get("samplers", []):
            sampler["input"], sampler["output"] = acc(sampler["input"]), acc(sampler["output"])
    for texture in js.get("textures", []):
        if isinstance(texture.get("source"), int):
            texture["source"] = images[texture["source"]]
    for key in ("extensionsUsed", "extensionsRequired"):  # the data are decompressed now
        if meshopt.EXTENSION in js.get(key, []):
            js[key] = [e for e in js[key] if e != meshopt.EXTENSION]
            if not js[key]:
                del js[key]
    js["accessors"], js["bufferViews"], js["images"] = [], [], []
    js.pop("buffers", None)
    out = Document(js)
    out.added = [*accessors, *images]
    return out
