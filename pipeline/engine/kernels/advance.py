"""The one stepping loop: a step of the chosen integrator, then the observers.

Work that follows the wave.  A chain ahead of the wave front is exactly at rest (every state row
+0.0), and one force evaluation moves the front by at most one body.  The loop keeps ``hi``, the
number of leading bodies that may be non-zero; a step of an integrator with K evaluations
computes bodies [0, min(M, hi + K + 1)) only (body hi + K stays at rest through the step, so
the open contact behind it makes the truncated force exact), then finds the new ``hi`` by
scanning down from the end of that range.  The observers look at the same range: bodies and
contacts beyond it are at rest, add exact zeros to the energies and leave the peak finder's
stored values as they were.  The results are bit-identical to the full chain's
(tests/test_engine.py).  ``hi`` never drops below a floor: the bodies of contacts compressed at
rest; a floor of M (:func:`active_range` with ``follow=False``) computes the whole chain.
"""

import math
import types

import numpy as np
from numba import njit
from numba.core.dispatcher import Dispatcher

from pipeline.engine.kernels.bm4 import bm4_step
from pipeline.engine.kernels.forces import LAW_CODES, POW
from pipeline.engine.kernels.gear4 import gear4_step
from pipeline.engine.kernels.observe import observe_peaks, sample_groups, watch_energy
from pipeline.engine.kernels.rkn4 import rkn4_step
from pipeline.engine.kernels.verlet import verlet_step


@njit(cache=True, inline="always")
def front_end(y: np.ndarray, top: int, floor: int) -> int:
    """1 + the last body below ``top`` with a state row not +0.0 (a -0.0 counts: a rest state
    is +0.0 everywhere), at least ``floor``: the one test of "moving" (scanned from ``top`` down)."""
    for i in range(top - 1, floor - 1, -1):
        for r in range(y.shape[0]):
            v = y[r, i]
            if v != 0.0 or math.copysign(1.0, v) < 0.0:
                return i + 1
    return floor


def active_range(y: np.ndarray, gap: np.ndarray, follow: bool = True) -> np.ndarray:
    """``[hi, floor]`` for the stepping loop: floor = 1 + the last body of a contact compressed at
    rest (gap < 0; 0 if none), hi = :func:`front_end` of the whole state above the floor.
    ``follow=False``: ``[M, M]``, the whole chain."""
    m = y.shape[1]
    if not follow:
        return np.array([m, m], np.int64)
    pressed = np.flatnonzero(gap < 0.0)
    floor = min(int(pressed[-1]) + 2, m) if pressed.size else 0
    return np.array([front_end(y, m, floor), floor], np.int64)


@njit(cache=True)
def hold(
    y: np.ndarray,
    work: np.ndarray,
    dt: float,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    coef_a: np.ndarray,
    coef_b: np.ndarray,
    m: int,
) -> None:
    """The step that takes no step: the state was advanced by another code (:mod:`pipeline.peers`)."""


take_step = hold
"""The step :func:`_advance` calls: a global that each copy made by :func:`stepping_loop` sets to
its integrator's step (``_advance`` itself is never compiled)."""
STEP_LAW = POW
"""The law code :func:`_advance` hands its step: a constant of each copy (:func:`stepping_loop`),
so the step is compiled with the one force law it runs (``forces._by_law`` folded to one pass)."""


def _advance(
    evals: int,
    y: np.ndarray,
    work: np.ndarray,
    step0: int,
    nsteps: int,
    dt: float,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    mass: np.ndarray,
    n: float,
    law: int,
    coef_a: np.ndarray,
    coef_b: np.ndarray,
    peaks: tuple,
    groups: tuple,
    watch: int,
    e_every: int,
    e_watch: np.ndarray,
    active: np.ndarray,
) -> int:
    """The stepping loop, compiled once per step function by :func:`stepping_loop` (``take_step``
    is a global of each copy).  Take up to ``nsteps`` steps from global step ``step0``; returns the steps taken.  Fewer
    when the peak buffer has no room for one more step (the caller grows it and goes on) or,
    with ``watch`` >= 0, right after the step that completed the first peak at observed
    contact ``watch`` (the caller's front stop; it then sets ``watch`` to -1).

    ``evals``: force evaluations per step (``integrators.Integrator.force_evals``;
    the front moves at most that many bodies a step).
    ``coef_a``/``coef_b``: the Gear corrector (gear4) or the drift/kick coefficients (bm4).
    ``law``: the force law's code (``forces.law_code(n)``) for the observers, the copy's
    ``STEP_LAW`` (the same code) for the step.  ``peaks``: the peak finder's arguments
    ``(pk_b, pk_thr, pk_prev_u, pk_prev_v, pk_c, pk_t, pk_v, pk_n)`` (``observe.observe_peaks``;
    ``pk_prev_u``/``pk_prev_v`` its memory, ``observe.peak_memory``); ``groups``: the sampled
    groups (``record.KernelGroups`` as a tuple, ``observe.sample_groups``).  Every ``e_every`` global steps (0:
    never) the energy deviation is kept in ``e_watch``.  ``active``: ``[hi, floor]`` of the
    front (module docstring; :func:`active_range`), ``hi`` updated in place.
    Time at global step s is s * dt.
    """
    pk_b, pk_thr, pk_prev_u, pk_prev_v, pk_c, pk_t, pk_v, pk_n = peaks
    g_stride, g_first, g_last, g_p0, g_p1, g_base, g_energy, prb_kind, prb_idx, out = groups
    n_obs = pk_b.shape[0]
    room = pk_t.shape[0]
    has_samples = g_stride.shape[0] > 0
    m_all = y.shape[1]
    hi = active[0]
    floor = active[1]
    follow = floor < m_all  # never for OBSERVE_ONLY: another code moves the whole state
    reach = evals + 1
    for s in range(nsteps):
        if n_obs > 0 and pk_n[0] + n_obs > room:
            return s
        m = min(m_all, hi + reach) if follow else m_all  # bodies computed: hi + K + 1
        take_step(y, work, dt, gap, P, inv_mass, n, STEP_LAW, coef_a, coef_b, m)
        if follow:  # the new front: the last body of the computed range with a state row not +0.0
            hi = front_end(y, m, floor)
            active[0] = hi
        step = step0 + s + 1
        if e_every > 0 and step % e_every == 0:
            watch_energy(y, m, gap, P, mass, n, law, e_watch)
        arrived = False
        if n_obs > 0:
            before = pk_n[0]
            observe_peaks(y, step, dt, gap, pk_b, pk_thr, pk_prev_u, pk_prev_v, pk_c, pk_t, pk_v, pk_n, m)
            if watch >= 0:
                for k in range(before, pk_n[0]):
                    if pk_c[k] == watch:
                        arrived = True
        if has_samples:
            sample_groups(
                step,
                y,
                m,
                gap,
                P,
                mass,
                n,
                law,
                g_stride,
                g_first,
                g_last,
                g_p0,
                g_p1,
                g_base,
                g_energy,
                prb_kind,
                prb_idx,
                out,
            )
        if arrived:
            return s + 1
    return nsteps


def stepping_loop(step: Dispatcher, name: str, law: int) -> Dispatcher:
    """The stepping loop :func:`_advance` of one integrator and force law, compiled with ``step``
    (a kernel ``step(y, work, dt, gap, P, inv_mass, n, law, coef_a, coef_b, m)`` advancing
    bodies 0..m-1 by one step) called with the law code ``law`` as a constant, and cached on
    disk as ``advance_<name>_law<law>``: a run compiles (or loads) its own integrator's loop and
    step, with its own force law only.  The step and the law are globals of the copy, not closure
    variables: numba keys a closure's cache entry on the pickled captured objects, which for a
    compiled function differ from process to process (it would compile again in every process)."""
    qualname = f"advance_{name}_law{law if law >= 0 else 'pow'}"
    scope = {**_advance.__globals__, "take_step": step, "STEP_LAW": law}
    loop = types.FunctionType(_advance.__code__, scope, qualname)
    loop.__qualname__ = qualname
    loop.__doc__ = _advance.__doc__
    return njit(cache=True)(loop)


OBSERVE_ONLY = stepping_loop(hold, "observe", POW)
"""The loop that only observes: one call with ``nsteps = 1`` runs the observers on a state that
another code advanced (with ``active`` from ``active_range(..., follow=False)``)."""

LOOPS: dict[str, dict[int, Dispatcher]] = {
    name: {law: stepping_loop(step, name, law) for law in LAW_CODES}
    for name, step in (("gear4", gear4_step), ("verlet", verlet_step), ("rkn4", rkn4_step), ("bm4", bm4_step))
}
"""Integrator name -> law code -> its stepping loop (each compiled only when a run uses it).  Made
here, among the kernels, so that the numba cache folder's hash of the kernel sources covers which
step each loop runs."""
