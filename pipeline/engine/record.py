"""What a run records: the scene's ``record`` turned into kernel arrays, and back into named
arrays with dims and attributes (:class:`Recorded`, what the store writes as it is and
``Recorded.to_xarray`` makes an xarray Variable of).  Nothing the scene did not ask for gets an
array.

Sampling happens on the step grid: a quantity sampled ``every`` time units is taken every
``round(every / dt)`` steps (at least one), and its time coordinate holds the exact step times.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from pipeline.engine.chain import Bodies
from pipeline.engine.kernels.observe import COMPRESSION, DISPLACEMENT, VELOCITY
from pipeline.scenes.model import Record, resolve_indices

if TYPE_CHECKING:  # annotations only: a run and its file need no xarray (pandas, dask.array)
    import xarray as xr

_KIND = {"compression": COMPRESSION, "velocity": VELOCITY, "displacement": DISPLACEMENT}
_FIELD_META = {
    "compression": ("compression", "grain diameters", "compression (overlap) at contact"),
    "velocity": ("velocity", "grain diameters per time unit", "grain velocity"),
    "displacement": ("displacement", "grain diameters", "grain displacement from its initial position"),
}
ENERGY_VARS = (
    ("kinetic_energy", "energy units (m = 1, diameter = 1)", "kinetic energy of the chain and strikers"),
    ("potential_energy", "energy units (m = 1, diameter = 1)", "elastic energy of all contacts"),
    ("total_energy", "energy units (m = 1, diameter = 1)", "total mechanical energy"),
    ("momentum", "mass x grain diameters per time unit", "total momentum"),
)


@dataclass
class Group:
    """One sampled block: ``rows`` samples of ``width`` values, every ``stride`` steps from
    step ``first``; ``name`` is the variable it becomes."""

    name: str
    stride: int
    first: int
    last: int
    width: int
    energy: bool
    kind: list[int] = field(default_factory=list)
    index: list[int] = field(default_factory=list)  # body or internal-contact indices
    labels: np.ndarray | None = None  # physics indices (contact or grain)

    def rows(self, steps: int) -> int:
        """Samples written in a run of ``steps`` steps."""
        end = min(self.last, steps)
        return 0 if end < self.first else (end - self.first) // self.stride + 1


class KernelGroups(NamedTuple):
    """The sampled groups' arrays in the order the kernels take them (``sample_groups``,
    ``advance``): per group its stride, first and last step, probe range [p0, p1), offset in
    ``out`` and whether it is an energy group; per probe its kind and index; and ``out``, every
    sample, NaN until written."""

    stride: np.ndarray
    first: np.ndarray
    last: np.ndarray
    p0: np.ndarray
    p1: np.ndarray
    base: np.ndarray
    energy: np.ndarray
    kind: np.ndarray
    idx: np.ndarray
    out: np.ndarray


@dataclass
class RecordPlan:
    """Kernel arrays for peaks and sampled groups, and the bookkeeping to read them back."""

    peak_internal: np.ndarray  # internal contacts observed for peaks
    peak_contacts: np.ndarray  # their physics indices
    peak_threshold: float  # absolute overlap
    groups: list[Group]
    max_steps: int

    def kernel_groups(self) -> KernelGroups:
        """The sampled groups as the kernels take them (pass them on as ``*groups``)."""
        g = self.groups
        stride = np.array([x.stride for x in g], dtype=np.int64)
        first = np.array([x.first for x in g], dtype=np.int64)
        last = np.array([x.last for x in g], dtype=np.int64)
        widths = [len(x.kind) for x in g]
        p1 = np.cumsum(widths).astype(np.int64)
        p0 = (p1 - np.array(widths, dtype=np.int64)) if g else np.zeros(0, np.int64)
        sizes = [x.width * x.rows(self.max_steps) for x in g]
        base = (
            (np.cumsum(sizes) - np.array(sizes, dtype=np.int64)).astype(np.int64)
            if g
            else np.zeros(0, np.int64)
        )
        energy = np.array([x.energy for x in g], dtype=np.bool_)
        kind = np.array([k for x in g for k in x.kind], dtype=np.int64)
        idx = np.array([i for x in g for i in x.index], dtype=np.int64)
        out = np.full(int(sum(sizes)), np.nan)
        return KernelGroups(stride, first, last, p0, p1, base, energy, kind, idx, out)


def plan_record(
    record: Record, bodies: Bodies, dt: float, max_steps: int, overlap_scale: float
) -> RecordPlan:
    """Translate the scene's record into kernel arrays for a run of at most ``max_steps``."""
    k, N = bodies.strikers, bodies.grains
    if record.peaks is not None:
        contacts = np.array(resolve_indices(record.peaks.contacts, -(k - 1), N - 1), dtype=np.int64)
        threshold = record.peaks.threshold * overlap_scale
    else:
        contacts, threshold = np.zeros(0, np.int64), 0.0
    internal = contacts + k - 1

    def span(window: tuple[float, float] | None, stride: int) -> tuple[int, int]:
        if window is None:
            return 0, max_steps
        return int(round(window[0] / dt)), min(int(round(window[1] / dt)), max_steps)

    groups: list[Group] = []
    for f in record.fields:
        stride = max(1, int(round(f.every / dt)))
        first, last = span(f.window, stride)
        if f.quantity == "compression":
            labels = np.array(resolve_indices(f.at, -(k - 1), N - 1), dtype=np.int64)
            index = list(labels + k - 1)
        else:
            labels = np.array(resolve_indices(f.at, -k, N - 1), dtype=np.int64)
            index = list(labels + k)
        groups.append(
            Group(
                f.quantity,
                stride,
                first,
                last,
                len(index),
                False,
                [_KIND[f.quantity]] * len(index),
                index,
                labels,
            )
        )
    if record.energy is not None:
        stride = max(1, int(round(record.energy.every / dt)))
        first, last = span(record.energy.window, stride)
        groups.append(Group("energy", stride, first, last, 4, True, [0] * 4, [0] * 4))
    if record.profiles is not None:
        labels = np.arange(-k, N, dtype=np.int64)
        for t in record.profiles.times:
            s = int(round(t / dt))  # a time after the run's end gives no row (simulate refuses it)
            groups.append(
                Group("profile", 1, s, s, k + N, False, [VELOCITY] * (k + N), list(range(k + N)), labels)
            )
    return RecordPlan(internal, contacts, threshold, groups, max_steps)


@dataclass
class Recorded:
    """One recorded array: its ``dims`` (names, in order), ``values`` (a numeric numpy array,
    used as it is) and ``attrs`` (``units``, ``long_name``).  Named after its one dim, it is an
    index coordinate once in a Dataset.  A run's process that only stores its run never imports
    xarray (its import, with pandas and the dask.array its first Variable imports, is most of a
    one-run process: docs/performance.md); :meth:`to_xarray` is the Variable where one is
    needed."""

    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict[str, Any]

    @property
    def shape(self) -> tuple[int, ...]:
        return self.values.shape

    @property
    def dtype(self) -> np.dtype:
        return self.values.dtype

    @property
    def size(self) -> int:
        return self.values.size

    def to_xarray(self) -> xr.Variable:
        """``xr.Variable(dims, values, attrs)`` with the array used as it is (``fastpath``):
        xarray's conversion checks, which leave such an array as it is, cost ~6 us a variable
        (measured; a small sweep member's Python around its run is ~100 us)."""
        import xarray as xr

        return xr.Variable(self.dims, self.values, self.attrs, fastpath=True)


def variable(dims: tuple[str, ...], data: np.ndarray, attrs: dict[str, str]) -> Recorded:
    """A :class:`Recorded` array of a numeric numpy array; arrays of objects, dates or
    durations are refused (the store writes numbers as they are)."""
    if not isinstance(data, np.ndarray) or data.dtype.kind in "OMmUSb":
        raise TypeError(f"variable {dims}: a numeric numpy array is needed, not {type(data).__name__}")
    return Recorded(dims, data, attrs)


def recorded_variables(
    plan: RecordPlan,
    out: np.ndarray,
    base: np.ndarray,
    steps: int,
    dt: float,
    peaks: tuple[np.ndarray, np.ndarray, np.ndarray] | None,
) -> dict[str, Recorded]:
    """The recorded arrays with physics dims, ``units`` and ``long_name``, by name, a variable
    named after its one dim an index coordinate once in a Dataset (no Dataset is built here: a
    run's file is written from them, a sweep's batch stacks them)."""
    data: dict[str, Recorded] = {}
    profile_rows: list[np.ndarray] = []
    profile_times: list[float] = []
    for g, b in zip(plan.groups, base):
        rows = g.rows(steps)
        block = out[b : b + rows * g.width].reshape(rows, g.width)
        times = (g.first + g.stride * np.arange(rows)) * dt
        if g.energy:
            tdim = "energy_time"
            for col, (name, units, long_name) in enumerate(ENERGY_VARS):
                data[name] = variable((tdim,), block[:, col], {"units": units, "long_name": long_name})
            data[tdim] = _time_coord(tdim, times, "time of the energy samples")
        elif g.name == "profile":
            if rows:
                profile_rows.append(block[0])
                profile_times.append(times[0])
        else:
            name, units, long_name = _FIELD_META[g.name]
            tdim = f"{g.name}_time"
            idim = "contact" if g.name == "compression" else "grain"
            data[name] = variable((tdim, idim), block, {"units": units, "long_name": long_name})
            data[tdim] = _time_coord(tdim, times, f"time of the {g.name} samples")
            data[idim] = _index_coord(idim, g.labels)
    if profile_rows:
        data["velocity_profile"] = variable(
            ("profile_time", "grain_all"),
            np.array(profile_rows),
            {
                "units": "grain diameters per time unit",
                "long_name": "velocity of every grain (strikers: < 0)",
            },
        )
        data["profile_time"] = _time_coord(
            "profile_time", np.array(profile_times), "time of the velocity profile"
        )
        data["grain_all"] = _index_coord("grain_all", plan.groups[-1].labels)
    if peaks is not None:
        q, t, v = peaks
        order = np.argsort(t, kind="stable")
        data["peak_contact"] = variable(
            ("peak",),
            plan.peak_contacts[q[order]].astype(np.int32),
            {"units": "1", "long_name": "contact of the compression maximum (0 = impact point)"},
        )
        data["peak_time"] = variable(
            ("peak",),
            t[order],
            {
                "units": "time units",
                "long_name": "time of the local compression maximum (Hermite-refined)",
            },
        )
        data["peak_compression"] = variable(
            ("peak",),
            v[order],
            {"units": "grain diameters", "long_name": "value of the local compression maximum"},
        )
    return data


def _time_coord(dim: str, times: np.ndarray, long_name: str) -> Recorded:
    return variable((dim,), times, {"units": "time units", "long_name": long_name})


def _index_coord(dim: str, labels: np.ndarray | None) -> Recorded:
    long = {
        "contact": "contact index (contact j between grain j-1 and grain j; 0 = impact point)",
        "grain": "grain index (0 = first chain grain; strikers -1, -2, ...)",
        "grain_all": "grain index (0 = first chain grain; strikers -1, -2, ...)",
    }[dim]
    return variable((dim,), np.asarray(labels, dtype=np.int32), {"units": "1", "long_name": long})
