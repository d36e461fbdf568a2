"""A synthetic recording like the paper's (Section 2, Figure 2), for ``--demo`` and tests."""

from __future__ import annotations

import numpy as np

from weldplace.vibration.recording import Recording

FS = 25_000.0
RPM = 2200.0
#: stage boundaries [s]: idle, plunge and dwell, welding, retract
STAGES = {
    "idle": (0.0, 15.0),
    "plunge": (15.0, 22.0),
    "weld": (22.0, 52.0),
    "retract": (52.0, 60.0),
}
#: per axis x, y, z: spindle-band tone [g] at 9 kHz, broadband noise σ [g], idle
#: fundamental [g], and the welding harmonics 1..4 [g]
AXIS = {
    "spindle": np.array([0.40, 0.41, 0.20]),
    "noise": np.array([0.20, 0.20, 0.10]),
    "idle_f0": np.array([0.05, 0.05, 0.02]),
    "harmonics": np.array(
        [[0.43, 0.15, 0.10, 0.07], [0.46, 0.16, 0.10, 0.07], [0.10, 0.04, 0.02, 0.01]]
    ),
}


def expected_rms(stage: str) -> np.ndarray:
    """RMS per axis [g] the demo signal is built to have in ``idle`` or ``weld``."""
    p = AXIS["spindle"] ** 2 / 2 + AXIS["noise"] ** 2
    if stage == "idle":
        return np.sqrt(p + AXIS["idle_f0"] ** 2 / 2)
    return np.sqrt(p + np.sum(AXIS["harmonics"] ** 2, axis=1) / 2)


def demo_recording(seed: int = 0, duration: float = 60.0, fs: float = FS) -> Recording:
    """x, y, z in g: idle spindle (≈0.35 g RMS), plunge transient, welding (≈0.49 g) with a
    36.7 Hz fundamental and harmonics, a spindle tone near 9 kHz throughout."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * fs)) / fs
    f0 = RPM / 60.0
    out = np.empty((len(t), 3))
    weld = (t >= STAGES["weld"][0]) & (t < STAGES["weld"][1])
    plunge = (t >= STAGES["plunge"][0]) & (t < STAGES["plunge"][1])
    for a in range(3):
        x = AXIS["spindle"][a] * np.sin(2 * np.pi * 9000.0 * t + a)
        x += AXIS["noise"][a] * rng.standard_normal(len(t))
        base = AXIS["idle_f0"][a] * np.sin(2 * np.pi * f0 * t)
        welding = sum(
            h * np.sin(2 * np.pi * (k + 1) * f0 * t + 0.3 * k)
            for k, h in enumerate(AXIS["harmonics"][a])
        )
        x += np.where(weld, welding, base)
        x += np.where(plunge, 1.5 * AXIS["harmonics"][a][0] * np.sin(2 * np.pi * 0.7 * f0 * t), 0)
        out[:, a] = x
    return Recording(out, fs, 0.0, "demo")
