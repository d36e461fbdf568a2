"""The natural-frequency section of a report page (docs/model.md §11): frequencies along the seam,
the margin to the spindle's harmonics, the safe spindle speeds."""

from __future__ import annotations

from weldplace.objective.modes import modes_doc
from weldplace.report.page import table

#: the robot whose link masses and inertias are estimates (its file says so)
ESTIMATED_MASSES = "fsw-heavy"


def modes_section(sm, rpm: float, img, robot) -> str:
    """Natural frequencies along the seam (`modes.seam.SeamModes`) of ``robot``, the
    margin to the spindle at ``rpm`` and the safe speeds."""
    from weldplace.plots.modes import campbell_figure, frequencies_figure  # matplotlib

    d = modes_doc(sm, rpm, 10.0)
    bands = ", ".join(f"{a:.0f}–{b:.0f}" for a, b in d["safe_rpm"]) or "none"
    rows = [
        [f"f{m + 1}", f"{d['f_min_hz'][m]:.2f}", f"{d['f_max_hz'][m]:.2f}"]
        for m in range(len(d["f_min_hz"]))
    ]
    estimates = f" ({ESTIMATED_MASSES}'s are estimates)" if robot.name == ESTIMATED_MASSES else ""
    return "\n".join(
        [
            "<h3>Natural frequencies</h3>",
            table(["mode", "min [Hz]", "max [Hz]"], rows),
            f"<p>At {d['rpm']:g} rpm the smallest margin of a mode to a spindle harmonic "
            f"(k = 1…5) is {d['margin_pct_min']:.1f} % (point {d['worst_point']}). Spindle "
            f"speeds keeping 10 % from every mode in {d['rpm_range'][0]:g}–"
            f"{d['rpm_range'][1]:g} rpm: {bands}.</p>",
            '<p class="note">Flexible joints, rigid links, from the masses in the robot file'
            f"{estimates}.</p>",
            img(
                frequencies_figure(sm.s_mm, sm.f, d["rpm"], d["harmonics"]),
                "natural frequencies along the seam",
                "modes_along_seam",
            ),
            img(
                campbell_figure(sm.f, d["rpm"], d["harmonics"], d["rpm_range"], d["safe_rpm"]),
                "Campbell chart",
                "modes_campbell",
            ),
        ]
    )
