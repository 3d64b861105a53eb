"""Pass: morph target deltas as sparse accessors (only the rows that move are stored).

A target accessor becomes sparse when at most `ratio` of its rows are non-zero; one with no non-zero
row then needs no bufferView at all (glTF reads it as zeros). Bounds stay those of the dense data.
"""

from __future__ import annotations

import numpy as np

from ..document import Accessor, Document


def sparse_morph_targets(doc: Document, ratio: float) -> None:
    """Mark the morph target accessors added to `doc` sparse where the non-zero share is <= ratio."""
    for mesh in doc.json.get("meshes", []):
        for prim in mesh.get("primitives", []):
            for target in prim.get("targets") or []:
                for acc in target.values():
                    if isinstance(acc, Accessor) and acc.count:
                        moving = np.count_nonzero(np.any(acc.stored != 0, axis=1))
                        acc.sparse = moving <= ratio * acc.count
