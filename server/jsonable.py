"""Engine values (dataclasses, numpy arrays, tuples) as plain JSON data."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np


def jsonable(value: object, digits: int = 5) -> object:
    if isinstance(value, np.ndarray):
        return jsonable(np.round(value.astype(float), digits).tolist(), digits)
    if isinstance(value, np.generic):
        return jsonable(value.item(), digits)
    if isinstance(value, float):
        return round(value, digits) if math.isfinite(value) else None
    if isinstance(value, bool | int | str) or value is None:
        return value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name), digits) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, digits) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [jsonable(v, digits) for v in value]
    if hasattr(value, "to_dict"):
        return jsonable(value.to_dict(), digits)
    return str(value)
