//! Derivatives of the geometric tip Jacobian with respect to q, in closed form.
//!
//! `(poses, J) => ∂J/∂q_k` and `(poses, J, w) => dJ[w] = Σ_k w_k ∂J/∂q_k` (= J̇ for q̇ = w).
//! With `z_k` the joint axes and `J_i = (J_vi; J_ωi)` the columns:
//! - k revolute, i ≥ k: `∂J_i/∂q_k = (z_k × J_vi; z_k × J_ωi)` (joint k rotates everything
//!   distal to it, column i included);
//! - i revolute, i < k: `∂J_i/∂q_k = (z_i × J_vk; 0)` (only the tip moves, by `J_vk`);
//! - otherwise 0 (prismatic joints do not rotate; translating the tip does not change a
//!   prismatic column).
//!
//! Used for singular-value and singular-vector rates (SC motion patterns, the type-II
//! potential gradient, the controllability tests of `singularity`). Never allocates. The
//! shapes are the caller's to get right (sized once from the model); they are checked with
//! `debug_assert!` only.

use nalgebra::{DVector, Matrix6xX, Vector3};
use singular_model::RobotModel;

use crate::KinematicsData;

fn col_v(j: &Matrix6xX<f64>, i: usize) -> Vector3<f64> {
    Vector3::new(j[(0, i)], j[(1, i)], j[(2, i)])
}

fn col_w(j: &Matrix6xX<f64>, i: usize) -> Vector3<f64> {
    Vector3::new(j[(3, i)], j[(4, i)], j[(5, i)])
}

fn put(out: &mut Matrix6xX<f64>, i: usize, v: &Vector3<f64>, w: &Vector3<f64>) {
    out[(0, i)] = v.x;
    out[(1, i)] = v.y;
    out[(2, i)] = v.z;
    out[(3, i)] = w.x;
    out[(4, i)] = w.y;
    out[(5, i)] = w.z;
}

/// `(J, axes, w) => dJ[w]` (6×n): the directional derivative of the world Jacobian along the
/// joint direction `w`. `rotational[k]` says whether joint k is revolute; `axes[k]` is its
/// world axis (`KinematicsData::axis_world`). Prerequisite: `tip_jacobian` at the same q.
pub fn jacobian_directional(
    jac: &Matrix6xX<f64>,
    axes: &[Vector3<f64>],
    rotational: &[bool],
    w: &DVector<f64>,
    out: &mut Matrix6xX<f64>,
) {
    let n = jac.ncols();
    debug_assert!(out.ncols() == n && axes.len() == n && rotational.len() == n && w.len() == n);
    // Ω_i = Σ_{k≤i, revolute} w_k z_k (prefix); Σ_{k>i} w_k J_vk = total − prefix
    let mut omega = Vector3::zeros();
    let mut total_v = Vector3::zeros();
    for k in 0..n {
        total_v += col_v(jac, k) * w[k];
    }
    let mut prefix_v = Vector3::zeros();
    for i in 0..n {
        if rotational[i] {
            omega += axes[i] * w[i];
        }
        prefix_v += col_v(jac, i) * w[i];
        let after = total_v - prefix_v; // Σ_{k>i} w_k J_vk
        let jv = col_v(jac, i);
        let jw = col_w(jac, i);
        let mut dv = omega.cross(&jv);
        let dw = omega.cross(&jw);
        if rotational[i] {
            dv += axes[i].cross(&after);
        }
        put(out, i, &dv, &dw);
    }
}

/// `(J, axes) => ∂J/∂q_k` (6×n) for one joint k (`k` ≥ n gives zeros).
pub fn jacobian_partial(
    jac: &Matrix6xX<f64>,
    axes: &[Vector3<f64>],
    rotational: &[bool],
    k: usize,
    out: &mut Matrix6xX<f64>,
) {
    debug_assert_eq!(rotational.len(), jac.ncols());
    partial(jac, axes, |i| rotational[i], k, out);
}

/// `(model, kin) => ∂J/∂q_k` (6×n, world frame, linear rows first) of the tip Jacobian in
/// `kin`. Prerequisites: [`crate::forward_kinematics`] and [`crate::tip_jacobian`] at the same
/// q. `k` ≥ n gives zeros.
pub fn jacobian_derivative(
    model: &RobotModel,
    kin: &KinematicsData,
    k: usize,
    out: &mut Matrix6xX<f64>,
) {
    let joints = model.joints();
    partial(
        &kin.jacobian,
        &kin.axis_world,
        |i| joints[i].kind.is_rotational(),
        k,
        out,
    );
}

fn partial(
    jac: &Matrix6xX<f64>,
    axes: &[Vector3<f64>],
    rotational: impl Fn(usize) -> bool,
    k: usize,
    out: &mut Matrix6xX<f64>,
) {
    let n = jac.ncols();
    debug_assert!(out.ncols() == n && axes.len() == n);
    if k >= n {
        out.fill(0.0);
        return;
    }
    let zk = axes[k];
    let jvk = col_v(jac, k);
    for i in 0..n {
        let (dv, dw) = if i >= k {
            if rotational(k) {
                (zk.cross(&col_v(jac, i)), zk.cross(&col_w(jac, i)))
            } else {
                (Vector3::zeros(), Vector3::zeros())
            }
        } else if rotational(i) {
            (axes[i].cross(&jvk), Vector3::zeros())
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        put(out, i, &dv, &dw);
    }
}
