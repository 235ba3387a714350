"""Reserve and primary actuators as Section 2.1 and Appendix A define them."""
import casadi as ca
import numpy as np
import pytest

from pitch_model.core.actuators import Actuators

pytestmark = pytest.mark.compute


def test_seven_reserves_on_the_throwing_arm_and_27_primaries(pitcher):
    act = Actuators.of(pitcher)
    assert act.is_reserve.sum() == 7 and (~act.is_reserve).sum() == 27
    reserves = dict(zip(np.array(act.coordinates)[act.is_reserve], act.peak_torques[act.is_reserve]))
    assert reserves == {"shoulder_flexion_r": 450, "shoulder_abduction_r": 450, "shoulder_rotation_r": 450,
                        "elbow_flexion_r": 350, "pro_sup_r": 350, "wrist_deviation_r": 120, "wrist_flexion_r": 300}
    assert act.names[pitcher.names.index("shoulder_rotation_r")] == "shoulder_rotation_r_reserve"
    assert act.names[0] == "pelvis_tilt_primary"


def test_controls_scale_by_peak_torque_numerically_and_symbolically(pitcher):
    act = Actuators.of(pitcher)
    u = np.linspace(-1, 1, 34)
    assert np.allclose(act.torques(u), u * pitcher.peak_torques)
    x = ca.SX.sym("u", 34)
    assert np.allclose(np.array(ca.Function("tau", [x], [act.torques(x)])(u)).ravel(), u * pitcher.peak_torques)
