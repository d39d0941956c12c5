"""Independent reference for the kinematics and dynamics tests: reads a JSON request on stdin
{"urdf": path, "tip": frame, "qs": [[...], ...], "qds": [[...], ...] (optional),
 "lock": {joint: value} (optional)} and prints, per q, Pinocchio's tip pose, LOCAL_WORLD_ALIGNED
Jacobian (linear rows first), CRBA mass matrix and generalized gravity; with "qds" also the
classical tip acceleration at zero q̈ (J̇q̇) and the Coriolis/centrifugal torque C(q, q̇)q̇.

Every joint that is not on the chain from the root to the tip frame is locked (at its "lock"
value, 0 by default) with pinocchio.buildReducedModel, which welds the locked bodies to their
parents and merges their inertia: the reference for arms with grippers and other branches."""
import json
import sys

import numpy as np
import pinocchio as pin

req = json.load(sys.stdin)
full = pin.buildModelFromUrdf(req["urdf"])
tip_full = full.getFrameId(req["tip"], pin.FrameType.BODY)
chain = set(full.supports[full.frames[tip_full].parentJoint])
locks = req.get("lock", {})
to_lock = [j for j in range(1, full.njoints) if j not in chain]
if to_lock:
    q_lock = pin.neutral(full)
    for jid in to_lock:
        j = full.joints[jid]
        v = float(locks.get(full.names[jid], 0.0))
        if j.nq == 2:
            q_lock[j.idx_q:j.idx_q + 2] = [np.cos(v), np.sin(v)]
        elif j.nq == 1:
            q_lock[j.idx_q] = v
    model = pin.buildReducedModel(full, to_lock, q_lock)
else:
    model = full
data = model.createData()
fid = model.getFrameId(req["tip"], pin.FrameType.BODY)
out = {
    "joint_names": [model.names[i] for i in range(1, model.njoints)],
    "locked": [full.names[j] for j in to_lock],
    "states": [],
}


def to_pinocchio(q):
    # continuous joints have nq = 2 in Pinocchio: (cos θ, sin θ)
    out = pin.neutral(model)
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        th = q[j.idx_v]
        if j.nq == 2:
            out[j.idx_q:j.idx_q + 2] = [np.cos(th), np.sin(th)]
        else:
            out[j.idx_q] = th
    return out


qds = req.get("qds")
for k, q in enumerate(req["qs"]):
    q = to_pinocchio(np.array(q, dtype=float))
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(model, data, q)
    oMf = data.oMf[fid]
    st = {
        "position": oMf.translation.tolist(),
        "rotation": oMf.rotation.tolist(),
        "jacobian": J.tolist(),
        "mass_matrix": M.tolist(),
        "gravity": g.tolist(),
    }
    if qds is not None:
        v = np.array(qds[k], dtype=float)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        a = pin.getFrameClassicalAcceleration(
            model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        st["bias_acceleration"] = np.concatenate([a.linear, a.angular]).tolist()
        st["coriolis"] = (pin.rnea(model, data, q, v, np.zeros(model.nv)) - g).tolist()
    out["states"].append(st)
json.dump(out, sys.stdout)
