"""One entry point for every dictionary backend: our format, a BVH folder, or the built-in demo."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .base import Dictionary
from .store import INDEX_FILE, DictionaryError, read_dictionary

ASSETS: Path = Path(__file__).resolve().parents[2] / "assets" / "dictionary"
DEMO_DICTIONARY: Path = ASSETS / "demo"
FINGERSPELLING_GSG: Path = ASSETS / "fingerspelling-gsg"
HAMNOSYS_DGS: Path = ASSETS / "hamnosys"
# The built-in stack, first match wins: recorded > hand-authored > synthesised from notation. The
# recorded DGS letters go over the hand-authored demo, which goes over the HamNoSys vocabulary.
BUILTIN_LAYERS: tuple[Path, ...] = (FINGERSPELLING_GSG, DEMO_DICTIONARY, HAMNOSYS_DGS)
BUILTIN = "@builtin"  # names the built-in stack among --dictionary values


def load_dictionaries(paths: Sequence[str | Path] | str | Path | None = None) -> Dictionary:
    """Several dictionaries stacked, first match wins (converter/dictionary/stack.py).

    None or empty: the built-in stack (BUILTIN_LAYERS). `@builtin` among the paths stands for it, so
    a user's folder goes over the built-in dictionaries with `[my_folder, "@builtin"]`."""
    from .stack import stack_dictionaries

    if paths is None or isinstance(paths, str | Path):
        paths = [] if paths is None else [paths]
    layers: list[Dictionary] = []
    for p in paths or [BUILTIN]:
        if str(p) == BUILTIN:
            layers += [load_dictionary(folder) for folder in BUILTIN_LAYERS]
        else:
            layers.append(load_dictionary(p))
    return stack_dictionaries(layers)


def load_dictionary(path: str | Path | Sequence[str | Path] | None = None) -> Dictionary:
    """Load a dictionary.

    None: the built-in stack (load_dictionaries()); a list: those folders stacked. A folder holding
    `index.json`: our format (converter/dictionary/store.py). Otherwise a folder of BVH files
    (`<class>/<GLOSS>.bvh`), read by `converter.dictionary.bvh_folder.load_bvh_folder`.
    Raises DictionaryError (a ValueError) naming the folder or file that is wrong.
    """
    if path is None or isinstance(path, list | tuple) or str(path) == BUILTIN:
        return load_dictionaries(path)
    folder = Path(path)
    if not folder.exists():
        builtin = {DEMO_DICTIONARY: "build-demo", FINGERSPELLING_GSG: "build-fingerspelling --language gsg"}
        what = (f"a built-in dictionary is missing (run `mms-player dictionary {builtin[folder]}`)"
                if folder in builtin else "no such dictionary folder")
        raise DictionaryError(f"{folder}: {what}")
    if not folder.is_dir():
        raise DictionaryError(f"{folder}: a dictionary is a folder, not a file")
    if (folder / INDEX_FILE).is_file():
        return read_dictionary(folder)
    if next(folder.rglob("*.bvh"), None) is None and next(folder.rglob("*.BVH"), None) is None:
        raise DictionaryError(
            f"{folder}: not a dictionary: no {INDEX_FILE} and no BVH files (<class>/<GLOSS>.bvh)"
        )
    from .bvh_folder import load_bvh_folder  # lazy: the BVH stack is only needed for BVH folders

    try:
        return load_bvh_folder(folder)
    except DictionaryError:
        raise
    except ValueError as exc:
        raise DictionaryError(f"{folder}: {exc}") from None


__all__ = ["BUILTIN", "BUILTIN_LAYERS", "DEMO_DICTIONARY", "FINGERSPELLING_GSG", "HAMNOSYS_DGS",
           "DictionaryError",
           "load_dictionaries", "load_dictionary"]
