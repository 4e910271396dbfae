"""Declared variables of a derived dataset: each name's dims, units and long name, written once
(in a figure's ``VARIABLES``) and applied to what its analysis returns.

:func:`apply_declared` checks the analysis against the declaration -- every declared variable
is there with the declared dims, and no data variable is undeclared -- and sets the ``units``
and ``long_name`` attributes from it, so an analysis computes values and nothing else.
Coordinates may be declared too (then the same checks and attributes apply to them).

:data:`SHARED` is the one catalogue of the coordinates and variables many figures carry (a
contact, a grain, a time, a gap, a generation, ...), with their units and long names: a figure
takes them with :func:`shared` and declares only what is its own.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only: figure discovery imports this module without xarray
    import xarray as xr


@dataclass(frozen=True)
class Variable:
    """One derived variable: its dims (in order), units (CF spelling or plain words; ``"1"`` for
    a dimensionless number; None for labels and counters, which carry no units attribute) and
    long name."""

    dims: tuple[str, ...]
    units: str | None
    long_name: str


class DeclarationError(ValueError):
    """A derived dataset that does not match its figure's declared variables."""


def apply_declared(ds: xr.Dataset, declared: Mapping[str, Variable], where: str) -> xr.Dataset:
    """``ds`` with units and long names from ``declared``; raises :class:`DeclarationError`
    naming ``where`` (the figure module) and each mismatch."""
    problems = []
    for name, var in declared.items():
        if name not in ds.variables:
            problems.append(f"{name}: declared but not computed")
        elif tuple(ds[name].dims) != tuple(var.dims):
            problems.append(f"{name}: dims {tuple(ds[name].dims)}, declared {tuple(var.dims)}")
    undeclared = sorted(str(n) for n in ds.data_vars if n not in declared)
    problems += [f"{n}: computed but not declared in VARIABLES" for n in undeclared]
    if problems:
        raise DeclarationError(f"{where}: derived dataset does not match VARIABLES: " + "; ".join(problems))
    out = ds.copy()
    for name, var in declared.items():
        attrs = {**out[name].attrs, "long_name": var.long_name}
        if var.units is not None:
            attrs["units"] = var.units
        out[name].attrs = attrs
    return out


@dataclass(frozen=True)
class Quantity:
    """Units and long name of a shared coordinate or variable (its dims are the figure's)."""

    units: str | None
    long_name: str


SHARED: Mapping[str, Quantity] = {
    "contact": Quantity("1", "contact index (contact j between grain j-1 and grain j; 0 = impact point)"),
    "grain": Quantity("1", "grain index (0 = struck end)"),
    "time": Quantity("time units", "time"),
    "compression_time": Quantity("time units", "time of the compression samples"),
    "frequency": Quantity("cycles per time unit", "frequency"),
    "gap": Quantity("grain diameters", "initial gap Delta x12"),
    "strikers": Quantity(None, "number of strikers k"),
    "generation": Quantity(None, "order of generation q (1 = first generated)"),
}
"""The shared coordinates and variables: name -> units and long name."""


def shared(*names: str, dims: Mapping[str, tuple[str, ...]] | None = None) -> dict[str, Variable]:
    """Declarations of the shared ``names`` (KeyError naming the catalogue for another name),
    each on the dims ``dims[name]`` (default: its own name, an index coordinate)."""
    dims = dims or {}
    unknown = [n for n in names if n not in SHARED]
    if unknown:
        raise KeyError(f"not in the shared catalogue: {', '.join(unknown)} (it has {', '.join(SHARED)})")
    return {n: Variable(dims.get(n, (n,)), SHARED[n].units, SHARED[n].long_name) for n in names}
