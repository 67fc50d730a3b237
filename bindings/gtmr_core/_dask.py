"""Sweeps on Dask distributed (optional group ``dask``): the grid's chunks become tasks, each
calling the C++ engine on a worker (:func:`evaluate_chunk`), so the numbers are those of a
local run. Results come back as they finish and are handed to the caller at once, which
stores them: that is what makes a killed run resumable."""

from __future__ import annotations

import contextlib
import logging
import re
import socket
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

import gtmr_core
from gtmr_core._deps import require


def evaluate_chunk(grid: dict, metrics: Sequence[str], begin: int, end: int, threads: int = 1) -> np.ndarray:
    """Values (end - begin, metrics) of the points [begin, end) of a grid given as
    ``SweepGrid.to_dict()``: the unit of work of every backend (called in-process for local
    runs and on Dask workers), so both give identical numbers."""
    return gtmr_core.sweep(gtmr_core.SweepGrid.from_dict(grid), list(metrics), begin, end, threads=threads)


def _worker_version() -> str:
    import gtmr_core as core

    return core.__version__


ADDRESS = r"(?:tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})"


def check_address(address: str) -> None:
    """ValueError unless `address` is tcp://HOST:PORT (or tls://), the port in 1..65535 (other
    Dask transports such as inproc:// reach no scheduler of another process)."""
    m = re.fullmatch(ADDRESS, address, re.ASCII)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        raise ValueError(f"{address!r}: expected an address tcp://HOST:PORT (PORT in 1..65535)")


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """ValueError at once when nothing listens at a tcp:// address (the Dask client would
    otherwise retry until its timeout)."""
    m = re.fullmatch(r"tcp://\[?([^\]]+?)\]?:(\d+)", address)
    if m is None:
        return
    try:
        socket.create_connection((m.group(1), int(m.group(2))), timeout=timeout).close()
    except OSError as e:
        raise ValueError(f"{address}: cannot connect ({e.strerror or e})") from None


CONNECT_SECONDS = 10.0  # the whole Dask handshake, not only the TCP connection


def _connect(distributed: Any, address: str, seconds: float = CONNECT_SECONDS) -> Any:
    """distributed.Client(address), given up after `seconds`: a server that accepts the TCP
    connection but never speaks Dask would otherwise hold the client forever (its own timeout
    covers the connection, not the handshake). ValueError naming the address."""
    result: dict = {}

    def work() -> None:
        try:
            result["client"] = distributed.Client(address, timeout=f"{seconds}s")
        except BaseException as e:  # noqa: BLE001 - handed to the caller's thread
            result["error"] = e

    thread = threading.Thread(target=work, name="gtmr-dask-connect", daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        raise ValueError(f"{address}: no Dask scheduler answered within {seconds:g} s")
    error = result.get("error")
    if isinstance(error, (OSError, TimeoutError)):
        raise ValueError(f"{address}: cannot connect ({error})") from None
    if error is not None:
        raise error
    return result["client"]


@contextlib.contextmanager
def client(workers: int | None = None, scheduler: str | None = None, threads: int = 1) -> Iterator[Any]:
    """A distributed.Client: to `scheduler` (tcp://HOST:PORT), or to a new LocalCluster of
    `workers` processes (default: one per core) with `threads` threads each; closed (and the
    cluster shut down) on exit. ValueError naming the address when it cannot connect."""
    distributed = require("distributed", "dask", "the Dask backend")
    cluster = None
    try:
        if scheduler is not None:
            check_address(scheduler)
            check_reachable(scheduler)
            c = _connect(distributed, scheduler)
        else:
            try:
                cluster = distributed.LocalCluster(
                    n_workers=workers,
                    threads_per_worker=threads,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
            except RuntimeError as e:  # "Nanny failed to start": no memory, no processes left
                raise OSError(f"the local Dask cluster did not start ({e})") from None
            c = distributed.Client(cluster)
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    try:
        yield c
    finally:
        with contextlib.suppress(Exception):
            c.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()


def check_workers(c: Any) -> None:
    """ValueError unless the workers import the same gtmr_core version as this process."""
    try:
        theirs = c.submit(_worker_version, pure=False).result(timeout=60)
    except (ImportError, ModuleNotFoundError) as e:
        raise ValueError(
            f"Dask workers cannot import gtmr_core ({e}); install gtmr on every worker"
        ) from None
    if theirs != gtmr_core.__version__:
        raise ValueError(
            f"Dask workers run gtmr {theirs}, this process {gtmr_core.__version__}; "
            "install the same version everywhere"
        )


def run_chunks(
    c: Any,
    grid: dict,
    metrics: Sequence[str],
    chunks: Sequence[tuple],
    pending: Sequence[int],
    finish: Callable[[int, np.ndarray], None],
    threads: int = 1,
) -> str:
    """Evaluate the `pending` chunks on the client's cluster; finish(i, values) as each arrives.
    KeyboardInterrupt (or any error) cancels the outstanding tasks. Returns the backend's
    description, e.g. 'Dask, 2 workers'."""
    distributed = require("distributed", "dask", "the Dask backend")
    check_workers(c)
    n_workers = len(c.scheduler_info().get("workers", {}))
    futures = {
        c.submit(evaluate_chunk, grid, list(metrics), chunks[i][0], chunks[i][1], threads, pure=False): i
        for i in pending
    }
    try:
        for fut in distributed.as_completed(list(futures)):
            try:
                values = fut.result()
            except (ImportError, ModuleNotFoundError) as e:
                raise ValueError(
                    f"Dask workers cannot import gtmr_core ({e}); install gtmr on every worker"
                ) from None
            finish(futures[fut], values)
    finally:
        outstanding = [f for f in futures if not f.done()]  # interrupted or failed: stop the work
        if outstanding:
            with contextlib.suppress(Exception):
                c.cancel(outstanding)
    return f"Dask, {n_workers} worker{'s' if n_workers != 1 else ''}"
