"""One entry point for every dictionary backend: our format, a BVH folder, or the built-in demo."""

from __future__ import annotations

from pathlib import Path

from .base import Dictionary
from .store import INDEX_FILE, DictionaryError, read_dictionary

DEMO_DICTIONARY: Path = Path(__file__).resolve().parents[2] / "assets" / "dictionary" / "demo"


def load_dictionary(path: str | Path | None = None) -> Dictionary:
    """Load a dictionary.

    None: the built-in demo dictionary (assets/dictionary/demo/, synthetic). A folder holding
    `index.json`: our format (converter/dictionary/store.py). Otherwise a folder of BVH files
    (`<class>/<GLOSS>.bvh`), read by `converter.dictionary.bvh_folder.load_bvh_folder`.
    Raises DictionaryError (a ValueError) naming the folder or file that is wrong.
    """
    folder = DEMO_DICTIONARY if path is None else Path(path)
    if not folder.exists():
        what = "the built-in demo dictionary is missing (run `mms-player dictionary build-demo`)"
        raise DictionaryError(f"{folder}: {what if path is None else 'no such dictionary folder'}")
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


__all__ = ["DEMO_DICTIONARY", "DictionaryError", "load_dictionary"]
