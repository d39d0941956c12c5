//! Pins the continuity of the reported singular directions along smooth paths that cross a
//! singularity (shoulder of the NTU arm, boundary of the planar 3R): the singular direction u_s
//! never flips sign; v_s flips exactly once, at the crossing, as det J's sign change forces;
//! any other vector flips only where its two largest components tie (the largest-component
//! convention has to switch somewhere); cold and warm (continuation) starts agree.

mod common;
use common::*;
use nalgebra::DVector;
use singular_analysis::*;
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::RobotModel;

fn follow(
    model: &RobotModel,
    task: TaskSpace,
    path: &[DVector<f64>],
    warm: bool,
) -> Vec<SingularityReport> {
    let params = AnalysisParams::for_model(model);
    let mut kin = KinematicsData::new(model);
    let mut data = SingularityData::new(model, task);
    data.warm_start = warm;
    path.iter()
        .map(|q| {
            forward_kinematics(model, &mut kin, q);
            tip_jacobian(model, &mut kin);
            analyze(model, &kin, &params, &mut data);
            data.report.clone()
        })
        .collect()
}

/// The two largest |components| of x are within 10 %.
fn tie(x: nalgebra::DVectorView<'_, f64>) -> bool {
    let mut m: Vec<f64> = x.iter().map(|v| v.abs()).collect();
    m.sort_by(|a, b| b.total_cmp(a));
    m.len() > 1 && m[1] > 0.9 * m[0]
}

fn check_path(reports: &[SingularityReport], crossing: usize) {
    let k = reports[0].raw.sigma.len();
    let mut v_flips = Vec::new();
    for (i, w) in reports.windows(2).enumerate() {
        let (a, b) = (&w[0].raw, &w[1].raw);
        for c in 0..k {
            let du = a.u.column(c).dot(&b.u.column(c));
            assert!(
                du.abs() > 0.9,
                "u_{c} jumps between steps {i} and {}: {du}",
                i + 1
            );
            if c + 1 == k {
                assert!(du > 0.9, "u_s flips between steps {i} and {}: {du}", i + 1);
            } else if du < 0.0 {
                assert!(
                    tie(a.u.column(c)) || tie(b.u.column(c)),
                    "u_{c} flips off a tie at {i}"
                );
            }
            let dv = a.v.column(c).dot(&b.v.column(c));
            if c + 1 < k {
                assert!(
                    dv.abs() > 0.9,
                    "v_{c} jumps between steps {i} and {}: {dv}",
                    i + 1
                );
                // v_c follows u_c (J v = σ u): it flips together with it
                assert_eq!(dv < 0.0, du < 0.0, "v_{c} and u_{c} at {i}");
            } else {
                assert!(
                    dv.abs() > 0.9,
                    "v_s jumps between steps {i} and {}: {dv}",
                    i + 1
                );
                if dv < 0.0 {
                    v_flips.push(i);
                }
            }
        }
    }
    // det J changes sign at the crossing: exactly one of u_s, v_s must flip there; u_s does not
    assert!(
        v_flips.len() == 1 && (v_flips[0] + 1 == crossing || v_flips[0] == crossing),
        "{v_flips:?}"
    );
}

#[test]
fn shoulder_crossing_ntu_arm() {
    let model = ntu();
    let path: Vec<DVector<f64>> = (0..=40)
        .map(|i| dv(&[0.2, (i as f64 - 20.0) * 0.01, 0.1, -90.0 * DEG, 0.3, 0.1]))
        .collect();
    for warm in [false, true] {
        let reports = follow(&model, TaskSpace::full(), &path, warm);
        assert_eq!(reports[20].rank, 5, "singular at q2 = 0");
        check_path(&reports, 20);
    }
    // cold and warm give the same directions
    let cold = follow(&model, TaskSpace::full(), &path, false);
    let warm = follow(&model, TaskSpace::full(), &path, true);
    for (a, b) in cold.iter().zip(&warm) {
        assert!((&a.raw.u - &b.raw.u).abs().max() < 1e-9);
        assert!((&a.raw.sigma - &b.raw.sigma).abs().max() < 1e-12);
    }
}

#[test]
fn boundary_crossing_planar_3r() {
    let model = planar_3r();
    let path: Vec<DVector<f64>> = (0..=40)
        .map(|i| dv(&[0.3, (i as f64 - 20.0) * 0.005, 0.5]))
        .collect();
    let reports = follow(&model, TaskSpace::planar(), &path, true);
    assert_eq!(reports[20].rank, 2);
    check_path(&reports, 20);
}
