"""Optional visual output of an episode: MuJoCo's interactive viewer or an offscreen-rendered video.

Both need things a headless machine may lack (a display; an OpenGL backend such as EGL or OSMesa).
They fail with :class:`VisualUnavailable` and a message that says what is missing, never a traceback.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, Protocol


class VisualUnavailable(RuntimeError):
    """The viewer or the offscreen renderer cannot run on this machine."""


class Observer(Protocol):
    """Called by the episode loop after every control step."""

    def on_tick(self, backend: Any) -> None: ...

    def close(self) -> None: ...


class ViewerObserver:
    """Mirror the simulation in ``mujoco.viewer`` (passive mode), syncing at about 60 Hz of sim time."""

    def __init__(self, every: int = 16) -> None:
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise VisualUnavailable("--viewer needs a display (DISPLAY is not set); use --video FILE.gif "
                                    "for offscreen rendering or run on a machine with a screen")
        self.every = every
        self._handle: Any = None
        self._n = 0

    def on_tick(self, backend: Any) -> None:
        self._n += 1
        if self._handle is None:
            import mujoco.viewer

            try:
                self._handle = mujoco.viewer.launch_passive(backend.model, backend.data)
            except Exception as exc:  # GLFW errors surface as many types
                raise VisualUnavailable(f"MuJoCo viewer could not start: {exc}") from None
        if self._n % self.every == 0:
            self._handle.sync()

    def close(self) -> None:
        if self._handle is not None:
            self._handle.close()


class VideoObserver:
    """Render frames offscreen at ``fps`` (simulated time) and write a .gif (Pillow) or .mp4 (ffmpeg)."""

    def __init__(self, path: Path, fps: int = 30, width: int = 640, height: int = 480) -> None:
        self.path = Path(path)
        if self.path.suffix.lower() not in (".gif", ".mp4"):
            raise VisualUnavailable(f"--video {path}: use a .gif or .mp4 file name")
        if self.path.suffix.lower() == ".mp4" and shutil.which("ffmpeg") is None:
            raise VisualUnavailable("--video .mp4 needs the ffmpeg program; install it or write a .gif")
        self.fps, self.width, self.height = fps, width, height
        self._renderer: Any = None
        self._frames: list[Any] = []
        self._every = 1
        self._n = 0

    def on_tick(self, backend: Any) -> None:
        if self._renderer is None:
            self._renderer = make_renderer(backend.model, self.width, self.height)
            self._every = max(1, round(1.0 / (self.fps * backend.dt)))
            self._camera = hole_camera(backend.hole_frame_nominal[:3, 3])
        if self._n % self._every == 0:
            self._renderer.update_scene(backend.data, camera=self._camera)
            self._frames.append(self._renderer.render().copy())
        self._n += 1

    def close(self) -> None:
        if not self._frames:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.suffix.lower() == ".gif":
            from PIL import Image

            images = [Image.fromarray(f) for f in self._frames]
            images[0].save(self.path, save_all=True, append_images=images[1:], duration=1000 // self.fps, loop=0)
        else:
            cmd = ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s",
                   f"{self.width}x{self.height}", "-r", str(self.fps), "-i", "-", "-pix_fmt", "yuv420p", str(self.path)]
            subprocess.run(cmd, input=b"".join(f.tobytes() for f in self._frames), check=True)
        self._renderer.close()


def hole_camera(lookat: Any, distance: float = 0.45, azimuth: float = 135.0, elevation: float = -25.0) -> Any:
    """A free camera looking at the hole: ``distance`` m, ``azimuth``/``elevation`` in degrees."""
    import mujoco

    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = lookat
    cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
    return cam


def make_renderer(model: Any, width: int, height: int) -> Any:
    """A ``mujoco.Renderer``, or :class:`VisualUnavailable` naming the missing OpenGL backend."""
    import mujoco

    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:
        backend = os.environ.get("MUJOCO_GL", "(unset)")
        raise VisualUnavailable(
            f"offscreen rendering is unavailable (MUJOCO_GL={backend}): {exc}. Install an OpenGL backend, "
            "e.g. Debian's libegl1 with MUJOCO_GL=egl, or libosmesa6 with MUJOCO_GL=osmesa") from None


class _Both:
    def __init__(self, *observers: Any) -> None:
        self.observers = observers

    def on_tick(self, backend: Any) -> None:
        for o in self.observers:
            o.on_tick(backend)

    def close(self) -> None:
        for o in self.observers:
            o.close()


def make_observer(viewer: bool = False, video: Path | None = None) -> Observer | None:
    """The observer for the CLI's ``--viewer`` / ``--video`` flags (None when neither is set)."""
    observers = ([ViewerObserver()] if viewer else []) + ([VideoObserver(video)] if video is not None else [])
    if not observers:
        return None
    return observers[0] if len(observers) == 1 else _Both(*observers)
