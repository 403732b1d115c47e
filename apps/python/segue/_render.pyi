# Type stubs of segue's renderer module (apps/python/render.cpp); segue.render and
# segue.render_file call it.
from typing import Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from ._segue import Clip

Clips = Union[Clip, Sequence[Clip]]
Frames = Union[None, int, tuple[Optional[int], Optional[int]]]

def render(clips: Clips, frame: int = 0, *, width: int = 640, height: int = 360, camera: str = "track", mode: str = "solid", layout: str = "side",
           character: str = "", yaw: float = 0.6, pitch: float = 0.3, shadow: bool = True, grid: bool = True, trajectory: bool = True,
           contacts: bool = True, skeleton: bool = False) -> npt.NDArray[np.uint8]:
    """One frame of one or more clips (side by side, or layout='overlay') as an H x W x 3 uint8 array, drawn headless
    as `segue render` does."""
    ...
def render_file(clips: Clips, path: str, *, frames: Frames = None, fps: float = 0.0, width: int = 640, height: int = 360, camera: str = "track",
                mode: str = "solid", layout: str = "side", character: str = "", yaw: float = 0.6, pitch: float = 0.3, shadow: bool = True,
                grid: bool = True, trajectory: bool = True, contacts: bool = True, skeleton: bool = False) -> int:
    """Render clips to .png (one frame), .mp4 or .gif (ffmpeg), written atomically; frames=(first, end) of the first
    clip. Returns the pictures drawn."""
    ...
