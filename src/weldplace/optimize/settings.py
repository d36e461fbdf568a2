"""Every optimizer's settings in one place: name, type, valid range, default, meaning.

One schema per method, read by ``--set`` parsing (`coerce`), by the error messages and by
the docs table (``docs/settings.md``, `markdown`; a test keeps it current). A new method
registers its schema here with `register`; a test fails for any method in
`weldplace.optimize.METHODS` without one, or whose schema differs from its constructor.

Regenerate the docs table with ``python -m weldplace.optimize.settings > docs/settings.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from weldplace.errors import SettingError

#: a float, or a pair LO,HI drawn from per generation (SciPy's "dithering")
DITHER = "dither"


@dataclass(frozen=True)
class Setting:
    """One setting of one method.

    ``kind`` is ``int``, ``float``, ``str`` (one of ``choices``) or `DITHER`; numbers lie in
    ``[low, high]`` (ends open where ``low_open``/``high_open``), or equal one of ``also``
    (special values such as 0 for "automatic", explained in ``meaning``).
    """

    name: str
    kind: type | str
    default: object
    meaning: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    also: tuple = ()

    def type_text(self) -> str:
        return {int: "integer", float: "number", str: "choice", DITHER: "number or LO,HI"}[
            self.kind
        ]

    def range_text(self) -> str:
        if self.kind is str:
            return "one of " + ", ".join(self.choices)
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        text = f"{lo}{_g(self.low, '−∞')}, {_g(self.high, '∞')}{hi}"
        if self.also:
            text += " or " + ", ".join(_g(v) for v in self.also)
        return text

    def coerce(self, value, where: str):
        """``value`` (text from ``--set``, or a Python value) as this setting's type, or a
        `SettingError` naming ``where``, the valid range and the meaning."""

        def bad(what: str) -> SettingError:
            valid = self.range_text()
            if self.kind is not str:
                valid = f"{self.type_text()} in {valid}"
            return SettingError(
                f"{where}: {what}; valid: {valid} ({self.meaning}; default {_g(self.default)})"
            )

        if self.kind is str:
            if value not in self.choices:
                raise bad(f"{value!r} is not a valid choice")
            return value
        if self.kind == DITHER:
            if isinstance(value, str):
                parts = value.strip("()[] ").split(",")
            elif isinstance(value, list | tuple):
                parts = list(value)
            else:
                parts = [value]
            if len(parts) not in (1, 2):
                raise bad(f"{value!r} is neither a number nor a pair LO,HI")
            nums = tuple(self._number(p, float, bad) for p in parts)
            if len(nums) == 2 and nums[0] > nums[1]:
                raise bad(f"{value!r}: LO must not exceed HI")
            return nums[0] if len(nums) == 1 else nums
        return self._number(value, self.kind, bad)

    def _number(self, value, kind, bad):
        if isinstance(value, bool):
            raise bad(f"{value!r} is not a number")
        try:
            if kind is int:
                if isinstance(value, float) and not value.is_integer():
                    raise ValueError
                v = int(value)
            else:
                v = float(value)
        except (TypeError, ValueError, OverflowError):
            raise bad(f"{value!r} is not {'an integer' if kind is int else 'a number'}") from None
        if v in self.also:
            return v
        if not math.isfinite(v) or not self._in_range(v):
            raise bad(f"{value!r} is out of range")
        return v

    def _in_range(self, v: float) -> bool:
        if self.low is not None and (v < self.low or (self.low_open and v == self.low)):
            return False
        return not (
            self.high is not None and (v > self.high or (self.high_open and v == self.high))
        )


def _g(v, none: str = "") -> str:
    if v is None:
        return none
    if isinstance(v, tuple):
        return ",".join(_g(x) for x in v)
    return f"{v:g}" if isinstance(v, int | float) else str(v)


SCHEMAS: dict[str, tuple[Setting, ...]] = {}


def register(method: str, *settings: Setting) -> None:
    """Declare the settings of ``method`` (the keywords of its constructor, in order)."""
    names = [s.name for s in settings]
    if len(set(names)) != len(names):
        raise ValueError(f"{method}: a setting is declared twice: {names}")
    SCHEMAS[method] = tuple(settings)


def schema(method: str) -> tuple[Setting, ...]:
    if method not in SCHEMAS:
        raise SettingError(f"method {method!r} has no settings schema (optimize/settings.py)")
    return SCHEMAS[method]


def coerce(method: str, settings: dict | None, where: str = "settings") -> dict:
    """Check ``settings`` of ``method`` (values as text or Python values) against its
    schema; return them typed. Unknown keys and bad values raise `SettingError`."""
    by_name = {s.name: s for s in schema(method)}
    out = {}
    for key, value in (settings or {}).items():
        if key not in by_name:
            raise SettingError(
                f"{where}: {method} has no setting {key!r} (its settings: {', '.join(by_name)})"
            )
        shown = value if isinstance(value, str) else _g(value) if value is not None else value
        out[key] = by_name[key].coerce(value, f"{where} {method}.{key}={shown}")
    return out


def markdown() -> str:
    """The settings of every method as Markdown tables (``docs/settings.md``)."""
    lines = [
        "# Optimizer settings",
        "",
        "Set with `weldplace optimize --method M --set KEY=VALUE` or",
        "`weldplace study --set M.KEY=VALUE`. Generated from `src/weldplace/optimize/settings.py`",
        "(`python -m weldplace.optimize.settings > docs/settings.md`); a test keeps it current.",
    ]
    for method, settings in SCHEMAS.items():
        lines += ["", f"## {method}", "", "| setting | type | valid | default | meaning |"]
        lines.append("|---|---|---|---|---|")
        for s in settings:
            lines.append(
                f"| `{s.name}` | {s.type_text()} | {s.range_text()} | {_g(s.default)} | "
                f"{s.meaning} |"
            )
    return "\n".join(lines) + "\n"


_SWARM = (
    Setting("n_particles", int, 50, "swarm size N", 2, 100_000),
    Setting("w", float, 0.5, "inertia weight (Eq. 23)", 0.0, 1.2),
    Setting("c1", float, 0.5, "cognitive coefficient", 0.0, 4.0),
    Setting("c2", float, 0.5, "social coefficient", 0.0, 4.0),
    Setting("vmax_frac", float, 0.2, "velocity clamp, share of each range", 0.0, 1.0, True),
)

register("pso", *_SWARM)
register(
    "spso2011",
    _SWARM[0],
    Setting("w", float, 1.0 / (2.0 * math.log(2.0)), "inertia weight 1/(2 ln 2)", 0.0, 1.2),
    Setting("c1", float, 0.5 + math.log(2.0), "cognitive coefficient 0.5 + ln 2", 0.0, 4.0),
    Setting("c2", float, 0.5 + math.log(2.0), "social coefficient 0.5 + ln 2", 0.0, 4.0),
    _SWARM[4],
)
register(
    "ddpso",
    *_SWARM,
    Setting("T_s", int, 5, "stagnation window [iterations]", 1, 100_000),
    Setting("delta_n", int, 20, "explorer increment ΔN (0 < ΔN < N)", 1, 100_000),
    Setting("n_min", int, 10, "smallest exploiter N_min (≤ N − ΔN)", 1, 100_000),
    Setting(
        "stall_tol",
        float,
        1e-4,
        "relative gain below which a swarm stagnates",
        0.0,
        1.0,
        high_open=True,
    ),
)
register(
    "cmaes",
    Setting("sigma0", float, 0.3, "initial step, share of each range", 0.0, 1.0, True),
    Setting("popsize", int, 0, "first population λ; 0: 4 + 3 ln(d)", 2, 100_000, also=(0,)),
    Setting("incpopsize", float, 2.0, "population factor per IPOP restart", 1.0, 10.0),
)
register(
    "de",
    Setting("popsize", int, 30, "population per free variable (SciPy's popsize)", 1, 10_000),
    Setting(
        "mutation",
        DITHER,
        (0.5, 1.0),
        "differential weight F, or LO,HI dithered",
        0.0,
        2.0,
        high_open=True,
    ),
    Setting("recombination", float, 0.7, "crossover probability CR", 0.0, 1.0),
    Setting(
        "strategy",
        str,
        "best1bin",
        "SciPy's mutation strategy",
        choices=tuple(
            f"{base}{x}"
            for x in ("bin", "exp")
            for base in ("best1", "rand1", "randtobest1", "currenttobest1", "best2", "rand2")
        ),
    ),
)
register("random", Setting("batch", int, 50, "placements per batch", 1, 100_000))
register(
    "multistart",
    Setting("restarts", int, 6, "independent restarts (the agreement counts them)", 1, 1000),
    Setting("samples", int, 2048, "Sobol samples per restart (rounded down to 2^m)", 2, 2**20),
    Setting("starts", int, 64, "local CMA-ES searches per restart", 1, 10_000),
    Setting("popsize", int, 8, "offspring per local search and iteration λ", 4, 1000),
    Setting(
        "sigma0",
        float,
        0.15,
        "initial step of the coarse searches, share of each range",
        0.0,
        1.0,
        True,
    ),
    Setting("coarse_iters", int, 200, "iterations of the coarse searches at most", 1, 100_000),
    Setting("polish", int, 4, "distinct ends polished on the full seam per restart", 1, 1000),
    Setting(
        "polish_sigma",
        float,
        0.02,
        "initial step of the polish, share of each range",
        0.0,
        1.0,
        True,
    ),
    Setting("polish_iters", int, 500, "iterations of the polish at most", 1, 100_000),
    Setting("coarse_points", int, 16, "seam points of the coarse search (2 or more)", 2, 100_000),
    Setting(
        "spread", float, 0.1, "least distance between starts, share of the box diagonal", 0.0, 1.0
    ),
    Setting(
        "coarse_tolfun",
        float,
        1e-4,
        "a coarse search stops when its best improves by less than this (relative) over "
        "10 + 30 d / λ iterations",
        0.0,
        1.0,
    ),
    Setting(
        "niche",
        float,
        0.02,
        "a coarse search stops when its mean comes this near a better one's, share of the "
        "box diagonal (0: never)",
        0.0,
        1.0,
    ),
    Setting(
        "polish_tolfun",
        float,
        1e-5,
        "a polish stops when its best improves by less than this (relative) over "
        "10 + 30 d / λ iterations",
        0.0,
        1.0,
    ),
    Setting(
        "polish_niche",
        float,
        0.005,
        "a polish stops when its mean comes this near a better one's, share of the box "
        "diagonal (0: never)",
        0.0,
        1.0,
    ),
)


if __name__ == "__main__":
    print(markdown(), end="")
