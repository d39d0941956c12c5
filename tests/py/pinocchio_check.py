"""Independent reference for the kinematics and dynamics tests: reads a JSON request on stdin
{"urdf": path, "tip": frame, "qs": [[...], ...]} and prints, per q, Pinocchio's tip pose,
LOCAL_WORLD_ALIGNED Jacobian (linear rows first), CRBA mass matrix and generalized gravity."""
import json
import sys

import numpy as np
import pinocchio as pin

req = json.load(sys.stdin)
model = pin.buildModelFromUrdf(req["urdf"])
data = model.createData()
fid = model.getFrameId(req["tip"])
out = {"joint_names": [model.names[i] for i in range(1, model.njoints)], "states": []}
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


for q in req["qs"]:
    q = to_pinocchio(np.array(q, dtype=float))
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(model, data, q)
    oMf = data.oMf[fid]
    out["states"].append({
        "position": oMf.translation.tolist(),
        "rotation": oMf.rotation.tolist(),
        "jacobian": J.tolist(),
        "mass_matrix": M.tolist(),
        "gravity": g.tolist(),
    })
json.dump(out, sys.stdout)
