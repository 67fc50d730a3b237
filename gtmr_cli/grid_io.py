"""Sweep grids on disk: NetCDF (xarray), CSV and zarr output written atomically,
and the chunk store that makes sweeps resumable.

Every output is first written beside its target under a temporary name and then
renamed over it, so a failed or interrupted run never leaves a half-written file.
The chunk store is a directory ``<output>.partial/`` holding one ``.npy`` file
per finished chunk (each itself written atomically) and ``plan.json``, the
fingerprint of the sweep it belongs to; ``--resume`` loads the chunks whose
fingerprint matches and computes only the rest.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from pathlib import Path

import numpy as np

from gtmr_cli.atomic import atomic_directory, atomic_file, check_output_target
from gtmr_cli.errors import UserError

FORMATS = {".nc": "NetCDF", ".csv": "CSV", ".zarr": "zarr"}


def output_format(path: str | os.PathLike, option: str = "--out") -> str:
    """The format a path's extension selects (``.nc``, ``.csv``, ``.zarr``); UserError otherwise."""
    p = Path(path)
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise UserError(f"{option} {p}: unknown extension '{p.suffix}'; expected one of .nc (NetCDF), .csv, .zarr")
    return fmt


def check_output_path(path: str | os.PathLike, option: str = "--out") -> Path:
    """Validate an output path before any work: known format, existing parent directory,
    not a directory (except an existing ``.zarr`` store, which is replaced)."""
    return check_output_target(path, option, directory_ok=output_format(path, option) == "zarr")


def _csv_value(v) -> str:
    if isinstance(v, (float, np.floating)):
        return "nan" if math.isnan(v) else repr(float(v))
    if isinstance(v, (np.integer,)):
        return str(int(v))
    return str(v)


def write_csv(ds, path: Path) -> None:
    """One row per grid point: the coordinates, then one column per metric.
    Leading ``#`` lines record the attributes and every column's unit."""
    dims = list(ds.sizes)
    names = list(ds.data_vars)
    with open(path, "w", newline="") as fh:
        fh.write("# gtmr sweep grid; one row per point; 'nan' where a metric is undefined\n")
        fh.writelines(f"# {k}: {' '.join(str(v).split())}\n" for k, v in ds.attrs.items())
        units = [f"{c}={ds[c].attrs.get('units', '')}" for c in dims + names]
        fh.write("# units: " + ", ".join(units) + "\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(dims + names)
        coords = np.meshgrid(*[ds[d].values for d in dims], indexing="ij")
        columns = [c.ravel() for c in coords] + [ds[n].transpose(*dims).values.ravel() for n in names]
        for row in zip(*columns):
            w.writerow([_csv_value(v) for v in row])


def write_grid(ds, path: str | os.PathLike) -> str:
    """Write a dataset atomically in the format of the path's extension; returns the format."""
    p = Path(path)
    fmt = output_format(p)
    if fmt == "NetCDF":
        with atomic_file(p) as tmp:
            ds.to_netcdf(tmp, engine="netcdf4")
    elif fmt == "CSV":
        with atomic_file(p) as tmp:
            write_csv(ds, tmp)
    else:
        with atomic_directory(p) as tmp:
            ds.to_zarr(tmp, mode="w", consolidated=False)
    return fmt


def open_grid(path: str | os.PathLike):
    """Open a grid written by write_grid (NetCDF or zarr) as an xarray Dataset, fully loaded."""
    import xarray as xr

    p = Path(path)
    if output_format(p) == "zarr":
        with xr.open_zarr(p, consolidated=False) as ds:
            return ds.load()
    with xr.open_dataset(p) as ds:
        return ds.load()


class ChunkStore:
    """Finished chunks of one sweep, one ``chunk_NNNNNN.npy`` each, in ``<output>.partial/``."""

    def __init__(self, output: str | os.PathLike, fingerprint: str, plan: dict):
        out = Path(output)
        self.directory = out.with_name(out.name + ".partial")
        self.fingerprint = fingerprint
        self.plan = plan

    def _chunk_path(self, index: int) -> Path:
        return self.directory / f"chunk_{index:06d}.npy"

    def stored_fingerprint(self) -> str | None:
        try:
            return json.loads((self.directory / "plan.json").read_text())["fingerprint"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def exists(self) -> bool:
        return self.directory.is_dir()

    def check_resumable(self) -> None:
        """UserError when the directory holds chunks of a different sweep."""
        if self.exists() and self.stored_fingerprint() != self.fingerprint:
            raise UserError(f"--resume: {self.directory} holds partial results of a different sweep "
                            "(other grid, metrics or parameters); rerun without --resume to start afresh")

    def start(self, resume: bool) -> None:
        """Create the directory (discarding a previous sweep's chunks unless resuming)."""
        if self.exists() and not resume:
            shutil.rmtree(self.directory)
        self.directory.mkdir(exist_ok=True)
        plan_file = self.directory / "plan.json"
        if not plan_file.exists():
            with atomic_file(plan_file) as tmp:
                tmp.write_text(json.dumps({"fingerprint": self.fingerprint, "plan": self.plan}, indent=1))

    def finished(self, chunks: list) -> dict:
        """{chunk index: values} of the stored chunks whose shape matches their range."""
        done = {}
        for i, (begin, end) in enumerate(chunks):
            f = self._chunk_path(i)
            if not f.is_file():
                continue
            try:
                v = np.load(f, allow_pickle=False)
            except (OSError, ValueError):
                continue  # unreadable: recompute
            if v.ndim == 2 and v.shape[0] == end - begin:
                done[i] = v
        return done

    def save(self, index: int, values: np.ndarray) -> None:
        with atomic_file(self._chunk_path(index)) as tmp, open(tmp, "wb") as fh:
            np.save(fh, np.ascontiguousarray(values, dtype=np.float64), allow_pickle=False)

    def remove(self) -> None:
        shutil.rmtree(self.directory, ignore_errors=True)
