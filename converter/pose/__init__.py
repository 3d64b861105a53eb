"""Recorded motion from MediaPipe Holistic landmarks (`.pose` files) onto an avatar skeleton.

`read_pose(path)` reads a file (converter/pose/format.py); `solve_pose(pose, skeleton)` turns it
into a Motion (converter/pose/solve.py); `import_poses(...)` writes a dictionary folder
(converter/pose/importer.py). Pure numpy/scipy; no network, no MediaPipe needed.
"""

from .format import PoseFile, PoseFormatError, read_pose
from .solve import PoseSolveError, SolveOptions, solve_pose, solve_poses

__all__ = ["PoseFile", "PoseFormatError", "PoseSolveError", "SolveOptions", "read_pose", "solve_pose",
           "solve_poses"]
