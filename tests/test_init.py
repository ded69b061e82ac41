"""The package: a lazy top level whose names load on first use."""

import subprocess
import sys

import pytest

import escs


def _modules_after(code):
    done = subprocess.run(
        [sys.executable, "-c", f"import sys\n{code}\nprint(' '.join(sorted(sys.modules)))"],
        capture_output=True,
        text=True,
        check=True,
    )
    return set(done.stdout.split())


def test_import_loads_nothing_heavy():
    loaded = _modules_after("import escs")
    assert not {"numpy", "scipy", "numba", "matplotlib", "pyarrow"} & loaded


def test_a_decision_needs_neither_scipy_nor_a_compiler():
    loaded = _modules_after(
        "import escs\nescs.decide(escs.Scenario(speed=20.0, occupants=2, pedestrians=2))"
    )
    assert "numpy" in loaded
    assert not {"scipy", "numba", "matplotlib"} & loaded  # the paper's braking: no Lambert W


@pytest.mark.parametrize("name", sorted(set(escs.__all__) - {"__version__"}))
def test_every_public_name_loads(name):
    assert getattr(escs, name) is not None
    assert name in dir(escs)


def test_unknown_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        _ = escs.nope
