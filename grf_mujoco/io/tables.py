"""Tables as files: CSV, Markdown and Parquet from columns (or rows) of named values.

A table here is a list of column names and their values, given either as
columns (a mapping from name to a sequence of cells, the fast form: a sweep
of 10,000 cases is written in one pass per column) or as rows (mappings from
column name to value; a missing key is an undefined value).  The cell
conventions are the same for every table the package writes:

* CSV: floats to :data:`CSV_DIGITS` significant digits, written in the
  shortest form that reads back as that rounded number (``repr`` of the
  rounded float: ``5000.0``, ``1.917889697``, ``1e-05``), so that a file is
  byte-identical on every CPU and libm although the last bits of a double
  may differ; undefined values (None) as empty cells, everything else as
  ``str`` (a :class:`~grf_mujoco.result.Status` as its value, e.g. ``t_max``);
* Markdown: floats to four significant digits, undefined values as ``–``;
* Parquet (needs pyarrow, the ``parquet`` extra): one typed column each,
  floats rounded as in the CSV (the same table, the same numbers),
  undefined values as nulls.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

Row = Mapping[str, Any]
Columns = Mapping[str, Sequence[Any]]

#: significant digits of a float in a CSV cell (and of a Parquet float)
CSV_DIGITS = 10
_FORMAT = f"%.{CSV_DIGITS}g"  # printf style: a third faster than str.format here


def rounded(value: float) -> float:
    """``value`` rounded to :data:`CSV_DIGITS` significant digits (nan and inf unchanged)."""
    return float(_FORMAT % value)


def csv_cell(value: Any) -> str:
    """One CSV cell: floats to CSV_DIGITS significant digits, empty for None."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(rounded(value))  # float(): a numpy float's repr names its type
    return str(value)


def csv_column(values: Iterable[Any]) -> list[str]:
    """The CSV cells of one column (as :func:`csv_cell`, in one pass)."""
    fmt = _FORMAT
    return [
        repr(float(fmt % v)) if isinstance(v, float) else ("" if v is None else str(v))
        for v in values
    ]


def columns_of(columns: Sequence[str], rows: Iterable[Row]) -> dict[str, list[Any]]:
    """Rows as columns: name -> the values of every row (None where a row lacks it)."""
    rows = list(rows)
    return {c: [r.get(c) for r in rows] for c in columns}


def csv_text(columns: Sequence[str], rows: Iterable[Row]) -> str:
    """The table as CSV text, a header line then one line per row (``\\n`` line ends)."""
    return csv_columns(columns_of(columns, rows))


def csv_columns(table: Columns) -> str:
    """A table of columns (name -> cells, all of one length) as CSV text, as :func:`csv_text`."""
    lengths = {len(v) for v in table.values()}
    if len(lengths) > 1:
        raise ValueError(f"columns of different lengths {sorted(lengths)}")
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(table)
    writer.writerows(zip(*(csv_column(v) for v in table.values())))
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


def write_parquet(
    path: Path,
    columns: Sequence[str],
    rows: Sequence[Row],
    *,
    kinds: Mapping[str, str] | None = None,
) -> None:
    """Write the table (rows) as a Parquet file; see :func:`write_parquet_columns`."""
    write_parquet_columns(path, columns_of(columns, rows), kinds=kinds)


def write_parquet_columns(
    path: Path, table: Columns, *, kinds: Mapping[str, str] | None = None
) -> None:
    """Write a table of columns (name -> cells) as a Parquet file.

    ``kinds``: column -> ``"float"`` (the default; rounded to
    :data:`CSV_DIGITS` digits as in the CSV), ``"int"`` or ``"string"``;
    string cells are written as ``str(value)`` (an enum as its value).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    types = {"float": pa.float64(), "int": pa.int64(), "string": pa.string()}
    kinds = dict(kinds or {})
    cols = {}
    for c, values in table.items():
        kind = kinds.get(c, "float")
        if kind == "string":
            values = [None if v is None else str(v) for v in values]
        elif kind == "float":
            values = [None if v is None else rounded(v) for v in values]
        cols[c] = pa.array(values, type=types[kind])
    pq.write_table(pa.table(cols), path)
