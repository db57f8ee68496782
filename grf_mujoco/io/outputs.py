"""Writing output files: a run's files appear together, or none do, and never mixed.

:func:`write_files` writes every file into a staging folder first and then
swaps the whole set in (:mod:`grf_mujoco.io.staging` says how), so a run
killed at any instant leaves the previous set or the new one; files in the
output folder that are not the run's own (notes, another command's outputs)
are kept as they are.  ``overwrite`` replaces existing outputs only once all
new files are written, and of two runs writing the same names into one
folder without ``overwrite`` one gets the existing-output error.

:func:`check_out_dir` does the checks that can be done before the work (the
path, existing outputs, that the folder can be written, the free space), so
that bad targets fail in one line before a long run.  A failure while
writing (a full disk) raises :class:`OutputError`, one line, with nothing
written and the old outputs intact.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Callable, Collection, Mapping
from pathlib import Path

from grf_mujoco.errors import ParameterError
from grf_mujoco.io import staging

#: a run whose files could exceed this many bytes says so before it starts
SIZE_NOTE_BYTES = 100e6
#: file name -> its content, or a function that writes the file at a path
Content = str | bytes | Callable[[Path], None]

_MB = 1e6


class OutputError(OSError):
    """Writing the outputs failed (e.g. the disk is full): one line; nothing was written."""


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc) or type(exc).__name__


def _existing_ancestor(path: Path) -> Path:
    while not os.path.lexists(path) and path != path.parent:
        path = path.parent
    return path


def check_out_dir(
    out_dir: Path,
    names: Collection[str],
    *,
    overwrite: bool,
    need_bytes: float = 0.0,
    what: str = "--out",
) -> None:
    """Refuse, in one line, a target the outputs ``names`` cannot be written to.

    Raises ParameterError when ``out_dir`` is a file, or lies below a file;
    already holds one of ``names`` and not ``overwrite``; cannot be written
    (read-only, no permission: a probe file is written and deleted there);
    or its file system has less than ``need_bytes`` free.
    """
    out = Path(out_dir)
    head = f"{what} = {str(out)!r}"
    try:
        _check_target(out, head, names, overwrite=overwrite, need_bytes=need_bytes)
    except OSError as exc:  # a name too long, a loop of links, a folder we may not look into
        raise ParameterError(f"{head}: cannot be used ({_reason(exc)})") from None


def _check_target(
    out: Path, head: str, names: Collection[str], *, overwrite: bool, need_bytes: float
) -> None:
    if os.path.lexists(out) and not out.is_dir():
        raise ParameterError(
            f"{head}: exists and is not a directory"
            if out.exists()
            else f"{head}: a link to nothing"
        )
    base = _existing_ancestor(out)
    if not base.is_dir():
        raise ParameterError(f"{head}: {str(base)!r} is a file, not a folder")
    clash = [n for n in names if out.is_dir() and os.path.lexists(out / n)]
    if clash and not overwrite:
        raise ParameterError(
            f"{head}: already holds {', '.join(sorted(clash))}; pass --overwrite to replace them"
        )
    _check_writable(head, out, base, names)
    if need_bytes > 0:
        free = shutil.disk_usage(base).free
        if free < need_bytes:
            raise ParameterError(
                f"{head}: the outputs need about {need_bytes / _MB:.0f} MB, "
                f"{free / _MB:.0f} MB are free there"
            )


def _check_writable(head: str, out: Path, base: Path, names: Collection[str]) -> None:
    # where the staging folder will go: beside a target that can be swapped, or failing
    # that inside it; inside one that cannot
    places = [base]
    if base == out:
        target = Path(os.path.realpath(out))
        places = [out] if staging.swap_blocker(target, names) else [target.parent, out]
    problem = None
    for place in places:
        try:
            staging.probe_dir(place)
            return
        except OSError as exc:
            problem = problem or f"cannot write in {str(place)!r} ({_reason(exc)})"
    raise ParameterError(f"{head}: {problem}")


def _check_names(names: Collection[str]) -> None:
    for name in names:
        if not name or name.startswith(".") or "/" in name or os.sep in name:
            raise ValueError(f"write_files: {name!r} is not a plain, visible file name")


def write_files(
    out_dir: Path,
    files: Mapping[str, Content],
    *,
    overwrite: bool = False,
    owned: Collection[str] = (),
    what: str = "--out",
) -> list[Path]:
    """Write ``files`` into ``out_dir`` as one set; returns their paths.

    Args:
      out_dir: the folder (created with its parents when missing).
      files: plain file name -> content (text, bytes, or a writer called
        with the staging path).
      overwrite: replace existing outputs (after all new ones are written).
      owned: other names this command writes at times (e.g. an optional
        Parquet file): counted as existing outputs, and an old one is
        deleted, so that the folder never holds a mixed set.
      what: how messages name the target (the CLI's ``--out``).

    Raises:
      ParameterError: as :func:`check_out_dir`, also when another run wrote
        the names meanwhile.
      OutputError: writing failed (disk full, ...): nothing was written.
      whatever a writer raises (after the staging folder is removed).
    """
    out_dir = Path(out_dir)
    names = list(files)
    _check_names([*names, *owned])
    mine = frozenset(names) | frozenset(owned)
    check_out_dir(out_dir, mine, overwrite=overwrite, what=what)
    head = f"{what} = {str(out_dir)!r}"
    target = Path(os.path.realpath(out_dir))
    made = _make_parents(head, target.parent)
    try:
        with staging.locked(target.parent, target):
            staging.clean_stale(target)
        stage = _new_staging(head, target, mine)
        try:
            _write_all(head, stage, files)
            with staging.locked(target.parent, target):
                staging.commit(stage, target, names=names, owned=mine, overwrite=overwrite)
        except staging.ExistingOutputs as exc:
            raise ParameterError(
                f"{head}: already holds {exc} (written by another run meanwhile); "
                "pass --overwrite to replace them"
            ) from None
        except OutputError:
            raise
        except OSError as exc:
            raise OutputError(
                f"{head}: could not put the new files in place ({_reason(exc)}); "
                "the old outputs are intact"
            ) from None
        finally:
            shutil.rmtree(stage, ignore_errors=True)
    except BaseException:
        _remove_empty(made)
        raise
    return [out_dir / name for name in names]


def _make_parents(head: str, parent: Path) -> list[Path]:
    """Create ``parent`` and its missing ancestors; returns those created, deepest first."""
    made = []
    p = parent
    while not os.path.lexists(p):
        made.append(p)
        p = p.parent
    try:
        for p in reversed(made):
            os.mkdir(p)
    except OSError as exc:
        _remove_empty(made)
        raise OutputError(f"{head}: cannot create {str(p)!r} ({_reason(exc)})") from None
    return made


def _remove_empty(folders: list[Path]) -> None:
    for folder in folders:
        with contextlib.suppress(OSError):
            os.rmdir(folder)  # only if still empty: never another run's files


def _new_staging(head: str, target: Path, mine: Collection[str]) -> Path:
    try:
        return staging.make_staging(target, mine)
    except OSError as exc:
        raise OutputError(f"{head}: cannot write there ({_reason(exc)})") from None


def write_content(path: Path, content: Content) -> None:
    """Write one file's content at ``path`` (text, bytes, or a writer function)."""
    if callable(content):
        content(path)
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)


def _write_all(head: str, stage: Path, files: Mapping[str, Content]) -> None:
    for name, content in files.items():
        try:
            write_content(stage / name, content)
        except OSError as exc:
            raise OutputError(
                f"{head}: could not write {name} ({_reason(exc)}); nothing was "
                "written, the old outputs are intact"
            ) from None
