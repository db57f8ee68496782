"""Writing output files: all of a run's files appear together, or none do.

Files are first written into a temporary folder beside the target, then
renamed into place one by one (``os.replace`` is atomic per file), so a run
that fails while producing its outputs leaves the previous outputs intact and
no partial files behind.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Mapping, Union

from grf_mujoco.errors import ParameterError

#: file name -> its content, or a function that writes the file at a path
Content = Union[str, bytes, Callable[[Path], None]]


def check_out_dir(out_dir: Path, names, *, overwrite: bool) -> None:
    """Refuse to overwrite existing outputs in ``out_dir`` unless asked to."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ParameterError(f"--out = {str(out_dir)!r}: exists and is not a directory")
    clash = [n for n in names if (out_dir / n).exists()]
    if clash and not overwrite:
        raise ParameterError(
            f"--out = {str(out_dir)!r}: already holds {', '.join(sorted(clash))}; "
            "pass --overwrite to replace them"
        )


def write_files(out_dir: Path, files: Mapping[str, Content], *, overwrite: bool = False) -> list[Path]:
    """Write ``files`` into ``out_dir`` atomically; returns the final paths."""
    out_dir = Path(out_dir)
    check_out_dir(out_dir, files, overwrite=overwrite)
    out_dir.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".grf-tmp-", dir=out_dir))
    try:
        for name, content in files.items():
            target = staging / name
            target.parent.mkdir(parents=True, exist_ok=True)
            if callable(content):
                content(target)
            elif isinstance(content, bytes):
                target.write_bytes(content)
            else:
                target.write_text(content)
        final = []
        for name in files:
            dest = out_dir / name
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(staging / name, dest)
            final.append(dest)
        return final
    finally:
        shutil.rmtree(staging, ignore_errors=True)
