"""The planar impulse-momentum collision (Brach 1983): properties and known cases."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from escs.kernel.formulas import planar_impulse

speeds = st.floats(-40.0, 40.0)
masses = st.floats(50.0, 40_000.0)
angles = st.floats(-math.pi, math.pi)


@given(
    vx=speeds, vy=speeds, ox=speeds, oy=speeds, angle=angles, m1=masses, m2=masses,
    e=st.floats(0.0, 1.0), mu=st.floats(0.0, 1.5),
)  # fmt: skip
def test_momentum_is_conserved_and_energy_never_rises(vx, vy, ox, oy, angle, m1, m2, e, mu):
    nx, ny = math.cos(angle), math.sin(angle)
    ax, ay, bx, by, jn, jt = planar_impulse(vx, vy, ox, oy, nx, ny, m1, m2, e, mu)
    scale = m1 * 40 + m2 * 40
    assert m1 * ax + m2 * bx == pytest.approx(m1 * vx + m2 * ox, abs=1e-9 * scale)
    assert m1 * ay + m2 * by == pytest.approx(m1 * vy + m2 * oy, abs=1e-9 * scale)
    before = 0.5 * m1 * (vx * vx + vy * vy) + 0.5 * m2 * (ox * ox + oy * oy)
    after = 0.5 * m1 * (ax * ax + ay * ay) + 0.5 * m2 * (bx * bx + by * by)
    assert after <= before * (1 + 1e-12) + 1e-9
    approach = (vx - ox) * nx + (vy - oy) * ny
    if approach > 0:
        # Along the normal the approach is reversed by the restitution ...
        assert (ax - bx) * nx + (ay - by) * ny == pytest.approx(-e * approach, abs=1e-9 * 80)
        # ... and across it friction takes at most mu (1 + e) v_n of relative speed.
        tx, ty = -ny, nx
        before_t = (vx - ox) * tx + (vy - oy) * ty
        after_t = (ax - bx) * tx + (ay - by) * ty
        assert abs(after_t) <= abs(before_t) + 1e-9
        assert abs(before_t) - abs(after_t) <= mu * (1 + e) * approach + 1e-9
        assert before_t * after_t >= -1e-9  # friction never reverses the sliding
        assert jn == pytest.approx((1 + e) * approach * m1 * m2 / (m1 + m2))
        assert 0.0 <= jt <= mu * jn * (1 + 1e-12)
    else:
        assert (ax, ay, bx, by, jn, jt) == (vx, vy, ox, oy, 0.0, 0.0)


def test_head_on_elastic_equal_masses_exchange_velocities():
    a = planar_impulse(10.0, 0.0, -4.0, 0.0, 1.0, 0.0, 1000.0, 1000.0, 1.0, 0.0)
    assert a[:4] == pytest.approx((-4.0, 0.0, 10.0, 0.0))


def test_plastic_impact_gives_the_common_velocity():
    # Newton's plastic impact: both move on at the momentum-weighted mean velocity.
    a = planar_impulse(20.0, 0.0, 5.0, 0.0, 1.0, 0.0, 1500.0, 500.0, 0.0, 0.0)
    common = (1500 * 20 + 500 * 5) / 2000
    assert a[0] == pytest.approx(common)
    assert a[2] == pytest.approx(common)


def test_a_barrier_stops_the_normal_motion_and_friction_slows_the_graze():
    # The graze of issue 19: 2.1 m/s normal to a wall at 17.3 m/s along it.
    vn, vt = 2.1, math.sqrt(17.3**2 - 2.1**2)
    for e, mu in ((0.0, 0.0), (0.4, 0.6)):
        vx, vy, ox, oy, jn, jt = planar_impulse(
            vt, -vn, 0.0, 0.0, 0.0, -1.0, 1500.0, math.inf, e, mu
        )
        assert (ox, oy) == (0.0, 0.0)  # the barrier does not move
        assert vy == pytest.approx(e * vn)  # bounced off the wall at e v_n
        assert vx == pytest.approx(vt - mu * (1 + e) * vn)  # it slides on
        assert jn == pytest.approx(1500.0 * (1 + e) * vn)
        assert jt == pytest.approx(mu * jn)  # sliding throughout: the full friction
    # Enough friction stops the sliding, never reverses it.
    vx, *_ = planar_impulse(1.0, -2.1, 0.0, 0.0, 0.0, -1.0, 1500.0, math.inf, 0.4, 5.0)
    assert vx == pytest.approx(0.0, abs=1e-12)
