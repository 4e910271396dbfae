"""The adaptive reference: scipy's DOP853 on y = [u, v], filling the same recording as the
fixed-step engine (``pipeline.engine.simulate``).  It is the ground truth of the tests and of the error
study, so it aims at being plainly correct, not fast.

* Tolerances: ``rtol = method.rtol``; ``atol = method.atol`` times the natural scales, as a
  vector: the overlap scale A for displacements, the striker velocity v0 for velocities.
* Right-hand side: the numba ``accelerations`` kernel (the same force as the engine); each call
  returns a fresh array (scipy keeps references to the derivative it is handed, so a reused
  buffer would be overwritten under it).
* Sampled groups (fields, energy, profiles): the dense output is evaluated at the step-grid
  times ``s * dt`` the groups need and handed, as rows 0 and 1 of a (5, M) state, to the same
  numba ``sample_groups`` kernel the engine uses: one way to sample.
* Peaks: one ``solve_ivp`` event per observed contact, on the compression rate
  r_b = v_b - v_{b+1} crossing zero downwards; the event time is the peak time, the dense
  output at it gives the value, kept above the threshold.  Python event functions make this
  slow for many contacts, so more than ``MAX_PEAK_CONTACTS`` are refused.
* Stop: the run is integrated in segments on the step grid; after each, the new peaks at
  ``stop.front_contact`` are looked at, and once the front has arrived the end is set to
  ``ceil((t_front + after) / dt)`` steps, as in the engine.  Whatever a segment computed past
  that end (samples, peaks) is dropped and the final state is the dense output at the end.
* Energy drift: the largest relative deviation of the total energy from its initial value at
  every segment end and every sampled grid time; momentum drift at the end.
* ``force_evals``: scipy's count of right-hand-side calls (dense-output stages included).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pipeline.engine import chain as ch
from pipeline.engine.kernels.forces import accelerations, law_code
from pipeline.engine.kernels.observe import sample_groups
from pipeline.engine.outcome import Recording, SimulationError, front_not_reached
from pipeline.engine.record import RecordPlan
from pipeline.scenes.model import Scene

MAX_PEAK_CONTACTS = 64
"""Most observed contacts the reference accepts for peaks (one Python event function each)."""

SEGMENT_NATURAL = 20.0
"""Length of one integration segment, in natural time units A / v0 (bounds the memory of the
dense output and the delay before a front stop is noticed)."""

_RATE_OFFSET = 1e-300
"""Added to the (normalised) compression rate in the peak events so that a contact at rest
(rate exactly 0 before the wave arrives) is not a zero crossing at every step; it moves a real
crossing by far less than one ulp of the time."""


_SAMPLE_BATCH = 2048
"""Grid times evaluated from the dense output at once."""


@njit(cache=True)
def _rhs(
    y: np.ndarray, gap: np.ndarray, P: np.ndarray, inv_mass: np.ndarray, n: float, law: int
) -> np.ndarray:
    m = gap.shape[0] + 1
    out = np.empty(2 * m)
    out[:m] = y[m:]
    accelerations(y[:m], gap, P, inv_mass, n, law, out[m:], m)
    return out


def _energy_columns(Y: np.ndarray, bodies: ch.Bodies) -> np.ndarray:
    """Total energy of each column of Y (2M, K): rows 0..M-1 displacements, then velocities."""
    m = bodies.size
    return ch.total_energy((Y[:m], Y[m:]), bodies)


def _needed_steps(plan: RecordPlan, lo: int, hi: int) -> np.ndarray:
    """Sorted grid steps in (lo, hi] at which some sampled group is due."""
    parts = []
    for g in plan.groups:
        a = max(lo + 1, g.first)
        b = min(hi, g.last)
        if b < a:
            continue
        k0 = -(-(a - g.first) // g.stride)  # first multiple of the stride at or after a
        s0 = g.first + k0 * g.stride
        if s0 <= b:
            parts.append(np.arange(s0, b + 1, g.stride, dtype=np.int64))
    if not parts:
        return np.zeros(0, np.int64)
    return np.unique(np.concatenate(parts))


def run_dop853(scene: Scene, bodies: ch.Bodies, plan: RecordPlan, dt: float, nmax: int) -> Recording:
    """Integrate ``scene`` with DOP853 and return the recording the fixed-step path would."""
    from scipy.integrate import solve_ivp  # here: a fixed-step run's process need not import scipy

    m = bodies.size
    n_obs = int(plan.peak_internal.shape[0])
    if n_obs > MAX_PEAK_CONTACTS:
        raise SimulationError(
            f"scene {scene.name!r}: the dop853 reference records peaks with one Python event per "
            f"contact and accepts at most {MAX_PEAK_CONTACTS} observed contacts, not {n_obs}; "
            "narrow record.peaks.contacts (a span or a list) or use a fixed-step integrator"
        )
    front = scene.stop.front_contact
    # Scene validation guarantees the front contact is among the observed ones
    front_q = int(np.searchsorted(plan.peak_contacts, front)) if front is not None else -1

    scales = ch.scales_of(scene)
    v0 = max(scene.strikers.velocities())
    rtol = scene.method.rtol
    atol = np.concatenate(
        [np.full(m, scene.method.atol * scales.overlap), np.full(m, scene.method.atol * v0)]
    )
    inv_mass = 1.0 / bodies.mass
    gap, Pc, n = bodies.gap, bodies.P, float(bodies.n)
    law = law_code(n)

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return _rhs(y, gap, Pc, inv_mass, n, law)

    def make_event(b: int):
        def event(t: float, y: np.ndarray) -> float:
            return (y[m + b] - y[m + b + 1]) / v0 + _RATE_OFFSET

        event.direction = -1.0
        event.terminal = False
        return event

    events = [make_event(int(b)) for b in plan.peak_internal]

    y0 = ch.initial_state(bodies)
    e0 = ch.total_energy(y0, bodies)
    p0 = ch.momentum(y0[1], bodies)
    groups = plan.kernel_groups()
    state = np.zeros((5, m))
    state[:2] = y0[:2]
    sample_groups(0, state, m, gap, Pc, bodies.mass, n, law, *groups)

    nfev = 0
    pk_c: list[np.ndarray] = []
    pk_t: list[np.ndarray] = []
    pk_v: list[np.ndarray] = []
    seg_steps = max(1, round(SEGMENT_NATURAL * scales.time / dt))
    target = nmax
    arrived = front is None
    stop_reason = "time"
    drift = 0.0
    y = np.concatenate([y0[0], y0[1]])
    s_a = 0
    while s_a < target:
        s_b = min(s_a + seg_steps, target)
        t_a, t_b = s_a * dt, s_b * dt
        sol = solve_ivp(
            fun,
            (t_a, t_b),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            dense_output=True,
            events=events or None,
        )
        if sol.status < 0:
            raise SimulationError(
                f"scene {scene.name!r}: DOP853 failed at t in [{t_a:.6g}, {t_b:.6g}]: {sol.message}"
            )
        nfev += sol.nfev
        seg_c, seg_t, seg_v = [], [], []
        for q, b in enumerate(plan.peak_internal):
            te, ye = sol.t_events[q], sol.y_events[q]
            if te.size == 0:
                continue
            d = ye[:, b] - ye[:, b + 1] - gap[b]
            keep = d > plan.peak_threshold
            seg_c.append(np.full(int(keep.sum()), q, np.int64))
            seg_t.append(te[keep])
            seg_v.append(d[keep])
        seg_c_a = np.concatenate(seg_c) if seg_c else np.zeros(0, np.int64)
        seg_t_a = np.concatenate(seg_t) if seg_t else np.zeros(0)
        seg_v_a = np.concatenate(seg_v) if seg_v else np.zeros(0)
        if not arrived:
            hit = seg_t_a[seg_c_a == front_q]
            if hit.size:
                arrived = True
                stop_reason = f"front reached contact {front}"
                target = min(nmax, math.ceil((hit.min() + scene.stop.after) / dt - 1e-9))
        s_end = min(s_b, target)
        t_end = s_end * dt
        keep = seg_t_a <= t_end
        pk_c.append(seg_c_a[keep])
        pk_t.append(seg_t_a[keep])
        pk_v.append(seg_v_a[keep])
        steps = _needed_steps(plan, s_a, s_end)
        for lo in range(0, steps.size, _SAMPLE_BATCH):  # batches bound the memory of the evaluation
            batch = steps[lo : lo + _SAMPLE_BATCH]
            Y = sol.sol(batch * dt).reshape(2 * m, batch.size)
            drift = max(drift, float(np.max(np.abs(_energy_columns(Y, bodies) - e0))) / e0)
            for j, s in enumerate(batch):
                state[0] = Y[:m, j]
                state[1] = Y[m:, j]
                sample_groups(
                    int(s),
                    state,
                    m,
                    gap,
                    Pc,
                    bodies.mass,
                    n,
                    law,
                    *groups,
                )
        y = sol.y[:, -1].copy() if s_end == s_b else sol.sol(t_end)
        drift = max(drift, abs(float(_energy_columns(y[:, None], bodies)[0]) - e0) / e0)
        if not np.isfinite(y).all():
            raise SimulationError(f"scene {scene.name!r}: non-finite state in DOP853 by t = {t_end:.6g}")
        s_a = s_end
    if not arrived:
        raise front_not_reached(scene.name, front, nmax * dt)
    peaks = None
    if n_obs:
        peaks = (np.concatenate(pk_c), np.concatenate(pk_t), np.concatenate(pk_v))
    final = np.stack([y[:m], y[m:]])
    mom = abs(ch.momentum(final[1], bodies) - p0) / abs(p0)
    return Recording(groups.out, groups.base, peaks, int(s_a), dt, drift, mom, stop_reason, final, nfev)
