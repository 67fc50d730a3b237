"""Outputs overwrite only what gtmr wrote: an existing directory that is not a store gtmr
wrote is refused (before any work, its contents untouched), a symbolic link is written
through (the link stays, nothing is left beside it). The outputs of one run replace their
targets together or not at all, and no run writes one path twice."""

from __future__ import annotations

import os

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


def test_staged_outputs_replace_all_targets_or_none(tmp_path):
    old = tmp_path / "a.csv"
    old.write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with io.staged_outputs() as out:
            out.file(old).write_text("new")
            d = out.mkdir(tmp_path / "new" / "deeper")
            out.file(d / "b.png").write_bytes(b"png")
            raise KeyboardInterrupt
    assert old.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"], "temporaries or created dirs left"
    with io.staged_outputs() as out:
        out.file(old).write_text("new")
        d = out.mkdir(tmp_path / "new" / "deeper")
        out.file(d / "b.png").write_bytes(b"png")
        assert old.read_text() == "old" and not (d / "b.png").exists()  # nothing before the commit
    assert old.read_text() == "new" and (tmp_path / "new" / "deeper" / "b.png").read_bytes() == b"png"
    assert not [p for p in tmp_path.rglob(".*")]


def test_staged_file_gets_the_mode_open_would_give(tmp_path):
    with io.staged_outputs() as out:
        out.file(tmp_path / "x.txt").write_text("x")
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "x.txt").stat().st_mode & 0o777 == 0o666 & ~mask


def test_one_path_written_twice_in_a_run_is_refused_and_nothing_is_left(tmp_path):
    with pytest.raises(ValueError, match="written twice"):
        with io.staged_outputs() as out:
            out.file(tmp_path / "a.png").write_text("first")
            out.file(tmp_path / "." / "a.png")
    with pytest.raises(ValueError, match="written twice"):
        with io.staged_outputs() as out:
            out.file(tmp_path / "d")
            out.mkdir(tmp_path / "d")
    assert list(tmp_path.iterdir()) == []


def test_same_path_for_two_outputs_of_a_command_is_refused_before_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("polytope", "--rotors", "6", "--out", "a.png", "--tilt-out", "./a.png")
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "the same file as --out" in r.stderr
    r = run(*SWEEP[:-2], "--out", "s.nc", "--plots", "s.nc")
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "the same path as --out" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_while_drawing_leaves_no_file_and_no_directory(tmp_path, monkeypatch):
    """ENOSPC on the third heat map: the sweep exits 2 with one line; neither the NetCDF file
    nor the plots directory it created remain (the store does, for --resume)."""
    import errno

    from gtmr_core import plot

    monkeypatch.chdir(tmp_path)
    real, calls = plot._write_figure, [0]

    def full_disk(fig, file, suffix):
        calls[0] += 1
        if calls[0] == 3:
            raise OSError(errno.ENOSPC, "No space left on device", str(file))
        real(fig, file, suffix)

    monkeypatch.setattr(plot, "_write_figure", full_disk)
    args = [
        "sweep",
        "--rotors",
        "6",
        "--alpha",
        "0,10",
        "--beta",
        "0,10",
        "--out",
        "s.nc",
        "--plots",
        "P",
        "--metric",
        "force_volume",
        "--metric",
        "z0_volume",
        "--metric",
        "hover_volume",
    ]
    r = run(*args, "-q")
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "No space left" in r.stderr, r.stderr
    # The file is named as the user would find it, not by its temporary name.
    assert r.stderr.startswith("gtmr: error: P/") and ".tmp" not in r.stderr, r.stderr
    assert calls[0] == 3  # the premise: drawn in this process (few heat maps: no workers)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.nc.partial"]
