//! Pins theory §12 cases 1, 3, 5, 6, 7, 9 and 11: singular values, ranks, singular
//! directions (in D-H frame 0), determinant identities, the adjugate of the planar 2R and the
//! classification at the known singular poses of the stand-in arms.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use singular_analysis::*;

fn sigma(data: &SingularityData) -> Vec<f64> {
    data.report.raw.sigma.iter().copied().collect()
}

/// The raw singular task direction u_k (smallest) in frame 0.
fn u_s_frame0(
    model: &singular_model::RobotModel,
    kin: &singular_kinematics::KinematicsData,
    data: &SingularityData,
) -> DVector<f64> {
    let r = world_from_base(model, kin);
    let k = data.report.raw.sigma.len() - 1;
    let u: Vec<f64> = data.report.raw.u.column(k).iter().copied().collect();
    six_in_frame0(&r, &u)
}

#[test]
fn case1_rank3_at_zero_with_left_null_space() {
    let model = ntu_ideal();
    let (kin, data) = analysis(&model, TaskSpace::full(), &DVector::zeros(6));
    for (got, want) in sigma(&data)
        .iter()
        .zip([1.849875, 1.732051, 0.364639, 0.0, 0.0, 0.0])
    {
        assert_close(*got, want, 1e-6, "σ at q = 0");
    }
    assert_eq!(data.report.rank, 3);
    assert_eq!(data.report.classification.region, Region::Singular);
    // left null space = span{v_y, v_z, ω_x} (frame 0)
    let r = world_from_base(&model, &kin);
    let basis: Vec<DVector<f64>> = data
        .report
        .singular_task_directions()
        .map(|u| six_in_frame0(&r, u.as_slice()))
        .collect();
    assert_eq!(basis.len(), 3);
    let b = DMatrix::from_columns(&basis);
    let projector = &b * b.transpose();
    let mut expected = DMatrix::zeros(6, 6);
    for i in [1, 2, 3] {
        expected[(i, i)] = 1.0;
    }
    assert!((projector - expected).norm() < 1e-9);
    // q = 0 is s2 = 0 plus s4² = 0: boundary first, shoulder named too
    let c = data.report.classification;
    assert_eq!(c.kind, Some(SingularityKind::Boundary));
    assert!(c.names(Factor::ElbowBoundary) && c.names(Factor::Shoulder));
}

#[test]
fn case3_determinant_identities() {
    let mut rng = Rng(31);
    for (model, ideal) in [(ntu_ideal(), true), (ntu(), false)] {
        let arm = ArmStructure::detect(&model).expect("3-1-2 arm");
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let q = rng.q(&model);
            let kin = kin_at(&model, &q);
            let mut j = DMatrix::from_iterator(6, 6, kin.jacobian.iter().copied());
            let det = determinant_in_place(&mut j);
            let closed = if ideal {
                let (s2, s4, c5) = (q[1].sin(), q[3].sin(), q[4].cos());
                -0.3 * 0.3 * 0.25 * s2 * s4 * s4 * c5
            } else {
                let (s2, c5) = (q[1].sin(), q[4].cos());
                let (s4, c4) = q[3].sin_cos();
                let (d3, d5, a3, a4) = (0.30, 0.25, 0.012, 0.010);
                let f1 = a4 + a3 * c4 - d3 * s4;
                let f2 = (d3 * d5 + a3 * a4) * s4 + (a4 * d3 - a3 * d5) * c4;
                s2 * c5 * f1 * f2
            };
            worst = worst.max((det - closed).abs());
            assert!((det - arm.determinant(&q)).abs() < 1e-15);
            // reference-point invariance: wrist centre and shoulder centre
            let jv = DMatrix::from_iterator(6, 6, kin.jacobian.iter().copied());
            for point in [kin.body_pos[5], arm.shoulder_centre] {
                let p = kin.tip_position();
                let mut jp = jv.clone();
                for c in 0..6 {
                    let w = Vector3::new(jv[(3, c)], jv[(4, c)], jv[(5, c)]);
                    let v =
                        Vector3::new(jv[(0, c)], jv[(1, c)], jv[(2, c)]) + w.cross(&(point - p));
                    jp[(0, c)] = v.x;
                    jp[(1, c)] = v.y;
                    jp[(2, c)] = v.z;
                }
                if point == arm.shoulder_centre {
                    // zero upper-left 3×3 block
                    let block = jp.view((0, 0), (3, 3)).abs().max();
                    assert!(block < 1e-15, "upper-left block {block:e}");
                }
                assert!((determinant_in_place(&mut jp) - det).abs() < 1e-15);
            }
            // the two 3×3 blocks
            let (det_b, det_a) = arm.shoulder_blocks(&kin);
            let f = arm.factors(&q);
            assert!((det_b + f.shoulder).abs() < 1e-14);
            assert!((det_a - f.wrist * f.elbow_internal * f.elbow_boundary).abs() < 1e-15);
            assert!((-det_b * det_a - det).abs() < 1e-15);
        }
        assert!(worst < 1e-15, "closed form error {worst}");
    }
}

#[test]
fn case5_boundary_rank_and_radial_direction() {
    let q = dv(&[0.0, 90.0 * DEG, 0.0, 0.0, 0.0, 0.0]);
    let model = ntu_ideal();
    let (_, data) = analysis(&model, TaskSpace::full(), &q);
    assert_eq!(data.report.rank, 4);
    for (got, want) in sigma(&data).iter().zip([
        1.849875,
        std::f64::consts::SQRT_2,
        1.192686,
        0.364639,
        0.0,
        0.0,
    ]) {
        assert_close(*got, want, 1e-6, "σ boundary (ideal)");
    }
    let c = data.report.classification;
    assert_eq!(c.region, Region::Singular);
    assert_eq!(c.kind, Some(SingularityKind::Boundary));
    assert!(c.names(Factor::ElbowBoundary));
    assert!(c.boundary_indicator < 1e-12);

    let model = ntu();
    let (_, data) = analysis(&model, TaskSpace::full(), &q);
    assert_eq!(data.report.rank, 5);
    assert_close(data.report.raw.sigma[4], 0.013042, 1e-6, "σ_5 (NTU-like)");
    let c = data.report.classification;
    assert_eq!(c.kind, Some(SingularityKind::Boundary));
    assert!(c.names(Factor::ElbowBoundary) && !c.names(Factor::ElbowInternal));

    // J at the wrist centre, rotated so that z = r̂: zero third row; ‖W − S‖
    let q = dv(&[0.4, 1.0, 0.3, 0.0, 0.2, 0.0]);
    for (model, reach) in [(ntu_ideal(), 0.55), (ntu(), 0.550440)] {
        let kin = kin_at(&model, &q);
        let (s, w, p) = (kin.body_pos[0], kin.body_pos[5], kin.tip_position());
        assert_close((w - s).norm(), reach, 1e-6, "‖W − S‖");
        let r_hat = (w - s).normalize();
        for c in 0..6 {
            let col = kin.jacobian.column(c);
            let om = Vector3::new(col[3], col[4], col[5]);
            let v_w = Vector3::new(col[0], col[1], col[2]) + om.cross(&(w - p));
            assert!(r_hat.dot(&v_w).abs() < 1e-15, "radial row, column {c}");
        }
    }
}

#[test]
fn case6_shoulder_internal() {
    let model = ntu_ideal();
    let q = dv(&[0.0, 0.0, 0.0, -90.0 * DEG, 0.0, 0.0]);
    let (kin, data) = analysis(&model, TaskSpace::full(), &q);
    assert_eq!(data.report.rank, 5);
    let j0 = jacobian_frame0(&model, &kin);
    let dependent = j0.row(1) + j0.row(5) * 0.35;
    assert!(dependent.norm() < 1e-12, "row2 + 0.35 row6 = {dependent}");
    let v6: DVector<f64> = data.report.raw.v.column(5).into_owned();
    assert!(same_direction(&v6, &dv(&[-1.0, 0.0, 1.0, 0.0, 0.0, 0.0])) > 1.0 - 1e-12);
    let u = u_s_frame0(&model, &kin, &data);
    assert!(same_direction(&u, &dv(&[0.0, 0.943858, 0.0, 0.0, 0.0, 0.330350])) > 1.0 - 1e-9);
    let c = data.report.classification;
    assert_eq!(c.kind, Some(SingularityKind::Internal));
    assert!(c.names(Factor::Shoulder));
    let ctl = controllability(
        &model,
        &q,
        TaskSpace::full(),
        &AnalysisParams::for_model(&model),
    );
    assert!(ctl.lemma_value.expect("square").abs() < 1e-12);
    assert_eq!(ctl.kind, ControllabilityType::Type1);
    // same EE pose after the self-motion q1 = 90°, q3 = −90°: u_s = (1, 0, 0, 0, 0, 0)
    let q = dv(&[90.0 * DEG, 0.0, -90.0 * DEG, -90.0 * DEG, 0.0, 0.0]);
    let (kin, data) = analysis(&model, TaskSpace::full(), &q);
    let u = u_s_frame0(&model, &kin, &data);
    assert!(same_direction(&u, &dv(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0])) > 1.0 - 1e-9);
}

#[test]
fn case7_wrist_internal() {
    let model = ntu_ideal();
    let q = dv(&[0.0, 90.0 * DEG, 0.0, -90.0 * DEG, 90.0 * DEG, 0.0]);
    let (kin, data) = analysis(&model, TaskSpace::full(), &q);
    assert_eq!(data.report.rank, 5);
    let u = u_s_frame0(&model, &kin, &data);
    assert!(same_direction(&u, &dv(&[-0.943858, 0.0, 0.0, 0.0, 0.330350, 0.0])) > 1.0 - 1e-9);
    let v6: DVector<f64> = data.report.raw.v.column(5).into_owned();
    let want = dv(&[0.452679, 0.0, 0.543214, 0.0, -0.452679, 0.543214]);
    assert!(same_direction(&v6, &want) > 1.0 - 1e-9, "{v6}");
    let c = data.report.classification;
    assert_eq!(c.kind, Some(SingularityKind::Internal));
    assert!(c.names(Factor::Wrist));
    let ctl = controllability(
        &model,
        &q,
        TaskSpace::full(),
        &AnalysisParams::for_model(&model),
    );
    assert!(ctl.lemma_value.expect("square").abs() > 1e-3);
    assert_eq!(ctl.kind, ControllabilityType::Type2);
}

#[test]
fn case9_planar_3r() {
    let model = planar_3r();
    let params = AnalysisParams::for_model(&model);
    let cases = [
        (
            std::f64::consts::PI,
            [2.909395, 0.539061, 0.0],
            [1.0, 0.0, -1.0],
            ControllabilityType::Type1,
        ),
        (
            0.0,
            [3.974722, 0.683431, 0.0],
            [1.0, -2.0, 1.0],
            ControllabilityType::Type2,
        ),
    ];
    for (theta2, s, null, kind) in cases {
        let q = dv(&[0.3, theta2, 0.5]);
        let (_, data) = analysis(&model, TaskSpace::planar(), &q);
        for (got, want) in sigma(&data).iter().zip(s) {
            assert_close(*got, want, 1e-6, "σ planar 3R");
        }
        assert_eq!(data.report.rank, 2);
        let v: DVector<f64> = data
            .report
            .null_joint_directions()
            .next()
            .expect("null")
            .into_owned();
        assert!(same_direction(&v, &dv(&null)) > 1.0 - 1e-12);
        // corrected K*: W*ᵀ J K* = diag(1, 1, 0)
        let d = decoupling(&data.task_jacobian, 1e-9);
        let prod = d.w.transpose() * &data.task_jacobian * &d.k;
        let mut want = DMatrix::zeros(3, 3);
        want[(0, 0)] = 1.0;
        want[(1, 1)] = 1.0;
        assert!((prod - want).norm() < 1e-12);
        assert_eq!(
            controllability(&model, &q, TaskSpace::planar(), &params).kind,
            kind
        );
    }
}

#[test]
fn case11_planar_2r_adjugate() {
    let model = singular_model::sample::planar_2r();
    let xy = TaskSpace {
        rows: [true, true, false, false, false, false],
    };
    let (_, data) = analysis(&model, xy, &dv(&[0.0, 0.1]));
    assert_close(data.report.det.expect("square"), 0.0998334, 1e-7, "det");
    let mut adj = DMatrix::zeros(2, 2);
    adjugate_from_svd(&data.report.raw, &mut adj);
    let want = DMatrix::from_row_slice(2, 2, &[0.995004, 0.099833, -1.995004, -0.099833]);
    assert!((&adj - want).abs().max() < 1e-6, "{adj}");
    let j = &data.task_jacobian;
    for u in [[1.0, 0.0], [0.3, -0.7]] {
        let u = dv(&u);
        assert!((j * (&adj * &u) - &u * data.report.det.unwrap_or(0.0)).norm() < 1e-12);
    }
    // θ = (0, 0): adj J = [[1, 0], [−2, 0]]
    let (_, data) = analysis(&model, xy, &dv(&[0.0, 0.0]));
    adjugate_from_svd(&data.report.raw, &mut adj);
    let want = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, -2.0, 0.0]);
    assert!((&adj - want).abs().max() < 1e-12, "{adj}");
    // radial command: q̇ ∝ (1, −2), null motion (ẋ = 0); tangential: common zero
    let qd = &adj * dv(&[1.0, 0.0]);
    assert!(same_direction(&qd, &dv(&[1.0, -2.0])) > 1.0 - 1e-12);
    assert!((&data.task_jacobian * &qd).norm() < 1e-12);
    assert!((&adj * dv(&[0.0, 1.0])).norm() < 1e-12);
    // near θ = (0, θ2): adj(J)·(0, 1) = s2·(1, −1)
    for t2 in [1e-3, -2e-3, 0.05] {
        let (_, data) = analysis(&model, xy, &dv(&[0.0, t2]));
        adjugate_from_svd(&data.report.raw, &mut adj);
        let w = &adj * dv(&[0.0, 1.0]);
        assert!((w - dv(&[1.0, -1.0]) * t2.sin()).norm() < 1e-12);
    }
    // 3-1-2 generic: SVD adjugate = cofactor adjugate
    let model = ntu();
    let (_, data) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.3, 0.7, -0.4, -1.2, 0.5, 0.2]),
    );
    let mut adj = DMatrix::zeros(6, 6);
    adjugate_from_svd(&data.report.raw, &mut adj);
    let cof = adjugate_cofactor(&data.task_jacobian);
    assert!((adj - cof).abs().max() < 1e-15);
    let _ = Matrix3::<f64>::identity();
}
