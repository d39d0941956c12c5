//! Pins the theory §12 reference values (cases 1, 2, 4, 8) for forward kinematics, det J,
//! singular values, M and g of the NTU-like arm, expressed in the D-H base frame 0.

mod common;
use common::*;
use nalgebra::{DVector, Matrix3, Matrix6, Vector3};
use singular_kinematics::*;

const DEG: f64 = std::f64::consts::PI / 180.0;

struct Frame0 {
    r: Matrix3<f64>,
    p: Vector3<f64>,
}

fn frame0(model: &singular_model::RobotModel, kin: &KinematicsData) -> Frame0 {
    let base = world_from_link(model, kin, model.link_id("base").expect("link base"));
    Frame0 {
        r: *base.rotation.to_rotation_matrix().matrix(),
        p: base.translation.vector,
    }
}

fn state(model: &singular_model::RobotModel, q: &[f64]) -> (KinematicsData, Matrix6<f64>) {
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, &mut kin, &dv(q));
    tip_jacobian(model, &mut kin);
    let f = frame0(model, &kin);
    let mut j0 = Matrix6::zeros();
    for c in 0..6 {
        let col = kin.jacobian.column(c);
        let v = f.r.transpose() * Vector3::new(col[0], col[1], col[2]);
        let w = f.r.transpose() * Vector3::new(col[3], col[4], col[5]);
        j0.fixed_view_mut::<3, 1>(0, c).copy_from(&v);
        j0.fixed_view_mut::<3, 1>(3, c).copy_from(&w);
    }
    (kin, j0)
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: got {a}, expected {b} (tol {tol})"
    );
}

fn sorted_sigma(j: &Matrix6<f64>) -> Vec<f64> {
    let mut s: Vec<f64> = j
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

#[test]
fn case1_fk_at_zero() {
    let model = ntu_ideal();
    let (kin, j) = state(&model, &[0.0; 6]);
    let f = frame0(&model, &kin);
    let ee = f.r.transpose() * (kin.world_from_tip.translation.vector - f.p);
    assert!(
        (ee - Vector3::new(0.0, 0.0, 0.65)).norm() < 1e-12,
        "EE at q=0: {ee:?}"
    );
    let x_axis = f.r.transpose() * (kin.world_from_tip.rotation * Vector3::x());
    assert!((x_axis - Vector3::z()).norm() < 1e-12);
    // joint origins (frame 0): S, S, S, elbow, (elbow), wrist
    let elbow = f.r.transpose() * (kin.body_pos[3] - f.p);
    let wrist = f.r.transpose() * (kin.body_pos[5] - f.p);
    assert!((elbow - Vector3::new(0.0, 0.0, 0.30)).norm() < 1e-12);
    assert!((wrist - Vector3::new(0.0, 0.0, 0.55)).norm() < 1e-12);
    // axes z0 = z2 = z4 = (0,0,1), z1 = z3 = z5 = (0,1,0)
    for (i, expected) in [
        Vector3::z(),
        Vector3::y(),
        Vector3::z(),
        Vector3::y(),
        Vector3::z(),
        Vector3::y(),
    ]
    .iter()
    .enumerate()
    {
        let a = f.r.transpose() * kin.axis_world[i];
        assert!((a - expected).norm() < 1e-12, "axis {i}: {a:?}");
    }
    let s = sorted_sigma(&j);
    for (got, want) in s.iter().zip([1.849875, 1.732051, 0.364639, 0.0, 0.0, 0.0]) {
        assert_close(*got, want, 1e-6, "σ at q=0");
    }
}

#[test]
fn case2_generic_pose() {
    let q = [0.3, 0.7, -0.4, -1.2, 0.5, 0.2];
    let model = ntu_ideal();
    let (kin, j) = state(&model, &q);
    let f = frame0(&model, &kin);
    let ee = f.r.transpose() * (kin.world_from_tip.translation.vector - f.p);
    assert!(
        (ee - Vector3::new(0.021721, 0.145542, 0.524653)).norm() < 1e-6,
        "{ee:?}"
    );
    let r = f.r.transpose() * kin.world_from_tip.rotation.to_rotation_matrix().matrix();
    let expected = Matrix3::new(
        -0.350343, 0.846402, -0.401079, 0.330052, 0.512315, 0.792842, 0.876542, 0.145390, -0.458843,
    );
    assert!((r - expected).abs().max() < 1e-6, "{r}");
    assert_close(j.determinant(), -0.0110502320, 1e-10, "det J (ideal)");
    assert_close(
        j.determinant(),
        -0.0225 * 0.7f64.sin() * 1.2f64.sin().powi(2) * 0.5f64.cos(),
        1e-12,
        "det J closed form",
    );
    let s = sorted_sigma(&j);
    for (got, want) in s
        .iter()
        .zip([1.814939, 1.530459, 0.878368, 0.308668, 0.142529, 0.102947])
    {
        assert_close(*got, want, 1e-6, "σ generic");
    }
    assert_close(s[0] / s[5], 17.62977, 1e-4, "κ");
    let (_, jn) = state(&ntu(), &q);
    assert_close(jn.determinant(), -0.0116358630, 1e-10, "det J (NTU-like)");
}

#[test]
fn case4_regular_pose() {
    let model = ntu_ideal();
    let (_, j) = state(&model, &[0.0, 90.0 * DEG, 0.0, -90.0 * DEG, 0.0, 0.0]);
    assert_close(j.determinant(), -0.0225, 1e-12, "det J");
    let s = sorted_sigma(&j);
    for (got, want) in s
        .iter()
        .zip([1.802209, 1.432559, 1.058848, 0.271057, 0.197777, 0.153531])
    {
        assert_close(*got, want, 1e-6, "σ regular");
    }
    assert_close(s[0] / s[5], 11.7384, 1e-4, "κ");
}

#[test]
fn case8_dynamics_reference_values() {
    let model = ntu_ideal();
    let q = [0.3, 0.7, -0.4, -1.2, 0.5, 0.2];
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    forward_kinematics(&model, &mut kin, &dv(&q));
    tip_jacobian(&model, &mut kin);
    mass_matrix(&model, &kin, &mut dy);
    coriolis_and_gravity(&model, &kin, &mut dy, &DVector::zeros(6));
    for (i, want) in [-4.39181, -2.72590, 2.31786, -0.29774, -0.03090, -0.10052]
        .iter()
        .enumerate()
    {
        assert_close(dy.gravity[i], *want, 1e-5, &format!("g[{i}]"));
    }
    for (i, want) in [0.08300, 0.35595, 0.05142, 0.05801, 0.00095, 0.00150]
        .iter()
        .enumerate()
    {
        assert_close(dy.mass_matrix[(i, i)], *want, 1e-5, &format!("M[{i}{i}]"));
    }
    // Λ = (J M⁻¹ Jᵀ)⁻¹; Λ11 is frame-independent only for the linear block's rotation, so
    // compute it in frame 0
    let (_, j0) = state(&model, &q);
    let m = nalgebra::Matrix6::from_iterator(dy.mass_matrix.iter().copied());
    let lambda = (j0 * m.try_inverse().unwrap() * j0.transpose())
        .try_inverse()
        .unwrap();
    assert_close(lambda[(0, 0)], 1.62346, 1e-5, "Λ11");
    // at q = 0: M22, M24 (1-based)
    forward_kinematics(&model, &mut kin, &DVector::zeros(6));
    mass_matrix(&model, &kin, &mut dy);
    assert_close(dy.mass_matrix[(1, 1)], 0.46303, 1e-5, "M22 at 0");
    assert_close(dy.mass_matrix[(1, 3)], 0.13742, 1e-5, "M24 at 0");
}

#[test]
fn hanging_pose_needs_no_gravity_torque() {
    let model = ntu_ideal();
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    forward_kinematics(
        &model,
        &mut kin,
        &dv(&[90.0 * DEG, 90.0 * DEG, 0.0, 0.0, 0.0, 0.0]),
    );
    coriolis_and_gravity(&model, &kin, &mut dy, &DVector::zeros(6));
    assert!(dy.gravity.norm() < 1e-12, "g = {}", dy.gravity);
    let f = frame0(&model, &kin);
    let ee = f.r.transpose() * (kin.world_from_tip.translation.vector - f.p);
    assert!((ee - Vector3::new(0.0, 0.65, 0.0)).norm() < 1e-12);
}
