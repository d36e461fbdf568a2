"""weldplace: where to install a weldment in front of a friction-stir-welding robot.

The library face (`weldplace.api`, loaded on first use so that ``import weldplace`` stays
cheap): `load_case`, `spec`, `problem`, `evaluate`, `optimize_placement`, `compensate`,
`seam_modes`. The model and its conventions: docs/model.md.
"""

from weldplace.version import __version__

#: the functions of `weldplace.api` served as ``weldplace.<name>``
_API = (
    "load_case",
    "spec",
    "problem",
    "check_spec",
    "evaluate",
    "optimize_placement",
    "compensate",
    "seam_modes",
)

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        from weldplace import api

        return getattr(api, name)
    raise AttributeError(f"module 'weldplace' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})
