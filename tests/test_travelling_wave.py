"""Tests for pipeline.analysis.travelling_wave: the exact (non time-stepping) solitary-wave reference.

What the speed is compared against
----------------------------------
No tabulated literature value of the exact discrete Hertz wave speed is used (none that could be
checked here).  Instead:

* exactness of the solve: fixed-point residual, the residual of the advance-delay equation itself,
  grid-spacing and box-size convergence, and an independent real-space discretisation (trapezoid
  rule for the tent-kernel integral equation, not the Fourier multiplier) extrapolated in h;
* the scaling symmetry c ~ sqrt(P/m) A^{(n-1)/2} from direct, unscaled solves;
* the two long-wave (continuum) approximations, derived in the module docstring:
  Nesterenko (displacement form)  c^2 = (P/m) A^{n-1} * 2/(n+1)       (Hertz: C0 = 0.8944),
  strain form of the lattice      c^2 = (P/m) A^{n-1} * (n+1)/(2n)    (Hertz: C0 = 0.9129);
  for Hertz the exact value must lie within a few percent of both (long-wave theory is only
  approximate for a 5-grain wave), between them, and both must become exact as n -> 1 with
  relative error O((n-1)^2).  n = 1 (linear chain) has no solitary wave and is refused;
* exact identities of the travelling wave: lattice energy independent of phase and equal to the
  integral formula, kinematics V(xi) - V(xi-1) = c R'(xi), momentum = m c int R, and the virial
  ratio KE/PE = (n+1)/2 (from the Fourier forms of V and R, see below).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.analysis import travelling_wave as tw

HERTZ = 1.5
NS = (1.5, 2.0, 2.5, 3.0)


# ---------------------------------------------------------------- the solve itself
@pytest.mark.parametrize("n", (1.2, 1.5, 2.0, 2.5, 3.0, 4.0))
def test_residuals_small(n):
    w = tw.solitary_wave(n)
    assert w.residual < 1e-13
    assert w.lattice_residual() < 1e-10  # (AD) directly; spectral R'' amplifies round-off
    # the crest is at xi = 0 and the wave is even and positive (up to round-off)
    i0 = w.xi.size // 2
    assert w.xi[i0] == 0.0 and w.profile[i0] == w.amplitude
    assert np.max(np.abs(w.profile[1:] - w.profile[1:][::-1])) < 1e-14 * w.amplitude
    assert w.profile.min() > -1e-14 * w.amplitude


@pytest.mark.parametrize("n", (1.5, 3.0))
def test_grid_convergence(n):
    """Halving (and quartering) the grid spacing changes C0 and the energy by < 1e-8."""
    ref = tw.solve_at_speed(n, 1.0, 1.0, 1.0, points_per_grain=16)
    for ppg in (32, 64):
        w = tw.solve_at_speed(n, 1.0, 1.0, 1.0, points_per_grain=ppg)
        assert abs(w.C0 / ref.C0 - 1) < 1e-8
        assert abs(w.energy / ref.energy - 1) < 1e-8


def test_box_size_convergence():
    """Doubling the periodic box does not change the Hertz wave speed."""
    a = tw.solve_at_speed(HERTZ, 1.0, 1.0, 1.0)
    b = tw.solve_at_speed(HERTZ, 1.0, 1.0, 1.0, half_width=2 * round(a.xi[-1] + a.xi[1] - a.xi[0]))
    assert b.xi.size == 2 * a.xi.size
    assert abs(b.C0 / a.C0 - 1) < 1e-12


def _real_space_C0(n: float, ppg: int, half: int = 16) -> float:
    """Independent discretisation: R(xi) = int T(xi - s) R(s)^n ds (c = P = m = 1) by the
    trapezoid rule (kinks of the tent on grid nodes -> O(h^2)), Petviashvili iteration."""
    h = 1.0 / ppg
    N = 2 * half * ppg
    xi = (np.arange(N) - N // 2) * h
    taps = np.arange(-ppg, ppg + 1) * h
    kernel = h * np.maximum(1.0 - np.abs(taps), 0.0)
    R = np.maximum(np.cos(np.clip(xi / math.sqrt(3.0), -np.pi / 2, np.pi / 2)), 0.0) ** (2 / (n - 1))
    g = n / (n - 1)
    for _ in range(500):
        MF = np.convolve(np.maximum(R, 0.0) ** n, kernel, mode="same")
        S = R @ R / (R @ MF)
        Rn = S**g * MF
        if np.max(np.abs(Rn - R)) < 1e-15 * Rn.max():
            R = Rn
            break
        R = Rn
    return R.max() ** (-(n - 1) / 2)


def test_independent_real_space_discretisation():
    c16, c32 = _real_space_C0(HERTZ, 16), _real_space_C0(HERTZ, 32)
    rich = (4 * c32 - c16) / 3  # Richardson: trapezoid error ~ h^2
    exact = tw.C0(HERTZ)
    assert abs(c32 / exact - 1) < 1e-4  # the O(h^2) scheme itself
    assert abs(rich / exact - 1) < 1e-7  # extrapolated: much closer to the spectral value
    assert abs(rich / exact - 1) < 0.1 * abs(c32 / exact - 1)


# ---------------------------------------------------------------- scaling symmetry
@pytest.mark.parametrize("n", NS)
def test_scaling_law_direct_solves(n):
    """Direct (unscaled) solves at different c, P, m give the same C0 = c/(sqrt(P/m) A^{(n-1)/2})."""
    a = tw.solve_at_speed(n, c=1.3, P=10.0, m=1.0)
    b = tw.solve_at_speed(n, c=0.4, P=3.0, m=2.5)
    assert abs(a.C0 / b.C0 - 1) < 1e-9
    assert abs(a.C0 / tw.C0(n) - 1) < 1e-9
    # energy scales as P A^{n+1}
    assert abs(a.energy / (a.P * a.amplitude ** (n + 1)) / tw.energy_constant(n) - 1) < 1e-9
    assert abs(b.energy / (b.P * b.amplitude ** (n + 1)) / tw.energy_constant(n) - 1) < 1e-9


@pytest.mark.parametrize("P,m,A", [(10.0, 1.0, 1.0), (10.0, 1.0, 0.01), (2.0, 3.0, 0.3)])
def test_speed_at_amplitude_matches_direct_solve(P, m, A):
    c = tw.speed_at_amplitude(HERTZ, P, m, A)
    assert c == pytest.approx(tw.C0(HERTZ) * math.sqrt(P / m) * A**0.25, rel=1e-15)
    w = tw.solve_at_speed(HERTZ, c, P, m)  # amplitude comes out of the solve
    assert abs(w.amplitude / A - 1) < 1e-9
    s = tw.solitary_wave(HERTZ, P, m, A)  # scaled cached wave
    assert s.amplitude == pytest.approx(A, rel=1e-14)
    assert s.speed == pytest.approx(c, rel=1e-14)
    assert s.residual < 1e-13
    assert np.max(np.abs(s.profile - w.profile)) < 1e-12 * A


# ---------------------------------------------------------------- continuum comparison
def test_hertz_against_long_wave_approximations():
    """Hertz: exact C0 lies between Nesterenko's sqrt(2/(n+1)) = sqrt(4/5) and the strain-form
    sqrt((n+1)/(2n)) = sqrt(5/6), within 2% of each (long-wave theory for a ~5-grain wave)."""
    c0 = tw.C0(HERTZ)
    nest, strain = tw.C0_nesterenko(HERTZ), tw.C0_strain_continuum(HERTZ)
    assert nest == pytest.approx(2 / math.sqrt(5))
    assert nest < c0 < strain
    assert abs(c0 / nest - 1) < 0.02
    assert abs(c0 / strain - 1) < 0.02


@pytest.mark.parametrize("n", (1.2, 1.5, 2.0, 2.5, 3.0))
def test_long_wave_approximations_bracket(n):
    assert tw.C0_nesterenko(n) < tw.C0(n) < tw.C0_strain_continuum(n)


def test_long_wave_limit_n_to_1():
    """As n -> 1 the wave widens and both continuum forms become exact, error O((n-1)^2);
    C0 -> 1, the linear chain's long-wave sound speed in units sqrt(P/m)."""
    err = {}
    for n in (1.1, 1.2):
        c0 = tw.C0(n)
        err[n] = max(abs(c0 / tw.C0_nesterenko(n) - 1), abs(c0 / tw.C0_strain_continuum(n) - 1))
    assert err[1.1] < 1e-3
    assert err[1.2] / err[1.1] > 3.0  # ~4 for a quadratic error
    assert 1.0 - tw.C0(1.1) < 1.0 - tw.C0(1.2) < 1.0 - tw.C0(1.5)


@pytest.mark.parametrize("n", (1.0, 0.5, 1.05, float("nan")))
def test_n_not_above_one_refused(n):
    """n = 1 is the linear chain: no solitary wave.  n < 1.1 is outside the supported range."""
    with pytest.raises(ValueError):
        tw.C0(n)


def test_hertz_shape():
    """~5 grains wide, super-exponential (doubly exponential) tails: log-decrements between
    successive grains grow by a factor -> n."""
    w = tw.solitary_wave(HERTZ, amplitude=1.0)
    wide = w.xi[w.profile > 1e-3 * w.amplitude]
    assert 4.0 < wide[-1] - wide[0] < 6.0
    j, r, _ = w.lattice_state(0.0)
    lr = np.log(r[(j >= 2) & (j <= 5)])
    d = -np.diff(lr)
    ratios = d[1:] / d[:-1]
    assert np.all(ratios > 1.0)
    assert abs(ratios[-1] - HERTZ) < 0.15


# ---------------------------------------------------------------- energy, kinematics
@pytest.mark.parametrize("n", NS)
def test_lattice_energy_phase_independent(n):
    w = tw.solitary_wave(n, P=10.0, m=1.0, amplitude=0.7)
    totals, kes = [], []
    for s in np.linspace(0.0, 1.0, 9):
        ke, pe = w.lattice_energies(s)
        totals.append(ke + pe)
        kes.append(ke)
    assert np.ptp(totals) < 1e-12 * w.energy
    assert abs(totals[0] / w.energy - 1) < 1e-12
    assert np.ptp(kes) > 1e-3 * w.energy  # the discreteness oscillation (paper Fig. 6) is real
    assert abs(kes[0] - kes[-1]) < 1e-12 * w.energy  # period one grain in phase


def test_the_lattice_ke_oscillation_scales_with_the_waves_energy():
    """The KE's peak to peak over a phase period: sampled finer it grows only slightly (the
    extrema are smooth), and since every solitary wave of one n is the same wave rescaled, it is
    the same fraction of the wave's energy at any amplitude."""
    w = tw.solitary_wave(1.5, P=10.0, m=1.0, amplitude=0.7)
    pp = w.lattice_ke_peak_to_peak()
    assert 1e-3 * w.energy < pp < w.energy
    # 64 phases resolve the smooth extrema: 256 change the range by well under 1 %
    assert w.lattice_ke_peak_to_peak(256) == pytest.approx(pp, rel=1e-2)
    assert w.lattice_ke_peak_to_peak(256) >= pp - 1e-15 * w.energy  # a finer sampling includes these phases
    other = tw.solitary_wave(1.5, P=10.0, m=1.0, amplitude=0.35)
    assert other.lattice_ke_peak_to_peak() / other.energy == pytest.approx(pp / w.energy, rel=1e-6)


@pytest.mark.parametrize("n", NS)
def test_virial_ratio(n):
    """int V^2 = (P/m) int R^{n+1}: V^ = (P/mc) e^{ik/2} sinc(k/2) F^ and R^ = (P/mc^2) sinc^2 F^
    give Parseval int V^2 = (P/mc)^2 (mc^2/P) int R F.  Hence KE/PE = (n+1)/2, E = e_n P A^{n+1}."""
    w = tw.solitary_wave(n, P=10.0, m=1.0, amplitude=1.0)
    assert w.kinetic_energy / w.potential_energy == pytest.approx((n + 1) / 2, rel=1e-12)


@pytest.mark.parametrize("n", NS)
def test_kinematics_and_momentum(n):
    """r_j' = v_{j-1} - v_j, i.e. V(xi) - V(xi-1) = c R'(xi); grains move forward; p = m c int R."""
    w = tw.solitary_wave(n, P=10.0, m=2.0, amplitude=0.5)
    ppg = w.points_per_grain
    k = 2 * np.pi * np.fft.rfftfreq(w.xi.size, d=1.0 / ppg)
    dR = np.fft.irfft(1j * k * np.fft.rfft(w.profile), w.xi.size)
    lhs = w.velocity - np.roll(w.velocity, ppg)  # V(xi) - V(xi - 1)
    assert np.max(np.abs(lhs - w.speed * dR)) < 1e-11 * w.speed * w.amplitude
    assert w.velocity.min() > -1e-12 * w.velocity.max()
    assert w.momentum == pytest.approx(w.m * w.speed * np.sum(w.profile) / ppg, rel=1e-12)


def test_lattice_state_phase_moves_wave():
    w = tw.solitary_wave(HERTZ)
    j, r0, v0 = w.lattice_state(0.0)
    _, r1, v1 = w.lattice_state(1.0)
    # a shift by one whole grain is relabelling: r_j(phase 1) = r_{j-1}(phase 0)
    assert np.max(np.abs(r1[1:] - r0[:-1])) < 1e-13
    assert np.max(np.abs(v1[1:] - v0[:-1])) < 1e-13
    assert r0[j == 0][0] == pytest.approx(w.amplitude, rel=1e-13)


# ---------------------------------------------------------------- impact-velocity constants
@pytest.mark.parametrize("n", NS)
def test_C0_prime_definitions(n):
    c0 = tw.C0(n)
    e = (n - 1) / (2 * (n + 1))
    assert tw.C0_prime_eq6(n) == pytest.approx(c0 * ((n + 1) / 2) ** e, rel=1e-15)
    # Eq. (5) with the true soliton energy: pick P, m, v0, find A with E(A) = 1/2 m v0^2 ...
    P, m, v0 = 10.0, 1.0, 1.0
    A = (0.5 * m * v0**2 / (tw.energy_constant(n) * P)) ** (1 / (n + 1))
    w = tw.solitary_wave(n, P, m, A)
    assert w.energy == pytest.approx(0.5 * m * v0**2, rel=1e-12)
    c_pred = tw.C0_prime_if_all_energy(n) * (P / m) ** (1 / (n + 1)) * v0 ** ((n - 1) / (n + 1))
    assert w.speed == pytest.approx(c_pred, rel=1e-12)
    # ... and Eq. (4)'s amplitude (one contact's potential energy) gives Eq. (6)
    A4 = ((n + 1) * 0.5 * m * v0**2 / P) ** (1 / (n + 1))
    c6 = tw.speed_at_amplitude(n, P, m, A4)
    assert c6 == pytest.approx(
        tw.C0_prime_eq6(n) * (P / m) ** (1 / (n + 1)) * v0 ** ((n - 1) / (n + 1)), rel=1e-12
    )
    # the wave carries more energy than one contact at the same amplitude: e_n > 1/(n+1),
    # so the all-energy soliton is lower and slower than Eq. (4)/(6) suggest
    assert tw.energy_constant(n) > 1 / (n + 1)
    assert tw.C0_prime_if_all_energy(n) < tw.C0_prime_eq6(n)


def test_regression_values():
    """Values of this solver (not literature), guarding against silent changes."""
    assert tw.C0(1.5) == pytest.approx(0.905515776419, rel=1e-10)
    assert tw.C0(2.0) == pytest.approx(0.845853642350, rel=1e-10)
    assert tw.C0_prime_if_all_energy(1.5) == pytest.approx(0.841043436583, rel=1e-10)
    assert tw.C0_prime_eq6(1.5) == pytest.approx(0.925948905228, rel=1e-10)
