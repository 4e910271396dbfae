"""The adaptive reference: DOP853 on y = [u, v] (``pipeline.engine.kernels.dop853``), filling the
same recording as the fixed-step engine (``pipeline.engine.simulate``).  It is the ground truth of
the tests and of the error study, so it aims at being plainly correct and at giving the same bits
on any CPU (its arithmetic in a fixed order, without BLAS), not at being fast.

* Tolerances: ``rtol = method.rtol``; ``atol = method.atol`` times the natural scales: the
  overlap scale A for displacements, the striker velocity v0 for velocities.
* Right-hand side: the numba ``accelerations`` kernel (the same force as the engine).
* Sampled groups (fields, energy, profiles): the dense output at the step-grid times ``s * dt``
  the groups need, handed to the same ``sample_groups`` kernel the engine uses.
* Peaks: at each observed contact where the compression rate r_b = v_b - v_{b+1} turned from
  > 0 to <= 0 within a step, its zero on the dense output (bisection) is the peak time, the
  dense compression there the value, kept above the threshold.
* Stop: the first peak at ``stop.front_contact`` sets the end to ``ceil((t_front + after) / dt)``
  steps, as in the engine; what lies past that end is dropped and the final state is the dense
  output at the end (else the last step lands on the end).
* Energy drift: the largest relative deviation of the total energy from its initial value at
  every accepted step and every sampled grid time; momentum drift at the end.
* ``force_evals``: the kernel's count of derivative evaluations (starting step, stages, dense
  output stages).

Its own error (``atol = rtol / 100``), largest deviation of compression / A and velocity / v0
at every contact and grain every 0.1 time units:

* the Hertz chain of the engine's order test (1 striker, 20 grains, t = 10): against itself one
  decade tighter, 3.1e-9 at rtol 1e-12, 1.9e-10 at 1e-13, 1.4e-11 at 1e-14 (falling about 10x
  per decade: about 2000 rtol, set by the steps across the kink of delta^(3/2), where the
  error estimate of a smooth solution under-reports); rkn4 at 128000 steps (dt_natural 1.8e-4,
  its own error about 7e-11 from its ladder, rounding about 1e-11) is within 1.5e-11 of rtol
  1e-15 and 1.9e-10 of rtol 1e-13;
* a smooth problem (three precompressed grains, t = 1): 1.9e-14 between rtol 1e-13 and 1e-14,
  4.7e-15 between 1e-14 and 1e-15; rkn4 at dt = 1/5120 within 2.1e-15 of rtol 1e-15.
"""

from __future__ import annotations

import numpy as np

from pipeline.engine import chain as ch
from pipeline.engine.kernels.forces import law_code
from pipeline.engine.kernels.observe import energies, sample_groups
from pipeline.engine.outcome import Recording, SimulationError, front_not_reached
from pipeline.engine.record import RecordPlan
from pipeline.scenes.model import Scene

PEAK_BUFFER = 1024
"""First capacity of the peak buffers (doubled whenever one more step's peaks may not fit)."""


def run_dop853(scene: Scene, bodies: ch.Bodies, plan: RecordPlan, dt: float, nmax: int) -> Recording:
    """Integrate ``scene`` with DOP853 and return the recording the fixed-step path would."""
    from pipeline.engine.kernels import dop853 as k  # here: a fixed-step run's process need not import scipy

    m = bodies.size
    n_obs = int(plan.peak_internal.shape[0])
    front = scene.stop.front_contact
    # Scene validation guarantees the front contact is among the observed ones
    front_q = int(np.searchsorted(plan.peak_contacts, front)) if front is not None else -1

    scales = ch.scales_of(scene)
    v0 = max(scene.strikers.velocities())
    atol = np.empty((2, m))
    atol[0] = scene.method.atol * scales.overlap
    atol[1] = scene.method.atol * v0
    inv_mass = 1.0 / bodies.mass
    gap, Pc, n = bodies.gap, bodies.P, float(bodies.n)
    law = law_code(n)
    groups = plan.kernel_groups()

    tab = k.tableau()
    y = np.zeros((2, m))
    y[1] = bodies.v_init
    ke, pe, p0 = energies(y, m, gap, Pc, bodies.mass, n, law)
    sample_groups(0, y, m, gap, Pc, bodies.mass, n, law, *groups)
    tf = np.array([0.0, 0.0, ke + pe, 0.0])
    ti = np.zeros(7, np.int64)
    ti[k.S_END] = nmax
    K, F = np.zeros((16, 2, m)), np.zeros((7, 2, m))
    y_new, tmp = np.zeros((2, m)), np.zeros((2, m))
    cap = max(PEAK_BUFFER, 2 * n_obs)
    pk_c, pk_t, pk_v = np.zeros(cap, np.int64), np.zeros(cap), np.zeros(cap)
    pk_n = np.zeros(1, np.int64)
    pk_b = np.ascontiguousarray(plan.peak_internal, dtype=np.int64)
    while True:
        k.integrate(
            tab,
            y, K, F, y_new, tmp, tf, ti, dt, nmax, scene.method.rtol, atol, gap, Pc, inv_mass,
            bodies.mass, n, law, pk_b, plan.peak_threshold, front_q, float(scene.stop.after),
            pk_c, pk_t, pk_v, pk_n, tuple(groups),
        )  # fmt: skip
        status = int(ti[k.STATUS])
        if status != k.FULL:
            break
        cap *= 2
        pk_c, pk_t, pk_v = (np.concatenate([a, np.zeros_like(a)]) for a in (pk_c, pk_t, pk_v))
    if status == k.TOO_SMALL:
        t = tf[k.T]
        raise SimulationError(
            f"scene {scene.name!r}: DOP853 failed at t in [{t:.6g}, {ti[k.S_END] * dt:.6g}]: "
            "Required step size is less than spacing between numbers."
        )
    if status == k.NON_FINITE:
        raise SimulationError(f"scene {scene.name!r}: non-finite state in DOP853 by t = {tf[k.T]:.6g}")
    if ti[k.ARRIVED] == 0 and front is not None:
        raise front_not_reached(scene.name, front, nmax * dt)
    steps = int(ti[k.S_END])
    stop_reason = f"front reached contact {front}" if front is not None else "time"
    peaks = None
    if n_obs:
        c = int(pk_n[0])
        peaks = (pk_c[:c].copy(), pk_t[:c].copy(), pk_v[:c].copy())
    drift = float(tf[k.EDEV]) / float(tf[k.E0])
    _, _, p1 = energies(y, m, gap, Pc, bodies.mass, n, law)
    mom = abs(p1 - p0) / abs(p0)
    return Recording(
        groups.out, groups.base, peaks, steps, dt, drift, mom, stop_reason, y.copy(), int(ti[k.NFEV])
    )
