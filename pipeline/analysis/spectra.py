"""Energy oscillations and beats (paper Sec. III C): spectra of the kinetic energy.

A solitary wave of speed c on the lattice makes every lattice sum, the kinetic energy among
them, periodic with f = c / lambda, lambda = 1 grain diameter; two solitons beat at f1 - f2.
Time in the paper's unit, frequencies in cycles per time unit, grains 0..N-1 from the struck
end.  The estimators (spectrum, spectral lines with uncertainties, the Hilbert-envelope beat,
the steady window, one KE cycle and its velocity profiles) are described in docs/spectra.md and
each in its own docstring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis import exact_sums as exact
from pipeline.analysis.fits import fit_speed
from pipeline.analysis.solitons import Track
from pipeline.store import members
from pipeline.store.variables import SHARED

PAD = 16
"""Zero padding: the FFT length is ``PAD`` times the (power-of-two rounded) series length."""
DETREND_DEGREE = 2
"""Degree of the polynomial trend removed before the spectrum and fitted with the sinusoids."""
STEADY_TOL = 1e-4
"""A soliton is steady from the first contact after which its peak compression stays within this
relative distance of its value at the end of the window."""
MIN_START_CONTACT = 10
"""The steady window never starts before the last soliton passes this contact (boundary
transient: the paper says 5-6 grains for one soliton)."""
END_MARGIN = 10
"""The steady window ends when the leading soliton reaches contact N - 1 - END_MARGIN."""
MIN_LINE_RATIO = 0.05
"""A periodogram maximum weaker than this fraction of the strongest one in the band is not a line
(the first side lobe of the Hann window is 0.027 of its main lobe)."""
HARMONICS = 3
"""Harmonics fitted with each line: the KE of a steady soliton, and the envelope of two beating
tones, are periodic but not sinusoidal."""
ENVELOPE_TRIM = 0.05
"""Fraction of the window cut from each end of the Hilbert envelope (end effects of the FFT)."""


# --------------------------------------------------------------------------------------------
# Signal processing (no physics): uniformly sampled series y(t)
# --------------------------------------------------------------------------------------------


def _check_series(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 16:
        raise ValueError(f"need two 1-D arrays of equal length >= 16; got {t.shape} and {y.shape}")
    if not (np.isfinite(t).all() and np.isfinite(y).all()):
        raise ValueError("series contains NaN or inf")
    dt = float(np.median(np.diff(t)))
    if dt <= 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise ValueError("series must be uniformly sampled in increasing time")
    return t, y, dt


def _lsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least-squares solution of A x = b (A tall, full rank, a few tens of columns):
    :func:`pipeline.analysis.exact_sums.least_squares`, whose sums are exactly rounded and so the
    same on every CPU (a BLAS's QR or its threaded products are neither; an OpenBLAS QR of a
    6000 x 17 matrix was also measured 20-50 times slower on a loaded 2-core machine)."""
    return exact.least_squares(A, b)


def _modulus(z: np.ndarray) -> np.ndarray:
    """|z| as sqrt(re^2 + im^2): correctly rounded IEEE operations only, so the same on every CPU
    (numpy's ``abs`` of a complex array takes a SIMD path chosen by the CPU, whose last bits
    differ).  The values here are far from overflow and underflow."""
    return np.sqrt(z.real * z.real + z.imag * z.imag)


def _scaled_time(t: np.ndarray) -> np.ndarray:
    """Time mapped onto [-1, 1] (for a well-conditioned polynomial trend)."""
    half = 0.5 * (t[-1] - t[0])
    return (t - 0.5 * (t[0] + t[-1])) / half


def detrend(t: np.ndarray, y: np.ndarray, degree: int = DETREND_DEGREE) -> np.ndarray:
    """``y`` minus its least-squares polynomial of ``degree`` in time (same units as ``y``)."""
    s = _scaled_time(np.asarray(t, dtype=float))
    V = np.polynomial.legendre.legvander(s, degree)
    coef = _lsq(V, y)
    return y - exact.times(V, coef)


def spectrum(
    t: np.ndarray, y: np.ndarray, pad: int = PAD, degree: int = DETREND_DEGREE
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of ``y(t)``: polynomial trend of ``degree`` removed, Hann window,
    zero-padded to ``pad`` x (next power of two of) the length.  Returns (frequency in cycles per
    time unit, amplitude in units of ``y``), normalised so that ``a cos(2 pi f t + phi)`` gives a
    peak of height ``a`` at ``f`` (for f well inside the band, T f >> 1).  Bin spacing
    ``1 / (n_fft dt)``; the Rayleigh resolution of the window is ``1 / T``."""
    t, y, dt = _check_series(t, y)
    x = detrend(t, y, degree)
    w = np.hanning(x.size)
    nfft = pad * (1 << int(np.ceil(np.log2(x.size))))
    amp = 2.0 * _modulus(np.fft.rfft(x * w, nfft)) / exact.total(w)
    return np.fft.rfftfreq(nfft, dt), amp


def _interpolated_peak(freq: np.ndarray, amp: np.ndarray, k: int) -> tuple[float, float]:
    """Frequency and height of the peak at bin ``k`` by a parabola through the logarithms of
    bins k-1, k, k+1 (exact for a Gaussian peak; for a padded Hann line the bias is far below
    the bin spacing)."""
    if k <= 0 or k >= amp.size - 1:
        return float(freq[k]), float(amp[k])
    la, lb, lc = np.log(np.maximum(amp[k - 1 : k + 2], 1e-300))
    den = la - 2.0 * lb + lc
    d = 0.0 if den >= 0 else 0.5 * (la - lc) / den
    d = float(np.clip(d, -0.5, 0.5))
    return float(freq[k] + d * (freq[1] - freq[0])), float(np.exp(lb - 0.25 * (la - lc) * d))


def periodogram_peaks(
    freq: np.ndarray,
    amp: np.ndarray,
    count: int,
    band: tuple[float, float],
    min_separation: float,
    min_ratio: float = MIN_LINE_RATIO,
) -> list[tuple[float, float]]:
    """The ``count`` highest local maxima of ``amp`` with frequency in ``band``, at least
    ``min_separation`` apart and at least ``min_ratio`` times the highest one (so that side
    lobes of the Hann window, -31 dB, are not taken for lines), strongest first, each refined by
    :func:`_interpolated_peak`.  Returns [(frequency, height)]; fewer when the band holds fewer
    such maxima."""
    inside = (freq >= band[0]) & (freq <= band[1])
    k = np.nonzero(inside[1:-1] & (amp[1:-1] >= amp[:-2]) & (amp[1:-1] > amp[2:]))[0] + 1
    chosen: list[tuple[float, float]] = []
    for i in k[np.argsort(-amp[k])]:
        f, h = _interpolated_peak(freq, amp, int(i))
        if chosen and h < min_ratio * chosen[0][1]:
            break
        if all(abs(f - g) >= min_separation for g, _ in chosen):
            chosen.append((f, h))
        if len(chosen) == count:
            break
    return chosen


@dataclass(frozen=True)
class ToneFit:
    """Least-squares fit of ``y = poly(t) + sum_k A_k cos(2 pi f_k (t - t_mid) + phi_k)``.

    ``frequency``/``frequency_se`` (cycles per time unit; formal standard error, residuals taken
    as white noise), ``amplitude`` (units of y), ``rms_residual`` (units of y)."""

    frequency: np.ndarray
    frequency_se: np.ndarray
    amplitude: np.ndarray
    rms_residual: float


def _design(t: np.ndarray, f: np.ndarray, degree: int, harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """Columns: Legendre trend of ``degree``, then for each tone k and harmonic h = 1..harmonics
    cos and sin of 2 pi h f_k tau (tau = t - t_mid)."""
    tau = t - 0.5 * (t[0] + t[-1])
    cols = [np.polynomial.legendre.legvander(_scaled_time(t), degree)]
    for fk in f:
        for h in range(1, harmonics + 1):
            cols.append(np.column_stack([np.cos(2 * np.pi * h * fk * tau), np.sin(2 * np.pi * h * fk * tau)]))
    return np.hstack(cols), tau


def _jacobian(
    t: np.ndarray, f: np.ndarray, beta: np.ndarray, degree: int, harmonics: int
) -> tuple[np.ndarray, np.ndarray]:
    """(design matrix X, full Jacobian [X, d model / d f_k]) of the tone model at (beta, f)."""
    X, tau = _design(t, f, degree, harmonics)
    ab = beta[degree + 1 :].reshape(f.size, harmonics, 2)
    dcols = []
    for k, fk in enumerate(f):
        d = np.zeros_like(tau)
        for h in range(1, harmonics + 1):
            ph = 2 * np.pi * h * fk * tau
            a, b = ab[k, h - 1]
            d += 2 * np.pi * h * tau * (-a * np.sin(ph) + b * np.cos(ph))
        dcols.append(d)
    return X, np.column_stack([X, *dcols])


def fit_tones(
    t: np.ndarray,
    y: np.ndarray,
    f_init: list[float] | np.ndarray,
    degree: int = DETREND_DEGREE,
    harmonics: int = 1,
) -> ToneFit:
    """Nonlinear least-squares fit of len(f_init) periodic tones plus a polynomial trend of
    ``degree``: tone k is ``sum_{h=1..harmonics} A_kh cos(2 pi h f_k tau + phi_kh)`` (``harmonics =
    1``: a sinusoid; more: a periodic signal of fundamental f_k, as the KE of a steady soliton is),
    tau = t - t_mid.  Gauss-Newton with step halving from the linear solution at ``f_init`` (which
    must come from a periodogram peak: within a fraction of 1/T of the true line); a frequency
    is not allowed to move by more than 1/T.  Standard errors from the full Jacobian at the
    optimum, scaled by the residual variance (white-noise assumption).  ``amplitude`` is that of
    the fundamental."""
    t, y, _ = _check_series(t, y)
    f0 = np.asarray(f_init, dtype=float)
    f = f0.copy()
    T = t[-1] - t[0]
    X, _ = _design(t, f, degree, harmonics)
    beta = _lsq(X, y)
    rss = exact.dot(r := y - exact.times(X, beta), r)
    p = X.shape[1]
    for _ in range(50):
        X, J = _jacobian(t, f, beta, degree, harmonics)
        step = _lsq(J, y - exact.times(X, beta))
        lam = 1.0
        while lam > 1e-6:
            f_new = np.clip(f + lam * step[p:], f0 - 1.0 / T, f0 + 1.0 / T)
            Xn, _ = _design(t, f_new, degree, harmonics)
            b_new = _lsq(Xn, y)  # variable projection of the linear part
            rss_new = exact.dot(r := y - exact.times(Xn, b_new), r)
            if rss_new <= rss:
                break
            lam *= 0.5
        else:
            break
        moved = np.max(np.abs(f_new - f)) * T
        f, beta, rss = f_new, b_new, rss_new
        if moved < 1e-12:
            break
    X, J = _jacobian(t, f, beta, degree, harmonics)
    dof = max(t.size - J.shape[1], 1)
    var = rss / dof * exact.inverse_diagonal(exact.gram(J))
    se = np.sqrt(np.maximum(var[p:], 0.0))
    ab = beta[degree + 1 :].reshape(f.size, harmonics, 2)
    return ToneFit(f, se, np.hypot(ab[:, 0, 0], ab[:, 0, 1]), float(np.sqrt(rss / t.size)))


@dataclass(frozen=True)
class Line:
    """One measured spectral line (cycles per time unit unless said otherwise).

    ``frequency``: the least-squares frequency; ``uncertainty``: sqrt(se^2 + split^2), with ``se``
    the formal fit error and ``split`` half the difference of the fits on the two halves of the
    window (catches drifts and unmodelled lines); ``resolution``: 1/T, the Rayleigh resolution of
    the window; ``periodogram_frequency``: the interpolated periodogram peak it started from;
    ``amplitude``: fitted amplitude (units of the series)."""

    frequency: float
    uncertainty: float
    se: float
    split: float
    resolution: float
    periodogram_frequency: float
    amplitude: float


def measure_lines(
    t: np.ndarray,
    y: np.ndarray,
    count: int,
    band: tuple[float, float],
    degree: int = DETREND_DEGREE,
    pad: int = PAD,
    harmonics: int = 1,
) -> list[Line]:
    """The ``count`` strongest lines of ``y(t)`` in ``band`` (cycles per time unit).

    1. :func:`spectrum` (trend of ``degree`` removed, Hann, zero padding ``pad``); the ``count``
       highest local maxima in ``band`` at least 1/T apart and at least ``MIN_LINE_RATIO`` of
       the highest (:func:`periodogram_peaks`), log-parabolic interpolation;
    2. :func:`fit_tones` from those frequencies on the whole window -> frequency and ``se``;
    3. the same fit on each half of the window (started from step 2) -> ``split``.
    Lines are returned in decreasing frequency.  Raises ValueError when fewer than ``count``
    separated maxima lie in the band."""
    t, y, _ = _check_series(t, y)
    T = t[-1] - t[0]
    freq, amp = spectrum(t, y, pad, degree)
    peaks = periodogram_peaks(freq, amp, count, band, 1.0 / T)
    if len(peaks) < count:
        raise ValueError(
            f"found {len(peaks)} spectral line(s) in {band}, wanted {count} "
            f"(window T = {T:.4g}, resolution {1 / T:.3g})"
        )
    f_start = np.array(sorted((f for f, _ in peaks), reverse=True))
    full = fit_tones(t, y, f_start, degree, harmonics)
    mid = t.size // 2
    halves = [
        fit_tones(t[:mid], y[:mid], full.frequency, degree, harmonics).frequency,
        fit_tones(t[mid:], y[mid:], full.frequency, degree, harmonics).frequency,
    ]
    split = 0.5 * np.abs(halves[0] - halves[1])
    order = np.argsort(-full.frequency)
    return [
        Line(
            float(full.frequency[i]),
            float(np.hypot(full.frequency_se[i], split[i])),
            float(full.frequency_se[i]),
            float(split[i]),
            float(1.0 / T),
            float(f_start[i]),
            float(full.amplitude[i]),
        )
        for i in order
    ]


def envelope(
    t: np.ndarray,
    y: np.ndarray,
    band: tuple[float, float],
    degree: int = DETREND_DEGREE,
    trim: float = ENVELOPE_TRIM,
) -> tuple[np.ndarray, np.ndarray]:
    """Hilbert envelope of ``y`` band-passed to ``band``: trend of ``degree`` removed, the
    analytic signal built in one FFT (positive frequencies inside ``band`` doubled, all else
    zeroed), its modulus taken.  ``trim`` x T is cut from each end (the FFT treats the window as
    periodic).  Returns (time, envelope in units of y)."""
    t, y, dt = _check_series(t, y)
    x = detrend(t, y, degree)
    nfft = 2 * x.size
    X = np.fft.fft(x, nfft)
    f = np.fft.fftfreq(nfft, dt)
    X = np.where((f >= band[0]) & (f <= band[1]), 2.0 * X, 0.0)
    z = np.fft.ifft(X)[: x.size]
    cut = round(trim * x.size)
    keep = slice(cut, x.size - cut)
    return t[keep], _modulus(z[keep])


def beat_frequency(
    t: np.ndarray,
    y: np.ndarray,
    carrier_band: tuple[float, float],
    degree: int = DETREND_DEGREE,
    harmonics: int = HARMONICS,
) -> tuple[Line, np.ndarray, np.ndarray]:
    """Beat frequency of ``y(t)``: the strongest line of the Hilbert :func:`envelope` of ``y``
    band-passed to ``carrier_band``, searched in [1.5/T_env, band width] (T_env the trimmed
    window; a beat slower than that is not measurable in the window), measured by
    :func:`measure_lines` with a linear trend and ``harmonics`` harmonics (the envelope is
    periodic, not sinusoidal, when the two amplitudes are close).  For ``a1 cos 2 pi f1 t + a2 cos 2 pi f2 t`` the
    envelope is periodic with period 1/|f1 - f2|, so this is |f1 - f2| without using the two
    lines.  Returns (line, envelope time, envelope)."""
    te, env = envelope(t, y, carrier_band, degree)
    T_env = te[-1] - te[0]
    width = carrier_band[1] - carrier_band[0]
    line = measure_lines(te, env, 1, (1.5 / T_env, width), degree=1, harmonics=harmonics)[0]
    return line, te, env


# --------------------------------------------------------------------------------------------
# Solitons from the recorded compression peaks
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Window:
    """The steady part of a run: ``start``/``end`` (time units), ``start_contact`` (where the
    last soliton to settle was at ``start``), ``end_contact`` (where the leading one is at
    ``end``)."""

    start: float
    end: float
    start_contact: int
    end_contact: int


def steady_window(tracks: list[Track], grains: int, tol: float = STEADY_TOL) -> Window:
    """See the module docstring: ``tracks`` are the primary solitons in generation order
    (:func:`pipeline.analysis.solitons.primary_tracks`).  The window ends when soliton 1 reaches contact
    ``grains - 1 - END_MARGIN``; soliton i is steady from the first contact j >= MIN_START_CONTACT
    after which its peak compression stays within ``tol`` (relative) of its value at the last
    contact it reaches before the end; the window starts when the last soliton to settle passes
    its steady contact."""
    end_contact = grains - 1 - END_MARGIN
    t_end = tracks[0].time_at(end_contact)
    if not np.isfinite(t_end):
        raise ValueError(f"the leading soliton was not tracked to contact {end_contact}; run longer")
    start, start_contact = -np.inf, MIN_START_CONTACT
    for i, tr in enumerate(tracks):
        reached = np.nonzero(
            (tr.time <= t_end) & (tr.contact <= end_contact) & (tr.contact >= MIN_START_CONTACT)
        )[0]
        if reached.size < 3:
            raise ValueError(f"soliton {i + 1} barely tracked before t = {t_end:.4g}")
        amp = tr.amplitude[reached]
        off = np.abs(amp - amp[-1]) > tol * amp[-1]
        settled = np.nonzero(off)[0][-1] + 1 if off.any() else 0
        if reached.size - settled < 3:
            raise ValueError(f"soliton {i + 1} is not steady before t = {t_end:.4g}; run a longer chain")
        t_i = float(tr.time[reached[settled]])
        if t_i > start:
            start, start_contact = t_i, int(tr.contact[reached[settled]])
    return Window(start, t_end, start_contact, end_contact)


def in_window(t: np.ndarray, window: Window) -> np.ndarray:
    """Mask of the times ``t`` (time units) inside the window, ends included (for a track's
    arrivals: ``in_window(track.time, window)``)."""
    return (t >= window.start) & (t <= window.end)


def speeds_in_window(tracks: list[Track], window: Window) -> list[tuple[float, float]]:
    """(speed, standard error) of each soliton (grain diameters per time unit): the
    least-squares line of arrival time against contact over its arrivals inside the window
    (:func:`pipeline.analysis.fits.fit_speed`)."""
    out = []
    for i, tr in enumerate(tracks):
        m = in_window(tr.time, window)
        if m.sum() < 3:
            raise ValueError(f"soliton {i + 1}: fewer than 3 arrivals in the steady window")
        out.append(fit_speed(tr.contact[m], tr.time[m]))
    return out


# --------------------------------------------------------------------------------------------
# Extrema of the kinetic energy and the velocity profiles at them (Fig. 6)
# --------------------------------------------------------------------------------------------


def refined_extremum(t: np.ndarray, y: np.ndarray, k: int, half: int) -> tuple[float, float]:
    """Time and value of the extremum near sample ``k``: vertex of the least-squares parabola
    through samples k-half .. k+half."""
    s = slice(max(k - half, 0), min(k + half + 1, t.size))
    tt = t[s] - t[k]
    c0, c1, c2 = _lsq(np.column_stack([np.ones_like(tt), tt, tt * tt]), y[s])
    dtau = -c1 / (2.0 * c2)
    if abs(dtau) > (tt[-1] - tt[0]) / 2:
        dtau = 0.0
    return float(t[k] + dtau), float(c0 + c1 * dtau + c2 * dtau * dtau)


def cycle_extrema(
    t: np.ndarray, ke: np.ndarray, lo: float, hi: float, period: float
) -> tuple[np.ndarray, np.ndarray]:
    """One steady cycle of the kinetic energy inside [lo, hi]: b = the minimum nearest the middle
    of [lo, hi], a = the maximum before it, c = the maximum after it.  Extrema are refined by
    :func:`refined_extremum` over +-period/8.  Returns (times (3,), values (3,)) for a, b, c."""
    dt = float(t[1] - t[0])
    half = max(2, round(period / 8 / dt))
    inside = np.nonzero((t >= lo) & (t <= hi))[0]
    i = inside[1:-1]
    mins = i[(ke[i] < ke[i - 1]) & (ke[i] <= ke[i + 1])]
    maxs = i[(ke[i] > ke[i - 1]) & (ke[i] >= ke[i + 1])]
    if mins.size == 0:
        raise ValueError(f"no kinetic-energy minimum in [{lo}, {hi}]")
    kb = mins[np.argmin(np.abs(t[mins] - 0.5 * (lo + hi)))]
    before, after = maxs[maxs < kb], maxs[maxs > kb]
    if before.size == 0 or after.size == 0:
        raise ValueError(
            f"[{lo}, {hi}] does not hold a full cycle max-min-max around t = {t[kb]:.4g}; "
            "widen the velocity field window"
        )
    pts = [refined_extremum(t, ke, int(k), half) for k in (before[-1], kb, after[0])]
    return np.array([p[0] for p in pts]), np.array([p[1] for p in pts])


def profiles_at(field_time: np.ndarray, velocity: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Grain velocities at ``times`` by a cubic spline in time through the sampled field
    ``velocity`` (field_time, grain).  Returns (len(times), grains)."""
    if times.min() < field_time[0] or times.max() > field_time[-1]:
        raise ValueError("profile times outside the recorded velocity field")
    # here: scipy.interpolate takes ~0.4 s to import, paid by whatever imports this module
    # (the parent of `figure --jobs N` imports every figure module before it forks)
    from scipy.interpolate import CubicSpline

    return CubicSpline(field_time, velocity, axis=0)(times)


# --------------------------------------------------------------------------------------------
# Reading a raw run
# --------------------------------------------------------------------------------------------

FREQUENCY_UNITS = SHARED["frequency"].units
SPEED_UNITS = "grain diameters per time unit"
ENERGY_UNITS = "energy units (m = 1, diameter = 1)"
"""The units of the quantities above, as the derived datasets spell them."""


def energy_series(raw: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """(time, kinetic energy) of one run, the samples where the kinetic energy is finite (a
    combined sweep pads shorter runs with NaN)."""
    t = raw["energy_time"].values
    ke = raw["kinetic_energy"].values
    ok = np.isfinite(ke)
    return t[ok], ke[ok]


def chain_grains(raw: xr.Dataset) -> int:
    """Grains of the chain of a group's raw dataset (``pipeline.store.members``), from its
    first run's scene (a sweep that changes the chain is not supported)."""
    return int(members.scene(raw)["chain"]["grains"])
