"""Tables as files: CSV, Markdown and Parquet from rows of named values.

A table here is a list of column names and rows (mappings from column name to
value; a missing key is an undefined value).  The cell conventions are the
same for every table the package writes:

* CSV: floats written so that they read back exactly (``repr``), undefined
  values (None) as empty cells, everything else as ``str`` (a
  :class:`~grf_mujoco.result.Status` as its value, e.g. ``t_max``);
* Markdown: floats to four significant digits, undefined values as ``–``;
* Parquet (needs pyarrow, the ``parquet`` extra): one typed column each,
  undefined values as nulls.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

Row = Mapping[str, Any]


def csv_cell(value: Any) -> str:
    """One CSV cell: exact floats, empty for None."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(float(value))  # float(): a numpy float's repr names its type
    return str(value)


def csv_text(columns: Sequence[str], rows: Iterable[Row]) -> str:
    """The table as CSV text, a header line then one line per row (``\\n`` line ends)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow(csv_cell(row.get(c)) for c in columns)
    return buf.getvalue()


def markdown_cell(value: Any) -> str:
    """One Markdown cell: floats to four significant digits, ``–`` for None."""
    if value is None:
        return "–"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def markdown_table(columns: Sequence[str], rows: Iterable[Row]) -> list[str]:
    """The table as Markdown lines: header, separator, one line per row."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(markdown_cell(r.get(c)) for c in columns) + " |" for r in rows]
    return lines


def have_pyarrow() -> bool:
    """True when Parquet files can be written (pyarrow importable)."""
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


#: column kinds of :func:`write_parquet`
PARQUET_KINDS = ("float", "int", "string")


def write_parquet(
    path: Path,
    columns: Sequence[str],
    rows: Sequence[Row],
    *,
    kinds: Mapping[str, str] | None = None,
) -> None:
    """Write the table as a Parquet file.

    ``kinds``: column -> ``"float"`` (the default), ``"int"`` or ``"string"``;
    string cells are written as ``str(value)`` (an enum as its value).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    types = {"float": pa.float64(), "int": pa.int64(), "string": pa.string()}
    kinds = dict(kinds or {})
    cols = {}
    for c in columns:
        kind = kinds.get(c, "float")
        values = [r.get(c) for r in rows]
        if kind == "string":
            values = [None if v is None else str(v) for v in values]
        cols[c] = pa.array(values, type=types[kind])
    pq.write_table(pa.table(cols), path)
