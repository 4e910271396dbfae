"""Observers that ride on the stepping loop: compression peaks and sampled probes.

Peaks.  At each observed contact the compression d = u[b] - u[b+1] - gap[b] and its rate
r = v[b] - v[b+1] are known at the end of every step.  A local maximum lies where r changes sign
from + to -; its time and value are refined with the cubic Hermite interpolant through
(d, r) at both ends of the step, whose error is O(dt^4) in value (so arrival times are good far
below dt).  Only maxima above ``threshold`` (absolute overlap) are kept.

Energy watch.  Every ``e_every`` steps the loop measures the total energy and keeps the largest
deviation from its initial value, so every run's drift is measured at a fine, fixed cadence
whether or not the scene records the energy series.

Probes.  A *group* of probes is sampled every ``stride`` steps from global step ``first`` to
``last`` (inclusive) into ``out[base + row * width + column]``.  An energy group writes four
columns (kinetic, potential, total energy, momentum) computed in one pass over the bodies.
"""

import math

import numpy as np
from numba import njit

from pipeline.engine.kernels.forces import contact_force

COMPRESSION, VELOCITY, DISPLACEMENT = 0, 1, 2


@njit(cache=True, inline="always")
def hermite_peak(d0: float, r0: float, d1: float, r1: float, h: float) -> tuple[float, float]:
    """Maximum of the cubic Hermite interpolant on [0, h] with values d0, d1 and slopes r0 > 0 >= r1.

    Returns (offset from the step start, value)."""
    a = 6.0 * (d0 - d1) + 3.0 * h * (r0 + r1)
    b = 6.0 * (d1 - d0) - h * (4.0 * r0 + 2.0 * r1)
    c = h * r0
    if abs(a) < 1e-14 * (abs(b) + abs(c)):
        tau = -c / b
    else:
        disc = max(b * b - 4.0 * a * c, 0.0)
        sq = math.sqrt(disc)  # math, not np: the same operations, less to compile
        # the root where the slope goes from + to - (numerically stable form)
        q = -0.5 * (b + math.copysign(sq, b))
        t1 = q / a
        t2 = c / q if q != 0.0 else -1.0
        tau = t1 if 0.0 <= t1 <= 1.0 else t2
    tau = min(max(tau, 0.0), 1.0)
    t2_ = tau * tau
    t3_ = t2_ * tau
    val = (
        (2.0 * t3_ - 3.0 * t2_ + 1.0) * d0
        + (t3_ - 2.0 * t2_ + tau) * h * r0
        + (-2.0 * t3_ + 3.0 * t2_) * d1
        + (t3_ - t2_) * h * r1
    )
    return tau * h, val


@njit(cache=True, inline="always")
def first_at_least(a: np.ndarray, x: int) -> int:
    """The first index i of the sorted ``a`` with a[i] >= x (``len(a)`` if none): what
    ``np.searchsorted(a, x)`` gives, by bisection (numba's generic searchsorted took ~1.4 s to
    compile)."""
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < x:
            lo = mid + 1
        else:
            hi = mid
    return lo


def peak_memory(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The peak finder's memory at the start: copies of the displacements and velocities of
    every body (``prev_u``, ``prev_v`` of :func:`observe_peaks`)."""
    return y[0].copy(), y[1].copy()


@njit(cache=True)
def _refine_peaks(
    y: np.ndarray,
    step: int,
    dt: float,
    gap: np.ndarray,
    pk_b: np.ndarray,
    threshold: float,
    prev_u: np.ndarray,
    prev_v: np.ndarray,
    pk_c: np.ndarray,
    pk_t: np.ndarray,
    pk_v: np.ndarray,
    pk_n: np.ndarray,
    b_end: int,
) -> None:
    """The maxima of :func:`observe_peaks` at the observed contacts ``pk_b[0] <= b < b_end``
    whose rate turned from + to -, refined from the compression and rate at both ends of the
    step (a pass of its own: it runs only on the few steps where a rate turned)."""
    nq = pk_b.shape[0]
    b0 = pk_b[0]
    contiguous = pk_b[nq - 1] - b0 == nq - 1
    t_end = step * dt
    for b in range(b0, b_end):
        r_old = prev_v[b] - prev_v[b + 1]
        r = y[1, b] - y[1, b + 1]
        if r_old > 0.0 and r <= 0.0:
            q = b - b0 if contiguous else first_at_least(pk_b, b)
            if pk_b[q] != b:
                continue  # between two observed contacts
            d_old = prev_u[b] - prev_u[b + 1] - gap[b]
            d = y[0, b] - y[0, b + 1] - gap[b]
            if d > threshold or d_old > threshold:
                off, val = hermite_peak(d_old, r_old, d, r, dt)
                if val > threshold:
                    k = pk_n[0]
                    pk_c[k] = q
                    pk_t[k] = t_end - dt + off
                    pk_v[k] = val
                    pk_n[0] = k + 1


@njit(cache=True)
def observe_peaks(
    y: np.ndarray,
    step: int,
    dt: float,
    gap: np.ndarray,
    pk_b: np.ndarray,
    threshold: float,
    prev_u: np.ndarray,
    prev_v: np.ndarray,
    pk_c: np.ndarray,
    pk_t: np.ndarray,
    pk_v: np.ndarray,
    pk_n: np.ndarray,
    limit: int,
) -> None:
    """Record the maxima completed in the step ending at global step ``step`` (time step * dt).
    The caller guarantees room for one peak per observed contact.  ``pk_b`` holds the observed
    internal contacts, sorted.  Only contacts b < ``limit`` are looked at: the caller's active
    range, beyond which every body is at rest (its previous state that of the start).

    ``prev_u``/``prev_v``: the displacements and velocities at the step before, kept here for
    the bodies of the contacts from ``pk_b[0]`` to ``pk_b[-1]``.  One read-only pass over those
    contacts counts the rates r = v[b] - v[b+1] that turned from + to -; only when there is one
    does :func:`_refine_peaks` refine the maxima.  The passes index with unsigned integers: no
    negative-index fix-up, so they vectorise, and no array views, whose set-up cost this call
    about 0.3 force evaluations of a 201-body chain per step (measured side by side)."""
    nq = pk_b.shape[0]
    b0 = pk_b[0]
    b_end = min(pk_b[nq - 1] + 1, limit)
    if b_end <= b0:
        return
    one = np.uint64(1)
    lo, hi = np.uint64(b0), np.uint64(b_end)
    turns = 0
    for b in range(lo, hi):
        turns += (prev_v[b] - prev_v[b + one] > 0.0) & (y[1, b] - y[1, b + one] <= 0.0)
    if turns > 0:
        _refine_peaks(y, step, dt, gap, pk_b, threshold, prev_u, prev_v, pk_c, pk_t, pk_v, pk_n, b_end)
    for b in range(lo, hi + one):
        prev_u[b] = y[0, b]
        prev_v[b] = y[1, b]


@njit(cache=True)
def energies(
    y: np.ndarray, m: int, gap: np.ndarray, P: np.ndarray, mass: np.ndarray, n: float, law: int
) -> tuple[float, float, float]:
    """(kinetic energy, potential energy, momentum) of bodies 0..m-1 of the state ``y`` and their
    contacts, in one pass each (bodies beyond, at rest, add exact zeros)."""
    ke, pe, mom = 0.0, 0.0, 0.0
    for i in range(m):
        ke += 0.5 * mass[i] * y[1, i] * y[1, i]
        mom += mass[i] * y[1, i]
    for b in range(m - 1):
        d = y[0, b] - y[0, b + 1] - gap[b]
        if d > 0.0:
            pe += contact_force(d, P[b], n, law) * d / (n + 1.0)
    return ke, pe, mom


@njit(cache=True)
def watch_energy(
    y: np.ndarray,
    m: int,
    gap: np.ndarray,
    P: np.ndarray,
    mass: np.ndarray,
    n: float,
    law: int,
    e_watch: np.ndarray,
) -> None:
    """Keep in ``e_watch[1]`` the largest |E - E0| seen so far, with E0 = ``e_watch[0]`` (bodies
    0..m-1: those that may move)."""
    ke, pe, _ = energies(y, m, gap, P, mass, n, law)
    dev = abs(ke + pe - e_watch[0])
    if dev > e_watch[1]:
        e_watch[1] = dev


@njit(cache=True)
def sample_groups(
    step: int,
    y: np.ndarray,
    m: int,
    gap: np.ndarray,
    P: np.ndarray,
    mass: np.ndarray,
    n: float,
    law: int,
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
) -> None:
    """Write every probe group that is due at global step ``step``; energies sum bodies 0..m-1
    (those that may move), probes read the state wherever they are."""
    for g in range(g_stride.shape[0]):
        if step < g_first[g] or step > g_last[g] or (step - g_first[g]) % g_stride[g] != 0:
            continue
        row = (step - g_first[g]) // g_stride[g]
        if g_energy[g]:
            ke, pe, mom = energies(y, m, gap, P, mass, n, law)
            o = g_base[g] + row * 4
            out[o] = ke
            out[o + 1] = pe
            out[o + 2] = ke + pe
            out[o + 3] = mom
            continue
        width = g_p1[g] - g_p0[g]
        o = g_base[g] + row * width
        for p in range(g_p0[g], g_p1[g]):
            i = prb_idx[p]
            kind = prb_kind[p]
            if kind == COMPRESSION:
                val = y[0, i] - y[0, i + 1] - gap[i]
            elif kind == VELOCITY:
                val = y[1, i]
            else:
                val = y[0, i]
            out[o + p - g_p0[g]] = val
