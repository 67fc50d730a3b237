"""Outputs overwrite only what gtmr wrote: an existing directory that is not a store gtmr
wrote is refused (before any work, its contents untouched), a symbolic link is written
through (the link stays, nothing is left beside it)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from gtmr_core import io

from gtmr_cli.main import cli

SWEEP = ["sweep", "--rotors", "6", "--alpha", "0,10", "--beta", "0", "--metric", "rank_F", "--no-plots", "-q"]


def dataset(value: float) -> xr.Dataset:
    return xr.Dataset({"x": ("i", np.full(3, value))}, coords={"i": [0, 1, 2]})


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


def test_an_unrelated_directory_is_never_replaced(tmp_path):
    precious = tmp_path / "precious.zarr"
    precious.mkdir()
    (precious / "thesis.tex").write_text("years of work")
    with pytest.raises(ValueError, match="gtmr did not write"):
        io.write_dataset(precious, dataset(1.0))
    r = run(*SWEEP, "--out", str(precious))
    assert r.exit_code == 2 and "gtmr did not write" in r.output and "Traceback" not in r.output
    assert [p.name for p in precious.iterdir()] == ["thesis.tex"]
    assert (precious / "thesis.tex").read_text() == "years of work"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["precious.zarr"]


def test_a_store_gtmr_wrote_is_replaced(tmp_path):
    out = tmp_path / "s.zarr"
    io.write_dataset(out, dataset(1.0))
    io.write_dataset(out, dataset(2.0))
    assert float(io.open_dataset(out).x[0]) == 2.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]  # no .old, no .tmp


@pytest.mark.parametrize("suffix", [".nc", ".csv", ".zarr"])
def test_a_symbolic_link_is_written_through(tmp_path, suffix):
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    real = real_dir / f"data{suffix}"
    io.write_dataset(real, dataset(1.0))
    link = tmp_path / f"link{suffix}"
    link.symlink_to(real)
    r = run(*SWEEP, "--out", str(link))
    assert r.exit_code == 0, r.output
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"link{suffix}", "real"]
    assert sorted(p.name for p in real_dir.iterdir()) == [f"data{suffix}"]
    if suffix != ".csv":
        assert list(io.open_dataset(real).data_vars) == ["rank_F"]
    else:
        assert "rank_F" in real.read_text()
