"""Fatality risk curves (Rosén & Sander 2009; Joksch 1993)."""

import numpy as np
import pytest

from escs.model.risk import occupant_fatality_risk, pedestrian_fatality_risk


def test_rosen_sander_ratios_from_their_abstract():
    r30, r40, r50 = pedestrian_fatality_risk(np.array([30.0, 40.0, 50.0]) / 3.6)
    assert r50 / r40 > 2.0
    assert r50 / r30 > 5.0
    assert r50 == pytest.approx(1 / (1 + np.exp(6.9 - 0.09 * 50)))


def test_pedestrian_risk_is_monotone_and_zero_without_impact():
    v = np.linspace(0.0, 40.0, 200)
    risk = pedestrian_fatality_risk(v)
    assert risk[0] == 0.0
    assert np.all(np.diff(risk[1:]) > 0)
    assert np.all((risk >= 0) & (risk < 1))


def test_joksch():
    assert float(occupant_fatality_risk(71 * 0.44704)) == pytest.approx(1.0)
    assert float(occupant_fatality_risk(100.0)) == 1.0
    assert float(occupant_fatality_risk(71 * 0.44704 / 2)) == pytest.approx(1 / 16)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: pedestrian_fatality_risk(-1.0), r"^Invalid impact_speed -1.0"),
        (lambda: occupant_fatality_risk(np.nan), r"^Invalid delta_v nan"),
        (lambda: occupant_fatality_risk(1.0, reference_speed=0.0), r"^Invalid reference_speed"),
    ],
)
def test_rejects(call, match):
    with pytest.raises(ValueError, match=match):
        call()
