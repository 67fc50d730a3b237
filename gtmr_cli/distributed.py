"""Sweeps on Dask distributed: the grid's chunks become tasks, each calling the
same C++ engine (``gtmr_cli.sweep.evaluate_chunk``) on a worker, so the numbers
are those of a local run. ``--workers N`` starts a LocalCluster of N worker
processes; ``--scheduler tcp://HOST:PORT`` uses a running cluster whose workers
have the same gtmr installed. Results come back as they finish and are stored
by the caller at once, which is what makes ``--resume`` work after a crash.
"""

from __future__ import annotations

import contextlib
import logging
import re
import socket
from collections.abc import Iterator, Sequence
from typing import Callable

from gtmr_cli import __version__
from gtmr_cli.errors import UserError


def _worker_version() -> str:
    import gtmr_cli

    return gtmr_cli.__version__


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None,
                threads: int = 1) -> Iterator[object]:
    """A distributed.Client: to `scheduler`, or to a new LocalCluster of `workers`
    processes with `threads` threads each; closed (and the cluster shut down) on exit."""
    from distributed import Client, LocalCluster

    cluster = None
    try:
        if scheduler is not None:
            check_reachable(scheduler)
            try:
                client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as e:
                raise UserError(f"--scheduler {scheduler}: cannot connect ({e})") from None
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=threads, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """Fail fast (UserError) when nothing listens at a tcp:// address; the Dask
    client would otherwise retry until its timeout."""
    m = re.fullmatch(r"tcp://\[?([^\]]+?)\]?:(\d+)", address)
    if m is None:
        return
    try:
        socket.create_connection((m.group(1), int(m.group(2))), timeout=timeout).close()
    except OSError as e:
        raise UserError(f"--scheduler {address}: cannot connect ({e.strerror or e})") from None


def check_workers(client) -> None:
    """UserError unless the workers import the same gtmr version as this process."""
    try:
        theirs = client.submit(_worker_version, pure=False).result(timeout=60)
    except (ImportError, ModuleNotFoundError) as e:
        raise UserError(f"Dask workers cannot import gtmr ({e}); install gtmr on every worker") from None
    if theirs != __version__:
        raise UserError(f"Dask workers run gtmr {theirs}, this process {__version__}; "
                        "install the same version everywhere")


def run_chunks(plan: dict, chunks: Sequence[tuple], pending: Sequence[int],
               finish: Callable[[int, object], None], *, workers: int | None = None,
               scheduler: str | None = None, threads: int = 1,
               progress: Callable[[int], None] | None = None, already: int = 0,
               client=None, where: str | None = None) -> str:
    """Evaluate the `pending` chunks of a plan on Dask; call finish(i, values) as each arrives.

    progress(points done, including `already`) after every chunk. Ctrl-C cancels the
    outstanding tasks. Returns a description of the backend for the summary.
    """
    from distributed import as_completed

    from gtmr_cli.sweep import evaluate_chunk

    with contextlib.ExitStack() as stack:
        if client is None:
            client = stack.enter_context(dask_client(workers, scheduler, threads))
        check_workers(client)
        n_workers = len(client.scheduler_info().get("workers", {}))
        futures = {}
        for i in pending:
            b, e = chunks[i]
            fut = client.submit(evaluate_chunk, plan, b, e, threads, pure=False)
            futures[fut] = i
        done_points = already
        try:
            for fut in as_completed(list(futures)):
                i = futures[fut]
                try:
                    values = fut.result()
                except (ImportError, ModuleNotFoundError) as e:
                    raise UserError(f"Dask workers cannot import gtmr ({e}); install gtmr on every worker") from None
                finish(i, values)
                b, e = chunks[i]
                done_points += e - b
                if progress is not None:
                    progress(done_points)
        finally:
            # Interrupted or failed: stop the work nobody will collect.
            outstanding = [f for f in futures if not f.done()]
            if outstanding:
                with contextlib.suppress(Exception):
                    client.cancel(outstanding)
    where = where or (scheduler if scheduler is not None else "local cluster")
    return f"Dask, {n_workers} worker{'s' if n_workers != 1 else ''} ({where})"
