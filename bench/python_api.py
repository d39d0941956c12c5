"""Per-call cost of the Python package against Pinocchio's Python bindings, in one process:
`robot.jacobian(q)` against `pinocchio.computeFrameJacobian` (the tip's LOCAL_WORLD_ALIGNED
Jacobian), `ControlStack.tick` (osc_type2, the full tick: kinematics, analysis, M, b, g,
controller), and the batched `robot.jacobian(Q)` over (N, n) per state.

    pip install ./python -r tests/py/requirements.txt
    python bench/python_api.py [--out bench/python_api.json]

Each figure is the best of 7 repeats of a timed loop (time.perf_counter), per call.
"""
import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import singular

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "robots/ntu_arm/ntu_arm.urdf"


def per_call(f, calls, repeats=7):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            f()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "bench/python_api.json"))
    ap.add_argument("--calls", type=int, default=20000)
    args = ap.parse_args()

    robot = singular.Robot.from_urdf(URDF)
    n = robot.dof
    rng = np.random.default_rng(1)
    q = rng.uniform(-1.0, 1.0, n)
    qd = np.zeros(n)

    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    fid = model.getFrameId(robot.tip, pin.FrameType.BODY)
    assert model.nq == n, "the arm has no continuous joints: q is Pinocchio's q"
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    np.testing.assert_allclose(pin.computeFrameJacobian(model, data, q, fid, frame), robot.jacobian(q), atol=1e-9)

    stack = singular.ControlStack.from_specs(
        robot, 'kind = "osc_type2"', 'kind = "hold"', q, 1e-3
    )

    calls = args.calls
    results = {
        "robot": robot.name,
        "dof": n,
        "python": platform.python_version(),
        "pinocchio": pin.__version__,
        "singular_jacobian_us": 1e6 * per_call(lambda: robot.jacobian(q), calls),
        "pinocchio_computeFrameJacobian_us": 1e6
        * per_call(lambda: pin.computeFrameJacobian(model, data, q, fid, frame), calls),
        "singular_tick_osc_type2_us": 1e6 * per_call(lambda: stack.tick(0.0, q, qd), calls // 4),
    }
    for N in (1000, 100000):
        Q = rng.uniform(-1.0, 1.0, (N, n))
        reps = max(1, 200000 // N)
        results[f"singular_jacobian_batched_N{N}_us_per_state"] = (
            1e6 * per_call(lambda: robot.jacobian(Q), reps) / N
        )
    results["ratio_jacobian_singular_over_pinocchio"] = (
        results["singular_jacobian_us"] / results["pinocchio_computeFrameJacobian_us"]
    )
    text = json.dumps(results, indent=2)
    print(text)
    Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
