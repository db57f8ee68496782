"""CSV and Parquet cells: 10 significant digits, the same text on any CPU, columns as rows."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from grf_mujoco.io import tables
from grf_mujoco.result import Status


@pytest.mark.parametrize(
    "value, text",
    [
        (1.9178896962030492, "1.917889696"),
        (1.9178896962030496, "1.917889696"),  # another CPU's last bits: the same cell
        (5000.0, "5000.0"),
        (12.0, "12.0"),
        (-0.012345678901234567, "-0.0123456789"),
        (1.2345678904e-05, "1.23456789e-05"),
        (6.02214076e23, "6.02214076e+23"),
        (0.1 + 0.2, "0.3"),
        (np.float64(2.5), "2.5"),
        (float("nan"), "nan"),
        (None, ""),
        (3, "3"),
        (Status.T_MAX, "t_max"),
        ("soft", "soft"),
    ],
)
def test_a_cell_has_ten_significant_digits(value, text):
    assert tables.csv_cell(value) == text
    assert tables.csv_column([value]) == [text]


def test_a_cell_reads_back_within_half_a_unit_of_the_tenth_digit():
    rng = np.random.default_rng(3)
    values = rng.normal(size=2000) * 10.0 ** rng.integers(-8, 9, size=2000)
    back = np.array([float(c) for c in tables.csv_column(values.tolist())])
    assert np.all(np.abs(back - values) <= 5e-10 * np.abs(values))
    # a last-ulp change (another libm) leaves the text alone unless it crosses a rounding edge
    nudged = tables.csv_column(np.nextafter(values, np.inf).tolist())
    same = sum(a == b for a, b in zip(nudged, tables.csv_column(values.tolist())))
    assert same == len(values)


def test_columns_and_rows_write_the_same_text_as_the_csv_module():
    rows = [
        {"case": 0, "x": 0.5, "status": Status.LIFTOFF, "error": None},
        {"case": 1, "x": None, "status": Status.FAILED, "error": 'ValueError: a, "b"\nc'},
        {"case": 2, "status": Status.T_MAX},
    ]
    columns = ["case", "x", "status", "error"]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for r in rows:
        writer.writerow(tables.csv_cell(r.get(c)) for c in columns)
    assert tables.csv_text(columns, rows) == buf.getvalue()
    assert tables.csv_columns(tables.columns_of(columns, rows)) == buf.getvalue()
    back = list(csv.DictReader(io.StringIO(buf.getvalue())))
    assert back[1]["error"] == 'ValueError: a, "b"\nc' and back[2]["x"] == ""


def test_columns_of_different_lengths_are_refused():
    with pytest.raises(ValueError, match=r"different lengths \[1, 2\]"):
        tables.csv_columns({"a": [1.0], "b": [1.0, 2.0]})


def test_parquet_holds_the_csv_numbers(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    table = {"case": [0, 1], "x": [1.9178896962030492, None], "status": ["liftoff", "failed"]}
    tables.write_parquet_columns(
        tmp_path / "t.parquet", table, kinds={"case": "int", "status": "string"}
    )
    back = pq.read_table(tmp_path / "t.parquet").to_pydict()
    assert back == {"case": [0, 1], "x": [1.917889696, None], "status": ["liftoff", "failed"]}
