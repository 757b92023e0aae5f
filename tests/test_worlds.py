"""The compiled MJCF models equal the paper's specification (README: the worlds)."""

import mujoco
import numpy as np
import pytest

from envs import load_model, mjcf_hashes


def box_inertia(mass, x, y, z):
    """Principal moments of a solid box with full side lengths x, y, z."""
    return mass / 12 * np.array([y**2 + z**2, x**2 + z**2, x**2 + y**2])


@pytest.mark.parametrize("world", ["acrobot", "cartpole"])
def test_common_physics(world):
    m = load_model(world)
    assert m.opt.timestep == 0.01
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    np.testing.assert_array_equal(m.opt.gravity, [0, 0, -9.81])
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert np.all(m.dof_damping == 0) and np.all(m.dof_frictionloss == 0)
    assert np.all(m.dof_armature == 0)
    assert m.nu == 1
    np.testing.assert_array_equal(m.actuator_ctrlrange, [[-1, 1]])
    assert m.actuator_ctrllimited[0]


def test_acrobot_spec():
    m = load_model("acrobot")
    link1, link2 = m.body("link1").id, m.body("link2").id
    for b in (link1, link2):
        assert m.body_mass[b] == pytest.approx(0.1274, abs=1e-4)
        np.testing.assert_allclose(m.body_ipos[b], [0, 0, -0.15])  # centre of mass mid-link
        np.testing.assert_allclose(
            sorted(m.body_inertia[b]), sorted(box_inertia(m.body_mass[b], 0.02, 0.02, 0.3))
        )
    np.testing.assert_allclose(m.body_pos[link2], [0, 0, -0.3])  # middle hinge at link 1's end
    np.testing.assert_allclose(m.site("tip").pos, [0, 0, -0.3])
    for j in ("shoulder", "elbow"):
        assert m.joint(j).type == mujoco.mjtJoint.mjJNT_HINGE
        np.testing.assert_array_equal(m.joint(j).axis, [0, 1, 0])
        np.testing.assert_allclose(m.joint(j).pos, [0, 0, 0])  # hinge at the top of its link
    # only the middle hinge is actuated, with 0.125 N.m at action 1
    assert m.actuator_trnid[0, 0] == m.joint("elbow").id
    assert m.actuator_gear[0, 0] == 0.125


def test_cartpole_spec():
    m = load_model("cartpole")
    cart, pole = m.body("cart").id, m.body("pole").id
    assert m.body_mass[cart] == pytest.approx(0.085)
    assert m.body_mass[pole] == pytest.approx(0.038)
    np.testing.assert_allclose(m.body_inertia[cart], box_inertia(0.085, 0.1, 0.04, 0.02))
    np.testing.assert_allclose(m.body_inertia[pole], box_inertia(0.038, 0.01333, 0.01333, 0.2))
    np.testing.assert_allclose(m.body_pos[cart], [0, 0, 0.02])  # cart centre 0.02 m above ground
    np.testing.assert_allclose(m.body_pos[pole], [0, 0, 0])  # pole hinged at the cart's centre
    np.testing.assert_allclose(m.body_ipos[pole], [0, 0, 0.1])  # pole's bottom end at the hinge
    slider, hinge = m.joint("slider"), m.joint("hinge")
    assert slider.type == mujoco.mjtJoint.mjJNT_SLIDE
    np.testing.assert_array_equal(slider.axis, [1, 0, 0])
    assert m.jnt_limited[slider.id]
    np.testing.assert_array_equal(slider.range, [-0.5, 0.5])
    assert hinge.type == mujoco.mjtJoint.mjJNT_HINGE
    np.testing.assert_array_equal(hinge.axis, [0, 1, 0])
    assert m.actuator_trnid[0, 0] == slider.id
    assert m.actuator_gear[0, 0] == 5.0


def test_rk4_is_an_option_and_bad_names_are_refused():
    assert load_model("acrobot", "rk4").opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    with pytest.raises(ValueError, match="unknown integrator"):
        load_model("acrobot", "verlet")
    with pytest.raises(ValueError, match="unknown world"):
        load_model("pendulum")


def test_mjcf_hashes_are_sha256():
    hashes = mjcf_hashes()
    assert set(hashes) == {"acrobot", "cartpole"}
    assert all(len(h) == 64 for h in hashes.values())
