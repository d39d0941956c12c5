//! `<inertial>` validation: finite numbers, mass ≥ 0, massless frame links (mass 0 and inertia
//! 0), and whether an inertia is physical (positive semidefinite, triangle inequality).
//!
//! - A link that does not move (the root and links welded to it) is in no rigid body, so its
//!   inertia is not used and not judged. This is how published arms on a legged or mobile base
//!   load: their base inertias are often degenerate.
//! - A moving link with a negative principal moment is an error naming the link.
//! - A moving link whose moments violate the triangle inequality is judged by the composite rigid
//!   body it ends up in (its chain link plus every link welded to it), which is what the
//!   dynamics uses. If that body satisfies it, or misses it by at most
//!   [`TRIANGLE_EXCESS_ACCEPTED`], the model loads with a note (`RobotModel::notes`);
//!   otherwise it is an error naming the link.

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

/// Validates the numbers of an `<inertial>`: finite, mass ≥ 0. Returns the mass, the centre of
/// mass in the link frame and the inertia about it in link-frame axes (the `<origin rpy>`
/// rotation applied: I_link = R I Rᵀ), or `None` for a massless frame link (mass 0 and inertia
/// 0, accepted as Pinocchio and Drake accept it). Mass 0 with a non-zero inertia is an error:
/// nothing physical has rotational inertia without mass. Whether the inertia is physical (positive
/// semidefinite, triangle inequality) is [`physical_violation`]'s question, asked by the caller
/// of the rigid body the link ends up in.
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
    let origin = pose_to_iso(&inertial.origin);
    let r = origin.rotation.to_rotation_matrix();
    let inertia_link = r.matrix() * i * r.matrix().transpose();
    Ok(Some((m, origin.translation.vector, inertia_link)))
}

/// How a rotational inertia (about the centre of mass) fails to be one a rigid body can have.
pub(crate) enum Unphysical {
    /// A negative principal moment: the mass matrix could lose positive definiteness.
    NotPsd(String),
    /// Principal moments A ≤ B ≤ C with A + B < C; `excess` is (C − A − B) / C. The mass matrix
    /// stays positive definite, but no mass distribution has these moments.
    Triangle { why: String, excess: f64 },
}

/// The largest triangle-inequality excess (C − A − B) / C of a composite rigid body that is
/// accepted with a note: published models carry rounded inertias off by a few tenths of a
/// percent (one shipped humanoid arm link by 0.18 %).
pub(crate) const TRIANGLE_EXCESS_ACCEPTED: f64 = 0.01;

/// Whether a rotational inertia (about the centre of mass) is unphysical: positive
/// semidefinite and the triangle inequality of the principal moments, both to 1e-9 of its
/// largest entry.
pub(crate) fn physical_violation(i: &Matrix3<f64>) -> Option<Unphysical> {
    let scale = i.abs().max().max(1e-12);
    let tol = 1e-9 * scale;
    // bounded (`symmetric_eigenvalues` iterates without limit; nalgebra issue 1528)
    let Some(eig) =
        nalgebra::SymmetricEigen::try_new(*i, f64::EPSILON, 10_000).map(|e| e.eigenvalues)
    else {
        return Some(Unphysical::NotPsd(
            "<inertia>: its principal moments did not converge".to_string(),
        ));
    };
    let (e0, e1, e2) = (eig[0], eig[1], eig[2]);
    if e0.min(e1).min(e2) < -tol {
        return Some(Unphysical::NotPsd(format!(
            "<inertia> is not positive semidefinite (principal moments {e0:.6e}, {e1:.6e}, {e2:.6e})"
        )));
    }
    let mut p = [e0, e1, e2];
    p.sort_by(|a, b| a.total_cmp(b));
    if p[0] + p[1] < p[2] - tol {
        return Some(Unphysical::Triangle {
            why: format!(
                "<inertia> violates the triangle inequality (principal moments {:.6e} + {:.6e} < {:.6e})",
                p[0], p[1], p[2]
            ),
            excess: (p[2] - p[0] - p[1]) / p[2],
        });
    }
    None
}
