"""HamNoSys 4 / SiGML: read sign notation into a typed description, synthesise clips from it.

    from converter.hamnosys import parse_hamnosys, HamNoSysError
    sign = parse_hamnosys("\ue001\ue020\ue038\ue052\ue089")  # flat hand, up, palm u, chest, move out
    sign.complete, sign.problems, sign.describe()

See docs/hamnosys.md.
"""

from .model import SignDescription
from .parser import HamNoSysError, parse_hamnosys, tokenize

__all__ = ["HamNoSysError", "SignDescription", "parse_hamnosys", "tokenize"]
