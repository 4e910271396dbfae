"""Energy oscillations and beats (paper Sec. III C, Figs. 6 and 7): spectra of the kinetic energy.

Physics
-------
A solitary wave travelling at speed ``c`` (grain diameters per time unit) along the discrete
chain is invariant under "shift by one grain and wait 1/c", so every lattice sum over it -- the
kinetic energy KE(t) in particular -- is periodic with frequency ``f = c / lambda``, lambda = 1
grain diameter (the paper's ``c = f lambda``).  Two solitons of speeds c1 > c2, once apart, add
two such oscillations of nearby frequencies f1 = c1/lambda, f2 = c2/lambda: the KE beats at
f1 - f2.

Units and conventions are those of :mod:`pipeline.scenes.model`: m = 1, P = 10, grain diameter 1; time in
the paper's unit; frequencies in cycles per time unit; grains 0..N-1 from the struck end; contact
j between grain j-1 and grain j (contact 0 = impact point).  "Soliton 1" is the first generated
(leading, fastest) one, "soliton 2" the second.  The kinetic energy is the one the engine records:
chain and strikers together (after the impact the strikers' share is constant, so it changes
only the mean, not the oscillation).

Estimators (each defined in its docstring, tested in ``tests/test_spectra.py``)
-------------------------------------------------------------------------------
* :func:`spectrum` -- amplitude spectrum of a detrended, Hann-windowed, zero-padded series;
* :func:`measure_lines` -- the ``count`` strongest spectral lines in a band: periodogram peaks
  (log-parabolic interpolation), polished by a nonlinear least-squares fit (:func:`fit_tones`) of
  ``count`` periodic tones (fundamental + ``HARMONICS - 1`` harmonics each) plus a polynomial
  trend; uncertainty = sqrt(formal fit error^2 + (half the difference between the two
  half-windows)^2), reported next to the Rayleigh resolution 1/T;
* :func:`beat_frequency` -- the beat frequency as the fundamental of the Hilbert envelope of the
  band-passed series, measured with :func:`measure_lines` (independent of the line estimates);
* :func:`pipeline.analysis.solitons.primary_tracks` -- the solitons are those of Figs. 1-5: the primary tracks of
  :mod:`pipeline.analysis.solitons` (``link_tracks``, ``primary_solitons``: the strikers' count of
  strongest tracks, in generation order), from the recorded compression peaks;
* :func:`speeds_in_window` -- each soliton's speed from the least-squares line of its arrival
  times against contact inside the steady window (:func:`pipeline.analysis.solitons.fit_speed`);
* :func:`steady_window` -- the steady part of the run: from the time every soliton has settled
  (its peak compression stays within ``STEADY_TOL`` of its final value) to the time the leading
  soliton reaches contact N-1-``END_MARGIN`` (before the far end is felt).

Analyses: ``ANALYSES = {"fig6": analyse_fig6, "fig7": analyse_fig7}``.

Derived variables (each with ``units`` and ``long_name``)
---------------------------------------------------------
fig6 (scalars unless a dim is given): ``kinetic_energy`` (time), ``ke_spectrum`` (frequency),
``ke_frequency`` f, ``ke_frequency_uncertainty``, ``ke_frequency_se``, ``ke_frequency_split``,
``ke_frequency_resolution``, ``ke_frequency_periodogram``, ``ke_oscillation_amplitude``,
``ke_mean``, ``soliton_speed`` c, ``soliton_speed_uncertainty``, ``soliton_amplitude``,
``wavelength`` lambda = c/f, ``wavelength_uncertainty``, ``window_start``, ``window_end``,
``window_start_contact``, ``window_end_contact``, ``cycle_time`` (cycle = a, b, c),
``cycle_kinetic_energy`` (cycle), ``velocity_profile`` (cycle, grain), ``profile_kinetic_energy``
(cycle), ``profile_top2_fraction`` (cycle), ``profile_top2_grains`` (cycle, pair),
``ke_peak_to_peak``, ``travelling_wave_ke_peak_to_peak``.

fig7 (dim ``member`` with coordinate ``gap`` = Delta x12 first; ``line`` 1 = higher frequency,
``soliton`` 1 = first generated): ``kinetic_energy``, ``ke_envelope_upper``, ``ke_envelope_lower``
(member, time); ``ke_spectrum`` (member, frequency); ``line_frequency``,
``line_frequency_uncertainty``, ``line_amplitude``, ``line_wavelength``,
``line_wavelength_uncertainty`` (member, line); ``soliton_speed``, ``soliton_speed_uncertainty``,
``soliton_amplitude``, ``predicted_line_frequency`` (member, soliton); ``line_frequency_resolution``,
``line_difference``, ``line_difference_uncertainty``, ``speed_difference_frequency``,
``speed_difference_frequency_uncertainty``, ``beat_frequency``, ``beat_frequency_uncertainty``,
``beat_minus_line_difference``, ``beat_period``, ``beats_in_window``, ``window_start``,
``window_end``, ``window_start_contact``, ``window_end_contact`` (member).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.interpolate import CubicSpline

from pipeline.analysis.solitons import Track, fit_speed, member_peaks, primary_tracks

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
SPECTRUM_GRID = 5e-4
"""Frequency step (cycles per time unit) of the common grid the Fig. 7 spectra are stored on."""
WAVELENGTH = 1.0
"""The paper's lambda (grain diameters), used to predict the lines of Fig. 7 from the speeds."""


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
    """Least-squares solution of A x = b (A tall, full rank, a few tens of columns) by the
    normal equations of the column-normalised A.  The products are taken with ``np.einsum``,
    which does not call the threaded BLAS: on a loaded 2-core machine an OpenBLAS QR or SVD of a
    6000 x 17 matrix was measured 20-50 times slower than single-threaded.  The columns here
    (Legendre trend, sines and cosines over many periods) are nearly orthogonal, so squaring the
    condition number costs nothing that matters (checked against numpy's lstsq in the tests)."""
    norm = np.sqrt(np.einsum("ij,ij->j", A, A))
    norm[norm == 0] = 1.0
    An = A / norm
    G = np.einsum("ij,ik->jk", An, An)
    return np.linalg.solve(G, np.einsum("ij,i->j", An, b)) / norm


def _scaled_time(t: np.ndarray) -> np.ndarray:
    """Time mapped onto [-1, 1] (for a well-conditioned polynomial trend)."""
    half = 0.5 * (t[-1] - t[0])
    return (t - 0.5 * (t[0] + t[-1])) / half


def detrend(t: np.ndarray, y: np.ndarray, degree: int = DETREND_DEGREE) -> np.ndarray:
    """``y`` minus its least-squares polynomial of ``degree`` in time (same units as ``y``)."""
    s = _scaled_time(np.asarray(t, dtype=float))
    V = np.polynomial.legendre.legvander(s, degree)
    coef = _lsq(V, y)
    return y - V @ coef


def spectrum(t: np.ndarray, y: np.ndarray, pad: int = PAD, degree: int = DETREND_DEGREE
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
    amp = 2.0 * np.abs(np.fft.rfft(x * w, nfft)) / np.sum(w)
    return np.fft.rfftfreq(nfft, dt), amp


def _interpolated_peak(freq: np.ndarray, amp: np.ndarray, k: int) -> tuple[float, float]:
    """Frequency and height of the peak at bin ``k`` by a parabola through the logarithms of
    bins k-1, k, k+1 (exact for a Gaussian peak; for a padded Hann line the bias is far below
    the bin spacing)."""
    if k <= 0 or k >= amp.size - 1:
        return float(freq[k]), float(amp[k])
    la, lb, lc = np.log(np.maximum(amp[k - 1: k + 2], 1e-300))
    den = la - 2.0 * lb + lc
    d = 0.0 if den >= 0 else 0.5 * (la - lc) / den
    d = float(np.clip(d, -0.5, 0.5))
    return float(freq[k] + d * (freq[1] - freq[0])), float(np.exp(lb - 0.25 * (la - lc) * d))


def periodogram_peaks(freq: np.ndarray, amp: np.ndarray, count: int, band: tuple[float, float],
                      min_separation: float, min_ratio: float = MIN_LINE_RATIO) -> list[tuple[float, float]]:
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


def _jacobian(t: np.ndarray, f: np.ndarray, beta: np.ndarray, degree: int, harmonics: int
              ) -> tuple[np.ndarray, np.ndarray]:
    """(design matrix X, full Jacobian [X, d model / d f_k]) of the tone model at (beta, f)."""
    X, tau = _design(t, f, degree, harmonics)
    ab = beta[degree + 1:].reshape(f.size, harmonics, 2)
    dcols = []
    for k, fk in enumerate(f):
        d = np.zeros_like(tau)
        for h in range(1, harmonics + 1):
            ph = 2 * np.pi * h * fk * tau
            a, b = ab[k, h - 1]
            d += 2 * np.pi * h * tau * (-a * np.sin(ph) + b * np.cos(ph))
        dcols.append(d)
    return X, np.column_stack([X, *dcols])


def fit_tones(t: np.ndarray, y: np.ndarray, f_init: list[float] | np.ndarray,
              degree: int = DETREND_DEGREE, harmonics: int = 1) -> ToneFit:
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
    rss = float(np.sum((y - X @ beta) ** 2))
    p = X.shape[1]
    for _ in range(50):
        X, J = _jacobian(t, f, beta, degree, harmonics)
        step = _lsq(J, y - X @ beta)
        lam = 1.0
        while lam > 1e-6:
            f_new = np.clip(f + lam * step[p:], f0 - 1.0 / T, f0 + 1.0 / T)
            Xn, _ = _design(t, f_new, degree, harmonics)
            b_new = _lsq(Xn, y)  # variable projection of the linear part
            rss_new = float(np.sum((y - Xn @ b_new) ** 2))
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
    cov = rss / dof * np.linalg.pinv(np.einsum("ij,ik->jk", J, J))  # einsum: see _lsq
    se = np.sqrt(np.maximum(np.diag(cov)[p:], 0.0))
    ab = beta[degree + 1:].reshape(f.size, harmonics, 2)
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


def measure_lines(t: np.ndarray, y: np.ndarray, count: int, band: tuple[float, float],
                  degree: int = DETREND_DEGREE, pad: int = PAD, harmonics: int = 1) -> list[Line]:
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
        raise ValueError(f"found {len(peaks)} spectral line(s) in {band}, wanted {count} "
                         f"(window T = {T:.4g}, resolution {1 / T:.3g})")
    f_start = np.array(sorted((f for f, _ in peaks), reverse=True))
    full = fit_tones(t, y, f_start, degree, harmonics)
    mid = t.size // 2
    halves = [fit_tones(t[:mid], y[:mid], full.frequency, degree, harmonics).frequency,
              fit_tones(t[mid:], y[mid:], full.frequency, degree, harmonics).frequency]
    split = 0.5 * np.abs(halves[0] - halves[1])
    order = np.argsort(-full.frequency)
    return [Line(float(full.frequency[i]), float(np.hypot(full.frequency_se[i], split[i])),
                 float(full.frequency_se[i]), float(split[i]), float(1.0 / T), float(f_start[i]),
                 float(full.amplitude[i])) for i in order]


def envelope(t: np.ndarray, y: np.ndarray, band: tuple[float, float], degree: int = DETREND_DEGREE,
             trim: float = ENVELOPE_TRIM) -> tuple[np.ndarray, np.ndarray]:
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
    return t[keep], np.abs(z[keep])


def beat_frequency(t: np.ndarray, y: np.ndarray, carrier_band: tuple[float, float],
                   degree: int = DETREND_DEGREE, harmonics: int = HARMONICS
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
        reached = np.nonzero((tr.time <= t_end) & (tr.contact <= end_contact)
                             & (tr.contact >= MIN_START_CONTACT))[0]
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


def _in_window(tr: Track, window: Window) -> np.ndarray:
    """Mask of the track's arrivals inside the window (time units, ends included)."""
    return (tr.time >= window.start) & (tr.time <= window.end)


def speeds_in_window(tracks: list[Track], window: Window) -> list[tuple[float, float]]:
    """(speed, standard error) of each soliton (grain diameters per time unit): the
    least-squares line of arrival time against contact over its arrivals inside the window
    (:func:`pipeline.analysis.solitons.fit_speed`)."""
    out = []
    for i, tr in enumerate(tracks):
        m = _in_window(tr, window)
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
    c2, c1, c0 = np.polyfit(tt, y[s], 2)
    dtau = -c1 / (2.0 * c2)
    if abs(dtau) > (tt[-1] - tt[0]) / 2:
        dtau = 0.0
    return float(t[k] + dtau), float(c0 + c1 * dtau + c2 * dtau * dtau)


def cycle_extrema(t: np.ndarray, ke: np.ndarray, lo: float, hi: float, period: float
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
        raise ValueError(f"[{lo}, {hi}] does not hold a full cycle max-min-max around t = {t[kb]:.4g}; "
                         "widen the velocity field window")
    pts = [refined_extremum(t, ke, int(k), half) for k in (before[-1], kb, after[0])]
    return np.array([p[0] for p in pts]), np.array([p[1] for p in pts])


def profiles_at(field_time: np.ndarray, velocity: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Grain velocities at ``times`` by a cubic spline in time through the sampled field
    ``velocity`` (field_time, grain).  Returns (len(times), grains)."""
    if times.min() < field_time[0] or times.max() > field_time[-1]:
        raise ValueError("profile times outside the recorded velocity field")
    return CubicSpline(field_time, velocity, axis=0)(times)


# --------------------------------------------------------------------------------------------
# The analyses
# --------------------------------------------------------------------------------------------

_F = "cycles per time unit"
_C = "grain diameters per time unit"
_E = "energy units (m = 1, diameter = 1)"


def _var(data, dims, units: str, long_name: str, **extra) -> xr.DataArray:
    return xr.DataArray(data, dims=dims, attrs={"units": units, "long_name": long_name, **extra})


def _series(raw: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    t = raw["energy_time"].values
    ke = raw["kinetic_energy"].values
    ok = np.isfinite(ke)
    return t[ok], ke[ok]


def _grains(raw: xr.Dataset) -> int:
    """Grains of the chain, from the resolved scene: the ``scene_json`` attribute of a single
    run, or the ``run_scene_json`` variable of a combined sweep (first member; a sweep of
    Fig. 7 does not change the chain)."""
    if "scene_json" in raw.attrs:
        text = raw.attrs["scene_json"]
    elif "run_scene_json" in raw:
        text = str(np.ravel(raw["run_scene_json"].values)[0])
    else:
        raise ValueError("raw dataset without scene_json / run_scene_json: chain length unknown")
    return int(json.loads(text)["chain"]["grains"])


def _in(t: np.ndarray, w: Window) -> np.ndarray:
    return (t >= w.start) & (t <= w.end)


def _travelling_wave_ke_peak_to_peak(raw: xr.Dataset, amplitude: float) -> float:
    """Peak-to-peak oscillation of the lattice kinetic energy of the exact solitary wave of peak
    compression ``amplitude`` (no time stepping: :mod:`pipeline.analysis.travelling_wave`), over one
    phase period sampled at 64 phases."""
    from pipeline.analysis.travelling_wave import solitary_wave

    law = json.loads(raw.attrs["scene_json"])["law"] if "scene_json" in raw.attrs else {"P": 10.0, "n": 1.5}
    mass = json.loads(raw.attrs["scene_json"])["chain"]["mass"] if "scene_json" in raw.attrs else 1.0
    wave = solitary_wave(float(law["n"]), float(law["P"]), float(mass), amplitude)
    ke = [wave.lattice_energies(p)[0] for p in np.linspace(0.0, 1.0, 64, endpoint=False)]
    return float(max(ke) - min(ke))


def analyse_fig6(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Fig. 6: the KE oscillation of one soliton, its frequency, the soliton speed, lambda = c/f,
    and the velocity profiles at the KE maximum, minimum, maximum (a, b, c) of one steady cycle.

    Input: one group with ``kinetic_energy`` (energy_time), peaks, and a ``velocity`` field
    (velocity_time, grain) over a short window holding one steady cycle.  The derived variables
    are listed in the module docstring.  The profiles are taken at the refined KE extrema by
    cubic interpolation in time of the recorded field (one pass: no second run at the extremum
    times is needed; Fig. 6 samples the field ~95 times per KE period)."""
    (raw,) = raws.values()
    t, ke = _series(raw)
    tracks = primary_tracks(*member_peaks(raw), 1)
    w = steady_window(tracks, _grains(raw))
    (c, c_se), = speeds_in_window(tracks, w)
    m = _in(t, w)
    line, = measure_lines(t[m], ke[m], 1, (0.2 * c, 2.0 * c), harmonics=HARMONICS)
    f, df = line.frequency, line.uncertainty
    lam = c / f
    dlam = lam * float(np.hypot(df / f, c_se / c))
    freq, amp = spectrum(t[m], ke[m])
    keep = freq <= 4.0 * f
    # the steady cycle inside the velocity field window
    vt = raw["velocity_time"].values
    grain = raw["grain"].values
    tc, kc = cycle_extrema(t, ke, float(vt[0]), float(vt[-1]), 1.0 / f)
    if tc[0] < w.start or tc[-1] > w.end:
        raise ValueError(f"the cycle a-c ({tc[0]:.4g}..{tc[-1]:.4g}) is not in the steady window "
                         f"[{w.start:.4g}, {w.end:.4g}]; move the velocity field window")
    prof = profiles_at(vt, raw["velocity"].values, tc)
    pos = np.maximum(prof, 0.0)
    top2 = np.sort(pos, axis=1)[:, -2:].sum(axis=1) / pos.sum(axis=1)
    top_grains = np.sort(grain[np.argsort(-prof, axis=1)[:, :2]], axis=1)
    lead = tracks[0]
    amp_at = lead.amplitude[(lead.contact >= w.start_contact) & (lead.contact <= w.end_contact)]
    tw_pp = _travelling_wave_ke_peak_to_peak(raw, float(np.mean(amp_at)))
    ds = xr.Dataset(
        {
            "kinetic_energy": _var(ke, ("time",), _E, "kinetic energy (chain and striker)"),
            "ke_spectrum": _var(amp[keep], ("frequency",), _E,
                                "amplitude spectrum of the detrended KE in the steady window (Hann)"),
            "ke_frequency": _var(f, (), _F, "KE oscillation frequency f (least-squares line)"),
            "ke_frequency_uncertainty": _var(df, (), _F, "uncertainty of f: sqrt(fit se^2 + half-window split^2)"),
            "ke_frequency_se": _var(line.se, (), _F, "formal least-squares standard error of f"),
            "ke_frequency_split": _var(line.split, (), _F, "half the difference of f on the two half-windows"),
            "ke_frequency_resolution": _var(line.resolution, (), _F, "Rayleigh resolution 1/T of the window"),
            "ke_frequency_periodogram": _var(line.periodogram_frequency, (), _F,
                                             "interpolated periodogram peak of the KE"),
            "ke_oscillation_amplitude": _var(line.amplitude, (), _E, "amplitude of the KE oscillation at f"),
            "ke_mean": _var(float(np.mean(ke[m])), (), _E, "mean KE in the steady window"),
            "soliton_speed": _var(c, (), _C, "soliton speed c from peak arrival times in the window"),
            "soliton_speed_uncertainty": _var(c_se, (), _C, "standard error of c (line fit)"),
            "soliton_amplitude": _var(float(np.mean(amp_at)), (), "grain diameters",
                                      "peak compression of the soliton in the window"),
            "wavelength": _var(lam, (), "grain diameters", "lambda = c / f (paper: 1 grain diameter)"),
            "wavelength_uncertainty": _var(dlam, (), "grain diameters", "uncertainty of lambda (propagated)"),
            "window_start": _var(w.start, (), "time units", "start of the steady window"),
            "window_end": _var(w.end, (), "time units", "end of the steady window"),
            "window_start_contact": _var(w.start_contact, (), "1", "contact of the soliton at window start"),
            "window_end_contact": _var(w.end_contact, (), "1", "contact of the soliton at window end"),
            "cycle_time": _var(tc, ("cycle",), "time units", "times a, b, c: KE maximum, minimum, maximum"),
            "cycle_kinetic_energy": _var(kc, ("cycle",), _E, "KE at a, b, c (refined extrema)"),
            "velocity_profile": _var(prof, ("cycle", "grain"), _C, "grain velocity at a, b, c"),
            "profile_kinetic_energy": _var(0.5 * np.sum(prof**2, axis=1), ("cycle",), _E,
                                           "KE of the recorded grains at a, b, c"),
            "profile_top2_fraction": _var(top2, ("cycle",), "1",
                                          "share of the positive velocity carried by the two fastest grains"),
            "ke_peak_to_peak": _var(float(max(kc[0], kc[2]) - kc[1]), (), _E,
                                    "KE oscillation peak to peak: max(KE(a), KE(c)) - KE(b)"),
            "travelling_wave_ke_peak_to_peak": _var(tw_pp, (), _E,
                                                    "the same for the exact solitary wave of the measured "
                                                    "amplitude (pipeline.analysis.travelling_wave, lattice sums)"),
            "profile_top2_grains": _var(top_grains.astype(np.int32), ("cycle", "pair"), "1",
                                        "the two fastest grains at a, b, c (0 = struck end)"),
        },
        coords={
            "time": _var(t, ("time",), "time units", "time"),
            "frequency": _var(freq[keep], ("frequency",), _F, "frequency"),
            "cycle": ("cycle", np.array(["a", "b", "c"]), {"long_name": "point of the cycle"}),
            "grain": _var(grain.astype(np.int32), ("grain",), "1", "grain index (0 = struck end)"),
        },
    )
    ds.attrs.update({"analysis": "pipeline.analysis.spectra.analyse_fig6",
                     "integrator": raw.attrs.get("integrator", ""), "dt": raw.attrs.get("dt", np.nan)})
    return ds


def _fig7_member(raw: xr.Dataset, grains: int) -> dict[str, np.ndarray | float]:
    """All Fig. 7 numbers of one run with two strikers (see :func:`analyse_fig7`)."""
    t_all = raw["energy_time"].values
    ke_all = raw["kinetic_energy"].values
    t, ke = _series(raw)
    tracks = primary_tracks(*member_peaks(raw), 2)
    w = steady_window(tracks, grains)
    speeds = speeds_in_window(tracks, w)
    m = _in(t, w)
    c_mean = float(np.mean([s for s, _ in speeds]))
    band = (0.5 * c_mean / WAVELENGTH, 1.5 * c_mean / WAVELENGTH)
    lines = measure_lines(t[m], ke[m], 2, band, harmonics=HARMONICS)
    beat, te, env = beat_frequency(t[m], ke[m], band)
    trend = ke[m] - detrend(t[m], ke[m])
    at = np.searchsorted(t_all, te)
    upper, lower = np.full(t_all.size, np.nan), np.full(t_all.size, np.nan)
    tr = np.interp(te, t[m], trend)
    upper[at], lower[at] = tr + env, tr - env
    f = np.array([ln.frequency for ln in lines])
    df = np.array([ln.uncertainty for ln in lines])
    c = np.array([s for s, _ in speeds])
    dc = np.array([e for _, e in speeds])
    amp = np.array([float(np.mean(tr.amplitude[_in_window(tr, w)])) for tr in tracks])
    freq, spec = spectrum(t[m], ke[m])
    return {
        "kinetic_energy": ke_all, "ke_envelope_upper": upper, "ke_envelope_lower": lower,
        "line_frequency": f, "line_frequency_uncertainty": df,
        "line_amplitude": np.array([ln.amplitude for ln in lines]),
        "line_frequency_resolution": lines[0].resolution,
        "soliton_speed": c, "soliton_speed_uncertainty": dc, "soliton_amplitude": amp,
        "predicted_line_frequency": c / WAVELENGTH,
        "line_wavelength": c / f, "line_wavelength_uncertainty": (c / f) * np.hypot(df / f, dc / c),
        "line_difference": f[0] - f[1], "line_difference_uncertainty": float(np.hypot(*df)),
        "speed_difference_frequency": (c[0] - c[1]) / WAVELENGTH,
        "speed_difference_frequency_uncertainty": float(np.hypot(*dc)) / WAVELENGTH,
        "beat_frequency": beat.frequency, "beat_frequency_uncertainty": beat.uncertainty,
        "beat_minus_line_difference": beat.frequency - (f[0] - f[1]),
        "beat_period": 1.0 / beat.frequency, "beats_in_window": beat.frequency * (w.end - w.start),
        "window_start": w.start, "window_end": w.end,
        "window_start_contact": w.start_contact, "window_end_contact": w.end_contact,
        "_spectrum": (freq, spec),
    }


_FIG7_META = {
    "kinetic_energy": (("time",), _E, "kinetic energy (chain and strikers)"),
    "ke_envelope_upper": (("time",), _E, "KE trend + Hilbert envelope of its band-passed oscillation"),
    "ke_envelope_lower": (("time",), _E, "KE trend - Hilbert envelope of its band-passed oscillation"),
    "line_frequency": (("line",), _F, "the two KE lines (least squares), line 1 the higher"),
    "line_frequency_uncertainty": (("line",), _F, "uncertainty of the lines: sqrt(fit se^2 + split^2)"),
    "line_amplitude": (("line",), _E, "amplitude of each KE line"),
    "line_frequency_resolution": ((), _F, "Rayleigh resolution 1/T of the window"),
    "soliton_speed": (("soliton",), _C, "speed of soliton 1 (leading) and 2 in the window"),
    "soliton_speed_uncertainty": (("soliton",), _C, "standard error of the speeds (line fit)"),
    "soliton_amplitude": (("soliton",), "grain diameters", "peak compression of each soliton in the window"),
    "predicted_line_frequency": (("soliton",), _F, "c_i / lambda with lambda = 1 grain diameter"),
    "line_wavelength": (("line",), "grain diameters", "c_i / f_i (line i paired with soliton i)"),
    "line_wavelength_uncertainty": (("line",), "grain diameters", "uncertainty of c_i / f_i"),
    "line_difference": ((), _F, "f1 - f2 from the two lines"),
    "line_difference_uncertainty": ((), _F, "uncertainty of f1 - f2"),
    "speed_difference_frequency": ((), _F, "(c1 - c2) / lambda, lambda = 1 grain diameter"),
    "speed_difference_frequency_uncertainty": ((), _F, "uncertainty of (c1 - c2) / lambda"),
    "beat_frequency": ((), _F, "beat frequency: fundamental of the Hilbert envelope of the KE"),
    "beat_frequency_uncertainty": ((), _F, "uncertainty of the beat frequency"),
    "beat_minus_line_difference": ((), _F, "beat frequency - (f1 - f2)"),
    "beat_period": ((), "time units", "1 / beat frequency"),
    "beats_in_window": ((), "1", "beat periods in the steady window"),
    "window_start": ((), "time units", "start of the steady window"),
    "window_end": ((), "time units", "end of the steady window"),
    "window_start_contact": ((), "1", "contact of the last soliton to settle at window start"),
    "window_end_contact": ((), "1", "contact of the leading soliton at window end"),
}


def analyse_fig7(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Fig. 7: for each initial gap Delta x12 (sweep dim ``gap`` on ``member``) the KE series,
    its two lines f1 > f2, the soliton speeds c1 > c2, the beat frequency from the envelope, and
    the comparisons f_i vs c_i / lambda and beat vs f1 - f2 vs (c1 - c2)/lambda."""
    (raw,) = raws.values()
    grains = _grains(raw)
    if "member" in raw.dims:
        rows = [_fig7_member(raw.isel(member=i), grains) for i in range(raw.sizes["member"])]
    else:
        rows = [_fig7_member(raw, grains)]
    t = raw["energy_time"].values
    data = {}
    for name, (dims, units, long_name) in _FIG7_META.items():
        data[name] = _var(np.array([row[name] for row in rows]), ("member", *dims), units, long_name)
    f_lo = 0.9 * min(float(row["line_frequency"][1]) for row in rows)
    f_hi = 1.1 * max(float(row["line_frequency"][0]) for row in rows)
    grid = np.arange(f_lo, f_hi, SPECTRUM_GRID)
    data["ke_spectrum"] = _var(np.array([np.interp(grid, *row["_spectrum"]) for row in rows]),
                               ("member", "frequency"), _E,
                               "amplitude spectrum of the detrended KE in the steady window (Hann)")
    gap = raw["gap"].values if "gap" in raw.coords else np.zeros(len(rows))
    ds = xr.Dataset(data, coords={
        "member": ("member", np.arange(len(rows), dtype=np.int32)),
        "gap": _var(np.asarray(gap, float), ("member",), "grain diameters", "initial gap Delta x12"),
        "time": _var(t, ("time",), "time units", "time"),
        "frequency": _var(grid, ("frequency",), _F, "frequency"),
        "line": ("line", np.array([1, 2], np.int32), {"long_name": "KE line (1: higher frequency)"}),
        "soliton": ("soliton", np.array([1, 2], np.int32), {"long_name": "soliton (1: first generated)"}),
    })
    ds.attrs.update({"analysis": "pipeline.analysis.spectra.analyse_fig7"})
    return ds


ANALYSES = {"fig6": analyse_fig6, "fig7": analyse_fig7}
