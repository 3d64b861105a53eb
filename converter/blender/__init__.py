"""Blender as a tool of the engine: a worker run in a Python that has `bpy` reads .blend files and
writes .fbx/.blend; everything it hands over is plain arrays (converter/blender/runner.py)."""

from .runner import BlenderError, BlenderMissingError, blender_available, blender_python

__all__ = ["BlenderError", "BlenderMissingError", "blender_available", "blender_python"]
