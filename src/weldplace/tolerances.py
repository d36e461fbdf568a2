"""Numerical tolerances shared by the reference code, the compiled kernel and the checks.

One place, so that the plain per-pose reference (`objective.reference`, `robot.ik`) and the
kernel (`objective.kernel`) can never disagree about what counts as "within a limit". The
kernel reads these as compile-time constants; an edit here recompiles it on the next run
(numba's cache is keyed on this file too: `weldplace.jitcache`).
"""

#: Angles [rad]: a joint this far past a limit still counts as within it; MDH twists and
#: zero lengths of the analytic-IK family are compared to this.
ANGLE_TOL = 1e-9
#: Reach: ``|cos β| ≤ 1 + REACH_TOL`` counts as reachable (round-off at full stretch).
REACH_TOL = 1e-9
#: Below this a wrist (sin θ5) or a force component is treated as singular / zero.
SINGULAR_TOL = 1e-12
#: Intrusion into the floor or the keep-out cylinder below this [m] counts as none.
CELL_TOL = 1e-12
#: Two configurations whose ranking keys differ by at most this, relative, tie (the
#: earlier is kept: noflip before flip, whose S_P differ only by round-off).
TIE_TOL = 1e-9
