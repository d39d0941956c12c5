//! The only place where rapier's glam math meets our nalgebra math.
//!
//! Rapier 0.36 uses glam for its public math (`DVec3`, `DQuat`, `DPose3` in its f64 build;
//! `Vec3`, `Quat`, `Pose3` in its f32 build); the rest of the workspace uses nalgebra in f64.
//! Every conversion goes through these functions, field by field (no reliance on the `From`
//! impls of either crate, whose presence depends on feature flags), and each has a round-trip
//! test below. [`real`] and [`wide`] are the one place where a scalar changes precision.

use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::rapier::math::{Matrix, Pose, Rotation, Vector};
use crate::Real;

/// f64 (the model's scalar) → the engine's scalar (a no-op in the f64 build).
#[inline]
#[allow(clippy::unnecessary_cast)]
pub fn real(x: f64) -> Real {
    x as Real
}

/// The engine's scalar → f64 (exact in both builds).
#[inline]
#[allow(clippy::unnecessary_cast)]
pub fn wide(x: Real) -> f64 {
    x as f64
}

/// glam vector → nalgebra vector.
#[inline]
pub fn vector_to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(wide(v.x), wide(v.y), wide(v.z))
}

/// nalgebra vector → glam vector.
#[inline]
pub fn vector_from_na(v: &Vector3<f64>) -> Vector {
    Vector::new(real(v.x), real(v.y), real(v.z))
}

/// glam point (a vector in rapier) → nalgebra point.
#[inline]
pub fn point_to_na(p: Vector) -> Point3<f64> {
    Point3::from(vector_to_na(p))
}

/// glam unit quaternion → nalgebra unit quaternion (re-normalised, so a slightly denormalised
/// rapier quaternion still gives a proper rotation).
#[inline]
pub fn rotation_to_na(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(wide(q.w), wide(q.x), wide(q.y), wide(q.z)))
}

/// nalgebra unit quaternion → glam quaternion.
#[inline]
pub fn rotation_from_na(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(real(q.i), real(q.j), real(q.k), real(q.w))
}

/// rapier pose → nalgebra isometry.
#[inline]
pub fn pose_to_na(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vector_to_na(p.translation)),
        rotation_to_na(p.rotation),
    )
}

/// nalgebra isometry → rapier pose.
#[inline]
pub fn pose_from_na(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        vector_from_na(&iso.translation.vector),
        rotation_from_na(&iso.rotation),
    )
}

/// nalgebra 3×3 matrix → glam matrix (glam is column-major: `from_cols`).
#[inline]
pub fn matrix_from_na(m: &Matrix3<f64>) -> Matrix {
    Matrix::from_cols(
        vector_from_na(&m.column(0).into_owned()),
        vector_from_na(&m.column(1).into_owned()),
        vector_from_na(&m.column(2).into_owned()),
    )
}

/// glam 3×3 matrix → nalgebra matrix.
#[inline]
pub fn matrix_to_na(m: &Matrix) -> Matrix3<f64> {
    Matrix3::from_columns(&[
        vector_to_na(m.x_axis),
        vector_to_na(m.y_axis),
        vector_to_na(m.z_axis),
    ])
}

/// URDF `<origin xyz rpy>` → rapier pose. URDF rpy are fixed-axis roll, pitch, yaw:
/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (the convention of nalgebra's `from_euler_angles`).
pub fn pose_from_urdf(p: &singular_model::urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0.map(real);
    let [roll, pitch, yaw] = p.rpy.0.map(real);
    let r = Rotation::from_rotation_z(yaw)
        * Rotation::from_rotation_y(pitch)
        * Rotation::from_rotation_x(roll);
    Pose::from_parts(Vector::new(x, y, z), r.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use singular_model::urdf_rs;

    /// A tolerance written for the f64 engine, scaled to the engine's precision.
    fn tol(f64_tol: f64) -> f64 {
        f64_tol * wide(Real::EPSILON) / f64::EPSILON
    }

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random_iso(seed: &mut u64) -> Isometry3<f64> {
        let t = Vector3::new(lcg(seed), lcg(seed), lcg(seed)) * 3.0;
        let axis = Vector3::new(lcg(seed), lcg(seed), lcg(seed));
        let r = UnitQuaternion::from_scaled_axis(axis * 3.0);
        Isometry3::from_parts(Translation3::from(t), r)
    }

    #[test]
    fn vector_round_trip() {
        let mut s = 1;
        for _ in 0..100 {
            let v = Vector3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) * 1e3;
            // exact in f64; one rounding per component in f32
            let rounding = tol(0.0) + v.amax() * wide(Real::EPSILON);
            assert!((vector_to_na(vector_from_na(&v)) - v).amax() <= rounding);
            let g = vector_from_na(&v);
            assert_eq!(vector_from_na(&vector_to_na(g)), g);
            assert!((point_to_na(g).coords - v).amax() <= rounding);
        }
    }

    #[test]
    fn rotation_round_trip_and_action() {
        let mut s = 2;
        for _ in 0..100 {
            let iso = random_iso(&mut s);
            let q = iso.rotation;
            let back = rotation_to_na(rotation_from_na(&q));
            assert!(back.angle_to(&q) < tol(1e-15));
            // the same rotation acts the same way on a vector
            let v = Vector3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s));
            let a = q * v;
            let b = vector_to_na(rotation_from_na(&q) * vector_from_na(&v));
            assert!((a - b).norm() < tol(1e-14));
        }
    }

    #[test]
    fn pose_round_trip_and_composition() {
        let mut s = 3;
        for _ in 0..100 {
            let a = random_iso(&mut s);
            let b = random_iso(&mut s);
            let back = pose_to_na(&pose_from_na(&a));
            assert!((back.translation.vector - a.translation.vector).norm() < tol(1e-15));
            assert!(back.rotation.angle_to(&a.rotation) < tol(1e-15));
            // composition and point transform agree in both libraries
            let ab_na = a * b;
            let ab_gl = pose_to_na(&(pose_from_na(&a) * pose_from_na(&b)));
            assert!((ab_na.translation.vector - ab_gl.translation.vector).norm() < tol(1e-13));
            assert!(ab_na.rotation.angle_to(&ab_gl.rotation) < tol(1e-14));
            let p = Point3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s));
            let pa = a * p;
            let pg = point_to_na(pose_from_na(&a) * vector_from_na(&p.coords));
            assert!((pa - pg).norm() < tol(1e-13));
            let inv = pose_to_na(&pose_from_na(&a).inverse());
            assert!((inv.translation.vector - a.inverse().translation.vector).norm() < tol(1e-13));
        }
    }

    #[test]
    fn matrix_round_trip_and_action() {
        let mut s = 4;
        for _ in 0..50 {
            let m = Matrix3::from_fn(|_, _| lcg(&mut s));
            assert!(
                (matrix_to_na(&matrix_from_na(&m)) - m).amax() <= m.amax() * wide(Real::EPSILON)
            );
            let v = Vector3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s));
            let a = m * v;
            let b = vector_to_na(matrix_from_na(&m) * vector_from_na(&v));
            assert!((a - b).norm() < tol(1e-14));
        }
    }

    #[test]
    fn urdf_rpy_matches_nalgebra_euler() {
        let mut s = 5;
        for _ in 0..100 {
            let (r, p, y) = (lcg(&mut s) * 3.0, lcg(&mut s) * 1.5, lcg(&mut s) * 3.0);
            let pose = urdf_rs::Pose {
                xyz: urdf_rs::Vec3([0.1, -0.2, 0.3]),
                rpy: urdf_rs::Vec3([r, p, y]),
            };
            let g = pose_to_na(&pose_from_urdf(&pose));
            let n = UnitQuaternion::from_euler_angles(r, p, y);
            assert!(g.rotation.angle_to(&n) < tol(1e-14));
            assert!(
                (g.translation.vector - Vector3::new(0.1, -0.2, 0.3)).amax()
                    <= tol(0.0) + 0.3 * wide(Real::EPSILON)
            );
        }
    }
}
