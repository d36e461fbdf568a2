"""The paper's vibration analysis (Section 2): RMS per stage, spectra, spindle harmonics,
zero-phase low-pass and the spindle's own band kept apart from the welding band."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from weldplace.errors import VibrationError
from weldplace.vibration.recording import Recording

DEFAULT_LOWPASS_HZ = 200.0
DEFAULT_SPINDLE_BAND = (8000.0, 10000.0)
DEFAULT_HARMONICS = 5
DEFAULT_WINDOW_S = 5.0


def rms(x: np.ndarray) -> np.ndarray:
    """RMS per axis of ``x (k, 3)`` about its mean [g] (accelerometers carry no DC)."""
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.mean((x - x.mean(axis=0)) ** 2, axis=0))


def amplitude_spectrum(x: np.ndarray, fs: float, window: str = "flattop"):
    """One-sided amplitude spectrum: a sinusoid of amplitude a [g] reads a.

    Returns ``freqs (m,)`` [Hz] and ``amp (m, 3)`` [g]. The flat-top window keeps the
    amplitude error below 0.1 % wherever the tone falls between bins.
    """
    x = np.asarray(x, dtype=float)
    x = x - x.mean(axis=0)
    w = signal.get_window(window, len(x))
    X = np.fft.rfft(x * w[:, None], axis=0)
    amp = np.abs(X) / w.sum()
    amp[1:] *= 2.0
    if len(x) % 2 == 0:
        amp[-1] /= 2.0
    return np.fft.rfftfreq(len(x), 1.0 / fs), amp


def refine_peak(x: np.ndarray, fs: float, f_guess: float, rel_search: float = 0.1) -> float:
    """Frequency [Hz] of the strongest peak within ``±rel_search·f_guess`` of ``f_guess``,
    summed over the axes, refined by a parabola through the log-magnitude of the Hann
    spectrum's three highest bins."""
    f, a = amplitude_spectrum(x, fs, window="hann")
    mag = a.sum(axis=1)
    band = np.flatnonzero(np.abs(f - f_guess) <= rel_search * f_guess)
    if len(band) < 3:
        raise VibrationError(
            f"window too short to resolve {f_guess:.1f} Hz (bin {f[1]:.2f} Hz); use a longer window"
        )
    k = band[np.argmax(mag[band])]
    k = min(max(k, 1), len(f) - 2)
    lm, l0, lp = np.log(mag[k - 1 : k + 2] + 1e-300)
    denom = lm - 2 * l0 + lp
    delta = 0.0 if denom == 0 else 0.5 * (lm - lp) / denom
    delta = min(max(delta, -0.5), 0.5)  # a parabola only refines within its peak's bin
    return float(f[k] + delta * (f[1] - f[0]))


def lowpass(x: np.ndarray, fs: float, cutoff: float = DEFAULT_LOWPASS_HZ, order: int = 4):
    """Zero-phase Butterworth low-pass (forward and backward: twice the order's slope)."""
    if not 0 < cutoff < fs / 2:
        raise VibrationError(f"low-pass {cutoff:g} Hz must lie between 0 and fs/2 = {fs / 2:g} Hz")
    sos = signal.butter(order, cutoff, btype="low", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, np.asarray(x, dtype=float), axis=0)


def band_rms(x: np.ndarray, fs: float, lo: float, hi: float) -> np.ndarray:
    """RMS per axis [g] of the content between ``lo`` and ``hi`` [Hz] (Parseval)."""
    f, P = signal.periodogram(
        np.asarray(x, dtype=float),
        fs,
        window="boxcar",
        detrend="constant",
        scaling="spectrum",
        axis=0,
    )
    sel = (f >= lo) & (f <= hi)
    return np.sqrt(P[sel].sum(axis=0))


@dataclass
class WindowResult:
    name: str
    start: float
    end: float
    rms: np.ndarray  #: (3,) [g]
    fundamental_hz: float | None
    harmonics: list[dict] = field(default_factory=list)  #: order, freq_hz, amplitude (3,)
    welding_band_rms: np.ndarray | None = None  #: (3,) [g], below the low-pass cut-off
    spindle_band_rms: np.ndarray | None = None  #: (3,) [g]

    def to_dict(self) -> dict:
        def vec(v):
            return None if v is None else [float(a) for a in v]

        return {
            "start": self.start,
            "end": self.end,
            "rms": vec(self.rms),
            "fundamental_hz": self.fundamental_hz,
            "harmonics": [
                {"order": h["order"], "freq_hz": h["freq_hz"], "amplitude": vec(h["amplitude"])}
                for h in self.harmonics
            ],
            "welding_band_rms": vec(self.welding_band_rms),
            "spindle_band_rms": vec(self.spindle_band_rms),
        }


def analyse_window(
    rec: Recording,
    name: str,
    start: float,
    end: float,
    rpm: float | None,
    n_harmonics: int = DEFAULT_HARMONICS,
    lowpass_hz: float = DEFAULT_LOWPASS_HZ,
    spindle_band: tuple[float, float] = DEFAULT_SPINDLE_BAND,
) -> WindowResult:
    """RMS, spindle fundamental and harmonics, band RMS of one time window."""
    x = rec.window(start, end)
    if len(x) < 16:
        raise VibrationError(f"window {name!r} ({start:g}–{end:g} s) holds too few samples")
    res = WindowResult(name, start, end, rms(x), None)
    res.welding_band_rms = band_rms(x, rec.fs, 0.0, lowpass_hz)
    lo, hi = spindle_band
    if hi <= rec.fs / 2:
        res.spindle_band_rms = band_rms(x, rec.fs, lo, hi)
    if rpm:
        f0 = refine_peak(x, rec.fs, rpm / 60.0)
        res.fundamental_hz = f0
        f, amp = amplitude_spectrum(x, rec.fs)
        df = f[1] - f[0]
        for k in range(1, n_harmonics + 1):
            fk = k * f0
            if fk >= rec.fs / 2:
                break
            sel = np.flatnonzero(np.abs(f - fk) <= max(2.5 * df, 1e-9))
            res.harmonics.append(
                {"order": k, "freq_hz": float(fk), "amplitude": amp[sel].max(axis=0)}
            )
    return res


def percent_change(new: np.ndarray, ref: np.ndarray) -> list[float | None]:
    """% change of ``new`` against ``ref`` per axis; None where ``ref`` is zero (a silent
    reference: no change can be said; `analyse` notes why)."""
    return [
        None if r == 0.0 else float(100.0 * (n / r - 1.0)) for n, r in zip(new, ref, strict=True)
    ]


AXES = ("x", "y", "z")


def silent_note(ref: WindowResult) -> str | None:
    """A note where the reference window's RMS is zero on an axis, else None."""
    zero = [a for a, r in zip(AXES, ref.rms, strict=True) if r == 0.0]
    if not zero:
        return None
    return (
        f"window {ref.name!r}: the RMS is zero on {', '.join(zero)} (a sensor unplugged or "
        f"a silent channel?): no % change against it"
    )


def suggest_windows(rec: Recording, length: float = DEFAULT_WINDOW_S) -> dict[str, tuple]:
    """Idle and welding windows from the moving RMS (x and y, 1 s steps).

    The stages split at the midpoint between the 10th and 90th percentile of the moving
    RMS; "weld" is ``length`` seconds in the last third of the longest loud stretch (as
    the paper takes it), "idle" the middle ``length`` seconds of the longest quiet
    stretch before it.
    """
    step = 1.0
    if rec.duration < 3 * length:
        raise VibrationError(
            f"{rec.source}: {rec.duration:.1f} s is too short to find idle and welding "
            f"stages of {length:g} s; give --window NAME START END"
        )
    n = int(rec.duration // step)
    seg = int(step * rec.fs)
    level = np.array([rms(rec.data[i * seg : (i + 1) * seg, :2]).mean() for i in range(n)])
    thr = 0.5 * (np.percentile(level, 10) + np.percentile(level, 90))
    loud = level > thr
    runs = _runs(loud)
    weld = max((r for r in runs if r[2]), key=lambda r: r[1] - r[0], default=None)
    if weld is None or (weld[1] - weld[0]) * step < length:
        raise VibrationError(
            f"{rec.source}: no welding stage of {length:g} s found; give --window NAME START END"
        )
    quiet = [r for r in runs if not r[2] and r[1] <= weld[0] and (r[1] - r[0]) * step >= length]
    if not quiet:
        raise VibrationError(
            f"{rec.source}: no idle stage of {length:g} s before the welding "
            "stage; give --window NAME START END"
        )
    idle = max(quiet, key=lambda r: r[1] - r[0])
    t0 = rec.t0
    i_mid = t0 + 0.5 * (idle[0] + idle[1]) * step
    w_end = t0 + weld[1] * step
    w_start = max(t0 + weld[0] * step, w_end - (weld[1] - weld[0]) * step / 3.0)
    w_start = min(w_start, w_end - length)
    return {"idle": (i_mid - length / 2, i_mid + length / 2), "weld": (w_start, w_start + length)}


def _runs(mask: np.ndarray) -> list[tuple[int, int, bool]]:
    out, start = [], 0
    for i in range(1, len(mask) + 1):
        if i == len(mask) or mask[i] != mask[start]:
            out.append((start, i, bool(mask[start])))
            start = i
    return out


def check_settings(fs: float, rpm=None, lowpass_hz=None, spindle_band=None) -> None:
    """Refuse settings that cannot be analysed at the sampling rate ``fs`` [Hz]."""
    nyq = fs / 2
    if rpm is not None and not 0 < rpm / 60.0 < nyq:
        raise VibrationError(
            f"--rpm {rpm:g}: the spindle frequency {rpm / 60:g} Hz must lie in (0, fs/2 = "
            f"{nyq:g} Hz)"
        )
    if lowpass_hz is not None and not 0 < lowpass_hz < nyq:
        raise VibrationError(
            f"--lowpass {lowpass_hz:g} Hz must lie between 0 and fs/2 = {nyq:g} Hz (Nyquist)"
        )
    if spindle_band is not None:
        lo, hi = spindle_band
        if not 0 <= lo < hi:
            raise VibrationError(
                f"--spindle-band {lo:g} {hi:g}: need 0 ≤ LO < HI [Hz]", "give the lower edge first"
            )


def analyse(
    rec: Recording,
    windows: dict[str, tuple[float, float]] | None = None,
    rpm: float | None = None,
    **kw,
) -> dict:
    """Every window, plus the % change of RMS of each window against the first (None on an
    axis where the first is silent, with the reason in ``changes["<key>_note"]``)."""
    check_settings(rec.fs, rpm, kw.get("lowpass_hz"), kw.get("spindle_band"))
    if not windows:
        windows = suggest_windows(rec)
    results = {name: analyse_window(rec, name, s, e, rpm, **kw) for name, (s, e) in windows.items()}
    names = list(results)
    ref = results[names[0]]
    changes, note = {}, silent_note(ref)
    for n in names[1:]:
        changes[f"{n}_vs_{ref.name}"] = percent_change(results[n].rms, ref.rms)
        if note is not None:  # beside the nulls, as `files.json_safe` notes a non-finite value
            changes[f"{n}_vs_{ref.name}_note"] = note
    return {"fs": rec.fs, "windows": results, "changes": changes}
