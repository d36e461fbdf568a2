"""Synthetic signals with known RMS, harmonics and filter response."""

import numpy as np
import pytest

from weldplace.errors import VibrationError
from weldplace.vibration.analysis import (
    amplitude_spectrum,
    analyse,
    band_rms,
    lowpass,
    refine_peak,
    rms,
    suggest_windows,
)
from weldplace.vibration.demo import RPM, STAGES, demo_recording, expected_rms
from weldplace.vibration.recording import Recording

FS = 25_000.0


def tones(freqs, amps, duration=5.0, fs=FS, noise=0.0, seed=0):
    t = np.arange(int(duration * fs)) / fs
    rng = np.random.default_rng(seed)
    x = sum(
        a * np.sin(2 * np.pi * f * t + 0.7 * k)
        for k, (f, a) in enumerate(zip(freqs, amps, strict=True))
    )
    return np.stack([x + noise * rng.standard_normal(len(t)) for _ in range(3)], axis=1)


def test_rms_of_sinusoids_and_noise():
    x = tones([36.7, 9000.0], [0.5, 0.3], noise=0.1)
    expected = np.sqrt(0.5**2 / 2 + 0.3**2 / 2 + 0.1**2)
    np.testing.assert_allclose(rms(x), expected, rtol=0.01)
    np.testing.assert_allclose(rms(x + 2.0), rms(x))  # the DC offset is removed


@pytest.mark.parametrize("f", [36.7, 36.6667, 50.0, 123.45])
def test_amplitude_spectrum_reads_the_amplitude(f):
    freqs, amp = amplitude_spectrum(tones([f], [0.5]), FS)
    k = np.argmin(np.abs(freqs - f))
    peak = amp[max(k - 3, 0) : k + 4].max(axis=0)
    np.testing.assert_allclose(peak, 0.5, rtol=0.003)


def test_fundamental_and_harmonics():
    f0 = 2200 / 60 * 1.004  # the spindle runs 0.4 % fast
    amps = [0.43, 0.15, 0.10, 0.07]
    rec = Recording(tones([f0 * (k + 1) for k in range(4)], amps, noise=0.2), FS)
    res = analyse(rec, {"weld": (0.0, 5.0)}, rpm=2200, n_harmonics=4)["windows"]["weld"]
    assert res.fundamental_hz == pytest.approx(f0, abs=0.2)
    assert abs(refine_peak(rec.data, FS, 2200 / 60) - f0) < 0.02
    for h, a in zip(res.harmonics, amps, strict=True):
        np.testing.assert_allclose(h["amplitude"], a, rtol=0.03)
        assert h["freq_hz"] == pytest.approx(h["order"] * f0, abs=0.5)


def test_lowpass_attenuation_and_zero_phase():
    passband = tones([36.7], [1.0])
    stop = tones([400.0], [1.0])
    assert rms(lowpass(stop, FS, 200.0)).max() / rms(stop).max() < 10 ** (-40 / 20)  # ≥ 40 dB
    y = lowpass(passband, FS, 200.0)
    mid = slice(5000, -5000)
    np.testing.assert_allclose(y[mid], passband[mid], atol=0.01)  # no phase shift, no loss
    with pytest.raises(VibrationError, match="fs/2"):
        lowpass(passband, FS, 20_000.0)


def test_bands_kept_apart():
    x = tones([36.7, 9000.0], [0.5, 0.3])
    np.testing.assert_allclose(band_rms(x, FS, 0, 200), 0.5 / np.sqrt(2), rtol=0.01)
    np.testing.assert_allclose(band_rms(x, FS, 8000, 10000), 0.3 / np.sqrt(2), rtol=0.01)


def test_demo_is_like_the_paper():
    rec = demo_recording()
    windows = suggest_windows(rec)
    s, e = windows["idle"]
    assert STAGES["idle"][0] <= s and e <= STAGES["idle"][1]
    s, e = windows["weld"]
    assert STAGES["weld"][0] <= s and e <= STAGES["weld"][1]
    res = analyse(rec, rpm=RPM)
    idle, weld = res["windows"]["idle"], res["windows"]["weld"]
    np.testing.assert_allclose(idle.rms, expected_rms("idle"), rtol=0.01)
    np.testing.assert_allclose(weld.rms, expected_rms("weld"), rtol=0.01)
    assert idle.rms[0] == pytest.approx(0.353, rel=0.03)  # the paper's idle x
    assert weld.rms[1] == pytest.approx(0.507, rel=0.03)  # the paper's welding y
    assert res["changes"]["weld_vs_idle"][0] == pytest.approx(38.2, abs=3)
    assert weld.fundamental_hz == pytest.approx(36.67, abs=0.2)
    # the 9 kHz tone plus the white noise's share of the 8–10 kHz band (2 of 12.5 kHz)
    spindle = np.sqrt(0.4**2 / 2 + 0.2**2 * 2000 / 12500)
    assert weld.spindle_band_rms[0] == pytest.approx(spindle, rel=0.02)


def test_short_or_quiet_recordings_ask_for_windows():
    rec = Recording(tones([36.7], [0.5], duration=4.0), FS)
    with pytest.raises(VibrationError, match="--window"):
        suggest_windows(rec)
    with pytest.raises(VibrationError, match="outside the recording"):
        rec.window(3.0, 9.0)
