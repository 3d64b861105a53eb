"""Realisation: a Plan on a Dictionary -> Motion (retime, inflect, compose, transitions, mirror)."""

from .realize import (
    LEAD_OUT,
    HandPath,
    RealizeOptions,
    RealizeResult,
    check_output_size,
    output_frames,
    realize,
    row_frames,
)

__all__ = ["LEAD_OUT", "HandPath", "RealizeOptions", "RealizeResult", "check_output_size", "output_frames",
           "realize", "row_frames"]
