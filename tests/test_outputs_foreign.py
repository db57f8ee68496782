"""An output folder holding anything of the user's is never swapped: a process working in it
keeps its folder and its files; the default folder of a plain second run is replaced."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from grf_mujoco.cli import main
from grf_mujoco.io import staging
from grf_mujoco.io.outputs import write_files

NAMES = [f"f{i}.txt" for i in range(4)]
SIMULATE = ["simulate", "--model", "4dof", "--t-max", "0.03"]

#: a user's program working inside the folder: it appends a numbered line to log.txt and
#: writes a new file every few ms until stop exists, then reports where it stands
WRITER = r"""
import os, sys, time
start = os.stat(".").st_ino
n = 0
with open("log.txt", "a") as log:
    print("ready", flush=True)
    while not os.path.exists("stop"):
        n += 1
        log.write(f"{n}\n"); log.flush()
        with open(f"data{n % 7}.bin", "w") as f:
            f.write(str(n))
        time.sleep(0.003)
print(n, os.stat(".").st_ino == start, os.getcwd(), flush=True)
"""


def _writer(cwd: Path) -> subprocess.Popen:
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER], cwd=cwd, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "ready"
    return proc


def _stop(proc: subprocess.Popen, folder: Path) -> tuple[int, bool, str]:
    (folder / "stop").write_text("")
    out, _ = proc.communicate(timeout=30)
    n, same, cwd = out.split()
    return int(n), same == "True", cwd


@pytest.mark.parametrize("idle", [False, True])
def test_a_process_working_in_the_folder_keeps_it_and_its_files(tmp_path, idle):
    out = tmp_path / "o"
    write_files(out, {n: "0" for n in NAMES})
    inode = out.stat().st_ino
    writer = _writer(out)
    if idle:  # it writes nothing until the runs are done: only its working directory is there
        (out / "stop").write_text("")
        writer.wait(timeout=30)
        writer = subprocess.Popen(  # a process sitting in the folder, writing nothing yet
            [sys.executable, "-c", "import sys; sys.stdin.read()"], cwd=out, stdin=subprocess.PIPE
        )
        time.sleep(0.3)
        (out / "stop").unlink()
        (out / "log.txt").unlink()
        for p in out.glob("data*.bin"):
            p.unlink()
    for gen in range(1, 6):
        write_files(out, {n: str(gen) for n in NAMES}, overwrite=True)
        time.sleep(0.02)
    assert out.stat().st_ino == inode  # the same folder: never swapped under the process
    if idle:
        writer.communicate(b"", timeout=30)
        assert sorted(os.listdir(out)) == NAMES
    else:
        n, same, cwd = _stop(writer, out)
        assert same and cwd == str(out) and n > 10
        lines = (out / "log.txt").read_text().split()
        assert lines == [str(i) for i in range(1, n + 1)]  # every line it wrote, in its file
        for k in range(7):  # its newest data, in place
            last = max(i for i in range(1, n + 1) if i % 7 == k)
            assert (out / f"data{k}.bin").read_text() == str(last)
    assert {n: (out / n).read_text() for n in NAMES} == {n: "5" for n in NAMES}
    assert [e for e in os.listdir(tmp_path) if e.startswith(".")] == []


def test_a_folder_holding_a_users_file_is_filled_in_place(tmp_path):
    out = tmp_path / "o"
    write_files(out, {n: "0" for n in NAMES})
    (out / "notes.txt").write_text("mine")
    before = {p.name: p.stat().st_ino for p in out.iterdir()}
    assert staging.swap_blocker(out, NAMES) == "it holds 'notes.txt', not an output of this package"
    write_files(out, {n: "1" for n in NAMES}, overwrite=True)
    after = {p.name: p.stat().st_ino for p in out.iterdir()}
    assert after["notes.txt"] == before["notes.txt"]  # the user's file untouched
    assert all(after[n] != before[n] for n in NAMES)  # each of ours replaced by a new file
    assert (out / "notes.txt").read_text() == "mine" and (out / NAMES[0]).read_text() == "1"


def test_a_folder_of_only_its_own_outputs_is_still_swapped_whole(tmp_path):
    out = tmp_path / "o"
    write_files(out, {n: "0" for n in NAMES})
    assert staging.swap_blocker(out, NAMES) is None
    inode = out.stat().st_ino
    write_files(out, {n: "1" for n in NAMES}, overwrite=True)
    assert out.stat().st_ino != inode and (out / NAMES[3]).read_text() == "1"


def test_the_default_folder_of_a_second_plain_run_is_replaced(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(SIMULATE) == 0
    first = (tmp_path / "grf_output" / "grf.csv").read_text()
    (tmp_path / "grf_output" / "notes.txt").write_text("mine")
    assert main([*SIMULATE, "--t-max", "0.02"]) == 0  # the package's own scratch folder
    second = (tmp_path / "grf_output" / "grf.csv").read_text()
    assert second != first and len(second.splitlines()) < len(first.splitlines())
    assert (tmp_path / "grf_output" / "notes.txt").read_text() == "mine"
    capsys.readouterr()
    assert main([*SIMULATE, "--out", "grf_output"]) == 2  # typed out: the user's folder
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already holds grf.csv" in err and "--overwrite" in err
