"""The demo DGS dictionary: handshapes, sign descriptions, and the compiler that turns them into clips.

Synthetic, not validated by signers. `build_demo(out)` writes assets/dictionary/demo/.
"""

from .build import build_demo

__all__ = ["build_demo"]
