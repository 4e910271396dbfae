"""A run's file written with netCDF4 alone: the file xarray's writer makes of the same arrays
(same dims, variables, types, filters, fill values and attributes, in the same order), without
importing xarray -- whose import, with pandas and the dask.array its first Variable imports, is
most of a process that simulates one run and stores it (docs/performance.md).

Only plain arrays are written here: numpy arrays of numbers or unicode strings (a batch's
member keys and per-member attributes) with their dims and attributes (the engine's
:class:`~pipeline.engine.record.Recorded`), each named after its one dim an index coordinate,
the others data variables.  ``tests/test_plain_write.py`` holds the two writers to the same
file.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np

COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True}
"""The filters of every float variable that has data (scalars cannot be chunked)."""

_LOCK = threading.Lock()
"""HDF5 is not thread-safe: one write at a time in a process (xarray's own lock instead, where
xarray is imported, so that its writes and these exclude each other)."""


class Array(Protocol):
    """What :func:`write` needs of a variable."""

    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict[str, Any]


def _lock() -> contextlib.AbstractContextManager[Any]:
    backend = sys.modules.get("xarray.backends.netCDF4_")
    return getattr(backend, "NETCDF4_PYTHON_LOCK", None) or _LOCK


def writable(variables: Mapping[str, Any]) -> bool:
    """Whether every variable is a plain array this module writes: numbers or unicode strings
    (no xarray Variable, no bytes, objects, dates or booleans)."""
    return all(
        isinstance(getattr(v, "values", None), np.ndarray)
        and not hasattr(v, "encoding")
        and v.values.dtype.kind in "iufU"
        for v in variables.values()
    )


def write(path: Path, variables: Mapping[str, Array], attrs: Mapping[str, Any]) -> None:
    """Write ``variables`` (name -> dims, values, attrs; attributes already netCDF-storable,
    ``netcdf.attrs_safe``) and the global ``attrs`` to a new netCDF4/HDF5 file at ``path``."""
    import netCDF4

    if not writable(variables):
        raise TypeError("plain.write takes arrays of numbers or strings only (write others through xarray)")
    with _lock():
        nc = netCDF4.Dataset(os.fspath(path), mode="w", format="NETCDF4")
        try:
            nc.set_auto_maskandscale(False)
            for key, value in attrs.items():
                nc.setncattr(key, value)
            sizes: dict[str, int] = {}
            for var in variables.values():
                for dim, n in zip(var.dims, var.values.shape, strict=True):
                    sizes.setdefault(dim, n)
            for dim, n in sizes.items():
                nc.createDimension(dim, n)
            # every variable defined before any is written: a definition after a write
            # re-enters netCDF's define mode, dearer with each variable written (a batch's 19
            # variables: 22 ms each defined and written in turn, xarray's way; 17 ms so)
            created = [(_variable(nc, name, var), var.values) for name, var in variables.items()]
            for out, data in created:
                out[...] = data.astype(object) if data.dtype.kind == "U" else data
        finally:
            nc.close()


def _variable(nc: Any, name: str, var: Array) -> Any:
    """One variable defined as xarray's netCDF4 backend defines it, its data not written: floats
    with a NaN ``_FillValue`` and, with data, :data:`COMPRESSION`; integers without a fill value,
    uncompressed; unicode strings as variable-length strings, without a fill value,
    uncompressed."""
    data = var.values
    if data.dtype.kind == "U":
        out = nc.createVariable(name, str, var.dims)
        out.setncatts(dict(var.attrs))
        return out
    floating = data.dtype.kind == "f"
    filters = COMPRESSION if floating and data.ndim > 0 else {}
    out = nc.createVariable(
        name,
        data.dtype,
        var.dims,
        zlib=filters.get("zlib", False),
        complevel=filters.get("complevel", 4),
        shuffle=filters.get("shuffle", True),
        fletcher32=False,
        contiguous=False,
        chunksizes=None,
        endian="native",
        least_significant_digit=None,
        fill_value=data.dtype.type(np.nan) if floating else None,
    )
    out.setncatts(dict(var.attrs))
    out.set_auto_maskandscale(False)
    return out
