"""The adaptive reference integrator: Dormand-Prince 8(5,3) (DOP853) with its 7th-order dense
output, written out as plain loops so that its result does not depend on the CPU.

State ``y`` has shape (2, M): row 0 displacements, row 1 velocities of bodies 0..M-1 (the
first-order system u' = v, v' = a(u)).  Stage derivatives ``K`` have shape (16, 2, M): rows 0-11
the method's stages (row 0 the derivative at the step start), row 12 the derivative at the step
end (first same as last: the next step's row 0), rows 13-15 the three extra stages of the dense
output.  Coefficients: Hairer's DOP853 tableau, taken from scipy's table
(``scipy.integrate._ivp.dop853_coefficients``, read by :func:`tableau`), not its code.

Why a kernel of its own: an adaptive controller turns a last-bit difference of its error norm
into a different step sequence, i.e. a trajectory that differs at the level of the tolerance.
scipy's DOP853 forms its stages and norm with BLAS (``np.dot``, ``np.linalg.norm``), whose
summation order is chosen per CPU; here every sum runs in a fixed order over the stages, then
the bodies, with no FMA contraction (numba without fastmath), and the controller's power
err^(-1/8) is three square roots and a division (IEEE exact roundings, where a libm ``pow`` may
differ between its per-CPU variants).  Same input, same bits, on any x86-64 or arm64 CPU.

Controller (Hairer, Norsett & Wanner, Solving ODEs I, II.4 and II.10): the error norm is
``|h| e5^2 / sqrt((e5^2 + 0.01 e3^2) N)``, e5 and e3 the root-sum-squares of the 5th- and
3rd-order error estimates scaled by ``atol_i + rtol max(|y_i|, |y_new_i|)``; a step is accepted
when the norm is <= 1; the next step is h * clip(0.9 norm^(-1/8), 0.2, 10) (at most 1 right after
a rejection).  The first step is Hairer's estimate (two derivative evaluations).

Observers, on each accepted step [t, t + h]:

* samples: every grid step s with t < s dt <= t + h that a group wants is the dense output at
  s dt (the step's end itself when s dt = t + h, so the final state is the integrated one);
  the dense output is a 7th-order interpolant, its error O(h^8) like the step's;
* peaks: at each observed contact whose compression rate r = v[b] - v[b+1] went from > 0 to
  <= 0, the rate's zero is found by bisection on the dense output to the last bit of the step
  fraction (about 53 halvings: deterministic, no tolerance to choose, cheap against the step's
  16 force evaluations); its time is the peak time, the dense compression there its value,
  kept above the threshold;
* front stop: the first peak at the front contact sets the end to ceil((t_peak + after)/dt)
  grid steps; a step that passes the new end keeps only what lies at or before it and the final
  state is the dense output at the end;
* energy: |E - E0| at every accepted step end and every sample, the largest kept.

The extra stages of the dense output are computed only on steps that hold a sample or a peak.
"""

import numpy as np
from numba import njit

from pipeline.engine.kernels.forces import accelerations
from pipeline.engine.kernels.observe import energies, sample_groups


def tableau() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A (16, 16) with row 12 = B, B (12,), E3 (12,), E5 (12,), D (4, 16)): the coefficients the
    kernels take as arguments (scipy imported here only, so that importing the kernels does not
    import scipy; the 13th error weights are 0 and dropped)."""
    from scipy.integrate._ivp import dop853_coefficients as tab

    def f64(a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a, dtype=np.float64)

    return f64(tab.A), f64(tab.B), f64(tab.E3[:12]), f64(tab.E5[:12]), f64(tab.D)


SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
"""Step-size controller: safety factor, least and largest factor of one change."""

RUNNING, DONE, FULL, TOO_SMALL, NON_FINITE = 0, 1, 2, -1, -2
"""Status codes of :func:`integrate` (``ti[STATUS]``)."""

T, H, E0, EDEV = 0, 1, 2, 3
"""Slots of the float carry ``tf``: time, next step, initial energy, largest |E - E0|."""
S_END, NFEV, ARRIVED, STATUS, S_DONE, STARTED, REJECTED = 0, 1, 2, 3, 4, 5, 6
"""Slots of the integer carry ``ti`` (7 of them): end step, derivative evaluations, front arrived
(0/1), status, last grid step sampled, first step chosen (0/1), last step rejected (0/1)."""


@njit(cache=True)
def _derivative(y, k, gap, P, inv_mass, n, law, m):
    """k = (v, a(u)) for the state y = (u, v): the one place a derivative is evaluated."""
    for i in range(m):
        k[0, i] = y[1, i]
    accelerations(y[0], gap, P, inv_mass, n, law, k[1], m)


@njit(cache=True)
def _combine(y, K, row, h, s, out, m):
    """out = y + h * sum_{j < s} row[j] K[j], the sum in the order of j (zero weights skipped:
    they add exact zeros)."""
    for r in range(2):
        for i in range(m):
            acc = 0.0
            for j in range(s):
                w = row[j]
                if w != 0.0:
                    acc += w * K[j, r, i]
            out[r, i] = y[r, i] + h * acc


@njit(cache=True)
def _root8(x):
    """x^(1/8) as three square roots (correctly rounded, unlike a libm power)."""
    return np.sqrt(np.sqrt(np.sqrt(x)))


@njit(cache=True)
def _error_norm(y, y_new, K, h, rtol, atol, m, E3, E5):
    """Hairer's DOP853 error norm of the step (see the module docstring); sums over rows, then
    bodies, in order."""
    e5, e3 = 0.0, 0.0
    for r in range(2):
        for i in range(m):
            a5, a3 = 0.0, 0.0
            for j in range(12):
                a5 += E5[j] * K[j, r, i]
                a3 += E3[j] * K[j, r, i]
            sc = atol[r, i] + rtol * max(abs(y[r, i]), abs(y_new[r, i]))
            a5 /= sc
            a3 /= sc
            e5 += a5 * a5
            e3 += a3 * a3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * (2 * m))


@njit(cache=True)
def _dense_coefficients(y, y_new, K, h, F, m, D):
    """The dense output's coefficients F (7, 2, M) of the step from y to y_new (K rows 0-15 filled)."""
    for r in range(2):
        for i in range(m):
            dy = y_new[r, i] - y[r, i]
            F[0, r, i] = dy
            F[1, r, i] = h * K[0, r, i] - dy
            F[2, r, i] = 2.0 * dy - h * (K[12, r, i] + K[0, r, i])
            for q in range(4):
                acc = 0.0
                for j in range(16):
                    w = D[q, j]
                    if w != 0.0:
                        acc += w * K[j, r, i]
                F[3 + q, r, i] = h * acc


@njit(cache=True)
def _dense_at(F, y, x, r, i):
    """Dense output of component (r, i) at the step fraction x in [0, 1]:
    y + x (F0 + (1-x) (F1 + x (F2 + (1-x) (F3 + x (F4 + (1-x) (F5 + x F6))))))."""
    acc = 0.0
    for q in range(6, -1, -1):
        acc += F[q, r, i]
        if q % 2 == 0:
            acc *= x
        else:
            acc *= 1.0 - x
    return y[r, i] + acc


@njit(cache=True)
def _dense_state(F, y, x, out, m):
    for r in range(2):
        for i in range(m):
            out[r, i] = _dense_at(F, y, x, r, i)


@njit(cache=True)
def _rate_zero(F, y, b):
    """Step fraction where the rate v[b] - v[b+1] of the dense output, > 0 at 0 and <= 0 at 1,
    crosses zero: bisection until the interval is two adjacent doubles."""
    lo, hi = 0.0, 1.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if _dense_at(F, y, mid, 1, b) - _dense_at(F, y, mid, 1, b + 1) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True)
def _next_due(s, g_stride, g_first, g_last):
    """The smallest grid step > s at which some group is due (-1 if none)."""
    best = -1
    for g in range(g_stride.shape[0]):
        a = max(s + 1, g_first[g])
        if a > g_last[g]:
            continue
        k = (a - g_first[g] + g_stride[g] - 1) // g_stride[g]
        c = g_first[g] + k * g_stride[g]
        if c <= g_last[g] and (best < 0 or c < best):
            best = c
    return best


@njit(cache=True)
def _watch(y, m, gap, P, mass, n, law, tf):
    ke, pe, _ = energies(y, m, gap, P, mass, n, law)
    dev = abs(ke + pe - tf[E0])
    if dev > tf[EDEV]:
        tf[EDEV] = dev


@njit(cache=True)
def _first_step(y, K, tmp, rtol, atol, t_span, gap, P, inv_mass, n, law, m):
    """Hairer's starting step for an 8th-order method (K[0] = f(y) on entry; K[1] scratch)."""
    d0, d1 = 0.0, 0.0
    for r in range(2):
        for i in range(m):
            sc = atol[r, i] + rtol * abs(y[r, i])
            d0 += (y[r, i] / sc) ** 2
            d1 += (K[0, r, i] / sc) ** 2
    d0 = np.sqrt(d0 / (2 * m))
    d1 = np.sqrt(d1 / (2 * m))
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_span)
    for r in range(2):
        for i in range(m):
            tmp[r, i] = y[r, i] + h0 * K[0, r, i]
    _derivative(tmp, K[1], gap, P, inv_mass, n, law, m)
    d2 = 0.0
    for r in range(2):
        for i in range(m):
            sc = atol[r, i] + rtol * abs(y[r, i])
            d2 += ((K[1, r, i] - K[0, r, i]) / sc) ** 2
    d2 = np.sqrt(d2 / (2 * m)) / h0
    dm = max(d1, d2)
    h1 = max(1e-6, h0 * 1e-3) if dm <= 1e-15 else _root8(0.01 / dm)
    return min(100.0 * h0, h1, t_span)


@njit(cache=True)
def integrate(
    tab, y, K, F, y_new, tmp, tf, ti, dt, nmax, rtol, atol, gap, P, inv_mass, mass, n, law,
    pk_b, threshold, front_q, after, pk_c, pk_t, pk_v, pk_n, groups,
):  # fmt: skip
    """Integrate from ``tf[T]`` to grid step ``ti[S_END]`` (times ``dt``), recording into the
    sample groups (``groups``: ``record.KernelGroups`` as a tuple, as :func:`sample_groups` takes
    them) and the peak buffers (``pk_*``, internal contacts ``pk_b``, the front's index
    ``front_q`` in them or -1).  Returns when done, on a failure, or when the peak buffers may
    not hold one more step's peaks (``ti[STATUS]`` = FULL: grow them and call again; the run goes
    on bit for bit as if uninterrupted).  ``y`` (2, M) is the state at ``tf[T]`` and ``K[0]`` its
    derivative.  ``atol`` (2, M) absolute tolerances; ``tab`` the coefficients
    ``(A, B, E3, E5, D)`` of :func:`tableau`."""
    A, B, E3, E5, D = tab
    g_stride, g_first, g_last, g_p0, g_p1, g_base, g_energy, prb_kind, prb_idx, out = groups
    m = y.shape[1]
    nq = pk_b.shape[0]
    cap = pk_c.shape[0]
    eps = 2.220446049250313e-16
    if ti[STARTED] == 0 and ti[S_END] * dt > tf[T]:
        _derivative(y, K[0], gap, P, inv_mass, n, law, m)
        tf[H] = _first_step(y, K, tmp, rtol, atol, ti[S_END] * dt - tf[T], gap, P, inv_mass, n, law, m)
        ti[NFEV] += 2
        ti[STARTED] = 1
    while True:
        t = tf[T]
        t_end = ti[S_END] * dt
        if t >= t_end:
            ti[STATUS] = DONE
            return
        if pk_n[0] + nq > cap:
            ti[STATUS] = FULL
            return
        h = tf[H]
        landing = t + h >= t_end
        if landing:
            h = t_end - t
        if h < 10.0 * eps * abs(t):
            ti[STATUS] = TOO_SMALL
            return
        for s in range(1, 12):
            _combine(y, K, A[s], h, s, tmp, m)
            _derivative(tmp, K[s], gap, P, inv_mass, n, law, m)
        ti[NFEV] += 11
        _combine(y, K, B, h, 12, y_new, m)
        err = _error_norm(y, y_new, K, h, rtol, atol, m, E3, E5)
        if not (err <= 1.0):
            if not np.isfinite(err):
                fac = MIN_FACTOR
            else:
                fac = max(MIN_FACTOR, SAFETY / _root8(err))
            tf[H] = h * fac
            ti[REJECTED] = 1
            continue
        fac = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY / _root8(err))
        if ti[REJECTED] == 1:
            fac = min(1.0, fac)
        ti[REJECTED] = 0
        h_next = h * fac
        t_new = t_end if landing else t + h
        _derivative(y_new, K[12], gap, P, inv_mass, n, law, m)
        ti[NFEV] += 1
        # what this step must observe
        turned = False
        for q in range(nq):
            b = pk_b[q]
            if y[1, b] - y[1, b + 1] > 0.0 and y_new[1, b] - y_new[1, b + 1] <= 0.0:
                turned = True
                break
        s_next = _next_due(ti[S_DONE], g_stride, g_first, g_last)
        sampled = s_next >= 0 and s_next <= ti[S_END] and s_next * dt <= t_new
        cut = False
        if turned or sampled:
            for s in range(13, 16):
                _combine(y, K, A[s], h, s, tmp, m)
                _derivative(tmp, K[s], gap, P, inv_mass, n, law, m)
            ti[NFEV] += 3
            _dense_coefficients(y, y_new, K, h, F, m, D)
            k0 = pk_n[0]
            k = k0
            if turned:
                for q in range(nq):
                    b = pk_b[q]
                    if y[1, b] - y[1, b + 1] > 0.0 and y_new[1, b] - y_new[1, b + 1] <= 0.0:
                        x = _rate_zero(F, y, b)
                        d = _dense_at(F, y, x, 0, b) - _dense_at(F, y, x, 0, b + 1) - gap[b]
                        if d > threshold:
                            tp = t + x * h
                            pk_c[k] = q
                            pk_t[k] = tp
                            pk_v[k] = d
                            k += 1
                            if q == front_q and ti[ARRIVED] == 0:
                                ti[ARRIVED] = 1
                                ti[S_END] = min(nmax, int(np.ceil((tp + after) / dt - 1e-9)))
                t_end = ti[S_END] * dt
                if t_end < t_new:  # the front stop ends the run inside this step
                    cut = True
                    j = k0
                    for i in range(k0, k):
                        if pk_t[i] <= t_end:
                            pk_c[j], pk_t[j], pk_v[j] = pk_c[i], pk_t[i], pk_v[i]
                            j += 1
                    k = j
            pk_n[0] = k
            t_stop = min(t_new, t_end)
            s = _next_due(ti[S_DONE], g_stride, g_first, g_last)
            while s >= 0 and s <= ti[S_END] and s * dt <= t_stop:
                if s * dt == t_new:
                    _watch(y_new, m, gap, P, mass, n, law, tf)
                    sample_groups(s, y_new, m, gap, P, mass, n, law,
                                  g_stride, g_first, g_last, g_p0, g_p1, g_base, g_energy,
                                  prb_kind, prb_idx, out)  # fmt: skip
                else:
                    _dense_state(F, y, (s * dt - t) / h, tmp, m)
                    _watch(tmp, m, gap, P, mass, n, law, tf)
                    sample_groups(s, tmp, m, gap, P, mass, n, law,
                                  g_stride, g_first, g_last, g_p0, g_p1, g_base, g_energy,
                                  prb_kind, prb_idx, out)  # fmt: skip
                ti[S_DONE] = s
                s = _next_due(s, g_stride, g_first, g_last)
            if cut:
                _dense_state(F, y, (t_end - t) / h, y_new, m)
                t_new = t_end
        for r in range(2):
            for i in range(m):
                if not np.isfinite(y_new[r, i]):
                    ti[STATUS] = NON_FINITE
                    tf[T] = t_new
                    return
                y[r, i] = y_new[r, i]
                K[0, r, i] = K[12, r, i]
        _watch(y, m, gap, P, mass, n, law, tf)
        tf[T] = t_new
        tf[H] = h_next
        if cut:
            ti[STATUS] = DONE
            return
