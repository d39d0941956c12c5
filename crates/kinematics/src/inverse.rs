//! Inverse kinematics of the tip pose, for setting up start states (a scenario's
//! `start_on_goal`, the stand-in scenarios, the examples): damped Newton on the pose error with
//! the model's own Jacobian, inside the joint limits. Setup only: allocates.

use crate::{forward_kinematics, tip_jacobian, KinematicsData};
use nalgebra::{DMatrix, DVector, Isometry3, Vector6};
use singular_model::RobotModel;

/// `(target, seed) => (q, residual)`: solves for q near `seed` with `world_from_tip(q) = target`
/// on the selected `rows` of the pose error `(p; θ)` (linear rows first; all six: the full
/// pose), q clamped to the joint limits. Returns the last iterate and its residual norm (m,
/// rad); the iteration stops below 1e-12.
pub fn solve_ik(
    model: &RobotModel,
    target: &Isometry3<f64>,
    seed: &DVector<f64>,
    rows: [bool; 6],
) -> (DVector<f64>, f64) {
    let n = model.dof();
    let mut kin = KinematicsData::new(model);
    let mut q = seed.clone();
    let mut residual = f64::INFINITY;
    let sel: Vec<usize> = (0..6).filter(|&i| rows[i]).collect();
    for _ in 0..500 {
        forward_kinematics(model, &mut kin, &q);
        tip_jacobian(model, &mut kin);
        let p = kin.world_from_tip.translation.vector;
        let pe = target.translation.vector - p;
        let r = kin.world_from_tip.rotation;
        let oe = (target.rotation * r.inverse()).scaled_axis();
        let e6 = Vector6::new(pe.x, pe.y, pe.z, oe.x, oe.y, oe.z);
        let e = DVector::from_iterator(sel.len(), sel.iter().map(|&i| e6[i]));
        residual = e.norm();
        if residual < 1e-12 {
            break;
        }
        let j = DMatrix::from_fn(sel.len(), n, |i, c| kin.jacobian[(sel[i], c)]);
        let lambda2 = 1e-6 + 1e-2 * residual.min(1.0).powi(2);
        let jjt = &j * j.transpose() + DMatrix::identity(sel.len(), sel.len()) * lambda2;
        let Some(inv) = jjt.try_inverse() else { break };
        let mut dq = j.transpose() * inv * e;
        let step = dq.norm();
        if step > 0.2 {
            dq *= 0.2 / step;
        }
        q += dq;
        for (i, jnt) in model.joints().iter().enumerate() {
            q[i] = q[i].clamp(jnt.limits.lower, jnt.limits.upper);
        }
    }
    (q, residual)
}

/// [`solve_ik`] from `seed`, and when that fails from 200 deterministic pseudo-random seeds in
/// the joint limits; returns the converged solution closest to `seed` (or the best residual).
pub fn solve_ik_multistart(
    model: &RobotModel,
    target: &Isometry3<f64>,
    seed: &DVector<f64>,
    rows: [bool; 6],
) -> (DVector<f64>, f64) {
    let (q, r) = solve_ik(model, target, seed, rows);
    if r < 1e-9 {
        return (q, r);
    }
    let mut best: (DVector<f64>, f64, f64) = (q, r, f64::INFINITY);
    let mut state = 0x2545f4914f6cdd1du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200 {
        let s = DVector::from_iterator(
            model.dof(),
            model.joints().iter().map(|j| {
                let lo = j.limits.lower.max(-std::f64::consts::PI);
                let hi = j.limits.upper.min(std::f64::consts::PI);
                lo + (hi - lo) * uniform()
            }),
        );
        let (q, r) = solve_ik(model, target, &s, rows);
        let dist = (&q - seed).norm();
        let better = if r < 1e-9 {
            best.1 >= 1e-9 || dist < best.2
        } else {
            best.1 >= 1e-9 && r < best.1
        };
        if better {
            best = (q, r, if r < 1e-9 { dist } else { f64::INFINITY });
        }
    }
    (best.0, best.1)
}
