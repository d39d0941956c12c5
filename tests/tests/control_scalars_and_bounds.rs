//! Pins the scalar laws of theory §12 case 10 (SVF h, DLS gain, variable damping λ²,
//! Nakamura–Hanafusa k) and the boundedness/continuity properties of the damped and filtered
//! inverses as σ_min → 0 (core functions over synthetic SVDs, then the NTU arm).

mod common;

use nalgebra::{DMatrix, DVector};
use singular_analysis::Svd;
use singular_control::{
    velocity::dls::solve as dls_solve,
    velocity::dls_selective::solve as dls_selective_solve,
    velocity::dls_variable::{
        damping_squared as variable_damping_squared, solve as dls_variable_solve,
    },
    velocity::pinv::solve as pinv_solve,
    velocity::sr_inverse::{damping as sr_damping, solve as sr_inverse_solve},
    velocity::svf::{filter as svf_filter, solve as svf_solve},
};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn svf_table_of_math_spec_9() {
    let table = [
        (0.0, 0.005),
        (0.005, 0.009878),
        (0.01, 0.0147617),
        (0.05, 0.053996),
        (0.1, 0.1033223),
        (0.5, 0.5013793),
        (1.0, 1.0007692),
        (2.0, 2.0003846),
    ];
    for (s, h) in table {
        let got = svf_filter(s, 10.0, 0.005);
        assert!(close(got, h, 5e-7), "h({s}) = {got}, expected {h}");
    }
    assert!(close(svf_filter(0.0, 10.0, 0.1), 0.1, 1e-12));
    assert!(close(svf_filter(0.1, 10.0, 0.1), 0.1664452, 5e-7));
    assert!(close(svf_filter(1.0, 10.0, 0.1), 1.0153846, 5e-7));
    assert!(close(svf_filter(0.1, 1.0, 0.1), 0.1947867, 5e-7));
    assert!(close(svf_filter(1.0, 1.0, 0.1), 1.05, 1e-12));
    // h ≥ σ, h − σ ≤ σ0, monotone for σ0ν < 2
    let mut prev = 0.0;
    for i in 0..2000 {
        let s = i as f64 * 1e-3;
        let h = svf_filter(s, 10.0, 0.005);
        assert!(h >= s && h - s <= 0.005 + 1e-15 && h >= prev);
        prev = h;
    }
}

#[test]
fn dls_gain_variable_damping_and_sr_scalars() {
    // σ/(σ² + λ²), λ = 0.1
    for (s, g) in [
        (0.0, 0.0),
        (0.01, 0.9901),
        (0.05, 4.0),
        (0.1, 5.0),
        (0.2, 4.0),
        (1.0, 0.9901),
    ] {
        let got = s / (s * s + 0.01);
        assert!(close(got, g, 5e-5), "gain({s}) = {got}");
    }
    // the λ² law (not the squared variant)
    for (s, l2) in [
        (0.0, 0.01),
        (0.01, 0.0096),
        (0.025, 0.0075),
        (0.05, 0.0),
        (0.1, 0.0),
    ] {
        let got = variable_damping_squared(s, 0.1, 0.05);
        assert!(close(got, l2, 1e-15), "λ²({s}) = {got}, expected {l2}");
    }
    for (w, k) in [
        (0.0, 0.01),
        (0.0025, 0.005625),
        (0.005, 0.0025),
        (0.01, 0.0),
    ] {
        let got = sr_damping(w, 0.01, 0.01);
        assert!(close(got, k, 1e-15), "k({w}) = {got}, expected {k}");
    }
}

/// A 3×3 SVD with orthonormal U, V (fixed rotations) and σ = (1, 0.5, s).
fn synthetic(s: f64) -> (Svd, DMatrix<f64>) {
    let u = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1)
        .matrix()
        .clone_owned();
    let v = nalgebra::Rotation3::from_euler_angles(-0.4, 0.2, 0.9)
        .matrix()
        .clone_owned();
    let sigma = nalgebra::Vector3::new(1.0, 0.5, s);
    let j = u * nalgebra::Matrix3::from_diagonal(&sigma) * v.transpose();
    let svd = Svd {
        sigma: DVector::from_column_slice(sigma.as_slice()),
        u: DMatrix::from_column_slice(3, 3, u.as_slice()),
        v: DMatrix::from_column_slice(3, 3, v.as_slice()),
    };
    (svd, DMatrix::from_column_slice(3, 3, j.as_slice()))
}

#[test]
fn damped_and_filtered_qd_stay_bounded_as_sigma_min_vanishes() {
    // command along every direction, including the vanishing one
    let xd = DVector::from_vec(vec![0.3, -0.4, 0.5]);
    let nx = xd.norm();
    let mut qd = DVector::zeros(3);
    let mut worst = [0.0f64; 6];
    for k in 0..=401 {
        // 0.2 → 2e-11 logarithmically, then exactly 0
        let s = if k == 401 {
            0.0
        } else {
            0.2 * 10f64.powf(-(k as f64) / 40.0)
        };
        let (svd, j) = synthetic(s);
        // constant DLS by Cholesky ≤ ‖ẋ‖/(2λ)
        dls_solve(
            &j,
            &xd,
            &singular_control::velocity::dls::DlsParams::new(0.05, 20.0).unwrap(),
            &mut qd,
        );
        worst[0] = worst[0].max(qd.norm());
        assert!(qd.norm() <= nx / (2.0 * 0.05) + 1e-9);
        // variable damping
        let l2 = variable_damping_squared(s, 0.1, 0.05);
        dls_variable_solve(&svd, &xd, l2, &mut qd);
        worst[1] = worst[1].max(qd.norm());
        // SVF ≤ ‖ẋ‖/σ0
        svf_solve(&svd, &xd, 10.0, 0.005, &mut qd);
        worst[2] = worst[2].max(qd.norm());
        assert!(qd.norm() <= nx / 0.005 + 1e-9);
        // selective
        dls_selective_solve(
            &svd,
            &xd,
            &singular_control::velocity::dls_selective::DlsSelectiveParams::default(),
            &mut qd,
        );
        worst[3] = worst[3].max(qd.norm());
        // SR inverse
        let w = svd.sigma.iter().product::<f64>();
        sr_inverse_solve(
            &j,
            &xd,
            w,
            &singular_control::velocity::sr_inverse::SrInverseParams::default(),
            &mut qd,
        );
        worst[4] = worst[4].max(qd.norm());
        // the undamped reference explodes
        pinv_solve(&svd, &xd, 1e-12, &mut qd);
        worst[5] = worst[5].max(qd.norm());
    }
    println!(
        "max ‖q̇‖: dls {:.2} dls_variable {:.2} svf {:.2} selective {:.2} sr {:.2} pinv {:.3e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
    // variable damping: gain ≤ 1/(2λ) below ε, ≤ 1/ε above
    // variable damping: 1/σ ≤ 1/ε above ε, and the damped gain stays of that order below
    assert!(
        worst[1] <= 1.5 * nx / 0.05,
        "variable DLS ‖q̇‖ = {}",
        worst[1]
    );
    assert!(worst[1] < 100.0 && worst[3] < 100.0 && worst[4] < 100.0);
    assert!(
        worst[5] > 1e8,
        "the pseudo-inverse must blow up (got {})",
        worst[5]
    );
}

#[test]
fn svf_and_variable_damping_are_continuous_across_their_thresholds() {
    // sweep σ_min through σ0 (SVF) and ε (variable damping) with fine steps: no jump
    let xd = DVector::from_vec(vec![0.1, 0.2, 0.3]);
    let mut prev_svf: Option<DVector<f64>> = None;
    let mut prev_dls: Option<DVector<f64>> = None;
    let mut qd = DVector::zeros(3);
    let ds = 1e-6;
    let mut max_jump_svf = 0.0f64;
    let mut max_jump_dls = 0.0f64;
    for k in 0..=100_000 {
        let s = 0.1 - k as f64 * ds; // 0.1 → 0: crosses ε = 0.05 and σ0 = 0.005
        let (svd, _) = synthetic(s);
        svf_solve(&svd, &xd, 10.0, 0.005, &mut qd);
        if let Some(p) = &prev_svf {
            max_jump_svf = max_jump_svf.max((&qd - p).norm());
        }
        prev_svf = Some(qd.clone());
        dls_variable_solve(&svd, &xd, variable_damping_squared(s, 0.1, 0.05), &mut qd);
        if let Some(p) = &prev_dls {
            max_jump_dls = max_jump_dls.max((&qd - p).norm());
        }
        prev_dls = Some(qd.clone());
    }
    // Lipschitz bounds: |d q̇/dσ| ≲ ‖ẋ‖/σ0² for SVF, ‖ẋ‖/λ² for DLS
    println!("largest step change over Δσ = 1e-6: svf {max_jump_svf:.3e}, dls_variable {max_jump_dls:.3e}");
    assert!(max_jump_svf < 0.05, "SVF jumped by {max_jump_svf}");
    assert!(max_jump_dls < 0.05, "variable DLS jumped by {max_jump_dls}");
}
