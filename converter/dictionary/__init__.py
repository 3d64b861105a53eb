"""Sign dictionaries: an index of glosses and one clip per gloss, on the dictionary's skeleton."""

from .base import Dictionary, Entry, Source
from .load import DictionaryError, load_dictionaries, load_dictionary

__all__ = ["Dictionary", "DictionaryError", "Entry", "Source", "load_dictionaries", "load_dictionary"]
