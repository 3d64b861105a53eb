"""Sign dictionaries: an index of glosses and one clip per gloss, on the dictionary's skeleton."""

from .base import Dictionary, Entry

__all__ = ["Dictionary", "Entry"]
