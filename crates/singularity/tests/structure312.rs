//! Pins the 3-1-2 detection from the model geometry: the NTU URDFs are recognised with their
//! D-H lengths, the closed-form factors reproduce det J and the shoulder-centred blocks at
//! random q (≤ 1e-12), and arms without the structure (PUMA 560, planar 3R, generic chains) are
//! not recognised.

mod common;
use common::*;
use nalgebra::DMatrix;
use singular_analysis::*;

#[test]
fn ntu_arms_are_detected_with_their_dh_lengths() {
    for (model, a3, a4) in [(ntu(), 0.012, 0.010), (ntu_ideal(), 0.0, 0.0)] {
        let arm = ArmStructure::detect(&model).expect("3-1-2 structure");
        assert_close(arm.d3, 0.30, 1e-12, "d3");
        assert_close(arm.d5, 0.25, 1e-12, "d5");
        assert_close(arm.a3, a3, 1e-12, "a3");
        assert_close(arm.a4, a4, 1e-12, "a4");
        // template coefficients: s2 = sin q2, c5 = cos q5,
        // f1 = a4 + a3 c4 − d3 s4, f2 = (d3 d5 + a3 a4) s4 + (a4 d3 − a3 d5) c4
        let (d3, d5) = (0.30, 0.25);
        for (got, want) in [
            (arm.shoulder.sin, 1.0),
            (arm.shoulder.cos, 0.0),
            (arm.wrist.cos, 1.0),
            (arm.wrist.sin, 0.0),
            (arm.elbow_internal.constant, a4),
            (arm.elbow_internal.cos, a3),
            (arm.elbow_internal.sin, -d3),
            (arm.elbow_boundary.sin, d3 * d5 + a3 * a4),
            (arm.elbow_boundary.cos, a4 * d3 - a3 * d5),
        ] {
            assert_close(got, want, 1e-12, "coefficient");
        }
        // S is the base origin, which the URDF hangs from `world` rotated
        assert!(arm.shoulder_centre.norm() < 1e-12);
    }
}

#[test]
fn closed_form_factors_reproduce_det_j_at_random_q() {
    let mut rng = Rng(7);
    for model in [ntu(), ntu_ideal()] {
        let arm = ArmStructure::detect(&model).expect("3-1-2 structure");
        for _ in 0..500 {
            let q = rng.q(&model);
            let kin = kin_at(&model, &q);
            let mut j = DMatrix::from_iterator(6, 6, kin.jacobian.iter().copied());
            let det = determinant_in_place(&mut j);
            let f = arm.factors(&q);
            assert!(
                (f.product() - det).abs() <= 1e-12,
                "det {det} vs {}",
                f.product()
            );
            let (det_b, det_a) = arm.shoulder_blocks(&kin);
            assert!((det_b + f.shoulder).abs() <= 1e-12, "det B = −s2");
            assert!((det_a - f.wrist * f.elbow_internal * f.elbow_boundary).abs() <= 1e-12);
            // closed-form gradient against central differences
            let g = arm.determinant_gradient(&q);
            for (k, gk) in g.iter().enumerate() {
                let h = 1e-6;
                let mut qp = q.clone();
                qp[k] += h;
                let mut qm = q.clone();
                qm[k] -= h;
                let fd = (arm.determinant(&qp) - arm.determinant(&qm)) / (2.0 * h);
                assert!((fd - gk).abs() < 1e-9, "∂det/∂q{k}");
            }
        }
    }
}

#[test]
fn factor_zero_sets_within_the_joint_limits() {
    // NTU-like: f1 vanishes only at q4 ≈ +4.2° and −179.6°, outside [−150°, 0°]
    let arm = ArmStructure::detect(&ntu()).expect("ntu");
    assert_eq!(arm.zero_within_limits, [true, true, false, true]);
    let arm = ArmStructure::detect(&ntu_ideal()).expect("ideal");
    assert_eq!(arm.zero_within_limits, [true, true, true, true]);
}

#[test]
fn other_arms_are_not_312() {
    assert!(ArmStructure::detect(&puma()).is_none());
    assert!(ArmStructure::detect(&planar_3r()).is_none());
    assert!(ArmStructure::detect(&singular_model::sample::serial_chain(6)).is_none());
    assert!(ArmStructure::detect(&singular_model::sample::serial_chain(7)).is_none());
    // the analysis still reports (generic classification)
    let (_, data) = analysis(
        &puma(),
        TaskSpace::full(),
        &dv(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]),
    );
    assert!(data.arm.is_none());
    assert!(data
        .report
        .classification
        .det_factors
        .iter()
        .all(|f| f.is_none()));
}
