//! `<inertial>` validation: finite numbers, mass ≥ 0, a positive semidefinite inertia that
//! satisfies the triangle inequality, and massless frame links (mass 0 and inertia 0).

use nalgebra::{Matrix3, Vector3};

use crate::error::ModelError;
use crate::urdf::{bounded3, finite3, pose_to_iso, Ctx, MAX_MAGNITUDE};

/// True when the mass and every inertia entry are exactly zero.
pub(crate) fn inertial_all_zero(i: &urdf_rs::Inertial) -> bool {
    let t = &i.inertia;
    i.mass.value == 0.0
        && [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz]
            .iter()
            .all(|&v| v == 0.0)
}

/// Validates an `<inertial>`: finite numbers, mass ≥ 0, inertia symmetric positive
/// semidefinite with principal moments satisfying the triangle inequality. Returns the mass,
/// the centre of mass in the link frame and the inertia about it in link-frame axes (the
/// `<origin rpy>` rotation applied: I_link = R I Rᵀ), or `None` for a massless frame link
/// (mass 0 and inertia 0, accepted as Pinocchio and Drake accept it). Mass 0 with a non-zero
/// inertia is an error: nothing physical has rotational inertia without mass.
pub(crate) fn validate_inertial(
    ctx: &Ctx<'_>,
    link: &str,
    inertial: &urdf_rs::Inertial,
) -> Result<Option<(f64, Vector3<f64>, Matrix3<f64>)>, ModelError> {
    let el = || ctx.link_el(link);
    let m = inertial.mass.value;
    if !m.is_finite() {
        return Err(ctx.invalid(el(), format!("<inertial> mass is not finite ({m})")));
    }
    if m > MAX_MAGNITUDE {
        return Err(ctx.invalid(
            el(),
            format!("<inertial> mass {m:e} kg is above the limit of 1e6 kg"),
        ));
    }
    if m < 0.0 {
        return Err(ctx.invalid(el(), format!("<inertial> mass must be ≥ 0 (got {m})")));
    }
    if !bounded3(&inertial.origin.xyz.0) || !finite3(&inertial.origin.rpy.0) {
        return Err(ctx.invalid(
            el(),
            "non-finite number in <inertial><origin>, or a coordinate beyond ±1e6 m",
        ));
    }
    let t = &inertial.inertia;
    let vals = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    if vals.iter().any(|v| !(v.abs() <= MAX_MAGNITUDE)) {
        return Err(ctx.invalid(
            el(),
            "non-finite number in <inertia>, or an entry beyond ±1e6 kg·m²",
        ));
    }
    if m == 0.0 {
        if vals.iter().all(|&v| v == 0.0) {
            return Ok(None);
        }
        return Err(ctx.invalid(
            el(),
            "<inertial> mass is 0 but the <inertia> is not: a massless frame link needs an all-zero inertia",
        ));
    }
    let i = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let scale = i.abs().max().max(1e-12);
    let tol = 1e-9 * scale;
    let eig = i.symmetric_eigenvalues();
    let (e0, e1, e2) = (eig[0], eig[1], eig[2]);
    if e0.min(e1).min(e2) < -tol {
        return Err(ctx.invalid(
            el(),
            format!("<inertia> is not positive semidefinite (principal moments {e0:.6e}, {e1:.6e}, {e2:.6e})"),
        ));
    }
    let mut p = [e0, e1, e2];
    p.sort_by(|a, b| a.total_cmp(b));
    if p[0] + p[1] < p[2] - tol {
        return Err(ctx.invalid(
            el(),
            format!(
                "<inertia> violates the triangle inequality (principal moments {:.6e} + {:.6e} < {:.6e})",
                p[0], p[1], p[2]
            ),
        ));
    }
    let origin = pose_to_iso(&inertial.origin);
    let r = origin.rotation.to_rotation_matrix();
    let inertia_link = r.matrix() * i * r.matrix().transpose();
    Ok(Some((m, origin.translation.vector, inertia_link)))
}
