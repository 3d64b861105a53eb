"""Realisation: a Plan on a Dictionary -> Motion (retime, inflect, compose, transitions, mirror)."""

from .realize import HandPath, RealizeOptions, RealizeResult, realize, row_frames

__all__ = ["HandPath", "RealizeOptions", "RealizeResult", "realize", "row_frames"]
