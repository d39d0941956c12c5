#!/usr/bin/env python3
"""Peers side by side, same machine, same sitting: Pinocchio (pip `pin`, Python API) for
FK + Jacobian, M (CRBA) and RNEA on robots/ntu_arm/ntu_arm.urdf, and MuJoCo (pip `mujoco`) for a
simulation step of the same arm, next to our criterion medians (run `cargo bench -p kinematics`
and `cargo bench -p sim` first). Pinocchio's Python binding overhead is measured with a no-op
call and subtracted; ratios are reported because machines are noisy.

Usage: target/pyvenv/bin/pip install pin mujoco && target/pyvenv/bin/python bench/peers.py
"""
import json
import os
import sys
import timeit

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
URDF = os.path.join(ROOT, "robots", "ntu_arm", "ntu_arm.urdf")


def best_ns(fn, number=20000, repeat=7):
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e9


def ours():
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from summary import collect

    res = collect(os.path.join(ROOT, "target", "criterion"))
    get = lambda k: res.get(k, {}).get("median_ns")
    return {
        "fk_jacobian": get("ntu_arm/fk_jacobian"),
        "mass_matrix": get("ntu_arm/mass_matrix"),
        "rnea": get("ntu_arm/rnea"),
        "sim_step": get("rapier_step/step_only_no_contact/4"),  # default 4 substeps
    }


def pinocchio_times():
    import numpy as np
    import pinocchio as pin

    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    fid = model.getFrameId("tool")
    q = np.array([0.3, 0.4, 0.5, -0.6, 0.7, 0.8])
    v = np.array([0.5, -0.4, 0.3, 0.2, -0.1, 0.05])
    a = np.array([0.2, 0.1, -0.3, 0.4, 0.0, -0.2])
    noop = best_ns(lambda: model.nq)  # attribute access through the binding: the floor of any call

    def fkj():
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)

    t = {
        "noop_binding_call": noop,
        "fk_jacobian": best_ns(fkj, number=5000),
        "mass_matrix": best_ns(lambda: pin.crba(model, data, q)),
        "rnea": best_ns(lambda: pin.rnea(model, data, q, v, a)),
    }
    # fk_jacobian makes 3 binding calls
    t["fk_jacobian_minus_overhead"] = t["fk_jacobian"] - 3 * noop
    t["mass_matrix_minus_overhead"] = t["mass_matrix"] - noop
    t["rnea_minus_overhead"] = t["rnea"] - noop
    return t, pin.__version__


def mujoco_times():
    import mujoco

    m = mujoco.MjModel.from_xml_path(URDF)
    d = mujoco.MjData(m)
    m.opt.timestep = 0.001
    d.qpos[:] = [0.3, 0.4, 0.5, -0.6, 0.7, 0.8]
    n = 20000
    # nstep runs the loop in C: no per-step Python overhead
    best = min(timeit.repeat(lambda: mujoco.mj_step(m, d, nstep=n), number=1, repeat=5)) / n * 1e9
    return {"step": best, "ncon_last": int(d.ncon)}, mujoco.__version__


def main():
    out = {"ours_ns": ours()}
    try:
        out["pinocchio_ns"], out["pinocchio_version"] = pinocchio_times()
    except Exception as e:  # noqa: BLE001
        out["pinocchio_error"] = str(e)
    try:
        out["mujoco_ns"], out["mujoco_version"] = mujoco_times()
    except Exception as e:  # noqa: BLE001
        out["mujoco_error"] = str(e)
    ours_ = out["ours_ns"]
    pin_ = out.get("pinocchio_ns", {})
    print(f"{'stage':16s} {'ours [ns]':>12s} {'pinocchio-py [ns]':>18s} {'pin - binding':>14s} {'ratio ours/pin':>15s}")
    for k in ["fk_jacobian", "mass_matrix", "rnea"]:
        o, p, pm = ours_.get(k), pin_.get(k), pin_.get(k + "_minus_overhead")
        ratio = f"{o / pm:.2f}" if o and pm else "-"
        print(f"{k:16s} {o or float('nan'):12.1f} {p or float('nan'):18.1f} {pm or float('nan'):14.1f} {ratio:>15s}")
    if "mujoco_ns" in out:
        s = ours_.get("sim_step")
        r = f"{s / out['mujoco_ns']['step']:.2f}" if s else "-"
        print(f"{'sim step':16s} {s or float('nan'):12.1f} {'mujoco: %.1f' % out['mujoco_ns']['step']:>18s} {'':>14s} {r:>15s}")
    with open(os.path.join(ROOT, "bench", "peers.json"), "w") as f:
        json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
