"""Fault detection and safety limits (sim.faults)."""

import mujoco
import numpy as np
import pytest

from sim.faults import PhysicsGuard, SafetyLimits, SafetyStop, SimulationFault

_XML = """
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <body name="link">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.02" mass="1"/>
    </body>
  </worldbody>
  <actuator><motor joint="hinge" gear="1"/></actuator>
</mujoco>
"""


def _model():
    model = mujoco.MjModel.from_xml_string(_XML)
    return model, mujoco.MjData(model)


def test_healthy_steps_pass():
    model, data = _model()
    guard = PhysicsGuard(model, data)
    for _ in range(100):
        data.ctrl[:] = 0.1
        mujoco.mj_step(model, data)
        guard.check()


def test_nan_control_is_a_fault_not_a_silent_warning():
    model, data = _model()
    guard = PhysicsGuard(model, data)
    data.ctrl[:] = np.nan
    mujoco.mj_step(model, data)
    with pytest.raises(SimulationFault, match="mjWARN_BADCTRL"):
        guard.check()


def test_autoreset_disabled():
    model, data = _model()
    PhysicsGuard(model, data)
    assert model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)


def test_velocity_blow_up_is_detected():
    model, data = _model()
    guard = PhysicsGuard(model, data, max_abs_qvel=50.0)
    data.qvel[:] = 100.0
    mujoco.mj_step(model, data)
    with pytest.raises(SimulationFault, match="blow-up"):
        guard.check()


def test_safety_limits_report_the_first_violation():
    lim = SafetyLimits(
        max_force=50.0,
        max_torque=5.0,
        joint_lower=np.array([-1.0, -1.0]),
        joint_upper=np.array([1.0, 1.0]),
        max_joint_speed=np.array([2.0, 2.0]),
        workspace_lower=np.zeros(3),
        workspace_upper=np.ones(3),
        joint_names=["a1", "a2"],
    )
    assert lim.violation(wrench=[30, 40, 0, 0, 0, 0]) is None  # |F| = 50 N, on the limit
    assert "force 50.1 N" in lim.violation(wrench=[30, 40.1, 0, 0, 0, 0])
    assert "torque" in lim.violation(wrench=[0, 0, 0, 3, 4.1, 0])
    assert "a2 position" in lim.violation(q=[0.0, 1.2])
    assert "a1 speed" in lim.violation(qd=[-2.5, 0.0])
    assert "workspace" in lim.violation(tcp=[0.5, 0.5, 1.5])
    with pytest.raises(SafetyStop, match=r"protective stop at t = 1\.0000 s: force"):
        lim.check(1.0, wrench=[100, 0, 0, 0, 0, 0])


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("qpos", np.nan, r"data\.qpos\[0\] = nan"),
        ("qpos", 2e10, r"data\.qpos\[0\] = 2"),  # beyond MAX_STATE (MuJoCo's mjMAXVAL)
        ("qvel", -np.inf, r"data\.qvel\[0\] = -inf"),
        ("qvel", 60.0, r"data\.qvel\[0\] = 60\.0"),  # above max_abs_qvel
    ],
)
def test_states_that_cannot_be_stepped_are_refused_before_the_step(field, value, needle):
    model, data = _model()
    guard = PhysicsGuard(model, data, max_abs_qvel=50.0)
    guard.check_before_step()  # the initial state is fine
    getattr(data, field)[0] = value
    with pytest.raises(SimulationFault, match=needle):
        guard.check_before_step()
    assert data.time == 0.0  # nothing was stepped


def test_the_state_bound_is_mujocos():
    """MAX_STATE is MuJoCo's own bound (mjMAXVAL): mj_checkPos warns just beyond it, not on it."""
    from sim.faults import MAX_STATE

    model, data = _model()
    guard = PhysicsGuard(model, data)  # MuJoCo's auto-reset off: it only counts the warning
    bad = int(mujoco.mjtWarning.mjWARN_BADQPOS)
    for value, beyond in ((MAX_STATE, False), (MAX_STATE * (1 + 1e-12), True)):
        mujoco.mj_resetData(model, data)
        data.qpos[0] = value
        before = int(data.warning[bad].number)
        mujoco.mj_checkPos(model, data)
        assert (int(data.warning[bad].number) > before) is beyond, value
    mujoco.mj_resetData(model, data)
    guard.reset()
    data.qpos[0] = MAX_STATE  # on the bound: accepted
    guard.check_before_step()
    data.qpos[0] = MAX_STATE * (1 + 1e-12)  # where MuJoCo warns: refused
    with pytest.raises(SimulationFault, match="qpos"):
        guard.check_before_step()
