"""The small protocol every analysis result follows (static, modal, Campbell, response, points,
bifurcation, sweep): a frozen dataclass with

    to_dict()          plain JSON-ready data (what ``--json`` prints)
    to_dataset()       an xarray.Dataset (NetCDF-ready, where the result has arrays)
    to_netcdf(path)    that dataset written atomically (a temporary file, then a rename)
    netcdf_bytes()     the same file's bytes (for a set of outputs written as a whole)
    from_netcdf(path)  the result rebuilt from such a file (where it makes sense)
    plot_...()         matplotlib Figures, from the plots package imported on first use

Results never import the plots package at import time, so analyses run without matplotlib's
state; a result's ``plot`` method imports its plotting module when called.

Every file follows the CF conventions of analysis.conventions: ``netcdf_bytes`` gives each dataset
their attributes before writing, ``read_netcdf`` renames the variables of older files to today's.
"""

from __future__ import annotations

import contextlib
import os
import stat
from typing import Any

import xarray as xr

from ..errors import OptionsError
from ..files import write_atomic
from .conventions import describe, upgrade


def netcdf_bytes(ds: xr.Dataset) -> bytes:
    """The NetCDF-4 file of a dataset (h5netcdf engine), made in memory: HDF5 never writes to the
    disk, so a full disk is one clean OSError on a plain write instead of a failure inside HDF5
    (which could crash the process and leave a temporary behind). The dataset is written with the
    attributes of analysis.conventions (``describe``)."""
    with _local_scheduler():  # a live Dask client would make xarray take a cluster-wide lock named by the path
        return bytes(describe(ds).to_netcdf(engine="h5netcdf"))


def _local_scheduler() -> contextlib.AbstractContextManager:
    try:
        import dask
    except ImportError:  # pragma: no cover - dask is a declared dependency
        return contextlib.nullcontext()
    return dask.config.set(scheduler="synchronous")


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike[str]) -> None:
    """Write a dataset with the h5netcdf engine, atomically (files.write_atomic)."""
    write_atomic(path, netcdf_bytes(ds))


def read_netcdf(path: str | os.PathLike[str], what: str | None = None, variables: tuple[str, ...] = (),
                attributes: tuple[str, ...] = ()) -> xr.Dataset:
    """Read a whole dataset into memory (the file is closed on return), the names of a file written
    before the CF conventions renamed to today's (conventions.upgrade). Refused (OptionsError, one
    line naming the file) when it is not a regular file, not a NetCDF file that reads whole (a
    truncated one), or, with ``what`` (the kind, e.g. "bifurcation diagram"), lacks one of the
    ``variables`` or ``attributes`` that kind has (a file of another kind)."""
    shown = f"{str(path)!r}"
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise OptionsError(f"{shown}: not a regular file")
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            data = upgrade(ds.load())
    except OptionsError:
        raise
    except Exception as exc:  # noqa: BLE001 - h5py, h5netcdf and xarray raise many kinds for a bad file
        text = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
        reason = getattr(exc, "strerror", None) or text
        raise OptionsError(f"{shown}: not a NetCDF file epicycle can read ({reason})") from None
    if what is not None:
        missing = [v for v in variables if v not in data.variables] + [a for a in attributes if a not in data.attrs]
        if missing:
            raise OptionsError(f"{shown}: not a {what} file of epicycle (it has no {', '.join(missing)})")
    return data


class Result:
    """Mixin of the result protocol: ``to_netcdf`` from ``to_dataset``."""

    def to_dataset(self) -> xr.Dataset:  # pragma: no cover - every result defines it
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:  # pragma: no cover - every result defines it
        raise NotImplementedError

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write ``to_dataset()`` to ``path`` (h5netcdf), atomically."""
        write_netcdf(self.to_dataset(), path)

    def netcdf_bytes(self) -> bytes:
        """The bytes ``to_netcdf`` writes."""
        return netcdf_bytes(self.to_dataset())
