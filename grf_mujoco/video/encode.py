"""Encoding a stance video's frames: MP4 (H.264) or GIF, through mediapy with
the ffmpeg binary imageio-ffmpeg ships (no system ffmpeg needed).

A failure of ffmpeg is one line (:class:`~grf_mujoco.video.gl.RenderError`);
a failure making a frame propagates as it is.  :func:`encode` writes one
file; the all-or-nothing placing of a video's files is
:func:`grf_mujoco.io.outputs.write_files`' job (see :func:`render_video`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from grf_mujoco.errors import ParameterError
from grf_mujoco.video.gl import RenderError

FORMATS = ("mp4", "gif")
MP4_CRF = 20  # visually lossless for flat-shaded graphics and text
# one palette for the whole clip, ordered dithering and only the changed
# rectangle per frame: flat graphics then compress to a few hundred kB
GIF_FILTER = (
    "split[s0][s1];[s0]palettegen=max_colors=128:stats_mode=full[p];"
    "[s1][p]paletteuse=dither=bayer:bayer_scale=3:diff_mode=rectangle"
)


def video_format(path: Path) -> str:
    """'mp4' or 'gif' from the file name; ParameterError otherwise."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ParameterError(f"out = {str(path)!r}: the file must end in .mp4 or .gif")
    return suffix


def _writer(path: Path, *, size: tuple[int, int], fps: float):
    """A mediapy.VideoWriter (not yet entered) for ``path``, using imageio-ffmpeg's binary."""
    import imageio_ffmpeg
    import mediapy

    try:
        mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    except RuntimeError as exc:
        raise RenderError(f"no ffmpeg: imageio-ffmpeg has no binary here ({exc})") from None
    w, h = size
    if video_format(path) == "mp4":
        return mediapy.VideoWriter(
            path,
            shape=(h, w),
            fps=fps,
            codec="h264",
            crf=MP4_CRF,
            ffmpeg_args=["-movflags", "+faststart"],
        )
    writer = mediapy.VideoWriter(path, shape=(h, w), fps=fps, codec="gif")
    # mediapy's GIF filter (one default palette, error diffusion) makes files
    # several times larger: replace its ffmpeg_args attribute, which it documents
    writer.ffmpeg_args = ["-vf", GIF_FILTER, "-f", "gif"]
    return writer


def encode(path: Path, frames: Iterable[np.ndarray], *, size: tuple[int, int], fps: float) -> int:
    """Write RGB frames, each (height, width, 3) uint8, as an MP4 (H.264) or GIF at ``path``.

    ``size`` is (width, height) px, ``fps`` frames per second.  Returns the
    number of frames written.

    Raises:
      RenderError: ffmpeg is missing or failed (one line).
      Whatever making a frame raised, as it was (the clip cut short is not reported).
    """
    writer = _writer(path, size=size, fps=fps)
    failed: list[BaseException] = []
    n = 0
    try:
        with writer:
            for frame in _until_failure(frames, failed):
                writer.add_image(frame)
                n += 1
    except (RuntimeError, OSError) as exc:
        if not failed:
            raise _ffmpeg_error(path, exc) from None
    if failed:  # the frame's own error is the one to report, not ffmpeg's about the cut clip
        raise failed[0]
    return n


def _ffmpeg_error(path: Path, exc: BaseException) -> RenderError:
    """One line: the file's name and ffmpeg's first line (without mediapy's
    "Error writing '<staging path>': ", a folder the user never sees)."""
    first = (str(exc).strip().splitlines() or ["ffmpeg failed"])[0]
    first = first.removeprefix(f"Error writing '{path}': ")
    return RenderError(f"out = {Path(path).name!r}: ffmpeg failed: {first}")


def _until_failure(
    frames: Iterable[np.ndarray], failed: list[BaseException]
) -> Iterator[np.ndarray]:
    """The frames, until making one raises: that error goes into ``failed``
    and the iteration ends, so the writer closes before it is re-raised."""
    it = iter(frames)
    while True:
        try:
            frame = next(it)
        except StopIteration:
            return
        except BaseException as exc:  # noqa: BLE001 - re-raised by encode, unchanged
            failed.append(exc)
            return
        yield frame
