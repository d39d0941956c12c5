#!/usr/bin/env python3
"""Groups a flat `perf` profile of the rapier step (self time per symbol) into pipeline stages.

    SINGULAR_PROFILE_STATE=free SINGULAR_PROFILE_CONFIG=shipped \\
        perf record -F 2999 -o free.data target/release/deps/step_profile-<hash> 6
    python3 bench/perf_stages.py free.data [contact.data ...]

Self time only (no call graphs: the release build has no frame pointers), so a symbol inlined
into its caller counts for the caller; the groups below follow rapier 0.36.1's function names.
Samples outside the step (the profiler's own loop, set-up) are under "other".
"""
import re
import subprocess
import sys

STAGES = [
    ("multibody dynamics: M, Coriolis, LU (every substep)",
     r"update_mass_matrix|quadform|LU<|lu::|MultibodyLu|update_acceleration|update_velocities|free_velocity_energy_guard|gemm|gemv|dof_inverse_inertia|rearrange"),
    ("multibody FK + body poses/velocities (every substep)",
     r"Multibody::forward_kinematics|body_to_parent|update_rigid_bodies|MultibodyJoint::jacobian|jacobian_mul_coordinates|MultibodyJoint::integrate|Multibody::integrate|world_com|world_inv_inertia|update_world_mass_properties|apply_displacements|sincos|sin|cos"),
    ("joint rows: limits and motors (every substep)",
     r"unit_joint_limit|unit_joint_motor|GenericJointConstraint|JointGenericInternalConstraintBuilder|JointGenericExternal|velocity_constraints|coupling"),
    ("contact rows (build + solve)",
     r"fill_jacobians|contact_constraint|ContactConstraint|ContactWithCoulomb|ContactWithTwist|coulomb|generic_contact|GenericContact|solver_contact|SolverContact|ContactPoint"),
    ("solver orchestration (staged workers, solver bodies)",
     r"staged_island_solver|SolverBodies|solver_body|StageSync|velocity_solver|VelocitySolver"),
    ("collider AABBs + broad phase",
     r"support_point|support_map_aabb|aabb|Aabb|bvh|Bvh|broad_phase|BroadPhase"),
    ("narrow phase (pairs, manifolds)",
     r"narrow_phase|NarrowPhase|contact_manifold|ContactManifold|parry3d_f64::query|pfm|PolygonalFeature|contact_pair|ContactPair|manifold"),
    ("islands", r"island|Island"),
    ("CCD", r"ccd|CCD"),
    ("step bookkeeping (user changes, quarantine, step_inner)",
     r"user_changes|step_inner|quarantine|Quarantine|PhysicsPipeline|PhysicsWorld|modification_tracking|RigidBodySet|ColliderSet|soft_bod|SoftBod"),
    ("ours: torque pairs, read-back, contact list", r"\bsim::"),
    ("allocation (malloc/free, Vec collects)", r"malloc|free|calloc|_int_|memset|memmove|memcpy|from_iter|unlink_chunk|RawVec|alloc::"),
]


def stages(path):
    out = subprocess.run(
        ["perf", "report", "-i", path, "--stdio", "--no-children", "--sort", "symbol"],
        capture_output=True, text=True, check=True,
    ).stdout
    acc = {name: 0.0 for name, _ in STAGES}
    acc["other"] = 0.0
    for line in out.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[[.k]\]\s+(.*)", line)
        if not m:
            continue
        pct, sym = float(m.group(1)), m.group(2)
        for name, pat in STAGES:
            if re.search(pat, sym):
                acc[name] += pct
                break
        else:
            acc["other"] += pct
    return acc


def main():
    files = sys.argv[1:]
    if not files:
        sys.exit(__doc__)
    res = [stages(f) for f in files]
    print(f"{'stage':58s}" + "".join(f"{f:>16s}" for f in files))
    for name in list(res[0]):
        print(f"{name:58s}" + "".join(f"{r[name]:15.1f}%" for r in res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
