//! Pins the SVD adjugate (theory §10): J·adj(J) = adj(J)·J = det(J)·I at random and singular
//! q, equality with the cofactor adjugate (< 1e-12), the rank-1 form ±(∏_{j<n} σ_j) v_n u_nᵀ at
//! rank n−1, and the det(U)·det(V) sign.

mod common;
use common::*;
use nalgebra::DMatrix;
use singular_analysis::*;

#[test]
fn identities_at_random_q() {
    let mut rng = Rng(11);
    for model in [ntu(), ntu_ideal(), puma(), planar_3r()] {
        let task = if model.dof() == 3 {
            TaskSpace::planar()
        } else {
            TaskSpace::full()
        };
        let n = model.dof();
        let mut adj = DMatrix::zeros(n, n);
        for _ in 0..100 {
            let q = rng.q(&model);
            let (_, data) = analysis(&model, task, &q);
            let j = &data.task_jacobian;
            let det = data.report.det.expect("square");
            adjugate_from_svd(&data.report.raw, &mut adj);
            let id = DMatrix::<f64>::identity(n, n) * det;
            assert!((j * &adj - &id).abs().max() < 1e-13, "J adj = det I");
            assert!((&adj * j - &id).abs().max() < 1e-13, "adj J = det I");
            let cof = adjugate_cofactor(j);
            assert!((&adj - &cof).abs().max() < 1e-12, "SVD vs cofactor");
        }
    }
}

#[test]
fn rank_deficient_adjugate() {
    // singular configurations of each kind (rank n−1) and q = 0 (rank 3: adj = 0)
    let model = ntu();
    let mut adj = DMatrix::zeros(6, 6);
    for q in [
        dv(&[0.2, 0.0, 0.1, -1.5, 0.3, 0.1]),
        dv(&[0.2, 0.8, 0.1, -1.5, std::f64::consts::FRAC_PI_2, 0.1]),
        dv(&[0.2, 0.8, 0.1, 0.0, 0.3, 0.1]),
        dv(&[0.0; 6]),
    ] {
        let (_, data) = analysis(&model, TaskSpace::full(), &q);
        adjugate_from_svd(&data.report.raw, &mut adj);
        let cof = adjugate_cofactor(&data.task_jacobian);
        assert!((&adj - &cof).abs().max() < 1e-12);
        let j = &data.task_jacobian;
        assert!((j * &adj).abs().max() < 1e-13 && (&adj * j).abs().max() < 1e-13);
        if data.report.rank == 5 {
            // adj = ±(∏_{j<6} σ_j) v_6 u_6ᵀ, rank 1 and nonzero
            let s = &data.report.raw;
            let p: f64 = s.sigma.iter().take(5).product();
            let outer = s.v.column(5) * s.u.column(5).transpose() * p;
            assert!((&adj - &outer).abs().max() < 1e-13 || (&adj + &outer).abs().max() < 1e-13);
            assert!(adj.norm() > 1e-6);
        }
    }
}

#[test]
fn sign_of_det_u_det_v_matters() {
    // flipping one singular pair leaves the SVD valid: the adjugate must not change
    let model = ntu();
    let (_, data) = analysis(
        &model,
        TaskSpace::full(),
        &dv(&[0.3, 0.7, -0.4, -1.2, 0.5, 0.2]),
    );
    let mut svd = data.report.raw.clone();
    let mut a = DMatrix::zeros(6, 6);
    adjugate_from_svd(&svd, &mut a);
    svd.u.column_mut(2).neg_mut();
    svd.v.column_mut(2).neg_mut();
    let mut b = DMatrix::zeros(6, 6);
    adjugate_from_svd(&svd, &mut b);
    assert!((a - b).abs().max() < 1e-15);
    // an SVD with flipped U alone (det(U)·det(V) = −1) represents −J: adj(−J) = −adj(J) for n = 6? (−1)^5
    let mut c = DMatrix::zeros(6, 6);
    svd.u.column_mut(0).neg_mut();
    adjugate_from_svd(&svd, &mut c);
    let j = &data.task_jacobian;
    let mut jm = svd.u.clone() * DMatrix::from_diagonal(&svd.sigma) * svd.v.transpose();
    assert!((&jm - j).abs().max() > 1e-3, "a different matrix");
    let det = determinant_in_place(&mut jm.clone());
    assert!(
        (&jm * &c - DMatrix::<f64>::identity(6, 6) * det)
            .abs()
            .max()
            < 1e-13
    );
    jm.fill(0.0);
}
