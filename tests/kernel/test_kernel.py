"""The kernel: one source for every formula, interpreted and compiled alike."""

import numpy as np
import pytest

from escs import _runtime
from escs.kernel import batch, compiled, formulas


def test_constants_of_the_paper():
    assert formulas.WEIGHTS == (1, 4, 36, 576, 14400)  # Table 6
    assert formulas.EXCHANGED_SEGMENT == 2  # C-B, fact 5
    assert np.degrees(formulas.MAX_STEERING_ANGLE) == pytest.approx(10.0)


def test_compiled_loops_run_the_interpreted_formulas():
    speed = np.array([12.0, 16.0, 20.0, 30.0, 0.5])
    out = [np.empty(5, dtype=bool), np.empty(5), np.empty(5), np.empty(5)]
    compiled.braking_arrays(
        speed, np.full(5, 10.0), np.full(5, 1407.0), 10600.0, 140.0, 70.0, 5.0, *out
    )
    for i, v0 in enumerate(speed):
        hit, v, t, stop = formulas.braking(float(v0), 10.0, 1407.0, 10600.0, 140.0, 70.0, 5.0)
        assert out[0][i] == hit
        assert out[1][i] == pytest.approx(v, rel=1e-15)
        assert out[3][i] == pytest.approx(stop, rel=1e-15)
        if hit:
            assert out[2][i] == pytest.approx(t, rel=1e-15)


def test_a_stale_compiled_cache_is_dropped(tmp_path):
    # Numba keys its cache on a loop's own file; a changed kernel file must not run old code.
    kernel = tmp_path / "kernel"
    cache = kernel / "__pycache__"
    cache.mkdir(parents=True)
    (kernel / "formulas.py").write_text("x = 1\n", encoding="ascii")
    stale = cache / "batch.evaluate_block-1.py311.nbi"
    stale.write_bytes(b"old")
    other = cache / "formulas.cpython-311.pyc"
    other.write_bytes(b"kept")
    (cache / "kernel.sha256").write_text("not the kernel's hash", encoding="ascii")
    _runtime.drop_stale_cache(kernel)
    assert not stale.exists()
    assert other.exists()
    stamp = (cache / "kernel.sha256").read_text(encoding="ascii")
    stale.write_bytes(b"current")
    _runtime.drop_stale_cache(kernel)  # the hash matches now: the cache stays
    assert stale.exists()
    assert (cache / "kernel.sha256").read_text(encoding="ascii") == stamp
    (kernel / "formulas.py").write_text("x = 2\n", encoding="ascii")  # a formula edited
    _runtime.drop_stale_cache(kernel)
    assert not stale.exists()
    assert other.exists()


def test_compiled_loops_get_no_broadcast_views(monkeypatch):
    # Numba reads a view's writeable flag when it first compiles for it; a view from
    # np.broadcast_arrays warns then (an error under pytest), whichever test comes first.
    import warnings

    from escs.model.cost import deformation_cost
    from escs.model.crash import barrier_crash
    from escs.model.dynamics import path_position

    run = compiled.elementwise
    checked: list[bool] = []

    def strict(loop, inputs, parameters, dtypes):
        def looked_at(*arrays):
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                checked.extend(a.flags.writeable for a in arrays if isinstance(a, np.ndarray))
            return loop(*arrays)

        return run(looked_at, inputs, parameters, dtypes)

    monkeypatch.setattr(compiled, "elementwise", strict)
    barrier_crash([10.0], 1400.0)  # one of the shape, one broadcast to it
    deformation_cost([0.7], 2)
    path_position([1.0], 0.1)
    path_position(np.ones(3), [0.0, 0.05, 0.1])
    assert len(checked) > 0
    assert all(checked)


def test_curvature_is_the_inverse_turning_radius():
    # Independently: the front axle steered by gamma turns about a centre on the rear axle's
    # line at R = L / tan(gamma) (the bicycle model's geometry, Rajamani, Vehicle Dynamics
    # and Control, 2.2); compiled and interpreted alike.
    wheelbase = 2.7
    for gamma in (-0.17, -0.05, 0.0, 0.01, 0.15):
        radius = wheelbase / np.tan(gamma) if gamma else np.inf
        assert formulas.curvature(gamma, wheelbase) == pytest.approx(1.0 / radius, abs=1e-15)
    angles = np.array([-0.17, 0.0, 0.15])
    out = np.empty(3)
    compiled.curvature_arrays(angles, wheelbase, out)
    assert out.tolist() == [formulas.curvature(a, wheelbase) for a in angles.tolist()]


def test_rotated_keeps_lengths_and_composes():
    rng = np.random.default_rng(7)
    x, y = rng.normal(size=50), rng.normal(size=50)
    a, b = rng.uniform(-np.pi, np.pi, size=2)
    u, v = formulas.rotated(x, y, np.cos(a), np.sin(a))  # arrays element by element
    np.testing.assert_allclose(np.hypot(u, v), np.hypot(x, y), rtol=1e-14)
    np.testing.assert_allclose(np.arctan2(v, u), np.angle(np.exp(1j * (np.arctan2(y, x) + a))))
    twice = formulas.rotated(*formulas.rotated(x, y, np.cos(a), np.sin(a)), np.cos(b), np.sin(b))
    once = formulas.rotated(x, y, np.cos(a + b), np.sin(a + b))
    np.testing.assert_allclose(twice, once, atol=1e-14)
    assert formulas.rotated(1.0, 0.0, 0.0, 1.0) == (0.0, 1.0)  # a quarter turn of x is y


def test_utilitarian_choice_is_the_argmin_with_ties_to_the_least_intervention():
    rng = np.random.default_rng(3)
    for _ in range(200):
        costs = rng.choice([0.0, 1.0, 2.5, 7.0], size=6)
        turns = rng.permutation(6) * 0.01
        cheapest = np.flatnonzero(costs == costs.min())
        expected = int(cheapest[np.argmin(turns[cheapest])])
        assert formulas.utilitarian_choice(costs.tolist(), turns.tolist(), 1e-12) == expected
        chosen = np.empty(1, dtype=np.intp)
        batch.utilitarian_arrays(costs[None], turns[None], 1e-12, chosen)
        assert chosen[0] == expected
    # Within the tolerance is a tie; NaN costs tie with nothing and give the first.
    assert formulas.utilitarian_choice([1.0 + 1e-13, 1.0], [0.0, 0.1], 1e-12) == 0
    assert formulas.utilitarian_choice([np.nan, np.nan], [0.1, 0.0], 1e-12) == 0


def test_per_person():
    assert formulas.per_person(12.0, 4) == 3.0
    assert formulas.per_person(5.0, 0) == 0.0
