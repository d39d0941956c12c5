//! Pins the classification: on each factor's zero set of the NTU arms the named factor and the
//! controllability verdict (shoulder Type-1; wrist and elbow boundary Type-2 on the NTU-like
//! arm; the ideal boundary degenerate), random regular q are Regular, the near-singular band,
//! and the generic reach test on the planar 3R and the PUMA 560.

mod common;
use common::*;
use nalgebra::DVector;
use singular_analysis::*;

/// Random q with the three other factors far from zero (normalised > 0.3).
fn random_q_on(
    rng: &mut Rng,
    model: &singular_model::RobotModel,
    arm: &ArmStructure,
    set: impl Fn(&mut DVector<f64>),
    skip: Factor,
) -> DVector<f64> {
    loop {
        let mut q = rng.q(model);
        set(&mut q);
        let n = arm.normalized(&arm.factors(&q));
        let [sh, wr, ei, eb] = arm.zero_within_limits;
        let others = [
            (Factor::Shoulder, n.shoulder, sh),
            (Factor::Wrist, n.wrist, wr),
            (Factor::ElbowBoundary, n.elbow_boundary, eb),
            (Factor::ElbowInternal, n.elbow_internal, ei),
        ];
        // factors that cannot vanish within the limits (f1 of the NTU-like arm) do not matter
        if others
            .iter()
            .all(|(f, v, can)| *f == skip || !can || *v > 0.3)
        {
            return q;
        }
    }
}

#[test]
fn zero_sets_name_the_factor_and_its_controllability() {
    let model = ntu();
    let params = AnalysisParams::for_model(&model);
    let arm = ArmStructure::detect(&model).expect("ntu");
    let root = arm.elbow_boundary.sin.atan2(arm.elbow_boundary.cos);
    // f2 = A c4 + B s4 = 0 at q4 = atan2(−A, B)
    let q4_root = (-arm.elbow_boundary.cos).atan2(arm.elbow_boundary.sin);
    let _ = root;
    let mut rng = Rng(2024);
    let cases: [(Factor, SingularityKind, ControllabilityType); 3] = [
        (
            Factor::Shoulder,
            SingularityKind::Internal,
            ControllabilityType::Type1,
        ),
        (
            Factor::Wrist,
            SingularityKind::Internal,
            ControllabilityType::Type2,
        ),
        (
            Factor::ElbowBoundary,
            SingularityKind::Boundary,
            ControllabilityType::Type2,
        ),
    ];
    for (factor, kind, ctl_type) in cases {
        for trial in 0..12 {
            let sign = if trial % 2 == 0 { 1.0 } else { -1.0 };
            let set = |q: &mut DVector<f64>| match factor {
                Factor::Shoulder => q[1] = 0.0,
                Factor::Wrist => q[4] = sign * std::f64::consts::FRAC_PI_2,
                _ => q[3] = q4_root,
            };
            let q = random_q_on(&mut rng, &model, &arm, set, factor);
            let (_, data) = analysis(&model, TaskSpace::full(), &q);
            let c = data.report.classification;
            assert_eq!(c.region, Region::Singular, "{factor:?} at {q}");
            assert_eq!(data.report.rank, 5);
            assert_eq!(c.kind, Some(kind), "{factor:?} at {q}");
            assert!(c.names(factor), "{factor:?} at {q}: {:?}", c.factors);
            let ctl = controllability(&model, &q, TaskSpace::full(), &params);
            assert_eq!(ctl.kind, ctl_type, "{factor:?} at {q}: {ctl:?}");
            assert_eq!(ctl.corank, 1);
        }
    }
}

#[test]
fn ideal_boundary_is_degenerate() {
    let model = ntu_ideal();
    let params = AnalysisParams::for_model(&model);
    // q5 ≠ 0: corank 1 with σ_6 ∝ s4² (repeated factor): ∇σ̃ = 0, the Lemma is degenerate; the
    // null vector is the q3-vs-q5 self-rotation (0, 0, 1, 0, −1, 0)/√2
    let q = dv(&[0.2, 0.8, 0.1, 0.0, 0.3, 0.1]);
    let ctl = controllability(&model, &q, TaskSpace::full(), &params);
    assert_eq!(ctl.corank, 1);
    assert!(ctl.lemma_degenerate);
    assert_eq!(ctl.kind, ControllabilityType::Degenerate);
    let x = dv(&[0.0, 0.0, 1.0, 0.0, -1.0, 0.0]);
    assert!(same_direction(&ctl.null_vector, &x) > 1.0 - 1e-9);
    let (_, data) = analysis(&model, TaskSpace::full(), &q);
    let c = data.report.classification;
    assert_eq!(c.kind, Some(SingularityKind::Boundary));
    assert!(c.names(Factor::ElbowBoundary) && c.names(Factor::ElbowInternal));
    // q5 = 0 (theory §12 case 5): corank 2, 2-D null space containing the self-rotation
    let q = dv(&[0.2, 0.8, 0.1, 0.0, 0.0, 0.1]);
    let ctl = controllability(&model, &q, TaskSpace::full(), &params);
    assert_eq!(ctl.corank, 2);
    assert_eq!(ctl.kind, ControllabilityType::Degenerate);
    let (_, data) = analysis(&model, TaskSpace::full(), &q);
    let null: Vec<DVector<f64>> = data
        .report
        .null_joint_directions()
        .map(|v| v.into_owned())
        .collect();
    assert_eq!(null.len(), 2);
    let x = x / 2f64.sqrt();
    let proj: f64 = null.iter().map(|v| v.dot(&x).powi(2)).sum();
    assert!((proj - 1.0).abs() < 1e-9);
}

#[test]
fn random_regular_configurations_are_regular() {
    let mut rng = Rng(99);
    for model in [ntu(), ntu_ideal()] {
        let arm = ArmStructure::detect(&model).expect("3-1-2");
        let mut checked = 0;
        while checked < 300 {
            let q = rng.q(&model);
            let n = arm.normalized(&arm.factors(&q));
            // more than ~37° from every zero set (a smaller margin is not enough: σ̃_min is a
            // product-like measure, e.g. 0.015 at a 0.4 margin)
            if [n.shoulder, n.wrist, n.elbow_boundary]
                .iter()
                .any(|v| *v < 0.6)
                || (arm.zero_within_limits[2] && n.elbow_internal < 0.6)
            {
                continue;
            }
            let (_, data) = analysis(&model, TaskSpace::full(), &q);
            let c = data.report.classification;
            assert_eq!(
                c.region,
                Region::Regular,
                "at {q}: σ̃_min {}",
                data.report.sigma_min_scaled
            );
            assert_eq!(c.kind, None);
            assert!(c.factors.iter().all(|f| f.is_none()));
            assert_eq!(data.report.rank, 6);
            checked += 1;
        }
    }
}

#[test]
fn near_singular_band_and_thresholds() {
    let model = ntu_ideal();
    // theory §6.1: σ̃_6 = 0.0287 at q2 = 5° (inside ε_i = 0.035), 0.0577 at 10°
    let (_, d5) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 5.0 * DEG, 0.0, -90.0 * DEG, 0.0, 0.0]),
    );
    assert_close(d5.report.sigma_min_scaled, 0.0287, 5e-4, "σ̃ at q2 = 5°");
    assert_eq!(d5.report.classification.region, Region::NearSingular);
    assert_eq!(
        d5.report.classification.kind,
        Some(SingularityKind::Internal)
    );
    // the factor is named within 5° of its zero set
    let (_, d4) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 4.0 * DEG, 0.0, -90.0 * DEG, 0.0, 0.0]),
    );
    assert!(d4.report.classification.names(Factor::Shoulder));
    assert!(!d10_names_shoulder(&model));
    let (_, d10) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 10.0 * DEG, 0.0, -90.0 * DEG, 0.0, 0.0]),
    );
    assert_close(d10.report.sigma_min_scaled, 0.0577, 5e-4, "σ̃ at q2 = 10°");
    assert_eq!(d10.report.classification.region, Region::Regular);
    // raw vs scaled (theory §4.4): q = (0, 90°, 0, −5°, 0, 0)
    let (_, d) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 90.0 * DEG, 0.0, -5.0 * DEG, 0.0, 0.0]),
    );
    assert_close(d.report.sigma_min, 0.00970, 1e-5, "raw σ_6");
    assert_close(d.report.sigma_min_scaled, 0.01763, 1e-5, "scaled σ̃_6");
    // boundary first: |s4| = sin 4° < sin 5°
    let (_, d) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 90.0 * DEG, 0.0, -4.0 * DEG, 0.0, 0.0]),
    );
    let c = d.report.classification;
    assert_eq!(
        (c.region, c.kind),
        (Region::NearSingular, Some(SingularityKind::Boundary))
    );
    assert_close(
        c.boundary_indicator,
        (4.0 * DEG).sin(),
        1e-12,
        "boundary indicator = |s4|",
    );
    // wrist band: σ_6 raw at q5 = 85° (theory §4.4 table)
    let (_, d) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 90.0 * DEG, 0.0, -90.0 * DEG, 85.0 * DEG, 0.0]),
    );
    assert_close(d.report.sigma_min, 0.01118, 1e-5, "σ_6 at q5 = 85°");
    // measures
    let (_, d) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.0, 90.0 * DEG, 0.0, -90.0 * DEG, 0.0, 0.0]),
    );
    assert_close(
        d.report.det.expect("square"),
        -0.0225,
        1e-12,
        "det (case 4)",
    );
    assert_close(d.report.manipulability, 0.0225, 1e-12, "w = |det|");
    assert_close(d.report.condition_number, 11.7384, 1e-4, "κ (case 4)");
}

fn d10_names_shoulder(model: &singular_model::RobotModel) -> bool {
    let (_, d) = analysis(
        model,
        TaskSpace::full(),
        &dv(&[0.0, 10.0 * DEG, 0.0, -90.0 * DEG, 0.0, 0.0]),
    );
    d.report.classification.names(Factor::Shoulder)
}

#[test]
fn generic_reach_test_planar_3r_and_puma() {
    let model = planar_3r();
    let (_, folded) = analysis(
        &model,
        TaskSpace::planar(),
        &dv(&[0.3, std::f64::consts::PI, 0.5]),
    );
    let c = folded.report.classification;
    assert_eq!(
        (c.region, c.kind),
        (Region::Singular, Some(SingularityKind::Internal))
    );
    assert!(c.factors.iter().all(|f| f.is_none()));
    let (_, straight) = analysis(&model, TaskSpace::planar(), &dv(&[0.3, 0.0, 0.5]));
    let c = straight.report.classification;
    assert_eq!(
        (c.region, c.kind),
        (Region::Singular, Some(SingularityKind::Boundary))
    );
    assert!(c.boundary_indicator < 1e-6);
    assert_close(straight.reach.max_distance(), 2.0, 1e-9, "planar d_max");

    // PUMA 560: wrist s5 = 0 internal; stretched elbow boundary
    let model = puma();
    let (_, wrist) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.3, -0.6, 0.4, 0.5, 0.0, 0.2]),
    );
    assert_eq!(wrist.report.classification.region, Region::Singular);
    assert_eq!(
        wrist.report.classification.kind,
        Some(SingularityKind::Internal)
    );
    // find the stretched q3 by scanning the reach indicator
    let data = singular_analysis::SingularityData::new(&model, TaskSpace::full());
    let mut best = (f64::INFINITY, 0.0);
    let mut q = dv(&[0.3, -0.6, 0.0, 0.5, 0.8, 0.2]);
    let (mut lo, mut hi) = (-std::f64::consts::PI, std::f64::consts::PI);
    for _ in 0..6 {
        for i in 0..=200 {
            let q3 = lo + (hi - lo) * i as f64 / 200.0;
            q[2] = q3;
            let ind = data.reach.indicator(&kin_at(&model, &q));
            if ind < best.0 {
                best = (ind, q3);
            }
        }
        let w = (hi - lo) / 100.0;
        lo = best.1 - w;
        hi = best.1 + w;
    }
    q[2] = best.1;
    let (_, stretched) = analysis(&model, TaskSpace::full(), &q);
    let c = stretched.report.classification;
    assert!(c.boundary_indicator < 1e-4, "{}", c.boundary_indicator);
    assert_eq!(c.kind, Some(SingularityKind::Boundary));
    assert!(
        stretched.report.sigma_min < 1e-6,
        "σ_min {}",
        stretched.report.sigma_min
    );
}
