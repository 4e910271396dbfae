"""Exact solitary travelling wave of the granular chain, by Petviashvili iteration on a periodic
grid: an independent reference for the soliton speed (nothing is integrated in time).

Units: m, P as given; lengths in grain diameters, speeds in grain diameters per time unit;
contact j between grain j-1 and grain j, overlap r_j = u_{j-1} - u_j.  The derivation (the
advance-delay equation, its fixed-point form, the iteration, grain velocities and energy) is in
docs/travelling_wave.md.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from pipeline.analysis import exact_sums as exact

__all__ = [
    "C0",
    "C0_nesterenko",
    "C0_prime_eq6",
    "C0_prime_if_all_energy",
    "C0_strain_continuum",
    "TravellingWave",
    "energy_constant",
    "solitary_wave",
    "solve_at_speed",
    "speed_at_amplitude",
]

DEFAULT_POINTS_PER_GRAIN = 32
_TOL = 2e-15
_FLOOR = 1e-13
_MAXIT = 20000
_N_MIN = 1.1


# ----------------------------------------------------------------------------------------------
# Long-wave (continuum) approximations, for comparison only
# ----------------------------------------------------------------------------------------------
def C0_nesterenko(n: float) -> float:
    """Nesterenko's long-wave value ``C0 = sqrt(2/(n+1))`` (c^2 = (P/m) 2/(n+1) A^{n-1}).

    From the displacement form of the continuum limit, ``m u_tt = -P d_x[ xi^n +
    (n xi^{n-1} xi_xx + (xi^n)_xx)/24 ]`` with ``xi = -u_x``, whose compacton is
    ``xi = A cos^{2/(n-1)}(beta x)``, ``beta^2 = 6 (n-1)^2 / (n (n+1))`` (Hertz: cos^4(sqrt(2/5) x)).
    A is then identified with the contact overlap."""
    return math.sqrt(2.0 / (n + 1.0))


def C0_strain_continuum(n: float) -> float:
    """Long-wave value from the strain form of the lattice, ``C0 = sqrt((n+1)/(2n))``.

    Expanding ``f(R(xi+1)) - 2 f(R) + f(R(xi-1)) ~ (f + f''/12)''`` in (AD) and integrating twice:
    ``(m c^2/P) R = R^n + (R^n)''/12``, solved by ``R = A cos^{2/(n-1)}(beta xi)``,
    ``beta = sqrt(12) (n-1)/(2n)``, ``m c^2 = P A^{n-1} (n+1)/(2n)`` (Hertz: A cos^4(xi/sqrt 3)).
    Both long-wave forms agree to leading order in (n-1); the exact value lies between them."""
    return math.sqrt((n + 1.0) / (2.0 * n))


# ----------------------------------------------------------------------------------------------
# Solver
# ----------------------------------------------------------------------------------------------
def _check_n(n: float) -> float:
    n = float(n)
    if not math.isfinite(n) or n <= 1.0:
        raise ValueError(f"n must be > 1 for a solitary wave (n = 1 is the linear chain); got {n}")
    if n < _N_MIN:
        raise ValueError(f"n < {_N_MIN} is not supported (wave too wide); got {n}")
    return n


def _initial_half_width(n: float) -> int:
    """Half box length (grains): a few compacton half-widths plus the super-exponential tail."""
    core = math.pi * n / (math.sqrt(12.0) * (n - 1.0))  # half support of the strain compacton
    tail = 2.0 * math.log(40.0) / math.log(n)  # grains for R(xi+1) ~ R^n to fall below eps
    half = 2.0 * core + tail + 4.0
    return int(8 * math.ceil(half / 8.0))


def _wavenumbers(N: int, h: float) -> np.ndarray:
    return 2.0 * np.pi * np.fft.rfftfreq(N, d=h)


def _petviashvili(n: float, lam: float, half: int, ppg: int) -> tuple[np.ndarray, int, float]:
    """Solve R = lam * sinc^2(k/2) * f(R) on xi in [-half, half), spacing 1/ppg.

    Arrays are in FFT order: index 0 is xi = 0 (the crest)."""
    L = 2 * half
    N = L * ppg
    h = 1.0 / ppg
    xi = np.fft.ifftshift((np.arange(N) - N // 2) * h)
    k = _wavenumbers(N, h)
    mult = lam * np.sinc(k / (2.0 * np.pi)) ** 2  # np.sinc(x) = sin(pi x)/(pi x)
    # start from the strain-continuum compacton, amplitude from its speed relation
    beta = math.sqrt(12.0) * (n - 1.0) / (2.0 * n)
    amp0 = (lam * (n + 1.0) / (2.0 * n)) ** (-1.0 / (n - 1.0))
    arg = np.clip(beta * xi, -np.pi / 2, np.pi / 2)
    R = amp0 * np.cos(arg) ** (2.0 / (n - 1.0))
    gamma = n / (n - 1.0)
    err = np.inf
    best, it_best = np.inf, 0
    for it in range(1, _MAXIT + 1):
        F = np.maximum(R, 0.0) ** n
        MF = np.fft.irfft(mult * np.fft.rfft(F).real, N)  # .real: even symmetry about xi = 0
        S = exact.dot(R, R) / exact.dot(R, MF)  # exactly rounded: the same on every CPU
        Rn = S**gamma * MF
        err = float(np.max(np.abs(Rn - R)) / np.max(np.abs(Rn)))
        R = Rn
        if err < best:
            best, it_best = err, it
        # stop at the round-off floor: tiny change, or no progress for 25 steps below _FLOOR
        if err < _TOL or (best < _FLOOR and it - it_best > 25):
            break
    else:
        raise RuntimeError(f"Petviashvili iteration did not converge for n={n} (last change {err:.2e})")
    return R, it, err


@functools.lru_cache(maxsize=64)
def _solve_cached(n: float, lam: float, ppg: int, half: int | None) -> tuple:
    """Pure helper: solved profile for R = lam M f(R), as read-only arrays in ascending xi.

    The box is widened until the tails at its edges are below 1e-14 of the crest."""
    n = _check_n(n)
    if half is None:
        half = _initial_half_width(n)
        auto = True
    else:
        auto = False
    for _ in range(6):
        R, it, err = _petviashvili(n, lam, half, ppg)
        R = np.fft.fftshift(R)  # ascending xi
        xi = (np.arange(R.size) - R.size // 2) / ppg
        A = R[R.size // 2]
        edge = np.abs(xi) > 0.75 * half
        tail = float(np.max(np.abs(R[edge])) / A)
        if tail < 1e-14 or not auto:
            break
        half *= 2
    else:
        raise RuntimeError(f"solitary wave for n={n} does not fit a box of half-width {half}")
    R.setflags(write=False)
    xi.setflags(write=False)
    return xi, R, it, err, tail


def _fixed_point_residual(n: float, lam: float, R: np.ndarray, ppg: int) -> float:
    """max |R - lam M f(R)| / max R on the grid (ascending-xi arrays)."""
    N = R.size
    k = _wavenumbers(N, 1.0 / ppg)
    mult = lam * np.sinc(k / (2.0 * np.pi)) ** 2
    F = np.maximum(R, 0.0) ** n
    return float(np.max(np.abs(R - np.fft.irfft(mult * np.fft.rfft(F), N))) / np.max(R))


def _shift(g: np.ndarray, s: float, ppg: int) -> np.ndarray:
    """Samples of g(xi - s) on the same periodic grid (band-limited interpolation)."""
    N = g.size
    k = _wavenumbers(N, 1.0 / ppg)
    return np.fft.irfft(np.fft.rfft(g) * np.exp(-1j * k * s), N)


@dataclass(frozen=True, eq=False)
class TravellingWave:
    """One exact solitary wave ``r_j(t) = R(j - c t)``, ``v_j(t) = V(j - c t)``.

    ``xi`` (ascending, spacing ``1/points_per_grain``, crest at xi = 0), ``profile`` = R(xi)
    (overlap, grain diameters), ``velocity`` = V(xi) (grain velocity), ``speed`` = c,
    ``amplitude`` = max R, ``residual`` = max|R - P/(m c^2) sinc^2(k/2) f(R)^| / A (the fixed
    point equation (FP)), ``energy`` = total (kinetic + potential) energy of the wave on the
    lattice, ``kinetic_energy`` / ``potential_energy`` = their averages over the phase.
    """

    n: float
    P: float
    m: float
    amplitude: float
    speed: float
    xi: np.ndarray
    profile: np.ndarray
    velocity: np.ndarray
    residual: float
    energy: float
    kinetic_energy: float
    potential_energy: float
    points_per_grain: int
    iterations: int

    @property
    def C0(self) -> float:
        """c / ((P/m)^{1/2} A^{(n-1)/2}) for this wave."""
        return self.speed / (math.sqrt(self.P / self.m) * self.amplitude ** ((self.n - 1.0) / 2.0))

    @property
    def momentum(self) -> float:
        """Total momentum ``sum_j m v_j`` (phase independent; = m c int R)."""
        return self.m * exact.total(self.velocity) / self.points_per_grain

    def lattice_state(self, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(j, r_j, v_j) at time t = phase / c: integers j in the box, overlap of contact j,
        velocity of grain j.  ``phase = 0`` puts the crest on contact 0."""
        ppg = self.points_per_grain
        Rs = _shift(self.profile, phase, ppg)
        Vs = _shift(self.velocity, phase, ppg)
        N = self.profile.size
        idx = np.arange(N // 2 % ppg, N, ppg)  # grid points with integer xi
        j = np.rint(self.xi[idx]).astype(int)
        return j, Rs[idx], Vs[idx]

    def lattice_energies(self, phase: float = 0.0) -> tuple[float, float]:
        """(kinetic, potential) energy of the lattice at phase ``c t``; their sum is constant."""
        _, r, v = self.lattice_state(phase)
        ke = 0.5 * self.m * exact.dot(v, v)
        pe = self.P / (self.n + 1.0) * exact.total(np.maximum(r, 0.0) ** (self.n + 1.0))
        return ke, pe

    def lattice_ke_peak_to_peak(self, phases: int = 64) -> float:
        """Peak-to-peak oscillation of the lattice kinetic energy over one phase period (a grain
        passed), sampled at ``phases`` equally spaced phases (energy units)."""
        ke = [self.lattice_energies(p)[0] for p in np.linspace(0.0, 1.0, phases, endpoint=False)]
        return float(max(ke) - min(ke))

    def lattice_residual(self) -> float:
        """Residual of the advance-delay equation (AD) itself on the grid, relative to P A^n:
        ``max |m c^2 R'' - P (f(R(xi+1)) - 2 f(R) + f(R(xi-1)))| / (P A^n)``, with R'' spectral
        and the unit shifts exact (a whole number of grid points).  Limited by round-off in R''
        (~ k_max^2 eps ~ 1e-12 at 32 points per grain)."""
        ppg = self.points_per_grain
        R = self.profile
        N = R.size
        k = _wavenumbers(N, 1.0 / ppg)
        R2 = np.fft.irfft(-(k**2) * np.fft.rfft(R), N)
        F = np.maximum(R, 0.0) ** self.n
        lap = np.roll(F, -ppg) - 2.0 * F + np.roll(F, ppg)
        res = self.m * self.speed**2 * R2 - self.P * lap
        return float(np.max(np.abs(res)) / (self.P * self.amplitude**self.n))


def _build(
    n: float, P: float, m: float, c: float, xi: np.ndarray, R: np.ndarray, ppg: int, iterations: int
) -> TravellingWave:
    N = R.size
    k = _wavenumbers(N, 1.0 / ppg)
    F = np.maximum(R, 0.0) ** n
    # V(xi) = P/(m c) int_xi^{xi+1} f(R): multiplier e^{ik/2} sinc(k/2)
    V = np.fft.irfft((P / (m * c)) * np.exp(0.5j * k) * np.sinc(k / (2.0 * np.pi)) * np.fft.rfft(F), N)
    h = 1.0 / ppg
    ke = 0.5 * m * exact.dot(V, V) * h
    pe = P / (n + 1.0) * exact.dot(F, np.maximum(R, 0.0)) * h
    A = float(np.max(R))
    lam = P / (m * c * c)
    res = _fixed_point_residual(n, lam, R, ppg)
    V.setflags(write=False)
    return TravellingWave(
        n=n,
        P=float(P),
        m=float(m),
        amplitude=A,
        speed=float(c),
        xi=xi,
        profile=R,
        velocity=V,
        residual=res,
        energy=ke + pe,
        kinetic_energy=ke,
        potential_energy=pe,
        points_per_grain=ppg,
        iterations=iterations,
    )


def _check_pos(**kw: float) -> None:
    for name, val in kw.items():
        if not (math.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be positive and finite; got {val}")


def solve_at_speed(
    n: float,
    c: float,
    P: float = 10.0,
    m: float = 1.0,
    *,
    points_per_grain: int = DEFAULT_POINTS_PER_GRAIN,
    half_width: int | None = None,
) -> TravellingWave:
    """Solve (FP) directly at the given speed and material constants (no rescaling); the
    amplitude comes out of the solution.  ``half_width`` (grains) fixes the box, else automatic."""
    n = _check_n(n)
    _check_pos(c=c, P=P, m=m)
    lam = P / (m * c * c)
    xi, R, it, _, _ = _solve_cached(n, float(lam), int(points_per_grain), half_width)
    return _build(n, P, m, c, xi, R, int(points_per_grain), it)


@functools.lru_cache(maxsize=64)
def _base_wave(n: float, ppg: int = DEFAULT_POINTS_PER_GRAIN) -> TravellingWave:
    """The wave with P = m = c = 1, from which all others follow by scaling."""
    return solve_at_speed(n, 1.0, 1.0, 1.0, points_per_grain=ppg)


def C0(n: float) -> float:
    """The constant of Eq. (3): ``c = C0(n) (P/m)^{1/2} A^{(n-1)/2}``, from the exact wave."""
    n = _check_n(n)
    return _base_wave(n).C0


def speed_at_amplitude(n: float, P: float = 10.0, m: float = 1.0, amplitude: float = 1.0) -> float:
    """Speed of the solitary wave of peak overlap ``amplitude`` (scaling law from one solved wave)."""
    n = _check_n(n)
    _check_pos(P=P, m=m, amplitude=amplitude)
    return C0(n) * math.sqrt(P / m) * amplitude ** ((n - 1.0) / 2.0)


def energy_constant(n: float) -> float:
    """``e_n`` in ``E = e_n P A^{n+1}`` (total energy of the wave of amplitude A)."""
    w = _base_wave(_check_n(n))
    return w.energy / (w.P * w.amplitude ** (n + 1.0))


def solitary_wave(
    n: float,
    P: float = 10.0,
    m: float = 1.0,
    amplitude: float = 1.0,
    *,
    points_per_grain: int = DEFAULT_POINTS_PER_GRAIN,
) -> TravellingWave:
    """The solitary wave of peak overlap ``amplitude``, by scaling the cached P = m = c = 1 wave:
    ``R -> s R`` with ``s = amplitude / A_1`` and ``c = C0 (P/m)^{1/2} amplitude^{(n-1)/2}``.
    (Use :func:`solve_at_speed` for an unscaled, direct solve.)"""
    n = _check_n(n)
    _check_pos(P=P, m=m, amplitude=amplitude)
    base = _base_wave(n, int(points_per_grain))
    s = amplitude / base.amplitude
    R = base.profile * s
    R.setflags(write=False)
    c = base.C0 * math.sqrt(P / m) * amplitude ** ((n - 1.0) / 2.0)
    return _build(n, P, m, c, base.xi, R, base.points_per_grain, base.iterations)


def C0_prime_if_all_energy(n: float) -> float:
    """C0' of Eq. (5) for one soliton carrying all of the striker's energy 1/2 m v0^2:
    ``C0 (2 e_n)^{-(n-1)/(2(n+1))}`` with ``E = e_n P A^{n+1}`` the wave's true energy."""
    n = _check_n(n)
    return C0(n) * (2.0 * energy_constant(n)) ** (-(n - 1.0) / (2.0 * (n + 1.0)))


def C0_prime_eq6(n: float) -> float:
    """The paper's Eq. (6), ``C0 ((n+1)/2)^{(n-1)/(2(n+1))}``: amplitude from Eq. (4), i.e. the
    striker's energy put into the potential energy of a single contact."""
    n = _check_n(n)
    return C0(n) * ((n + 1.0) / 2.0) ** ((n - 1.0) / (2.0 * (n + 1.0)))
