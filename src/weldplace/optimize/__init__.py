"""Optimizers behind one protocol (`optimize.base`): the paper's PSO and DDPSO and baselines."""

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
