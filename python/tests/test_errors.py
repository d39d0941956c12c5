"""Pins the errors of the Python API: a hostile URDF raises `ModelError`, a hostile scenario,
controller or goal raises `ScenarioError` (both `ValueError`s, with the command line's one-line
message naming the file and field), an array of the wrong shape, dtype or value raises
`ValueError` naming the argument, and nothing crashes the interpreter."""
import subprocess

import numpy as np
import pytest

import singular
from conftest import ROBOTS, ROOT

PUMA = ROBOTS / "puma560/puma560.urdf"


def test_error_classes_are_value_errors():
    assert issubclass(singular.ModelError, ValueError)
    assert issubclass(singular.ScenarioError, ValueError)
    assert not issubclass(singular.ModelError, singular.ScenarioError)


HOSTILE_URDFS = {
    "not xml": "this is not a robot",
    "no links": "<robot name='x'></robot>",
    "nan joint origin": PUMA.read_text().replace(
        '<joint name="joint1" type="revolute">', '<joint name="joint1" type="revolute">\n<origin xyz="nan 0 0"/>', 1
    ),
    "negative mass": PUMA.read_text().replace('<mass value="', '<mass value="-', 1),
    "cycle": "<robot name='c'><link name='a'/><link name='b'/>"
    "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
    "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
    "<joint name='j2' type='revolute'><parent link='b'/><child link='a'/><axis xyz='0 0 1'/>"
    "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>",
}


@pytest.mark.parametrize("name", sorted(HOSTILE_URDFS))
def test_hostile_urdf_raises_model_error_with_cli_message(cli, tmp_path, name):
    path = tmp_path / "hostile.urdf"
    path.write_text(HOSTILE_URDFS[name])
    assert HOSTILE_URDFS[name] != PUMA.read_text()
    with pytest.raises(singular.ModelError) as e:
        singular.Robot.from_urdf(path)
    msg = str(e.value)
    assert "\n" not in msg and str(path) in msg
    out = subprocess.run(
        [str(cli), "analyze", "--robot", str(path), "--q", "0"], capture_output=True, text=True
    )
    assert out.returncode == 1
    assert out.stderr.strip() == f"error: {msg}"


def test_robot_options_errors():
    with pytest.raises(singular.ModelError, match="missing.urdf"):
        singular.Robot.from_urdf(ROBOTS / "missing.urdf")
    with pytest.raises(singular.ModelError, match="tip"):
        singular.Robot.from_urdf(PUMA, tip="no_such_link")
    with pytest.raises(singular.ModelError, match="--lock"):
        singular.Robot.from_urdf(PUMA, lock="joint1")
    with pytest.raises(ValueError, match="lock"):
        singular.Robot.from_urdf(PUMA, lock=3)
    with pytest.raises(ValueError, match="package_path"):
        singular.Robot.from_urdf(PUMA, package_path=3)


def test_wrong_shapes_dtypes_and_values_name_the_argument():
    robot = singular.Robot.from_urdf(PUMA)
    q = np.zeros(6)
    cases = [
        (lambda: robot.jacobian(np.zeros(5)), r"q: expected shape \(6,\) or \(N, 6\), got \(5,\)"),
        (lambda: robot.jacobian(np.zeros((2, 3, 6))), r"q: expected shape"),
        (lambda: robot.jacobian(np.zeros(6, dtype=np.float32)), "q: dtype float32 is not float64"),
        (lambda: robot.jacobian(np.zeros(6, dtype=int)), "q: dtype int64 is not float64"),
        (lambda: robot.jacobian("abc"), "q: expected a float64 array"),
        (lambda: robot.jacobian(np.full(6, np.nan)), "q: entry 0 is not finite"),
        (lambda: robot.bias(q, np.zeros(3)), "qd: expected shape"),
        (lambda: robot.bias(np.zeros((4, 6)), np.zeros((3, 6))), "qd: shape differs from q's"),
        (lambda: robot.inverse_kinematics(np.zeros(2), np.eye(3), q), r"p: expected shape \(3,\)"),
        (lambda: robot.inverse_kinematics(np.zeros(3), np.eye(2), q), r"R: expected shape \(3, 3\)"),
        (lambda: singular.analyze(robot, q, task="sideways"), "--task: unknown task"),
        (lambda: singular.analyze(robot, np.zeros(7)), "q: expected shape"),
    ]
    for call, pattern in cases:
        with pytest.raises(ValueError, match=pattern):
            call()
    # lists of numbers are taken as float64
    np.testing.assert_array_equal(robot.jacobian([0.0] * 6), robot.jacobian(q))


def test_hostile_scenarios_raise_scenario_error(tmp_path):
    good = (ROOT / "scenarios/type2_boundary.toml").read_text()
    hostile = {
        "syntax": "version = 1\nname = \n",
        "unknown key": good.replace("[sim]", "[sim]\nwarp = 9", 1),
        "negative dt": good.replace("dt = 0.001", "dt = -0.001", 1),
        "unknown controller kind": good.replace('kind = "osc_dls"', 'kind = "magic"', 1),
    }
    for name, text in hostile.items():
        path = tmp_path / f"{name.replace(' ', '_')}.toml"
        path.write_text(text)
        with pytest.raises(singular.ScenarioError) as e:
            singular.Scenario.load(path)
        assert "\n" not in str(e.value) and str(path) in str(e.value), name
        with pytest.raises(singular.ScenarioError, match="<toml>"):
            singular.Scenario.from_toml(text)
    with pytest.raises(singular.ScenarioError, match="cannot read"):
        singular.Scenario.load(tmp_path / "missing.toml")
    sc = singular.Scenario.load(ROOT / "scenarios/type2_boundary.toml")
    with pytest.raises(singular.ScenarioError, match='controller: unknown controller "nope"'):
        singular.run(sc, controller="nope")
    with pytest.raises(singular.ScenarioError, match='controllers: unknown controller "nope"'):
        singular.compare(sc, controllers=["nope"])


def test_control_stack_errors():
    robot = singular.Robot.from_urdf(PUMA)
    q0 = np.array([0.0, 0.5, -0.5, 0.0, 0.5, 0.0])
    goal = 'kind = "hold"'
    with pytest.raises(singular.ScenarioError, match="controller: "):
        singular.ControlStack.from_specs(robot, 'kind = "magic"', goal, q0, 1e-3)
    with pytest.raises(singular.ScenarioError, match="damping"):
        singular.ControlStack.from_specs(robot, 'kind = "dls"\ndamping = -1.0', goal, q0, 1e-3)
    with pytest.raises(singular.ScenarioError, match="goal: "):
        singular.ControlStack.from_specs(robot, 'kind = "dls"', 'kind = "spiral"', q0, 1e-3)
    with pytest.raises(singular.ScenarioError, match="dt"):
        singular.ControlStack.from_specs(robot, 'kind = "dls"', goal, q0, 0.0)
    with pytest.raises(ValueError, match="q0: expected shape"):
        singular.ControlStack.from_specs(robot, 'kind = "dls"', goal, np.zeros(2), 1e-3)
    stack = singular.ControlStack.from_specs(robot, 'kind = "dls"', goal, q0, 1e-3)
    with pytest.raises(ValueError, match="qd: expected shape"):
        stack.tick(0.0, q0, np.zeros(5))
    with pytest.raises(ValueError, match="t: not finite"):
        stack.tick(float("nan"), q0, np.zeros(6))
    env = singular.IdealEnv(robot)
    with pytest.raises(ValueError, match="kind: unknown command kind"):
        env.apply(np.zeros(6), "joint_force")
