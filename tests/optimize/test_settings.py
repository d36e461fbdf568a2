"""The settings schemas: one per method, equal to its constructor, read by --set and docs."""

import inspect
from pathlib import Path

import pytest

from weldplace.errors import SettingError
from weldplace.optimize import METHODS
from weldplace.optimize.settings import SCHEMAS, coerce, markdown, schema
from weldplace.study.run import make_optimizer

DOCS = Path(__file__).parents[2] / "docs" / "settings.md"


@pytest.mark.parametrize("method", list(METHODS))
def test_every_method_has_a_schema_equal_to_its_constructor(method):
    params = inspect.signature(METHODS[method].__init__).parameters
    declared = {k: p.default for k, p in params.items() if k != "self"}
    assert method in SCHEMAS, f"register a settings schema for {method} in optimize/settings.py"
    assert {s.name: s.default for s in schema(method)} == declared
    for s in schema(method):  # every default is valid under its own schema
        assert coerce(method, {s.name: s.default}) == {s.name: s.default}
    make_optimizer(method, {s.name: s.default for s in schema(method)})


def test_no_schema_without_a_method():
    assert set(SCHEMAS) == set(METHODS)


def test_docs_table_is_current():
    assert DOCS.read_text(encoding="utf-8") == markdown(), (
        "regenerate: python -m weldplace.optimize.settings > docs/settings.md"
    )


@pytest.mark.parametrize(
    "method, key, value, typed",
    [
        ("de", "popsize", "20", 20),
        ("de", "mutation", "0.7", 0.7),
        ("de", "mutation", "0.4,0.9", (0.4, 0.9)),
        ("de", "strategy", "rand1exp", "rand1exp"),
        ("cmaes", "popsize", "0", 0),
        ("ddpso", "T_s", "20", 20),
        ("pso", "w", "0.7", 0.7),
    ],
)
def test_text_values_are_typed(method, key, value, typed):
    assert coerce(method, {key: value}) == {key: typed}


@pytest.mark.parametrize(
    "method, key, value",
    [
        ("de", "popsize", "0"),
        ("de", "popsize", "-3"),
        ("de", "popsize", "2.5"),
        ("de", "recombination", "5"),
        ("de", "recombination", "abc"),
        ("de", "strategy", "bogus"),
        ("de", "mutation", "0.9,0.5"),
        ("de", "mutation", "nan"),
        ("pso", "w", "abc"),
        ("pso", "n_particles", "0"),
        ("cmaes", "sigma0", "0"),
        ("cmaes", "popsize", "1"),
        ("random", "batch", "inf"),
        ("ddpso", "T_s", "True"),
        ("de", "nonsense", "1"),
    ],
)
def test_bad_values_name_the_setting_and_its_range(method, key, value):
    with pytest.raises(SettingError) as err:
        coerce(method, {key: value}, "--set")
    msg = str(err.value)
    assert f"{method}" in msg and key in msg and "--set" in msg
    if key != "nonsense":
        assert "valid:" in msg
