"""Pins the kinematics and dynamics of `singular.Robot` (fk, jacobian, jacobian_dot_qdot,
mass_matrix, gravity, bias, and their batched forms) against Pinocchio, through the workspace's
own checker tests/py/pinocchio_check.py, at random states of the shipped arms and of two
published arms (example-robot-data's UR5 and Franka Panda)."""
import json
import subprocess
import sys

import numpy as np
import pytest

import singular
from conftest import ROBOTS, ROOT, SHIPPED

TOL = 1e-9


def pinocchio(urdf, tip, qs, qds, lock=None):
    req = {"urdf": str(urdf), "tip": tip, "qs": qs.tolist(), "qds": qds.tolist()}
    if lock:
        req["lock"] = lock
    out = subprocess.run(
        [sys.executable, str(ROOT / "tests/py/pinocchio_check.py")],
        input=json.dumps(req),
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


def random_states(robot, count, seed):
    rng = np.random.default_rng(seed)
    lo, hi = robot.limits
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    q = rng.uniform(lo, hi, size=(count, robot.dof))
    qd = rng.uniform(-1.5, 1.5, size=(count, robot.dof))
    return q, qd


def check_against_pinocchio(urdf, tip=None, lock=None, package_path=None, seed=1):
    robot = singular.Robot.from_urdf(urdf, tip=tip, lock=lock, package_path=package_path)
    q, qd = random_states(robot, 12, seed)
    ref = pinocchio(urdf, robot.tip, q, qd, lock)
    assert ref["joint_names"] == robot.joint_names
    p, R = robot.fk(q)
    J = robot.jacobian(q)
    M = robot.mass_matrix(q)
    g = robot.gravity(q)
    a = robot.jacobian_dot_qdot(q, qd)
    b = robot.bias(q, qd)
    for k, st in enumerate(ref["states"]):
        np.testing.assert_allclose(p[k], st["position"], atol=TOL)
        np.testing.assert_allclose(R[k], st["rotation"], atol=TOL)
        np.testing.assert_allclose(J[k], st["jacobian"], atol=TOL)
        np.testing.assert_allclose(M[k], st["mass_matrix"], atol=TOL)
        np.testing.assert_allclose(g[k], st["gravity"], atol=TOL)
        np.testing.assert_allclose(a[k], st["bias_acceleration"], atol=TOL)
        np.testing.assert_allclose(b[k], st["coriolis"], atol=TOL)
        # the single-state forms are the batched rows
        np.testing.assert_array_equal(robot.jacobian(q[k]), J[k])
        np.testing.assert_array_equal(robot.mass_matrix(q[k]), M[k])
        np.testing.assert_array_equal(robot.bias(q[k], qd[k]), b[k])


@pytest.mark.parametrize("rel", SHIPPED)
def test_shipped_arms_agree_with_pinocchio(rel):
    check_against_pinocchio(ROBOTS / rel)


def test_ur5_agrees_with_pinocchio(erd_share):
    urdf = erd_share / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    check_against_pinocchio(urdf, tip="tool0", package_path=[erd_share], seed=2)


def test_panda_agrees_with_pinocchio(erd_share):
    urdf = erd_share / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    lock = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
    check_against_pinocchio(urdf, tip="panda_link8", lock=lock, package_path=[erd_share], seed=3)


def test_inverse_kinematics_reaches_a_reachable_pose():
    robot = singular.Robot.from_urdf(ROBOTS / "puma560/puma560.urdf")
    q_goal = np.array([0.3, 0.4, -0.5, 0.2, 0.6, -0.1])
    p, R = robot.fk(q_goal)
    q, residual = robot.inverse_kinematics(p, R, q_goal + 0.05)
    assert residual < 1e-9
    p2, R2 = robot.fk(q)
    np.testing.assert_allclose(p2, p, atol=1e-9)
    np.testing.assert_allclose(R2, R, atol=1e-9)
