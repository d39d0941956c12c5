"""Pins that no input crashes the interpreter or escapes the documented errors: a mutation fuzz
through the Python API (mutated URDF text into `Robot.from_urdf`, mutated scenario text into
`Scenario.from_toml`, mutated arrays into the kinematics, `analyze` and `ControlStack`) where
each call either succeeds or raises `ModelError`, `ScenarioError` or `ValueError`. Heavy, so it
runs only with SINGULAR_PY_FUZZ set to the number of inputs (e.g. 10000); a fixed seed, or
SINGULAR_PY_FUZZ_SEED."""
import os
import random

import numpy as np
import pytest

import singular
from conftest import ROBOTS, ROOT

CASES = int(os.environ.get("SINGULAR_PY_FUZZ", "0") or 0)
pytestmark = pytest.mark.skipif(CASES == 0, reason="set SINGULAR_PY_FUZZ=N to run N inputs")

NUMBERS = ["nan", "inf", "-inf", "1e308", "-1", "0", "1e-320", "-0", "9" * 40, "", "x"]


def mutate(text, rng):
    s = list(text)
    for _ in range(rng.randint(1, 4)):
        op = rng.random()
        i = rng.randrange(len(s)) if s else 0
        if op < 0.3 and s:
            del s[i : i + rng.randint(1, 20)]
        elif op < 0.5:
            s[i:i] = list(rng.choice(NUMBERS))
        elif op < 0.7 and s:
            s[i] = chr(rng.randrange(32, 127))
        else:
            j = rng.randrange(len(s)) if s else 0
            s[i:i] = s[j : j + rng.randint(1, 40)]
    return "".join(s)


def hostile_array(rng, n):
    kind = rng.randrange(6)
    if kind == 0:
        return np.full(n, rng.choice([np.nan, np.inf, -np.inf, 1e308, -1e308]))
    if kind == 1:
        return np.zeros(rng.choice([0, 1, n - 1, n + 1, 3 * n]))
    if kind == 2:
        return np.zeros((rng.randrange(0, 3), rng.randrange(0, n + 2), 2))
    if kind == 3:
        return np.zeros(n, dtype=rng.choice([np.int32, np.float32, np.complex128, bool, object]))
    if kind == 4:
        return rng.choice(["q", None, 3, [1, "a"], {"a": 1}])
    return np.random.default_rng(rng.randrange(1 << 30)).uniform(-1e3, 1e3, size=n)


def test_mutation_fuzz_raises_only_documented_errors(tmp_path):
    rng = random.Random(int(os.environ.get("SINGULAR_PY_FUZZ_SEED", "7")))
    urdfs = [(ROBOTS / r).read_text() for r in ("puma560/puma560.urdf", "ntu_arm/ntu_arm.urdf")]
    scenario = (ROOT / "scenarios/type2_boundary.toml").read_text()
    scenario = scenario.replace('urdf = "../robots', f'urdf = "{ROOT}/robots')
    robot = singular.Robot.from_urdf(ROBOTS / "puma560/puma560.urdf")
    q0 = np.array([0.0, 0.5, -0.5, 0.0, 0.5, 0.0])
    stack = singular.ControlStack.from_specs(robot, 'kind = "dls"', 'kind = "hold"', q0, 1e-3)
    path = tmp_path / "m.urdf"
    outcomes = {"ok": 0, "error": 0}
    for k in range(CASES):
        which = k % 3
        try:
            if which == 0:
                path.write_text(mutate(rng.choice(urdfs), rng))
                r = singular.Robot.from_urdf(path)
                r.jacobian(np.zeros(r.dof))
                r.mass_matrix(np.zeros(r.dof))
            elif which == 1:
                sc = singular.Scenario.from_toml(mutate(scenario, rng))
                sc.start()
            else:
                a = hostile_array(rng, robot.dof)
                call = rng.randrange(4)
                if call == 0:
                    robot.bias(a, np.zeros(robot.dof))
                elif call == 1:
                    singular.analyze(robot, a)
                elif call == 2:
                    stack.tick(0.0, a, np.zeros(robot.dof))
                else:
                    robot.fk(a)
            outcomes["ok"] += 1
        except (singular.ModelError, singular.ScenarioError, ValueError) as e:
            assert "\n" not in str(e), str(e)
            outcomes["error"] += 1
    print(f"\nfuzz: {CASES} inputs, {outcomes['ok']} accepted, {outcomes['error']} rejected")
    assert outcomes["ok"] + outcomes["error"] == CASES
