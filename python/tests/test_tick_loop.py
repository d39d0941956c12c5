"""Pins the tick level: a loop driven from Python (`ControlStack.tick` on `IdealEnv`, the
scenario's controller and goal tables) reproduces the Rust run of the same scenario on the
ideal engine step for step, and Ctrl-C during `singular.run` raises KeyboardInterrupt after
finishing a readable recording."""
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from mcap.reader import make_reader

import singular
from conftest import ROOT


@pytest.mark.parametrize("scenario,label", [
    ("scenarios/type2_boundary.toml", "osc_type2"),
    ("scenarios/puma560_wrist.toml", None),
])
def test_python_tick_loop_reproduces_the_rust_run(scenario, label):
    sc = singular.Scenario.load(ROOT / scenario)
    assert sc.engine == "ideal"
    label = label or sc.controllers[0]
    rust = singular.run(sc, controller=label).trace
    robot = sc.robot()
    q0 = sc.start()
    stack = singular.ControlStack.from_specs(robot, sc.controller_toml(label), sc.goal_toml(), q0, sc.dt)
    env = singular.IdealEnv(robot, sc.dt)
    env.set_state(q0, np.zeros(robot.dof))
    steps = len(rust.t)
    qs, taus, codes = np.zeros((steps, robot.dof)), np.zeros((steps, robot.dof)), []
    for k in range(steps):
        q, qd = env.state()
        command, _ = stack.tick(k * sc.dt, q, qd)
        qs[k], taus[k] = q, command
        codes.append(stack.status_code)
        env.apply(command, stack.command_kind)
        env.step()
    np.testing.assert_array_equal(qs, rust.q)
    np.testing.assert_array_equal(taus, rust.tau)
    np.testing.assert_array_equal(np.array(codes, dtype=np.uint8), rust.status)


CHILD = """
import sys, singular
sc = singular.Scenario.from_toml(open(sys.argv[1]).read().replace("duration = 1.8", "duration = 600.0"))
print("started", flush=True)
try:
    singular.run(sc, controller="osc_type2", record=sys.argv[2])
except KeyboardInterrupt:
    print("interrupted", flush=True)
"""


def test_ctrl_c_interrupts_a_run_and_leaves_a_readable_recording(tmp_path):
    text = (ROOT / "scenarios/type2_boundary.toml").read_text()
    text = text.replace('urdf = "../robots', f'urdf = "{ROOT}/robots')
    src = tmp_path / "long.toml"
    src.write_text(text)
    out = tmp_path / "long.mcap"
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(src), str(out)], stdout=subprocess.PIPE, text=True
    )
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.5)
    child.send_signal(signal.SIGINT)
    rest, _ = child.communicate(timeout=60)
    assert child.returncode == 0 and rest.strip() == "interrupted"
    with open(out, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count > 0
        assert sum(1 for _ in reader.iter_messages()) == summary.statistics.message_count
