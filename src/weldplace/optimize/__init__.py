"""Optimizers behind one ask/tell protocol (`optimize.base`): the paper's PSO and DDPSO,
baselines and the default multistart; `make` builds one by name from its settings."""

from weldplace.errors import InputError
from weldplace.optimize.baselines import CMAES, DifferentialEvolution, RandomSearch
from weldplace.optimize.ddpso import DDPSO
from weldplace.optimize.multistart import Multistart
from weldplace.optimize.pso import PSO, SPSO2011

METHODS = {
    "multistart": Multistart,
    "ddpso": DDPSO,
    "pso": PSO,
    "spso2011": SPSO2011,
    "cmaes": CMAES,
    "de": DifferentialEvolution,
    "random": RandomSearch,
}


def make(method: str, settings: dict | None = None):
    """An optimizer by name with explicit settings (`optimize.settings` schemas); unknown
    names or keys are errors. ``make(result.method, result.settings)`` rebuilds the
    optimizer of a result."""
    from weldplace.optimize.settings import coerce

    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    settings = coerce(method, settings)
    try:
        return METHODS[method](**settings)
    except TypeError as exc:
        raise InputError(f"method {method}: {exc}") from None
