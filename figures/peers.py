"""LAMMPS beside the engine on the paper's scenes that carry numbers.

Runs ``peers.yaml``: groups ``strikers`` (Fig. 2, k = 1..5), ``gap`` (Figs. 5/7, two strikers
at Delta x12 = 0, 0.1, 0.2, 0.3) and ``one`` (Fig. 6, the KE oscillation), each run by LAMMPS's
velocity Verlet (``method.integrator: lammps``, ``pipeline.peers.lammps``) and by the project's
default (bm4), each at its step and at half of it (dim ``run``).  Both codes' peaks go through
the same analysis (``pipeline.analysis.solitons`` and ``spectra``) on the same windows: the
speed fits on contacts every run of the four reached, the KE line in the steady window of the
project's finer run.  Derived on ``quantity`` (every number both codes measure):

* ``lammps`` and ``engine``: each code's value at its step;
* ``lammps_step_error`` and ``engine_step_error``: |v(dt) - v(dt/2)| 2^p / (2^p - 1), the
  Richardson estimate of the error at dt (p = 2 for Verlet, 4 for bm4);
* ``tolerance``: ``SAFETY`` x (the sum of both step errors) + ``FLOOR`` x |value| (plus, for the
  KE frequency, 3 x the two line fits' standard errors, since the codes sample the energy on
  different step grids);
* ``agrees``: 1 when |lammps - engine| <= tolerance.

Needs LAMMPS (``figure.peer`` in its YAML): found always, computed only where it loads (``nox -s peers``); the page
shows it and the report's LAMMPS column reads it only when its derived data is cached
(``figure.peer``, ``PEER_CHECKS``).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.publish.claims import Measurement, NotEvaluated, PeerCheck
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import num, table
from pipeline.store import members
from pipeline.store.variables import Variable

SAFETY = 3.0
"""Times the summed step-error estimates allowed between the codes."""
FLOOR = 1e-9
"""Relative difference allowed on top (the analysis's round-off on identical physics)."""
ORDER = {"lammps": 2, "engine": 4}
"""Order of each code's method here (velocity Verlet, bm4)."""
CODES = ("lammps", "engine")

VARIABLES = {
    "lammps": Variable(("quantity",), None, "LAMMPS's value at its step"),
    "engine": Variable(("quantity",), None, "the engine's value at its step (bm4, default step)"),
    "lammps_step_error": Variable(("quantity",), None, "Richardson estimate of LAMMPS's step error"),
    "engine_step_error": Variable(("quantity",), None, "Richardson estimate of the engine's step error"),
    "tolerance": Variable(("quantity",), None, "allowed |lammps - engine|"),
    "agrees": Variable(("quantity",), "1", "1 when |lammps - engine| <= tolerance"),
    "kind": Variable(("quantity",), None, "strikers: C0' of k touching strikers; gap: two strikers; ke"),
    "quantity": Variable(("quantity",), None, "what both codes measure"),
}


# ------------------------------------------------------------------------------ analysis


def _runs(ds: xr.Dataset) -> dict[tuple[str, int], int]:
    """(code, level) -> member, level 0 at the code's step, 1 at half of it, for each run of
    one physics value; ``ds`` is one physics value's members (a sweep over ``run``)."""
    found: dict[str, list[tuple[float, int]]] = {c: [] for c in CODES}
    for m in range(ds.sizes["member"]):
        method = members.scene(ds, m)["method"]
        code = "lammps" if method["integrator"] == "lammps" else "engine"
        found[code].append((float(method["dt_natural"]), m))
    out = {}
    for code, runs in found.items():
        if len(runs) != 2:
            raise ValueError(f"{code}: expected runs at dt and dt/2, found {len(runs)}")
        (_, fine), (_, coarse) = sorted(runs)
        out[(code, 0)], out[(code, 1)] = coarse, fine
    return out


def _by(ds: xr.Dataset, dim: str) -> dict[float, xr.Dataset]:
    """The members of a combined sweep grouped by the value of sweep coordinate ``dim``."""
    values = np.asarray(ds[dim].values, dtype=float)
    return {float(v): ds.isel(member=np.flatnonzero(values == v)) for v in np.unique(values)}


def _speeds(ds: xr.Dataset, k: int) -> dict[tuple[str, int], np.ndarray]:
    """C0' of the k primaries of every run, fitted on the same contacts in all four runs."""
    runs = _runs(ds)
    prim = {key: so.primaries(ds, m, k)[1] for key, m in runs.items()}
    phys = so.physics_of(ds, 0)
    out = {key: np.full(k, math.nan) for key in runs}
    for q in range(k):
        last = min(int(p[q].contact.max()) for p in prim.values())
        for key, p in prim.items():
            fit = so.asymptotic_speed(so.truncated(p[q], last), so.FIT_WINDOW, 0)
            out[key][q] = phys.c0_prime(fit.speed)
    return out


def _ke_frequency(ds: xr.Dataset) -> dict[tuple[str, int], tuple[float, float]]:
    """(KE frequency, its line-fit standard error) of every run, in the steady window of the
    engine's finer run."""
    runs = _runs(ds)
    ref = ds.isel(member=runs[("engine", 1)])
    tracks = so.primary_tracks(*so.member_peaks(ref), 1)
    w = sp.steady_window(tracks, sp.chain_grains(ds))
    ((c, _),) = sp.speeds_in_window(tracks, w)
    out = {}
    for key, m in runs.items():
        t, ke = sp.energy_series(ds.isel(member=m))
        inside = sp.in_window(t, w)
        (line,) = sp.measure_lines(t[inside], ke[inside], 1, (0.2 * c, 2.0 * c), harmonics=sp.HARMONICS)
        out[key] = (line.frequency, line.se)
    return out


def _row(label: str, kind: str, v: dict[tuple[str, int], float], extra: float = 0.0) -> dict:
    err = {
        c: abs(v[(c, 0)] - v[(c, 1)]) * 2 ** ORDER[c] / (2 ** ORDER[c] - 1) for c in CODES
    }  # Richardson: the error of the value at dt
    tol = SAFETY * (err["lammps"] + err["engine"]) + FLOOR * abs(v[("engine", 0)]) + extra
    return {
        "quantity": label,
        "kind": kind,
        "lammps": v[("lammps", 0)],
        "engine": v[("engine", 0)],
        "lammps_step_error": err["lammps"],
        "engine_step_error": err["engine"],
        "tolerance": tol,
        "agrees": int(abs(v[("lammps", 0)] - v[("engine", 0)]) <= tol),
    }


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Every number both codes measure, each code's step error and the agreement (see the
    module docstring)."""
    rows = []
    for k, ds in _by(raws["strikers"], "strikers").items():
        c = _speeds(ds, int(k))
        rows += [
            _row(f"C0'({int(k)},{q + 1})", "strikers", {key: float(x[q]) for key, x in c.items()})
            for q in range(int(k))
        ]
    for g, ds in _by(raws["gap"], "gap").items():
        c = _speeds(ds, 2)
        rows += [
            _row(f"gap {g:g}: C0'(2,{q + 1})", "gap", {key: float(x[q]) for key, x in c.items()})
            for q in range(2)
        ]
    f = _ke_frequency(raws["one"])
    se = math.hypot(f[("lammps", 0)][1], f[("engine", 0)][1])
    rows.append(_row("KE frequency", "ke", {key: x[0] for key, x in f.items()}, 3.0 * se))
    data = {
        name: (("quantity",), np.array([r[name] for r in rows])) for name in VARIABLES if name != "quantity"
    }
    data["agrees"] = (("quantity",), np.array([r["agrees"] for r in rows], dtype=np.int32))
    out = xr.Dataset(data, coords={"quantity": ("quantity", [r["quantity"] for r in rows])})
    rel = np.abs(out["lammps"] - out["engine"]) / np.abs(out["engine"])
    out.attrs.update(
        {
            "safety": SAFETY,
            "floor": FLOOR,
            "max_relative_difference": float(rel.max()),
            "all_agree": int(out["agrees"].all()),
            "lammps_dt": _dt(raws["one"], "lammps"),
            "engine_dt": _dt(raws["one"], "engine"),
            "lammps_version": _version(raws["one"]),
        }
    )
    return out


def _version(ds: xr.Dataset) -> str:
    """The LAMMPS that ran (``LAMMPS <version>``, from its runs' ``peer_version``)."""
    m = _runs(ds)[("lammps", 0)]
    return str(np.ravel(ds["run_peer_version"].values)[m]) if "run_peer_version" in ds else "unknown"


def _dt(ds: xr.Dataset, code: str) -> float:
    """The absolute step of ``code``'s coarser run."""
    m = _runs(ds)[(code, 0)]
    return float(np.ravel(ds["run_dt"].values)[m]) if "run_dt" in ds else math.nan


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """Every quantity from both codes, the step errors, the tolerance and the verdict."""
    rows = [
        [
            str(q),
            num(float(ds["lammps"].sel(quantity=q)), 9),
            num(float(ds["engine"].sel(quantity=q)), 9),
            num(abs(float(ds["lammps"].sel(quantity=q)) - float(ds["engine"].sel(quantity=q))), 2),
            num(float(ds["lammps_step_error"].sel(quantity=q)), 2),
            num(float(ds["engine_step_error"].sel(quantity=q)), 2),
            num(float(ds["tolerance"].sel(quantity=q)), 2),
            "yes" if int(ds["agrees"].sel(quantity=q)) else "**NO**",
        ]
        for q in ds["quantity"].values
    ]
    return [
        *table(
            [
                "quantity",
                "LAMMPS",
                "engine",
                "|difference|",
                "LAMMPS step error",
                "engine step error",
                "tolerance",
                "agree",
            ],
            rows,
        ),
        "",
        f"{ds.attrs.get('lammps_version', 'LAMMPS')} at dt = {num(ds.attrs['lammps_dt'], 3)}, the engine (bm4) at dt = "
        f"{num(ds.attrs['engine_dt'], 3)}; largest relative difference {num(ds.attrs['max_relative_difference'], 2)}. "
        f"Tolerance: {SAFETY:g} × (both codes' step errors, each |v(dt) − v(dt/2)|·2^p/(2^p − 1)) + "
        f"{FLOOR:g} × |value| (+ 3 × the line fits' standard errors for the KE frequency). KE frequency in "
        "cycles per time unit.",
    ]


# ------------------------------------------------------------------------------ the report's LAMMPS column


def _agreement(kind: str, suffix: str = "") -> object:
    """A peer measure: the worst-agreeing quantity of ``kind`` (label ending with ``suffix``):
    LAMMPS's value, expected the engine's, with its tolerance."""

    def measure(ds: xr.Dataset) -> Measurement:
        labels = [str(q) for q in ds["quantity"].values]
        pick = [i for i, q in enumerate(labels) if str(ds["kind"].values[i]) == kind and q.endswith(suffix)]
        if not pick:
            raise NotEvaluated(f"no {kind} quantities in the peers data")
        lam, eng, tol = (
            np.asarray(ds[n].values, dtype=float)[pick] for n in ("lammps", "engine", "tolerance")
        )
        z = np.abs(lam - eng) / tol
        j = int(np.argmax(z))
        return Measurement(
            float(lam[j]),
            float(np.asarray(ds["lammps_step_error"].values, dtype=float)[pick][j]),
            "1",
            expected=float(eng[j]),
            tolerance=float(tol[j]),
            note=f"worst of {len(pick)}: {labels[pick[j]]} (|difference| = {z[j]:.2g} tolerances)",
        )

    return measure


_TOL = "3 × (LAMMPS's + the engine's step error, each from a rerun at dt/2) + 1e-9 relative"
PEER_CHECKS = [
    PeerCheck("fig2-depends-on-k", "LAMMPS", "peers", _agreement("strikers", ",1)"), _TOL),
    PeerCheck("fig2-leading-grows", "LAMMPS", "peers", _agreement("strikers", ",1)"), _TOL),
    PeerCheck("fig2-hierarchy", "LAMMPS", "peers", _agreement("strikers"), _TOL),
    PeerCheck("fig5-gap-single-speed", "LAMMPS", "peers", _agreement("gap"), _TOL),
    PeerCheck("fig5-gap-monotone", "LAMMPS", "peers", _agreement("gap"), _TOL),
    PeerCheck("fig6-wavelength", "LAMMPS", "peers", _agreement("ke"), _TOL + " + 3 × the line fits' errors"),
]


# ------------------------------------------------------------------------------ drawing


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``: C0' of both codes, and |difference| vs tolerance."""
    labels = [str(q) for q in derived["quantity"].values]
    kinds = [str(k) for k in derived["kind"].values]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.4))
    s = [i for i, k in enumerate(kinds) if k == "strikers"]
    ks = [int(labels[i][4]) for i in s]
    for code, mk, face in (("lammps", "o", "none"), ("engine", "x", None)):
        y = derived[code].values[s]
        a.scatter(
            ks,
            y,
            marker=mk,
            facecolors=face,
            edgecolors="C0" if face else None,
            color="C1" if not face else None,
            label=code,
        )
    a.set_xlabel("number of colliding spheres k")
    a.set_ylabel("C0'(3/2)")
    a.set_title("(a) C0' of every soliton, both codes")
    a.legend(frameon=False)
    x = np.arange(len(labels))
    diff = np.abs(derived["lammps"].values - derived["engine"].values)
    b.semilogy(x, np.maximum(diff, 1e-17), "o", ms=4, label="|LAMMPS − engine|")
    b.semilogy(x, derived["tolerance"].values, "_", ms=10, color="k", label="tolerance")
    b.set_xticks(x, labels, rotation=90, fontsize=6)
    b.set_title("(b) difference between the codes and its tolerance")
    b.legend(frameon=False, fontsize=8)
    fig.tight_layout()
    return save_figure(fig, stem_path)
