//! Orientation error: the log map `e_o = log(R_d Rᵀ)^∨` (theory §5 allows it in place of
//! Siciliano's `½ Σ n × n_d`).
//!
//! `e_o` is the rotation vector (axis · angle, world frame) that takes the current orientation
//! to the desired one. It equals `½ Σ n × n_d` to first order and, unlike that form, stays
//! proportional to the angle up to π (no loss of gain for large errors).

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

/// `(R, R_d) => e_o = log(R_d Rᵀ)^∨` (rad, world frame). Never allocates.
pub fn orientation_error(rotation: &Rotation3<f64>, desired: &Rotation3<f64>) -> Vector3<f64> {
    let delta = desired * rotation.transpose();
    let e = log_map(&UnitQuaternion::from_rotation_matrix(&delta));
    if e.iter().all(|x| x.is_finite()) {
        e
    } else {
        Vector3::zeros()
    }
}

/// Rotation vector of a unit quaternion, accurate for small angles:
/// `2 atan2(‖v‖, w) v/‖v‖` (shortest rotation; `2v/w` below ‖v‖ = 1e-12).
pub fn log_map(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let n = v.norm();
    if n < 1e-12 {
        v * (2.0 / w.max(1e-300))
    } else {
        v * (2.0 * n.atan2(w) / n)
    }
}

/// Siciliano's `½ (n × n_d + s × s_d + a × a_d)` (columns n, s, a of R), for comparison.
pub fn orientation_error_cross(
    rotation: &Rotation3<f64>,
    desired: &Rotation3<f64>,
) -> Vector3<f64> {
    let r = rotation.matrix();
    let d = desired.matrix();
    let mut e = Vector3::zeros();
    for i in 0..3 {
        e += r.column(i).cross(&d.column(i));
    }
    e * 0.5
}
