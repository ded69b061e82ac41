"""The kernel: one source for every formula, interpreted and compiled alike."""

import numpy as np
import pytest

from escs.kernel import compiled, formulas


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


def test_a_stale_compiled_cache_is_dropped(tmp_path, monkeypatch):
    # Numba keys its cache on a loop's own file; a changed kernel file must not run old code.
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    stale = cache / "compiled.evaluate_block-1.py311.nbi"
    stale.write_bytes(b"old")
    other = cache / "formulas.cpython-311.pyc"
    other.write_bytes(b"kept")
    (cache / "kernel.sha256").write_text("not the kernel's hash", encoding="ascii")
    monkeypatch.setattr(compiled, "__file__", str(tmp_path / "compiled.py"))
    compiled._drop_stale_cache()
    assert not stale.exists()
    assert other.exists()
    stamp = (cache / "kernel.sha256").read_text(encoding="ascii")
    stale.write_bytes(b"current")
    compiled._drop_stale_cache()  # the hash matches now: the cache stays
    assert stale.exists()
    assert (cache / "kernel.sha256").read_text(encoding="ascii") == stamp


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
