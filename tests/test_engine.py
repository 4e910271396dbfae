"""Tests of the integration engine (pipeline.engine.simulate, pipeline.engine.kernels, pipeline.engine.reference).

Every bound below is a *measured* value times a margin (about 3), with the measured value in a
comment next to it (numba 0.68, numpy 2.4, x86-64; the runs are deterministic, so the margin
only covers other compilers and libm).  The physics: 1 striker of mass 1 hitting a chain of
grains of mass 1 with F = P delta^n, P = 10, n = 3/2, v0 = 1 unless said otherwise; the natural
scales are A = 0.4353 (overlap) and A/v0 = 0.4353 (time).

Measured convergence orders (see the two order tests):

* on a smooth problem (three grains whose contacts stay closed), with the start-up derivatives
  exact: verlet 2.0, rkn4 4.0, bm4 4.0, and gear4 4.0 -- the paper's Gear 5-value
  predictor-corrector is a 4th-order method globally for x'' = a(x); its error falls faster
  (local slopes 4.3-4.8) before it settles to 4 below dt ~ 1/300 of the time window;
* on the real Hertz chain (1 striker + 20 grains, t = 10): verlet 2.0, while every 4th-order
  method drops to about 2.2-2.6 (fitted over 5 halvings: gear4 2.63, rkn4 2.29, bm4 2.19),
  with a staircase (the error sometimes barely changes over one
  halving, then falls by 10x): each contact that opens or closes crosses the kink of
  delta^(3/2) at delta = 0 inside some step, which costs O(dt^2.5) in velocity per event
  whatever the method, and where the kink falls in its step varies with dt.  The test asserts
  what follows from this (KINK_ORDER), not these fits, against a reference whose own error it
  measures.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import gamma

from pipeline.engine import chain as ch
from pipeline.engine import simulate as sim
from pipeline.engine.integrators import INTEGRATORS
from pipeline.engine.kernels.advance import active_range
from pipeline.engine.kernels.forces import accelerations, law_code
from pipeline.engine.kernels.observe import peak_memory
from pipeline.engine.record import plan_record
from pipeline.engine.reference import run_dop853
from pipeline.scenes.model import (
    FIXED_STEP,
    Chain,
    Energy,
    Field_,
    Law,
    Method,
    Peaks,
    Profiles,
    Record,
    Scene,
    Span,
    Stop,
    Strikers,
    Tolerance,
)

FIXED = FIXED_STEP


ONE_STRIKER, PAPER_LAW, NOTHING = Strikers(), Law(), Record()


def make_scene(
    integrator: str = "bm4",
    grains: int = 20,
    time: float = 10.0,
    strikers: Strikers = ONE_STRIKER,
    law: Law = PAPER_LAW,
    record: Record = NOTHING,
    tolerance: float = 1.0,
    **method,
) -> Scene:
    if integrator != "dop853" and "dt" not in method and "dt_natural" not in method:
        method["dt_natural"] = 0.01
    return Scene(
        name=f"test-{integrator}",
        chain=Chain(grains=grains),
        strikers=strikers,
        law=law,
        method=Method(integrator=integrator, **method),
        stop=Stop(time=time),
        record=record,
        tolerance=Tolerance(energy=tolerance),
    )


def fitted_order(h: np.ndarray, err: np.ndarray) -> float:
    """Least-squares slope of log(err) against log(h)."""
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


def start_derivatives(bodies: ch.Bodies, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
    """a, da/dt, d2a/dt2 at (u, v), exact (for gear4's start-up on a precompressed state)."""
    m, n, inv = bodies.size, bodies.n, 1.0 / bodies.mass
    a = np.zeros(m)
    accelerations(u, bodies.gap, bodies.P, inv, n, law_code(n), a, m)
    d = np.maximum(u[:-1] - u[1:] - bodies.gap, 0.0)
    dd, ddd = v[:-1] - v[1:], a[:-1] - a[1:]
    f1 = bodies.P * n * d ** (n - 1) * dd
    with np.errstate(divide="ignore"):
        dn2 = np.where(d > 0, d ** (n - 2), 0.0)
    f2 = bodies.P * n * (n - 1) * dn2 * dd**2 + bodies.P * n * d ** (n - 1) * ddd

    def acc(f: np.ndarray) -> np.ndarray:
        r = np.zeros(m)
        r[:-1] -= f
        r[1:] += f
        return r * inv

    return a, acc(f1), acc(f2)


def run_kernel(
    name: str,
    bodies: ch.Bodies,
    dt: float,
    nsteps: int,
    record: Record = NOTHING,
    overlap_scale: float = 1.0,
    cap: int = 1 << 20,
    exact_start: bool = True,
):
    """The stepping loop called directly (no guards, no chunks), from u = 0, v = bodies.v_init.
    Returns (state, plan, peaks (q, t, v) in recording order)."""
    integ = INTEGRATORS[name]
    m = bodies.size
    y = np.zeros((5, m))
    y[1] = bodies.v_init
    a, a1, a2 = start_derivatives(bodies, y[0], y[1])
    y[2] = a
    if exact_start:
        y[3], y[4] = a1, a2
    plan = plan_record(record, bodies, dt, nsteps, overlap_scale)
    groups = plan.kernel_groups()
    pk = plan.peak_internal
    prev_u, prev_v = peak_memory(y)
    pk_c, pk_t, pk_v = np.zeros(cap, np.int64), np.zeros(cap), np.zeros(cap)
    pk_n = np.zeros(1, np.int64)
    done = integ.loops[law_code(bodies.n)](
        integ.force_evals,
        y,
        np.zeros((3, m)),
        0,
        nsteps,
        dt,
        bodies.gap,
        bodies.P,
        1.0 / bodies.mass,
        bodies.mass,
        bodies.n,
        law_code(bodies.n),
        integ.coef_a,
        integ.coef_b,
        (pk, plan.peak_threshold, prev_u, prev_v, pk_c, pk_t, pk_v, pk_n),
        tuple(groups),
        -1,
        0,
        np.zeros(2),
        active_range(y, bodies.gap),
    )
    assert done == nsteps
    k = int(pk_n[0])
    return y, plan, (pk_c[:k], pk_t[:k], pk_v[:k])


# --------------------------------------------------------------------------------------------
# Two-grain Hertz collision
# --------------------------------------------------------------------------------------------


def two_grain_contact(P: float, m: float, v0: float, n: float) -> tuple[float, float]:
    """(largest overlap A2, contact duration t_c) for two equal masses m, one at rest.

    Relative coordinate delta, reduced mass m/2:  (m/2) delta'' = -P delta^n, so
    delta'^2 = v0^2 - 4 P delta^(n+1) / ((n+1) m), A2 from (m/2) v0^2 / 2 = P A2^(n+1) / (n+1), and
    t_c = 2 int_0^A2 d delta / delta' = 2 (A2/v0) int_0^1 dx / sqrt(1 - x^(n+1))
        = 2 (A2/v0) sqrt(pi) Gamma(1 + 1/(n+1)) / Gamma(1/2 + 1/(n+1))   (a Beta function).
    """
    p = n + 1.0
    a2 = (p * (m / 2.0) * v0**2 / (2.0 * P)) ** (1.0 / p)
    tc = 2.0 * (a2 / v0) * math.sqrt(math.pi) * gamma(1.0 + 1.0 / p) / gamma(0.5 + 1.0 / p)
    return a2, tc


@pytest.mark.parametrize("n", [1.0, 1.5, 2.5])
def test_contact_time_formula(n: float) -> None:
    P, m, v0 = 10.0, 1.0, 1.0
    a2, tc = two_grain_contact(P, m, v0, n)
    num = (
        2.0
        * quad(lambda d: 1.0 / math.sqrt(v0**2 - 4.0 * P * d ** (n + 1) / ((n + 1) * m)), 0.0, a2, limit=200)[
            0
        ]
    )
    assert tc == pytest.approx(num, rel=1e-10)  # measured 5e-13 .. 2e-12 (quad at the endpoint singularity)
    if n == 1.0:  # a linear spring: half a period of sqrt(2P/m)
        assert tc == pytest.approx(math.pi / math.sqrt(2.0 * P / m), rel=1e-14)


# bounds at dt_natural = 0.01 (about 330 steps per contact): velocity exchange |v_striker|/v0 and
# |v_grain - v0|/v0, relative contact-time error, relative error of the largest overlap (peak)
TWO_GRAIN_BOUNDS = {
    #          velocity  t_c     peak      measured: velocity, t_c, peak
    "gear4": (3e-7, 5e-7, 2e-6),  # 7.5e-8, 1.3e-7, 5.1e-7
    "verlet": (3e-7, 3e-5, 3e-5),  # 7.5e-8, 1.0e-5, 9.6e-6
    "rkn4": (5e-8, 5e-8, 2e-7),  # 1.3e-8, 1.3e-8, 5.0e-8
    "bm4": (3e-8, 1e-8, 3e-8),  # 7.7e-9, 1.7e-9, 7.1e-9
    "dop853": (3e-11, 3e-12, 3e-12),  # 7.0e-13, 1.2e-13, 1.7e-13 (rtol 1e-12)
}


@pytest.mark.parametrize("integrator", list(TWO_GRAIN_BOUNDS))
def test_two_grain_collision(integrator: str) -> None:
    P, v0, n = 10.0, 1.0, 1.5
    a2, tc = two_grain_contact(P, 1.0, v0, n)
    scene = make_scene(
        integrator,
        grains=1,
        time=1.5 * tc,
        law=Law(P=P, n=n),
        dt_natural=0.01,
        record=Record(final_state=True, peaks=Peaks(contacts="all")),
    )
    ds = sim.simulate(scene)
    u, v = ds.final_displacement.values, ds.final_velocity.values  # [striker, grain]
    bv, btc, bpk = TWO_GRAIN_BOUNDS[integrator]
    # exchange of velocities: the striker stops, the grain leaves with v0
    assert abs(v[0]) / v0 < bv
    assert abs(v[1] - v0) / v0 < bv
    # contact duration: after the contact opens both grains fly freely, so the overlap is linear
    # in time and the final state extrapolates exactly back to its zero crossing
    t_end = ds.attrs["end_time"]
    assert u[0] - u[1] < 0  # apart at the end
    t_open = t_end - (u[0] - u[1]) / (v[0] - v[1])
    assert abs(t_open - tc) / tc < btc
    # one compression maximum, A2 at t_c / 2
    assert ds.peak_time.size == 1
    assert abs(ds.peak_compression.item() / a2 - 1.0) < bpk
    assert abs(ds.peak_time.item() - tc / 2) / tc < bpk


# --------------------------------------------------------------------------------------------
# Conservation
# --------------------------------------------------------------------------------------------

# (integrator, method, bound on the largest relative energy deviation over the run, measured)
CONSERVATION = [
    ("gear4", {"dt": 1e-4}, 3e-10),  # the paper's step: measured 7.6e-11 (steady from t = 1)
    ("verlet", {"dt_natural": 0.005}, 1.1e-5),  # measured 3.6e-6: bounded oscillation during contacts
    ("bm4", {"dt_natural": 0.01}, 1.7e-7),  # measured 5.7e-8: steps at kinks, no secular drift
]


@pytest.mark.parametrize("integrator,method,bound", CONSERVATION, ids=[c[0] for c in CONSERVATION])
def test_energy_and_momentum_conservation(integrator: str, method: dict, bound: float) -> None:
    scene = make_scene(integrator, grains=50, time=30.0, record=Record(energy=Energy(every=0.05)), **method)
    ds = sim.simulate(scene)
    e, p = ds.total_energy.values, ds.momentum.values
    dev = np.abs(e - e[0]) / e[0]
    print(
        f"{integrator} {method}: largest relative energy deviation {dev.max():.3g}, at the end {dev[-1]:.3g}, "
        f"momentum {np.abs(p - p[0]).max() / p[0]:.3g}"
    )
    assert dev.max() < bound
    assert ds.attrs["energy_rel_drift"] < bound
    assert np.abs(p - p[0]).max() / p[0] < 1e-12  # measured 1e-13 (rounding)
    assert ds.attrs["momentum_rel_drift"] < 1e-12


# --------------------------------------------------------------------------------------------
# Convergence orders
# --------------------------------------------------------------------------------------------


REFERENCE_MARGIN = 100.0
"""Every fitted error is at least this many times the reference's own error, so that error moves
each fitted error by at most 1 % and the fitted slope by at most log(1.01/0.99)/log(32) = 0.006."""


@pytest.fixture(scope="module")
def smooth_problem():
    """Three grains, both contacts precompressed (overlap 0.05) and closing further
    (v = 0.6, 0, -0.3): over t in [0, 1] the overlaps stay in [0.05, 0.25], so the force is
    smooth.  Reference: dop853 at rtol 1e-15, with the bound on its own error, its distance to
    the same at rtol 1e-14 (measured 4.7e-15; rtol 1e-13 is within 1.9e-14 of rtol 1e-14, so the
    error falls with rtol; rkn4 at dt = 1/5120 agrees with rtol 1e-15 to 2.1e-15)."""
    bodies = ch.Bodies(
        0, 3, np.ones(3), np.array([-0.05, -0.05]), np.full(2, 10.0), 1.5, np.array([0.6, 0.0, -0.3])
    )
    dt, n = 1e-3, 1000
    plan = plan_record(
        Record(fields=(Field_(quantity="compression", at="all", every=dt),)), bodies, dt, n, 1.0
    )
    finals = []
    for rtol in (1e-15, 1e-14):
        scene = Scene(
            name="smooth",
            chain=Chain(grains=3),
            method=Method(integrator="dop853", rtol=rtol, atol=rtol / 100),
            stop=Stop(time=1.0),
        )
        rec = run_dop853(scene, bodies, plan, dt, n)
        assert rec.out.min() >= 0.05 - 1e-12  # the contacts never open
        finals.append(rec.final)
    return bodies, finals[0], smooth_error(finals[1], finals[0])


def smooth_error(y: np.ndarray, ref: np.ndarray) -> float:
    """Largest deviation of the final state: displacement / 0.05 and velocity / 0.6."""
    return max(np.abs(y[0] - ref[0]).max() / 0.05, np.abs(y[1] - ref[1]).max() / 0.6)


SMOOTH_STEPS = {  # steps over t = 1, halved three times; errors 4e-3 .. 6e-13, at least 100x the
    # reference's error (checked in the test)
    "gear4": [160, 320, 640, 1280],  # local slopes 4.22 3.97 3.96 (4.3-4.8 at coarser steps)
    "verlet": [20, 40, 80, 160],  # 2.01 2.00 2.00
    "rkn4": [20, 40, 80, 160],  # 4.05 4.03 4.01
    "bm4": [10, 20, 40, 80],  # 4.01 4.01 4.00
}


@pytest.mark.parametrize("integrator", FIXED)
def test_order_on_smooth_problem(integrator: str, smooth_problem) -> None:
    """Where the force is smooth, each method shows its own order (INTEGRATORS[...].order);
    0.3 covers the higher-order terms at the coarse end (gear4's local slopes reach 4.2)."""
    bodies, ref, ref_error = smooth_problem
    steps = np.array(SMOOTH_STEPS[integrator])
    err = np.array([smooth_error(run_kernel(integrator, bodies, 1.0 / n, int(n))[0], ref) for n in steps])
    order = fitted_order(1.0 / steps, err)
    print(f"{integrator}: reference error {ref_error:.2g}, errors {err}, fitted order {order:.3f}")
    assert err.min() >= REFERENCE_MARGIN * ref_error
    assert order == pytest.approx(INTEGRATORS[integrator].order, abs=0.3)


def test_gear4_start_up_matters(smooth_problem) -> None:
    """Starting gear4 with x''' = x'''' = 0 on a state where they are not (a precompressed
    chain): the first corrector turns the wrong predicted acceleration (off by dt x''') into a
    velocity error 3/4 (dt/2) dt x''' = O(dt^2) that stays: measured order 2.00.  The scenes
    never need this (strikers just touch, the force and its derivatives vanish at t = 0)."""
    bodies, ref, _ = smooth_problem
    steps = np.array([160, 320, 640, 1280])
    err = [
        smooth_error(run_kernel("gear4", bodies, 1.0 / n, int(n), exact_start=False)[0], ref) for n in steps
    ]
    order = fitted_order(1.0 / steps, np.array(err))
    print(f"gear4, naive start-up: errors {np.array(err)}, fitted order {order:.3f}")
    assert 1.8 < order < 2.2  # measured 2.000


CHAIN_T = 10.0
CHAIN_STEPS = {  # steps over t = 10 (dt_natural 0.046 .. 0.0007), halved five times; every error
    # at least 100x the reference's own error (checked in the test)
    "gear4": [1000, 2000, 4000, 8000, 16000, 32000],  # local slopes 2.2 3.4 1.8 2.3 3.9, fit 2.63
    "verlet": [1000, 2000, 4000, 8000, 16000],  # 2.00 2.00 2.00 2.00, fit 2.00
    "rkn4": [500, 1000, 2000, 4000, 8000, 16000],  # 4.4 0.03 3.2 3.4 0.3, fit 2.29
    "bm4": [500, 1000, 2000, 4000, 8000, 16000],  # 0.9 2.8 3.3 0.8 2.7, fit 2.19
}
KINK_ORDER = 2.5
"""Global order of a method of order >= 3 on the Hertz chain: the force P delta^(3/2) is
C^1 with a second derivative singular (delta^(-1/2)) where a contact opens or closes.  A step
across such a time sees a force whose deviation from any linear polynomial is O(dt^(3/2)), so
it makes a velocity error O(dt^(5/2)) whatever the method's order; a run crosses a number of
kinks that does not depend on dt, so these local errors add up to O(dt^(5/2)) globally, and the
smooth O(dt^p) error falls faster.  Second-order verlet keeps its O(dt^2)."""
KINK_SPREAD = 0.5
"""Half-width of the band the fitted order of a 4th-order method must fall in around
KINK_ORDER.  The coefficient of each kink's dt^(5/2) error depends on where the kink falls in
its step, which changes erratically with dt (the staircase of local slopes above): over five
halvings a factor 2^2.5 = 5.7 of that coefficient between the coarse and the fine end moves the
fitted slope by 0.5.  The band [2, 3] keeps the two statements the physics makes: faster than a
second-order method, and clearly not the method's 4."""


def chain_scene(integrator: str, steps: int, **method) -> Scene:
    every = 0.1
    rec = Record(
        fields=(
            Field_(quantity="compression", at="all", every=every),
            Field_(quantity="velocity", at="all", every=every),
        )
    )
    return make_scene(integrator, grains=20, time=CHAIN_T, record=rec, dt=CHAIN_T / steps, **method)


def chain_error(ds, ref) -> float:
    """Largest deviation over the whole trajectory: compression / A and velocity / v0 (v0 = 1)
    every 0.1 time units at every contact and grain."""
    assert np.array_equal(ds.compression_time.values, ref.compression_time.values)
    A = ref.attrs["overlap_scale"]
    return max(
        np.abs(ds.compression.values - ref.compression.values).max() / A,
        np.abs(ds.velocity.values - ref.velocity.values).max(),
    )


@pytest.fixture(scope="module")
def chain_reference():
    """dop853 at rtol 1e-15 and the bound on its own error: its distance to the same at rtol 1e-14
    (the error falls about 10x per decade of rtol here: 3.1e-9, 1.9e-10, 1.4e-11 between rtol
    1e-12, 1e-13, 1e-14 and 1e-15, so the tighter run's error is below that distance)."""
    ref = sim.simulate(chain_scene("dop853", 1000, rtol=1e-15, atol=1e-17))
    looser = sim.simulate(chain_scene("dop853", 1000, rtol=1e-14, atol=1e-16))
    return ref, chain_error(looser, ref)


@pytest.mark.parametrize("integrator", FIXED)
def test_order_on_hertz_chain(integrator: str, chain_reference) -> None:
    """The fitted order of each method on the Hertz chain: verlet's 2, and for the 4th-order
    methods the kink's 2.5 (KINK_ORDER, KINK_SPREAD), fitted only on errors well above the
    reference's own (REFERENCE_MARGIN)."""
    ref, ref_error = chain_reference
    steps = np.array(CHAIN_STEPS[integrator])
    err = np.array([chain_error(sim.simulate(chain_scene(integrator, int(n))), ref) for n in steps])
    order = fitted_order(CHAIN_T / steps, err)
    print(
        f"{integrator}: reference error {ref_error:.2g}, errors {err}, "
        f"local slopes {np.log2(err[:-1] / err[1:])}, fitted order {order:.3f}"
    )
    assert err.min() >= REFERENCE_MARGIN * ref_error  # the ladder stays above the reference's error
    if INTEGRATORS[integrator].order == 2:
        # the smooth O(dt^2) error dominates the kinks' O(dt^2.5) (local slopes 2.00 throughout);
        # 0.1 lets the kink term be as large as the smooth one at the coarse end
        assert order == pytest.approx(2.0, abs=0.1)
    else:
        assert order == pytest.approx(KINK_ORDER, abs=KINK_SPREAD)


def test_reference_error_on_hertz_chain(chain_reference) -> None:
    """The reference against a method of known order run far finer: rkn4 at 128000 steps
    (dt_natural 1.8e-4).  Its own error there is about its value at 16000 steps (1.2e-8) over
    8^KINK_ORDER = 181, i.e. about 7e-11, and rounding over 128000 steps adds about 1e-11: the
    two agree to that, an independent check of the error bound the order test relies on
    (measured: 1.5e-11 against rtol 1e-15, whose own bound is 1.4e-11)."""
    ref, ref_error = chain_reference
    fine = chain_error(sim.simulate(chain_scene("rkn4", 128000)), ref)
    assert fine < 1e-10  # rkn4's estimated 7e-11 plus its rounding, with the reference's 1.4e-11
    assert ref_error < 1e-10  # the same budget: the reference is at least as good as the fine run


# --------------------------------------------------------------------------------------------
# Scaling invariance
# --------------------------------------------------------------------------------------------


def test_scaling_invariance() -> None:
    """With dt_natural fixed, v0 over 1e-4..1e4 and P over 1e-2..1e4 give the same run in
    natural units: C0' (leading soliton, contacts 20..80 of 100 grains) equal to rounding
    (measured 2.4e-15 relative), compression / A equal to 1.4e-12 (measured)."""
    results = {}
    for v0, P in [(1.0, 10.0), (1e-4, 1e-2), (1e-4, 1e4), (1e4, 1e-2), (1e4, 1e4)]:
        law = Law(P=P)
        scales = ch.natural_scales(law, 1.0, v0)
        scene = Scene(
            name="scaling",
            chain=Chain(grains=100),
            strikers=Strikers(velocity=v0),
            law=law,
            method=Method(integrator="bm4", dt_natural=0.02),
            stop=Stop(time=130.01 * scales.time),
            record=Record(
                peaks=Peaks(contacts=Span(first=20, last=80)),
                fields=(Field_(quantity="compression", at=[10, 50, 90], every=scales.time),),
            ),
        )
        ds = sim.simulate(scene)
        c, t = ds.peak_contact.values, ds.peak_time.values
        contacts = np.arange(20, 81)
        first = np.array([t[c == j].min() for j in contacts])
        speed = 1.0 / np.polyfit(contacts, first, 1)[0]
        results[(v0, P)] = (
            ch.c0_prime(speed, law, 1.0, v0),
            ds.compression.values / scales.overlap,
            ds.attrs["steps"],
        )
    c_ref, f_ref, n_ref = results[(1.0, 10.0)]
    assert 0.8 < c_ref < 0.9  # 0.8405 with this fit window
    for key, (c0p, f, n) in results.items():
        assert n == n_ref
        assert abs(c0p / c_ref - 1.0) < 1e-10, key
        assert np.abs(f - f_ref).max() < 1e-10, key


# --------------------------------------------------------------------------------------------
# Peaks
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("count", [1, 2])
def test_peak_times_far_below_dt(count: int) -> None:
    """The Hermite-refined peak times of bm4 at dt_natural 0.02 agree with those at 0.002 to
    about 2e-5 dt (measured: 2.1e-5 dt, one striker; 2.1e-5 dt, two)."""

    def run(dtn: float):
        return sim.simulate(
            make_scene(
                "bm4",
                grains=60,
                time=30.0,
                strikers=Strikers(count=count),
                dt_natural=dtn,
                record=Record(peaks=Peaks(contacts="all", threshold=0.01)),
            )
        )

    coarse, fine = run(0.02), run(0.002)
    dt = coarse.attrs["dt"]
    assert coarse.peak_time.size == fine.peak_time.size > 50
    assert np.array_equal(coarse.peak_contact.values, fine.peak_contact.values)
    assert np.abs(coarse.peak_time.values - fine.peak_time.values).max() < 1e-4 * dt
    rel = np.abs(coarse.peak_compression.values / fine.peak_compression.values - 1.0)
    big = fine.peak_compression.values > 0.1 * coarse.attrs["overlap_scale"]
    assert rel[big].max() < 2e-7  # measured 4e-8


def test_peak_buffer_growth() -> None:
    """A heavy double striker rattles the first contacts: 3325 peaks at 64 observed contacts,
    three times the engine's first buffer (1024), which grows twice; the peaks equal those of
    one uninterrupted loop with a buffer big enough from the start."""
    scene = Scene(
        name="buffer",
        chain=Chain(grains=100),
        strikers=Strikers(count=2, mass=100.0, gaps=(0.3,)),
        method=Method(integrator="bm4", dt_natural=0.01),
        stop=Stop(time=300.0),
        record=Record(peaks=Peaks(contacts=Span(first=-1, last=62), threshold=1e-9)),
    )
    ds = sim.simulate(scene)
    assert ds.peak_time.size > 2048
    bodies = ch.build_bodies(scene)
    _, plan, (q, t, v) = run_kernel(
        "bm4",
        bodies,
        ds.attrs["dt"],
        ds.attrs["steps"],
        record=scene.record,
        overlap_scale=ds.attrs["overlap_scale"],
        exact_start=False,
    )
    order = np.argsort(t, kind="stable")
    assert np.array_equal(plan.peak_contacts[q[order]], ds.peak_contact.values)
    assert np.array_equal(t[order], ds.peak_time.values)
    assert np.array_equal(v[order], ds.peak_compression.values)


# --------------------------------------------------------------------------------------------
# Guards
# --------------------------------------------------------------------------------------------


def test_too_large_step_is_refused_naming_the_safe_step() -> None:
    scene = make_scene("bm4", dt_natural=0.5)
    with pytest.raises(sim.SimulationError, match="too large") as err:
        sim.simulate(scene)
    safe = sim.safe_dt(scene)
    msg = str(err.value)
    named = float(re.search(r"use dt <= ([0-9.eE+-]+)", msg).group(1))
    assert named == pytest.approx(safe, rel=1e-3)
    named_nat = float(re.search(r"dt_natural <= ([0-9.eE+-]+)", msg).group(1))
    assert named_nat == pytest.approx(safe / ch.scales_of(scene).time, rel=1e-3)
    sim.check_step(scene, 0.999 * safe)  # just below: accepted
    with pytest.raises(sim.SimulationError):
        sim.check_step(scene, 1.001 * safe)


def test_non_finite_state_is_detected() -> None:
    """The guard is bypassed by calling the driver directly with ten times the safe step: three
    touching strikers blow the state up to inf/nan within the run."""
    scene = make_scene("verlet", grains=20, time=50.0, strikers=Strikers(count=3))
    dt = 10 * sim.safe_dt(scene)
    bodies = ch.build_bodies(scene)
    n = int(50.0 / dt) + 1
    plan = plan_record(scene.record, bodies, dt, n, ch.scales_of(scene).overlap)
    with np.errstate(all="ignore"), pytest.raises(sim.SimulationError, match="non-finite state") as err:
        sim._run_fixed_step(scene, bodies, plan, dt, n, False)
    assert f"reduce the step below dt = {sim.safe_dt(scene):.4g}" in str(err.value)
    assert "grain" in str(err.value)


def test_energy_tolerance_violation_suggests_a_smaller_step() -> None:
    scene = make_scene("verlet", grains=20, time=10.0, dt_natural=0.05, tolerance=1e-7)
    with pytest.raises(sim.SimulationError, match="exceeds the tolerance") as err:
        sim.simulate(scene)
    m = re.search(r"try dt <= ([0-9.eE+-]+) \(dt_natural <= ([0-9.eE+-]+)\)", str(err.value))
    assert m is not None
    suggested = float(m.group(2))
    assert suggested < 0.05
    # the suggestion is good: the run at it passes
    ok = sim.simulate(make_scene("verlet", grains=20, time=10.0, dt_natural=suggested, tolerance=1e-7))
    assert ok.attrs["energy_rel_drift"] <= 1e-7


def test_front_contact_must_be_observed() -> None:
    """Refused when the scene is validated, before anything runs."""
    with pytest.raises(ValueError, match="not among record.peaks.contacts"):
        Scene(
            name="front",
            chain=Chain(grains=80),
            method=Method(integrator="bm4", dt_natural=0.02),
            stop=Stop(front_contact=50, time=200.0),
            record=Record(peaks=Peaks(contacts=[5, 60])),
        )


def test_front_stop_and_profiles() -> None:
    """A front stop ends ``after`` time units after the first peak at the front contact (to the
    step, when ``after`` spans several of the engine's look-out chunks)."""
    scene = Scene(
        name="front",
        chain=Chain(grains=80),
        method=Method(integrator="bm4", dt_natural=0.02),
        stop=Stop(front_contact=40, after=5.0),
        record=Record(peaks=Peaks(contacts=[10, 40, 60]), profiles=Profiles(times=(1.0, 20.0))),
    )
    ds = sim.simulate(scene)
    dt = ds.attrs["dt"]
    hit = ds.peak_time.values[ds.peak_contact.values == 40].min()
    assert ds.attrs["steps"] == math.ceil((hit + 5.0) / dt - 1e-9)
    assert ds.attrs["stop_reason"] == "front reached contact 40"
    assert ds.velocity_profile.shape == (2, 81)


def test_profiles_after_the_end_are_refused() -> None:
    """A profile time past stop.time is refused at validation; one that a front stop never
    reaches fails the run instead of being silently dropped."""
    with pytest.raises(ValueError, match="after stop.time"):
        Scene(
            name="late",
            chain=Chain(grains=20),
            method=Method(integrator="bm4", dt_natural=0.02),
            stop=Stop(time=5.0),
            record=Record(profiles=Profiles(times=(50.0,))),
        )
    scene = Scene(
        name="late",
        chain=Chain(grains=40),
        method=Method(integrator="bm4", dt_natural=0.02),
        stop=Stop(front_contact=10, after=0.5, time=200.0),
        record=Record(peaks=Peaks(contacts="chain"), profiles=Profiles(times=(150.0,))),
    )
    with pytest.raises(sim.SimulationError, match="after the end of the run"):
        sim.simulate(scene)
    late_field = scene.model_copy(
        update={
            "record": Record(
                peaks=Peaks(contacts="chain"),
                fields=(Field_(quantity="velocity", every=0.1, window=(150.0, 160.0)),),
            )
        }
    )
    with pytest.raises(sim.SimulationError, match=r"record.fields \(velocity\).window starts at t = 150"):
        sim.simulate(late_field)
