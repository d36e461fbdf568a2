"""``weldplace vibration``: the paper's Section 2 analysis of an accelerometer recording."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from weldplace.cli.common import (
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    emit_json,
    json_option,
    out_option,
)
from weldplace.cli.options import field_option
from weldplace.errors import VibrationError
from weldplace.files import dump_json
from weldplace.io import write_text_atomic
from weldplace.vibration.analysis import (
    DEFAULT_HARMONICS,
    DEFAULT_LOWPASS_HZ,
    DEFAULT_SPINDLE_BAND,
    amplitude_spectrum,
    analyse,
    lowpass,
)
from weldplace.vibration.recording import UNITS, read_recording


@click.command(short_help="Vibration analysis of an accelerometer recording (Section 2).")
@click.argument("file", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--demo", is_flag=True, help="Analyse a synthetic recording like the paper's.")
@click.option(
    "--fs",
    type=POSITIVE,
    default=None,
    metavar="HZ",
    help="Sampling rate [Hz] when the file has no time column (the paper: 25000).",
)
@field_option(
    "spindle_rpm",
    default=None,
    note="Here the fundamental rpm/60 is refined to the nearby peak (default: found).",
)
@click.option(
    "--window",
    "windows",
    type=(str, FINITE, FINITE),
    multiple=True,
    metavar="NAME START END",
    help="Analysis window [s], e.g. --window idle 2 7 --window weld 40 45. The first "
    "is the reference for % changes. Default: suggested from the moving RMS.",
)
@click.option(
    "--columns",
    type=(str, str, str),
    default=None,
    metavar="X Y Z",
    help="Acceleration columns by name or 1-based position (default x y z).",
)
@click.option(
    "--time-column",
    default="auto",
    show_default=True,
    metavar="NAME|none",
    help="Time column [s] of a CSV; 'none' to use --fs.",
)
@click.option(
    "--unit",
    type=click.Choice(list(UNITS), case_sensitive=False),
    default="g",
    show_default=True,
    help="Unit of the acceleration columns.",
)
@click.option(
    "--lowpass",
    "lowpass_hz",
    type=POSITIVE,
    default=DEFAULT_LOWPASS_HZ,
    show_default=True,
    metavar="HZ",
    help="Zero-phase low-pass cut-off [Hz].",
)
@click.option(
    "--spindle-band",
    type=(NON_NEGATIVE, POSITIVE),
    default=DEFAULT_SPINDLE_BAND,
    show_default=True,
    metavar="LO HI",
    help="The spindle's own band [Hz].",
)
@click.option(
    "--harmonics",
    "n_harmonics",
    type=click.IntRange(1, 50),
    default=DEFAULT_HARMONICS,
    show_default=True,
    help="Harmonics to report.",
)
@click.option(
    "--modes",
    "modes_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="RESULT",
    help="Mark the predicted natural frequencies of a placement on the spectra: modes.json "
    "of 'weldplace modes --out' or result.json of 'weldplace optimize --out'.",
)
@out_option("Write analysis.json and the figures (PNG and SVG) here.")
@json_option
def vibration(
    file,
    modes_file,
    demo,
    fs,
    rpm,
    windows,
    columns,
    time_column,
    unit,
    lowpass_hz,
    spindle_band,
    n_harmonics,
    out_dir,
    as_json,
):
    """RMS per window and its % change, spectra, spindle harmonics, low-passed waveform.

    Reads CSV (a time column or --fs) or LabVIEW TDMS. Accelerations in g (or m/s²).
    """
    if demo == (file is not None):
        raise click.UsageError("give a recording FILE or --demo (not both)")
    modes = None
    if modes_file is not None:  # predicted modes of a placement (issue #13)
        from weldplace.results.modes import predicted_modes

        modes = predicted_modes(modes_file)
    if demo:
        from weldplace.vibration.demo import RPM, demo_recording

        rec = demo_recording()
        rpm = rpm or RPM
    else:
        rec = read_recording(
            file,
            fs=fs,
            columns=list(columns) if columns else None,
            unit=unit,
            time_column=None if time_column.lower() == "none" else time_column,
        )
    win = {}
    for name, start, end in windows:
        if name in win:
            raise VibrationError(f"window {name!r} given twice")
        if not end > start:
            raise VibrationError(f"window {name!r}: end {end:g} s must follow start {start:g} s")
        win[name] = (start, end)
    res = analyse(
        rec,
        win or None,
        rpm,
        n_harmonics=n_harmonics,
        lowpass_hz=lowpass_hz,
        spindle_band=tuple(spindle_band),
    )
    doc = {
        "source": rec.source,
        "fs": rec.fs,
        "duration_s": rec.duration,
        "rpm": rpm,
        "lowpass_hz": lowpass_hz,
        "spindle_band_hz": list(spindle_band),
        "windows_suggested": not win,
        "windows": {n: w.to_dict() for n, w in res["windows"].items()},
        "changes": res["changes"],
    }
    if modes is not None:
        doc["predicted_modes"] = modes
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        write_text_atomic(out_dir / "analysis.json", dump_json(doc) + "\n")
        figures = _figures(rec, res, lowpass_hz, out_dir, modes)
        doc["figures"] = figures
    if as_json:
        emit_json(doc)
        return
    click.echo(_table(doc))
    if modes is not None:
        bands = ", ".join(
            f"f{m + 1} {lo:.1f}–{hi:.1f} Hz"
            for m, (lo, hi) in enumerate(zip(modes["f_min_hz"], modes["f_max_hz"], strict=True))
        )
        click.echo(f"\npredicted modes of the placement ({modes['source']}): {bands}")
    if out_dir is None:
        click.echo("\n(add --out DIR for analysis.json and figures)")
    else:
        click.echo("\nfigures: " + ", ".join(doc["figures"]))


def _table(doc: dict) -> str:
    lines = [
        f"{doc['source']}: {doc['duration_s']:.1f} s at {doc['fs']:g} Hz"
        + (", windows suggested from the moving RMS" if doc["windows_suggested"] else "")
    ]
    lines.append(f"{'window':<10}{'start–end [s]':>16}{'RMS x':>9}{'RMS y':>9}{'RMS z':>9}   [g]")
    for name, w in doc["windows"].items():
        r = w["rms"]
        lines.append(
            f"{name:<10}{w['start']:>8.2f}–{w['end']:<7.2f}{r[0]:>9.3f}{r[1]:>9.3f}{r[2]:>9.3f}"
        )
    changes = doc["changes"]
    for key, ch in changes.items():
        if not key.endswith("_note"):
            cells = "".join("     n/a " if v is None else f"{v:>+8.1f}%" for v in ch)
            lines.append(f"{key:<26}{cells}")
    lines += sorted({f"note: {v}" for k, v in changes.items() if k.endswith("_note")})
    for name, w in doc["windows"].items():
        if w["fundamental_hz"]:
            lines.append(f"\n{name}: spindle fundamental {w['fundamental_hz']:.2f} Hz")
            lines.append(f"  {'order':<6}{'freq [Hz]':>10}{'x [g]':>9}{'y [g]':>9}{'z [g]':>9}")
            for h in w["harmonics"]:
                a = h["amplitude"]
                lines.append(
                    f"  {h['order']:<6}{h['freq_hz']:>10.2f}{a[0]:>9.4f}{a[1]:>9.4f}{a[2]:>9.4f}"
                )
        wb, sb = w["welding_band_rms"], w["spindle_band_rms"]
        lines.append(
            f"{name}: welding band (< {doc['lowpass_hz']:g} Hz) RMS "
            + " / ".join(f"{v:.3f}" for v in wb)
            + " g"
            + (
                ""
                if sb is None
                else ";  spindle band "
                f"{doc['spindle_band_hz'][0]:g}–{doc['spindle_band_hz'][1]:g} Hz RMS "
                + " / ".join(f"{v:.3f}" for v in sb)
                + " g"
            )
        )
    return "\n".join(lines)


def _figures(rec, res, cutoff, out_dir: Path, modes: dict | None = None) -> list[str]:
    from weldplace.plots.vibration import signal_figure, spectrum_figure, waveform_figure

    spans = {n: (w.start, w.end) for n, w in res["windows"].items()}
    spectra = {n: amplitude_spectrum(rec.window(*spans[n]), rec.fs) for n in spans}
    harm = {n: w.harmonics for n, w in res["windows"].items() if w.harmonics}
    waves = {}
    for n, (s, e) in spans.items():
        x = lowpass(rec.window(s, e), rec.fs, cutoff)
        k = min(len(x), int(0.2 * rec.fs))
        waves[n] = (s + np.arange(k) / rec.fs, x[:k])
    figs = {
        "signal": signal_figure(rec.time, rec.data, spans),
        "spectrum_0-300Hz": spectrum_figure(
            spectra, 300.0, harm, title="Amplitude spectrum, 0–300 Hz", modes=modes
        ),
        "spectrum_full": spectrum_figure(spectra, None, title="Amplitude spectrum, full band"),
        "lowpass": waveform_figure(waves, cutoff),
    }
    names = []
    for name, fig in figs.items():
        for ext in ("png", "svg"):
            path = out_dir / f"vibration_{name}.{ext}"
            fig.savefig(path, dpi=110)
            names.append(str(path))
    return names
