"""--scheduler: a malformed address is refused in one line (exit 2), a service that is not a
Dask scheduler fails within the timeout (exit 1), never hangs nor allocates what it announces;
SIGTERM to a sweep on a process pool ends it and all its workers within 5 s."""

from __future__ import annotations

import http.server
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from grf_mujoco.cli import main
from grf_mujoco.errors import ParameterError, SimulationError
from grf_mujoco.study.pool import check_scheduler, dask_executor, probe_scheduler

SWEEP = ["sweep", "--model", "4dof", "--grid", "k1=5000,7000", "--t-max", "0.03"]


@pytest.mark.parametrize(
    "address",
    [
        "garbage://x",
        "tcp://127.0.0.1",
        "inproc://x",
        "tcp://:8786",
        "tcp://h:0",
        "tcp://h:99999",
        "tcp://h:8786/x",
        "tls://h:8786",
        "ws://h:1",
        "h",
        ":",
        "tcp://[::1]:x",
    ],
)
def test_malformed_addresses_are_refused_in_one_line(address, tmp_path, capsys):
    with pytest.raises(ParameterError, match=r"--scheduler = "):
        check_scheduler(address)
    assert main([*SWEEP, "--scheduler", address, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("grf-mujoco: error: --scheduler = ")
    assert not (tmp_path / "o").exists()


def test_well_formed_addresses_parse():
    assert check_scheduler("tcp://10.0.0.1:8786") == ("10.0.0.1", 8786)
    assert check_scheduler("host.example:1") == ("host.example", 1)
    assert check_scheduler("tcp://[::1]:65535") == ("::1", 65535)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # noqa: D102 - no access log on the test's stderr
        pass


def _serve(server: socket.socket, answer: bytes | None) -> None:
    while True:
        try:
            conn, _ = server.accept()
        except OSError:
            return
        if answer is not None:
            conn.sendall(answer)  # a proxy's or a web server's first words
        threading.Timer(30, conn.close).start()


@pytest.mark.parametrize(
    "answer",
    [None, b"HTTP/1.1 400 Bad Request\r\n\r\n", b"\xff" * 8, b"\x00" * 8, b"SSH-2.0-OpenSSH\r\n"],
)
def test_a_service_that_is_not_dask_fails_within_its_timeout(answer):
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    threading.Thread(target=_serve, args=(server, answer), daemon=True).start()
    t0 = time.monotonic()
    try:
        with pytest.raises(SimulationError, match="not a Dask scheduler"):
            probe_scheduler(f"tcp://127.0.0.1:{port}", timeout_s=1.0)
        with pytest.raises(SimulationError, match="not a Dask scheduler"):
            with dask_executor(f"tcp://127.0.0.1:{port}", timeout_s=1.0):
                pass
    finally:
        server.close()
    assert time.monotonic() - t0 < 4.0  # two probes of 1 s, not distributed's retries


def test_an_http_server_as_scheduler_is_one_line_exit_1_within_the_timeout(tmp_path, capsys):
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Quiet)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    address = f"tcp://127.0.0.1:{httpd.server_address[1]}"
    t0 = time.monotonic()
    try:
        code = main([*SWEEP, "--scheduler", address, "--out", str(tmp_path / "o")])
    finally:
        httpd.shutdown()
    elapsed = time.monotonic() - t0
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "no Dask handshake within 10 s" in err
    assert 9.5 < elapsed < 14  # its stated 10 s, not more
    assert not (tmp_path / "o").exists()


def _children(pid: int) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            if ppid == pid:
                found.append(int(entry))
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _pooled_sweep(out: Path) -> list[str]:
    """A two-worker sweep with far more work than the tests wait for."""
    grid = ",".join(str(8 + i * 0.25) for i in range(200))
    return [
        *(sys.executable, "-m", "grf_mujoco.cli", "sweep", "--model", "5dof"),
        *("--ground", "callback", "--grid", f"speed={grid}", "--workers", "2", "--out", str(out)),
    ]


def _started_workers(proc: subprocess.Popen) -> list[int]:
    """The pool's live worker processes, once two have started (within 60 s)."""
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while len(workers) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
        workers = [p for p in _children(proc.pid) if _alive(p)]
    return workers


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_ends_a_pooled_sweep_and_all_its_workers_within_5_s(tmp_path, sig):
    cmd = _pooled_sweep(tmp_path / "o")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    workers = _started_workers(proc)
    assert len(workers) >= 2, "the pool did not start"
    time.sleep(1.0)  # its cases are running
    t0 = time.monotonic()
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=5)  # the pipes close: no worker holds them
    while any(_alive(p) for p in workers) and time.monotonic() - t0 < 5:
        time.sleep(0.05)
    assert time.monotonic() - t0 < 5 and not any(_alive(p) for p in workers)
    assert proc.returncode == 130 and err.decode().strip() == "grf-mujoco: interrupted"
    assert not (tmp_path / "o").exists()
    assert [e for e in os.listdir(tmp_path) if e.startswith(".")] == []


def test_workers_die_with_a_killed_parent(tmp_path):
    cmd = _pooled_sweep(tmp_path / "o")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers = _started_workers(proc)
    proc.kill()  # SIGKILL: no handler runs; the workers follow it by themselves
    proc.wait()
    t0 = time.monotonic()
    # a worker still importing (seconds, on a loaded machine) follows once its initializer runs
    while any(_alive(p) for p in workers) and time.monotonic() - t0 < 60:
        time.sleep(0.05)
    assert workers and not any(_alive(p) for p in workers)
