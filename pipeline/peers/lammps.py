"""LAMMPS as a second code: one translation Scene -> LAMMPS input, run through LAMMPS's Python
interface, observed by the engine's own peak finder and samplers, into the engine's raw dataset.

* Model: grains on the x axis, ``atom_style sphere`` of the chain's diameter D, per-atom masses,
  ``pair_style granular`` without damping or tangential force: ``hertz`` at k_n = P / sqrt(D/4)
  (F = k_n sqrt(R_eff) delta^(3/2), R_eff = D/4) for n = 3/2, ``hooke`` at k_n = P for n = 1.
  Body b starts at x = b D plus the gaps before it; transverse forces are zeroed (2d,
  ``fix enforce2d``).  Other exponents cannot be written and are refused.
* Method: LAMMPS's velocity Verlet (``fix nve``) at the scene's step (``dt`` or ``dt_natural``).
* Observation: ``fix external`` calls back after the force of every step; the full-step velocity
  is v_(n+1/2) + dt/2 f/m (the kick LAMMPS applies next) and the state goes through the
  engine's own loop, ``pipeline.engine.kernels.advance.advance`` with the ``OBSERVE`` code (no
  step of its own): the same peaks (Hermite-refined), samples and energy watch.  The run goes in chunks (``run N pre no post no``);
  between chunks the front stop and the finite state are checked.
* Refused: exponents other than 3/2 and 1; ``record.final_state`` with a front stop (the run
  goes in chunks, and peaks and samples past the stop are dropped, but the state is not).
* Loading: the ``lammps`` wheel needs ``libmpi.so.12`` of the ``mpich`` wheel (in the
  environment's ``lib/``); it is loaded with ``RTLD_GLOBAL`` before ``import lammps``.
  Without them, :class:`PeerUnavailable` says what to install.
"""

from __future__ import annotations

import ctypes
import glob
import math
import os
import sys
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from pipeline.engine import chain as ch
from pipeline.engine.kernels.advance import OBSERVE_ONLY, active_range
from pipeline.engine.observation import Observation
from pipeline.engine.outcome import Recording, SimulationError
from pipeline.engine.record import RecordPlan
from pipeline.engine.simulate import ENERGY_WATCH_EVERY
from pipeline.engine.simulate import simulate as engine_simulate
from pipeline.scenes.model import Scene

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

NAME = "lammps"
"""The integrator name of scenes that run here."""

INSTALL = "pip install 'lammps==2025.7.22.4.0' 'mpich==5.0.2'  (or: pip install -e .[peers])"
"""What makes the peer loadable."""

CHUNK_STEPS = 2000
"""Steps per ``run`` command (between front checks)."""

EXPONENTS = {1.5: "hertz", 1.0: "hooke"}
"""Contact exponents LAMMPS's granular pair can write, and its model name."""


class PeerUnavailable(SimulationError):
    """LAMMPS cannot be loaded here; the message says what to install."""


def _mpi_libraries() -> list[str]:
    """``libmpi.so.12`` candidates: the environment's ``lib/`` (where the mpich wheel puts it)."""
    found: list[str] = []
    for prefix in dict.fromkeys((sys.prefix, sys.base_prefix)):
        found += sorted(glob.glob(os.path.join(prefix, "lib", "libmpi.so.12*")))
    return found


def load() -> ModuleType:
    """The ``lammps`` Python module with MPI loaded, or :class:`PeerUnavailable`."""
    for lib in _mpi_libraries()[:1]:
        try:
            ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)
        except OSError as e:
            raise PeerUnavailable(f"LAMMPS's MPI library {lib} does not load ({e}); {INSTALL}") from e
    try:
        import lammps
    except ImportError as e:
        raise PeerUnavailable(f"LAMMPS is not installed or does not load ({e}); {INSTALL}") from e
    return lammps


def available() -> str | None:
    """None when LAMMPS loads with the GRANULAR package, else why not (a message)."""
    try:
        lmp = open_lammps(load())
    except (PeerUnavailable, OSError, RuntimeError) as e:
        return str(e)
    try:
        if not lmp.has_package("GRANULAR"):
            return f"this LAMMPS build lacks the GRANULAR package; {INSTALL}"
    finally:
        lmp.close()
    return None


def open_lammps(module: ModuleType):
    """A silent LAMMPS instance (no log, no screen output)."""
    try:
        return module.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    except Exception as e:  # the wheel raises OSError or its own exceptions when MPI is missing
        raise PeerUnavailable(f"LAMMPS does not start ({e}); {INSTALL}") from e


def refusal(scene: Scene) -> str | None:
    """Why LAMMPS cannot express ``scene`` (a message), or None."""
    if scene.law.n not in EXPONENTS:
        return (
            f"scene {scene.name!r}: LAMMPS's granular pair writes F = P d^n only for n in "
            f"{sorted(EXPONENTS)} (hooke, hertz), not n = {scene.law.n:g}"
        )
    if scene.method.integrator != NAME:
        return f"scene {scene.name!r}: integrator {scene.method.integrator!r} is not {NAME!r}"
    if scene.record.final_state and scene.stop.front_contact is not None:
        return (
            f"scene {scene.name!r}: LAMMPS runs in chunks of {CHUNK_STEPS} steps and cannot stop at the step "
            "a front stop sets, so record.final_state with stop.front_contact is not available; stop at a time"
        )
    return None


def positions(bodies: ch.Bodies, diameter: float) -> np.ndarray:
    """Initial x of every body (strikers first, the last striker leftmost): touching
    neighbours one diameter apart, plus the gaps."""
    steps = diameter + bodies.gap
    x = np.concatenate([[0.0], np.cumsum(steps)])
    return x - x[bodies.strikers]  # grain 0 at x = 0


def _num(x: float) -> str:
    """A number as LAMMPS reads it, exactly (the shortest repr of the float)."""
    return repr(float(x))


def commands(scene: Scene, bodies: ch.Bodies, dt: float, observe: bool = True) -> list[str]:
    """The LAMMPS input of ``scene`` (before the run), one command a line; ``observe``: with
    the ``fix external`` the observer rides on (False: LAMMPS alone, for timing)."""
    why = refusal(scene)
    if why:
        raise SimulationError(why)
    D = scene.chain.diameter
    x = positions(bodies, D)
    k_n = scene.law.P / math.sqrt(D / 4.0) if scene.law.n == 1.5 else scene.law.P
    lo, hi = x[0] - 2.0 * D, x[-1] + 2.0 * D
    lines = [
        "units lj",
        "dimension 2",
        "boundary m p p",
        "atom_style sphere",
        "atom_modify map array sort 0 0.0",
        "comm_modify vel yes",
        f"region box block {_num(lo)} {_num(hi)} {_num(-D)} {_num(D)} -0.5 0.5",
        "create_box 1 box",
    ]
    lines += [f"create_atoms 1 single {_num(xi)} 0.0 0.0 units box" for xi in x]
    lines += [f"set atom {i + 1} diameter {_num(D)} mass {_num(m)}" for i, m in enumerate(bodies.mass)]
    lines += ["velocity all set 0.0 0.0 0.0 units box"]
    lines += [f"set atom {i + 1} vx {_num(v)}" for i, v in enumerate(bodies.v_init) if v != 0.0]
    lines += [
        "pair_style granular",
        f"pair_coeff * * {EXPONENTS[scene.law.n]} {_num(k_n)} 0.0 tangential linear_nohistory 0.0 0.0",
        f"neighbor {_num(0.3 * D)} bin",
        "neigh_modify delay 0 every 1 check yes",
        "fix integrate all nve",
        "fix line all enforce2d",
        *(["fix observe all external pf/callback 1 1"] if observe else []),
        f"timestep {_num(dt)}",
        "thermo 0",
    ]
    return lines


class LammpsRunner:
    """The peer as an engine runner (``pipeline.engine.outcome.Runner``): LAMMPS's velocity
    Verlet, observed every step."""

    order = 2

    def __call__(self, scene: Scene, bodies: ch.Bodies, plan: RecordPlan, dt: float, nmax: int) -> Recording:
        lmp = open_lammps(load())
        try:
            return _run(lmp, scene, bodies, plan, dt, nmax)
        finally:
            lmp.close()


def _run(lmp, scene: Scene, bodies: ch.Bodies, plan: RecordPlan, dt: float, nmax: int) -> Recording:
    try:
        lmp.commands_list(commands(scene, bodies, dt))
    except SimulationError:
        raise
    except Exception as e:  # LAMMPS raises a bare Exception with its ERROR line
        raise SimulationError(f"scene {scene.name!r}: LAMMPS refused the input: {e}") from e
    x0 = positions(bodies, scene.chain.diameter)
    m = bodies.size
    obs = Observation.start(scene, bodies, plan)
    y = obs.y
    errors: list[Exception] = []
    half = 0.5 * dt / bodies.mass
    none, no_work = np.zeros(0), np.zeros((3, 0))  # the step's arrays, unused by OBSERVE
    whole = active_range(y, bodies.gap, follow=False)  # LAMMPS moves the state: observe all of it
    arrays: dict[str, np.ndarray] = {}

    def callback(_caller, step: int, nlocal: int, tag: np.ndarray, xs: np.ndarray, _f: np.ndarray) -> None:
        # LAMMPS swallows exceptions raised here: keep the first, skip the rest, raise after the run
        if errors:
            return
        try:
            observe(int(step), nlocal, tag, xs)
        except Exception as e:  # noqa: BLE001 -- re-raised by the run loop
            errors.append(e)

    def observe(step: int, nlocal: int, tag: np.ndarray, xs: np.ndarray) -> None:
        if nlocal != m:
            raise SimulationError(f"scene {scene.name!r}: LAMMPS lost atoms ({nlocal} of {m})")
        idx = slice(None) if tag[0] == 1 and tag[-1] == m else np.argsort(tag)  # one process: in order
        if "v" not in arrays:  # LAMMPS keeps its per-atom arrays while the atoms do not change
            for name in ("v", "f"):
                arrays[name] = np.asarray(lmp.numpy.extract_atom(name)).reshape(-1, 3)[:m]  # rows: nmax >= m
        v, f = arrays["v"], arrays["f"]
        y[0] = xs[:m][idx, 0] - x0
        y[1] = v[idx, 0] + half * f[idx, 0]
        obs.make_room()
        OBSERVE_ONLY(
            0, y, no_work, step - 1, 1, dt, bodies.gap, bodies.P, none, bodies.mass, bodies.n, obs.law,
            none, none, obs.peak_arguments(), tuple(obs.groups), -1, ENERGY_WATCH_EVERY, obs.e_watch, whole,
        )  # fmt: skip

    lmp.set_fix_external_callback("observe", callback, None)
    target, step, first = nmax, 0, True
    while step < target:
        todo = min(CHUNK_STEPS, target - step)
        lmp.command(f"run {todo}" + ("" if first else " pre no post no"))
        first = False
        step += todo
        arrays.clear()
        if errors:
            err = errors[0]
            raise (
                err
                if isinstance(err, SimulationError)
                else SimulationError(
                    f"scene {scene.name!r}: observing LAMMPS's state failed: {type(err).__name__}: {err}"
                )
            ) from err
        if not np.isfinite(y[:2]).all():
            raise SimulationError(f"scene {scene.name!r}: non-finite state in LAMMPS by t = {step * dt:.6g}")
        obs.check_energy(m)
        target = obs.front_stop(target, dt)
    if step > target:  # the last chunk ran past the end: drop what it saw after it
        _truncate(obs, target * dt)
    return obs.recording(min(step, target), dt, step)


def _truncate(obs: Observation, t_end: float) -> None:
    """Keep only the peaks found up to ``t_end``."""
    k = int(obs.pk_n[0])
    keep = obs.pk_t[:k] <= t_end + 1e-12
    kept = int(keep.sum())
    for a in (obs.pk_c, obs.pk_t, obs.pk_v):
        a[:kept] = a[:k][keep]
    obs.pk_n[0] = kept


RUNNER = LammpsRunner()


def simulate(scene: Scene, progress: bool = False) -> xr.Dataset:
    """Run ``scene`` (integrator ``lammps``) in LAMMPS; the raw dataset the engine would write,
    with attribute ``peer_version`` (``LAMMPS <version>``)."""
    why = refusal(scene)
    if why:
        raise SimulationError(why)
    ds = engine_simulate(scene, progress=progress, runner=RUNNER)
    lmp = open_lammps(load())
    try:
        ds.attrs["peer_version"] = f"LAMMPS {lmp.version()}"
    finally:
        lmp.close()
    return ds
