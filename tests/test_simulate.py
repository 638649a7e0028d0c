import math

import numpy as np
import pytest

from tspaper import PAPER_PARAMS as P
from tspaper import controllers, friction, lmi, simulate

pytestmark = pytest.mark.filterwarnings("ignore:Solution may be inaccurate:UserWarning")


@pytest.fixture(scope="module")
def design():
    return controllers.tracking_design(P)


@pytest.fixture(scope="module")
def runs(design):
    return simulate.compare(design=design)


def test_table4_has_every_controller_and_quantity(runs):
    table = {k: r.rmse for k, r in runs.items()}
    assert set(table) == {"pid", "ts", "ts_paper", "ct"}
    assert all(set(v) == {"q1", "q2", "dq1", "dq2"} for v in table.values())
    assert all(math.isfinite(x) and x > 0 for v in table.values() for x in v.values())


def test_table4_is_deterministic(design, runs):
    again = simulate.table4(design=design)
    assert again == {k: r.rmse for k, r in runs.items()}


def test_ts_tracks_better_than_plain_pid(runs):
    assert runs["ts"].rmse["q1"] < runs["pid"].rmse["q1"] / 10


def test_refining_the_plant_step_tenfold_changes_rmse_below_one_percent(design):
    conv = simulate.convergence(10, design=design)
    assert max(v for d in conv.values() for v in d.values()) < 0.01


def test_static_friction_holds_a_joint_below_breakaway():
    f = friction.Stribeck(tau_s=2.0, tau_c=1.5)
    inv_m = (1.0, 0.0, 1.0)
    tf1, tf2, s1, s2 = f.torques(0.0, 0.0, 1.5, -0.5, inv_m)
    assert s1 and s2 and (tf1, tf2) == (1.5, -0.5)
    tf1, _, s1, _ = f.torques(0.0, 0.0, 3.0, 0.0, inv_m)
    assert not s1 and tf1 == 2.0


def test_slip_friction_follows_the_stribeck_curve():
    f = friction.Stribeck(tau_s=2.0, tau_c=1.5, v_s=0.05)
    assert math.isclose(f.slip_torque(1e-9), 2.0, rel_tol=1e-6)
    assert math.isclose(f.slip_torque(-10.0), -1.5, rel_tol=1e-9)


def test_invalid_friction_is_rejected():
    with pytest.raises(ValueError):
        friction.Stribeck(tau_s=1.0, tau_c=2.0)


def test_unstable_loop_raises_instead_of_returning_nan():
    ctl = controllers.PID(kp=-5e5, ki=0.0, kd=0.0, params=P, name="bad")
    with pytest.raises(RuntimeError, match="non-finite"):
        simulate.simulate(ctl)


def test_leaving_the_region_is_flagged(design):
    small = lmi.CERTIFIED_REGION.symmetric([0.1, 0.1, 0.1, 0.1], name="tiny")
    r = simulate.simulate(controllers.ComputedTorque(P), region=small)
    assert r.left_region


def test_without_friction_computed_torque_tracks_almost_exactly():
    r = simulate.simulate(controllers.ComputedTorque(P), friction=friction.NO_FRICTION)
    assert r.rmse["q1"] < 1e-5 and r.rmse["q2"] < 1e-5
