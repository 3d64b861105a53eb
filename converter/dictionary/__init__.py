"""Sign dictionaries: an index of glosses and one clip per gloss, on the dictionary's skeleton."""

from .base import Dictionary, Entry
from .load import DictionaryError, load_dictionary

__all__ = ["Dictionary", "DictionaryError", "Entry", "load_dictionary"]
