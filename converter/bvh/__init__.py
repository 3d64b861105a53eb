"""BVH import and export, converted to and from our glTF world (metres, Y up, world-aligned rests)."""

from .format import BvhFormat
from .reader import BvhClip, BvhError, fps_from_frame_time, peek_bvh, read_bvh
from .writer import write_bvh

__all__ = ["BvhClip", "BvhError", "BvhFormat", "fps_from_frame_time", "peek_bvh", "read_bvh", "write_bvh"]
