//! Pins (proptest) that every report is finite at random and at exactly singular q (q = 0 of the
//! NTU arms: rank 3 ideal, s2·s4²; rank 4 with the offsets, s2·f2 with f1 ≠ 0), for the 3-1-2
//! arms, the PUMA 560 and the planar 3R: σ, U, V, the measures and the classification are finite
//! (only the condition number may be ∞), U and V orthonormal.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use singular_analysis::*;

fn assert_finite(data: &SingularityData) {
    let r = &data.report;
    for svd in [&r.raw, &r.scaled] {
        assert!(svd
            .sigma
            .iter()
            .chain(svd.u.iter())
            .chain(svd.v.iter())
            .all(|x| x.is_finite()));
        let (m, n) = (svd.u.nrows(), svd.v.nrows());
        assert!((svd.u.transpose() * &svd.u - DMatrix::identity(m, m)).norm() < 1e-12);
        assert!((svd.v.transpose() * &svd.v - DMatrix::identity(n, n)).norm() < 1e-12);
    }
    for x in [
        r.sigma_min,
        r.sigma_min_scaled,
        r.manipulability,
        r.manipulability_scaled,
        r.inverse_condition_scaled,
        r.classification.boundary_indicator,
    ] {
        assert!(x.is_finite());
    }
    assert!(r.condition_number.is_finite() || r.condition_number == f64::INFINITY);
    assert!(r.condition_number >= 1.0 - 1e-12);
    assert!((0.0..=1.0).contains(&r.inverse_condition_scaled));
    assert!(r.det.is_none_or(|d| d.is_finite()));
    assert!(r
        .classification
        .det_factors
        .iter()
        .flatten()
        .all(|(_, v)| v.is_finite()));
}

#[test]
fn exactly_singular_configurations() {
    let (_, data) = analysis(&ntu(), TaskSpace::full(), &DVector::zeros(6));
    let na = data.task_jacobian.clone().svd(false, false);
    let na_rank = na.singular_values.iter().filter(|s| **s > 1e-9).count();
    assert_eq!(data.report.rank, 4);
    assert_eq!(na_rank, 4);
    assert_eq!(data.report.condition_number, f64::INFINITY);
    assert_finite(&data);
    let (_, data) = analysis(&ntu_ideal(), TaskSpace::full(), &DVector::zeros(6));
    assert_eq!(data.report.rank, 3);
    assert_finite(&data);
    let (_, data) = analysis(&planar_3r(), TaskSpace::planar(), &dv(&[0.0, 0.0, 0.0]));
    assert_finite(&data);
    // a non-finite Jacobian is read as zeros and flagged
    let model = ntu();
    let mut kin = kin_at(&model, &DVector::zeros(6));
    kin.jacobian[(2, 3)] = f64::NAN;
    let mut data = SingularityData::new(&model, TaskSpace::full());
    analyze(&model, &kin, &AnalysisParams::for_model(&model), &mut data);
    assert!(!data.report.input_finite);
    assert_finite(&data);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_configurations(q in proptest::collection::vec(-4.0f64..4.0, 6), pick in 0usize..4, snap in 0usize..4) {
        let mut q = DVector::from_vec(q);
        // snap some joints onto singular sets
        match snap {
            1 => q[1] = 0.0,
            2 => q[4] = std::f64::consts::FRAC_PI_2,
            3 => q[3] = 0.0,
            _ => {}
        }
        let (model, task) = match pick {
            0 => (ntu(), TaskSpace::full()),
            1 => (ntu_ideal(), TaskSpace::full()),
            2 => (puma(), TaskSpace::full()),
            _ => (planar_3r(), TaskSpace::planar()),
        };
        let q = DVector::from_iterator(model.dof(), q.iter().copied().take(model.dof()));
        let (_, data) = analysis(&model, task, &q);
        assert_finite(&data);
    }
}
