"""Pins that the Python package reports what the command line reports: `singular.analyze`
equals `singular analyze --json` field for field, a `singular.run` summary equals `singular run
--json` for the same scenario (all but the wall time), `compare` equals `compare --json`, `suite`
returns and writes `singular suite`'s report, and a run's trace agrees with its summary (steps, start state, σ_min, errors, final status)."""
import json
import subprocess

import numpy as np
import pytest

import singular
from conftest import ROBOTS, ROOT

STATES = [
    ("puma560/puma560.urdf", "full", [0.0] * 6, None),
    ("puma560/puma560.urdf", "full", [0.3, -0.2, 0.5, 0.1, -0.4, 0.7], [0.1, 0.2, -0.3, 0.4, 0.0, 0.5]),
    ("ntu_arm/ntu_arm.urdf", "full", [0.1, 0.2, 0.3, 0.0, 0.5, 0.0], None),
    ("planar_3r/planar_3r.urdf", "planar", [0.0, 0.0, 0.0], [0.5, -0.5, 0.2]),
    ("planar_3r/planar_3r.urdf", "planar", [0.4, 1.1, -0.7], None),
]


def cli_json(cli, *args):
    out = subprocess.run([str(cli), *args], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode in (0, 2), out.stderr
    return json.loads(out.stdout)


@pytest.mark.parametrize("rel,task,q,qd", STATES)
def test_analyze_equals_cli_json(cli, rel, task, q, qd):
    urdf = ROBOTS / rel
    args = ["analyze", "--robot", str(urdf), "--q", ",".join(map(repr, q)), "--task", task, "--json"]
    if qd is not None:
        args += ["--qd", ",".join(map(repr, qd))]
    expected = cli_json(cli, *args)
    robot = singular.Robot.from_urdf(urdf)
    a = singular.analyze(robot, np.array(q), task=task, qd=None if qd is None else np.array(qd))
    assert a.as_dict() == expected
    assert list(a.sigma) == expected["singular_values"]
    assert a.region == expected["classification"]["kind"]
    assert a.controllability == expected["controllability"]
    # the full SVD reproduces the raw task Jacobian
    rows = [0, 1, 5] if task == "planar" else list(range(6))
    J = np.asarray(expected["jacobian"])[rows]
    S = np.zeros((len(rows), robot.dof))
    np.fill_diagonal(S, a.sigma)
    np.testing.assert_allclose(a.U @ S @ a.V.T, J, atol=1e-10)


def without_wall_time(report):
    for c in report["controllers"]:
        c.pop("wall_time_s")
    return report


SCENARIO = "scenarios/type2_boundary.toml"


def test_run_summary_equals_cli_json(cli):
    expected = without_wall_time(cli_json(cli, "run", SCENARIO, "--no-record", "--json"))
    sc = singular.Scenario.load(ROOT / SCENARIO)
    r = singular.run(sc)
    summary = without_wall_time(r.summary)
    # the file is named as given: the CLI got a relative path, Python an absolute one
    assert summary.pop("scenario_file") == str(ROOT / SCENARIO)
    expected.pop("scenario_file")
    assert summary == expected


def test_trace_agrees_with_summary():
    sc = singular.Scenario.load(ROOT / SCENARIO)
    label = sc.controllers[1]
    r = singular.run(sc, controller=label)
    m, tr = r.metrics, r.trace
    assert m["controller"] == label
    steps = m["steps"]
    assert tr.t.shape == (steps,)
    assert tr.q.shape == tr.qd.shape == tr.tau.shape == (steps, 6)
    assert tr.tip_position.shape == (steps, 3) and tr.tip_rotation.shape == (steps, 3, 3)
    np.testing.assert_array_equal(tr.q[0], m["initial_q"])
    np.testing.assert_array_equal(tr.t, np.arange(steps) * sc.dt)
    assert tr.sigma_min.min() == m["min_sigma"]
    assert np.linalg.norm(tr.position_error, axis=1).max() == pytest.approx(m["max_position_error"], rel=1e-12)
    # the last step's status is the summary's final status
    robot = sc.robot()
    stack = singular.ControlStack.from_specs(
        robot, sc.controller_toml(label), sc.goal_toml(), tr.q[0], sc.dt
    )
    name = None
    for k in range(steps):
        _, name = stack.tick(tr.t[k], tr.q[k], tr.qd[k])
        assert stack.status_code == tr.status[k]
    assert name == m["final_status"]
    # the tip pose is the model's forward kinematics of the traced q
    p, R = robot.fk(tr.q)
    np.testing.assert_array_equal(p, tr.tip_position)
    np.testing.assert_array_equal(R, tr.tip_rotation)


def test_compare_equals_cli_json(cli, tmp_path):
    expected = without_wall_time(cli_json(cli, "compare", SCENARIO, "--json"))
    sc = singular.Scenario.load(ROOT / SCENARIO)
    res = singular.compare(sc, plots=tmp_path / "plots")
    summary = without_wall_time(res.summary)
    summary.pop("scenario_file")
    expected.pop("scenario_file")
    assert summary == expected
    assert sorted(res.traces) == sorted(sc.controllers)
    assert (tmp_path / "plots" / "report.md").is_file()


def test_suite_report_equals_cli(cli, tmp_path):
    args = ["--seed", "3", "--cases", "2", "--robots", str(ROOT / "robots")]
    out = subprocess.run(
        [str(cli), "suite", *args, "--out", str(tmp_path / "cli")], capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    expected = json.loads((tmp_path / "cli/report/summary.json").read_text())
    report = singular.suite(3, 2, out=tmp_path / "py", robots=ROOT / "robots")
    assert report == expected
    assert json.loads((tmp_path / "py/report/summary.json").read_text()) == expected
    with pytest.raises(singular.ScenarioError, match='--families: unknown family "nope"'):
        singular.suite(3, 2, out=tmp_path / "bad", families=["nope"])
