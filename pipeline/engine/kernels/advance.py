"""The one stepping loop: a step of the chosen integrator, then the observers."""

import numpy as np
from numba import njit

from pipeline.engine.kernels.bm4 import bm4_step
from pipeline.engine.kernels.gear4 import gear4_step
from pipeline.engine.kernels.observe import observe_peaks, sample_groups, watch_energy
from pipeline.engine.kernels.rkn4 import rkn4_step
from pipeline.engine.kernels.verlet import verlet_step

GEAR4, VERLET, RKN4, BM4, OBSERVE = 0, 1, 2, 3, 4
METHOD_CODES = {"gear4": GEAR4, "verlet": VERLET, "rkn4": RKN4, "bm4": BM4}
"""Integrator codes.  ``OBSERVE`` takes no step: the state was advanced by someone else (another
code, :mod:`pipeline.peers`), and one call with ``nsteps = 1`` runs the observers on it."""


@njit(cache=True)
def advance(
    method: int,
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
    coef_a: np.ndarray,
    coef_b: np.ndarray,
    pk_b: np.ndarray,
    pk_thr: float,
    pk_prev_d: np.ndarray,
    pk_prev_r: np.ndarray,
    pk_c: np.ndarray,
    pk_t: np.ndarray,
    pk_v: np.ndarray,
    pk_n: np.ndarray,
    g_stride: np.ndarray,
    g_first: np.ndarray,
    g_last: np.ndarray,
    g_p0: np.ndarray,
    g_p1: np.ndarray,
    g_base: np.ndarray,
    g_energy: np.ndarray,
    prb_kind: np.ndarray,
    prb_idx: np.ndarray,
    out: np.ndarray,
    watch: int,
    e_every: int,
    e_watch: np.ndarray,
) -> int:
    """Take up to ``nsteps`` steps from global step ``step0``; returns the steps taken.  Fewer
    when the peak buffer has no room for one more step (the caller grows it and goes on) or,
    with ``watch`` >= 0, right after the step that completed the first peak at observed
    contact ``watch`` (the caller's front stop; it then sets ``watch`` to -1).

    ``coef_a``/``coef_b``: the Gear corrector (gear4) or the drift/kick coefficients (bm4).
    Every ``e_every`` global steps (0: never) the energy deviation is kept in ``e_watch``.
    Time at global step s is s * dt.
    """
    n_obs = pk_b.shape[0]
    room = pk_t.shape[0]
    has_samples = g_stride.shape[0] > 0
    for s in range(nsteps):
        if n_obs > 0 and pk_n[0] + n_obs > room:
            return s
        if method == GEAR4:
            gear4_step(y, work, dt, gap, P, inv_mass, n, coef_a)
        elif method == VERLET:
            verlet_step(y, dt, gap, P, inv_mass, n)
        elif method == RKN4:
            rkn4_step(y, work, dt, gap, P, inv_mass, n)
        elif method == BM4:
            bm4_step(y, dt, gap, P, inv_mass, n, coef_a, coef_b)
        step = step0 + s + 1
        if e_every > 0 and step % e_every == 0:
            watch_energy(y, gap, P, mass, n, e_watch)
        arrived = False
        if n_obs > 0:
            before = pk_n[0]
            observe_peaks(y, step * dt, dt, gap, pk_b, pk_thr, pk_prev_d, pk_prev_r, pk_c, pk_t, pk_v, pk_n)
            if watch >= 0:
                for k in range(before, pk_n[0]):
                    if pk_c[k] == watch:
                        arrived = True
        if has_samples:
            sample_groups(
                step,
                y,
                gap,
                P,
                mass,
                n,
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
