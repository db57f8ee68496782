"""How fast are stance videos?  Frames per second, measured in one run.

    python benchmarks/bench_render.py [--frames N] [--size WxH]

Prints frames/s of:

* the MuJoCo part of a frame alone (pose, scene geoms, render, read back),
  with shadows and reflections off (the default) and on (``--shadows``), and
  their ratio;
* whole frames (3D views, close-up, trace and text), one run and two side by
  side (``--compare``), shadows off and on;
* a whole MP4 written (frames + H.264 encoding by imageio-ffmpeg's ffmpeg).

Off and on are measured in the same process, interleaved, best of a few
repeats, so the ratio holds on a noisy machine.  With software OpenGL (Mesa
llvmpipe, no GPU) the shadow maps are the expensive part.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import grf_mujoco  # noqa: F401  (sets MUJOCO_GL=egl without a display, before mujoco loads)
from grf_mujoco import make_params, simulate
from grf_mujoco.video import FrameRenderer, parse_size, plan_frames, render_video

REPEATS = 3


def bench(frames: int, size: tuple[int, int]) -> dict[str, float]:
    runs = {kind: simulate(make_params(), model=kind) for kind in ("4dof", "5dof")}
    plans = {
        "single": plan_frames(runs["5dof"]),
        "compare": plan_frames([runs["4dof"], runs["5dof"]]),
    }
    n = min(frames, plans["single"].n_frames)
    renderers = {
        (name, shadows): FrameRenderer(plan, size=size, shadows=shadows)
        for name, plan in plans.items()
        for shadows in (False, True)
    }
    jobs = {}
    for (name, shadows), fr in renderers.items():
        on_off = "on" if shadows else "off"
        jobs[f"whole frame, {name}, shadows {on_off}"] = lambda fr=fr: [
            fr.frame(k) for k in range(n)
        ]
        if name == "single":
            jobs[f"mujoco view, shadows {on_off}"] = lambda fr=fr: [
                fr.render_main(0, k) for k in range(n)
            ]
    best = {key: float("inf") for key in jobs}
    try:
        for fr in renderers.values():
            fr.frame(0)  # GL warm-up, not measured
        for _ in range(REPEATS):  # configurations interleaved: load changes hit all alike
            for key, job in jobs.items():
                t0 = time.perf_counter()
                job()
                best[key] = min(best[key], time.perf_counter() - t0)
    finally:
        for fr in renderers.values():
            fr.close()
    out = {
        key: n / best[key] for key in sorted(jobs, key=lambda k: (not k.startswith("mujoco"), k))
    }
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        info = render_video(runs["5dof"], Path(tmp) / "bench.mp4", size=size)
        out["MP4 written, single (frames + encoding)"] = info.n_frames[0] / (
            time.perf_counter() - t0
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--frames", type=int, default=30, help="frames per measurement (default 30)"
    )
    parser.add_argument("--size", default="960x540", help="frame size (default 960x540)")
    args = parser.parse_args(argv)
    size = parse_size(args.size)
    print(
        f"stance video rendering, {size[0]}x{size[1]} px, MUJOCO_GL={os.environ.get('MUJOCO_GL')}, "
        f"{os.cpu_count()} CPUs, best of {REPEATS} x {args.frames} frames"
    )
    res = bench(args.frames, size)
    width = max(len(k) for k in res)
    for key, fps in res.items():
        print(f"  {key:<{width}}  {fps:7.1f} frames/s  ({1e3 / fps:6.1f} ms/frame)")
    for what in ("mujoco view", "whole frame, single", "whole frame, compare"):
        off, on = res[f"{what}, shadows off"], res[f"{what}, shadows on"]
        print(f"  {what}: shadows on is {off / on:.1f}x slower than off")
    return 0


if __name__ == "__main__":
    sys.exit(main())
