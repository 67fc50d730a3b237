"""Atomic file output: write to a temporary name beside the target, then rename,
so an interrupted or failed run never leaves a half-written file."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from gtmr_cli.errors import UserError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _directory_of(target: Path) -> Path:
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise FileNotFoundError(2, "directory does not exist", str(directory))
    return directory


def check_output_target(path: str | os.PathLike, option: str, directory_ok: bool = False) -> Path:
    """Validate an output path before any work is done: its directory exists and is
    writable, and the path is not a directory (unless `directory_ok`)."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise UserError(f"{option} {p}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise UserError(f"{option} {p}: directory {parent} is not writable")
    if p.is_dir() and not directory_ok:
        raise UserError(f"{option} {p}: is a directory; expected a file name")
    return p


@contextlib.contextmanager
def atomic_file(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary file beside `path` that replaces `path` on success and is
    removed on any failure.

    The temporary name keeps the target's suffix so that writers choosing a format
    by extension (matplotlib, xarray) see the right one.
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".tmp{target.suffix}",
                               dir=_directory_of(target))
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp's 0600 -> what open() would give
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary directory beside `path` that takes its place on success (an
    existing directory is moved aside first and deleted after the swap)."""
    target = Path(path)
    tmp_path = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp",
                                     dir=_directory_of(target)))
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o777 & ~_umask())  # mkdtemp's 0700 -> what mkdir() would give
        old = None
        if target.exists() or target.is_symlink():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=tmp_path.parent))
            os.rmdir(old)
            os.replace(target, old)
        os.replace(tmp_path, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True) if old.is_dir() else old.unlink()
    except BaseException:
        shutil.rmtree(tmp_path, ignore_errors=True)
        raise
