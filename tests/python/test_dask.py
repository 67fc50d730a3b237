"""Sweeps on Dask distributed: a real LocalCluster with 2 worker processes gives
the local engine's numbers bit for bit, through the Python API and through
`gtmr sweep --scheduler`, and a sweep killed mid-way resumes to the same file."""

from __future__ import annotations

import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from gtmr_core import study
from gtmr_core._hold import ENV as HOLD_ENV
from gtmr_core.io import open_dataset as open_grid

from gtmr_cli.main import cli
from gtmr_cli.sweep import build_plan

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    """One LocalCluster for the module: 2 worker processes, 1 thread each."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
    ) as c:
        yield c


def same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def test_workers_are_separate_processes(cluster):
    with distributed.Client(cluster) as client:
        pids = set(client.run(os.getpid).values())
    assert len(pids) == 2 and os.getpid() not in pids


def test_local_cluster_equals_local_engine(cluster):
    plan = study.plan(
        6, np.radians(np.arange(-90, 91, 10.0)), np.radians(np.arange(-90, 91, 15.0)), chunk=2, kappa=0.01
    )
    local = plan.run()
    remote = plan.run(scheduler=cluster.scheduler_address)
    assert remote.chunks == 10 and "Dask, 2 workers" in remote.backend
    assert same(local.values, remote.values)
    assert not np.isnan(local.values[:, 0]).any()  # ranks everywhere: every point was computed


def test_cli_on_the_cluster_writes_the_local_file(cluster, tmp_path):
    args = [
        "sweep",
        "--rotors",
        "4,6",
        "--alpha",
        "0:80:20",
        "--beta",
        "-20:20:20",
        "--metric",
        "z0_volume",
        "--metric",
        "hover_margin",
        "--metric",
        "tilt_max",
        "--no-plots",
        "-q",
    ]
    r = CliRunner().invoke(cli, [*args, "--out", str(tmp_path / "local.nc")])
    assert r.exit_code == 0, r.stderr
    r = CliRunner().invoke(
        cli,
        [*args, "--out", str(tmp_path / "dask.nc"), "--scheduler", cluster.scheduler_address, "--chunk", "1"],
    )
    assert r.exit_code == 0, r.stderr
    xr.testing.assert_identical(open_grid(tmp_path / "local.nc"), open_grid(tmp_path / "dask.nc"))


def test_library_sweep_on_the_cluster_is_the_local_dataset(cluster, tmp_path):
    """study.sweep(backend="dask") with an address or a Client, resumable, gives the local Dataset."""
    keywords = dict(
        n=6,
        alpha=np.radians(np.arange(-90, 91, 15.0)),
        beta=np.radians(np.arange(-60, 61, 30.0)),
        metrics=["z0_volume", "tilt_omni", "robust1"],
        kappa=0.01,
        chunk=3,
    )
    local = study.sweep(**keywords)
    xr.testing.assert_identical(study.sweep(**keywords, scheduler=cluster.scheduler_address), local)
    with distributed.Client(cluster) as client:
        on_client = study.sweep(**keywords, backend="dask", scheduler=client, store=tmp_path / "s")
        assert client.status == "running"  # a Client given is the caller's: left open
    xr.testing.assert_identical(on_client, local)
    assert len(list((tmp_path / "s").glob("chunk_*.npy"))) == 5


def test_unreachable_scheduler_is_a_one_line_error(tmp_path):
    r = CliRunner().invoke(
        cli,
        [
            "sweep",
            "--rotors",
            "6",
            "--alpha",
            "0",
            "--beta",
            "0",
            "--metric",
            "rank_F",
            "--out",
            str(tmp_path / "x.nc"),
            "--scheduler",
            "tcp://127.0.0.1:9",
            "--no-plots",
        ],
    )
    assert r.exit_code == 2
    assert r.stderr.startswith("gtmr: error: --scheduler tcp://127.0.0.1:9: cannot connect")
    assert r.stderr.count("\n") == 1 and not (tmp_path / "x.nc").exists()


def test_a_server_that_never_speaks_dask_is_a_one_line_error(tmp_path):
    """A TCP server that accepts and stays silent: the Dask handshake would wait forever;
    the command gives up after gtmr_core._dask.CONNECT_SECONDS with one line."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted = []
    threading.Thread(target=lambda: accepted.extend(server.accept() for _ in range(8)), daemon=True).start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    try:
        r = subprocess.run(
            [sys.executable, "-m", "gtmr_cli", "sweep", "--rotors", "6", "--alpha", "0", "--beta", "0"]
            + ["--metric", "rank_F", "--no-plots", "--out", str(tmp_path / "x.nc"), "--scheduler", address],
            capture_output=True,
            text=True,
            timeout=120,
        )
    finally:
        server.close()
    assert r.returncode == 2, r.stderr
    assert r.stderr == f"gtmr: error: --scheduler {address}: no Dask scheduler answered within 10 s\n"
    assert not list(tmp_path.iterdir())


def test_killed_dask_sweep_resumes_to_the_uninterrupted_file(cluster, tmp_path):
    grid = ["--rotors", "6", "--alpha", "-90:90:3", "--beta", "-90:90:6", "--chunk", "1", "--no-plots", "-q"]
    out = tmp_path / "big.nc"
    partial = tmp_path / "big.nc.partial"
    # The command holds after 6 stored chunks until it is killed: it cannot finish first.
    env = {**os.environ, "PYTHONUNBUFFERED": "1", HOLD_ENV: "chunk:6"}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "gtmr_cli",
            "sweep",
            *grid,
            "--out",
            str(out),
            "--scheduler",
            cluster.scheduler_address,
        ],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        t0 = time.monotonic()
        while len(list(partial.glob("chunk_*.npy"))) < 4:
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() - t0 < 120, "no chunk arrived"
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        proc.kill()
    done = len(list(partial.glob("chunk_*.npy")))
    assert 4 <= done <= 6 and not out.exists()
    r = CliRunner().invoke(
        cli, ["sweep", *grid, "--out", str(out), "--scheduler", cluster.scheduler_address, "--resume"]
    )
    assert r.exit_code == 0, r.stderr
    assert not partial.exists()
    plan = build_plan(
        platform_file=None,
        rotors="6",
        alpha="-90:90:3",
        beta="-90:90:6",
        arm=None,
        kappa=None,
        twr=None,
        cf=None,
        umax=None,
        mass=None,
        failed=(),
        metrics=(),
        chunk_rows=1,
    )
    xr.testing.assert_identical(open_grid(out), plan.dataset(plan.run().values))
