//! Pins the one-sided Jacobi SVD against nalgebra's SVD at random matrices of several shapes,
//! including rank-deficient and badly scaled ones: σ to 1e-13 relative to σ_1, orthonormal U and
//! V, exact reconstruction, singular subspaces, descending order, the sign convention, and the
//! pair / warm / continuation variants.

mod common;
use common::*;
use nalgebra::DMatrix;
use singular_analysis::*;

fn check(a: &DMatrix<f64>, s: &Svd) {
    let (m, n) = a.shape();
    let k = m.min(n);
    let scale = a.norm().max(1e-300);
    let mut sig = DMatrix::zeros(m, n);
    for i in 0..k {
        sig[(i, i)] = s.sigma[i];
    }
    assert!(
        (&s.u * sig * s.v.transpose() - a).norm() <= 1e-14 * scale * 10.0,
        "reconstruction"
    );
    assert!(
        (s.u.transpose() * &s.u - DMatrix::identity(m, m)).norm() < 1e-13,
        "UᵀU"
    );
    assert!(
        (s.v.transpose() * &s.v - DMatrix::identity(n, n)).norm() < 1e-13,
        "VᵀV"
    );
    for i in 1..k {
        assert!(s.sigma[i - 1] >= s.sigma[i]);
    }
    // against nalgebra
    let na = a.clone().svd(false, false);
    let mut ns: Vec<f64> = na.singular_values.iter().copied().collect();
    ns.sort_by(|x, y| y.total_cmp(x));
    for (x, y) in s.sigma.iter().zip(&ns) {
        assert!((x - y).abs() <= 1e-13 * ns[0].max(1e-300), "σ {x} vs {y}");
    }
    // sign convention for non-null pairs
    let null = s.null_level();
    for i in 0..k {
        if s.sigma[i] > null {
            let u = s.u.column(i);
            let imax = u.iamax();
            assert!(u[imax] > 0.0);
        }
    }
}

#[test]
fn random_full_rank_matrices() {
    let mut rng = Rng(17);
    for (m, n) in [
        (6, 6),
        (3, 3),
        (6, 3),
        (3, 6),
        (6, 7),
        (7, 7),
        (2, 2),
        (1, 4),
        (5, 2),
    ] {
        let mut s = Svd::new(m, n);
        for _ in 0..50 {
            let a = rng.matrix(m, n);
            svd_into(&a, &mut s);
            check(&a, &s);
        }
    }
}

#[test]
fn rank_deficient_matrices_and_subspaces() {
    let mut rng = Rng(23);
    for (m, n) in [(6, 6), (6, 7), (3, 6), (6, 4)] {
        for r in 0..m.min(n) {
            let a = rng.matrix(m, r) * rng.matrix(r, n);
            let mut s = Svd::new(m, n);
            svd_into(&a, &mut s);
            check(&a, &s);
            assert_eq!(s.rank(1e-9), r);
            // null space: A v = 0 for v in columns r..n, left null space: uᵀ A = 0
            for v in s.joint_directions(r) {
                assert!((&a * v).norm() < 1e-13 * a.norm().max(1.0));
            }
            for u in s.task_directions(r) {
                assert!((u.transpose() * &a).norm() < 1e-13 * a.norm().max(1.0));
            }
        }
    }
}

#[test]
fn graded_tiny_and_huge_scales() {
    let mut rng = Rng(29);
    for scale in [1e-200, 1e-30, 1.0, 1e30, 1e200] {
        let a = rng.matrix(6, 6) * scale;
        let mut s = Svd::new(6, 6);
        svd_into(&a, &mut s);
        check(&a, &s);
    }
    // near-singular with a tiny but nonzero σ_6 (relative accuracy of the smallest)
    let u = rng.matrix(6, 6).qr().q();
    let v = rng.matrix(6, 6).qr().q();
    let sig = [2.0, 1.5, 1.0, 0.5, 0.1, 1e-12];
    let a =
        &u * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&sig)) * v.transpose();
    let mut s = Svd::new(6, 6);
    svd_into(&a, &mut s);
    assert!((s.sigma[5] - 1e-12).abs() < 1e-15, "σ_6 = {}", s.sigma[5]);
    assert!(s.v.column(5).dot(&v.column(5)).abs() > 1.0 - 1e-9);
}

#[test]
fn pair_warm_and_update_variants_agree() {
    let mut rng = Rng(31);
    for _ in 0..30 {
        let a = rng.matrix(6, 6);
        let b = rng.matrix(6, 6);
        let (mut sa, mut sb) = (Svd::new(6, 6), Svd::new(6, 6));
        svd_into(&a, &mut sa);
        svd_into(&b, &mut sb);
        let (mut pa, mut pb) = (Svd::new(6, 6), Svd::new(6, 6));
        svd_pair_into(&a, &b, &mut pa, &mut pb);
        assert_eq!(sa.sigma, pa.sigma, "pair is bit-identical");
        assert_eq!(sa.u, pa.u);
        assert_eq!(sb.v, pb.v);
        // warm start from a nearby matrix, and continuation from the previous SVD
        let a2 = &a + rng.matrix(6, 6) * 1e-3;
        let mut w = Svd::new(6, 6);
        svd_warm_into(&a2, &sa.v, &mut w);
        check(&a2, &w);
        let mut c = sa.clone();
        svd_update_into(&a2, &mut c);
        check(&a2, &c);
        let mut cold = Svd::new(6, 6);
        svd_into(&a2, &mut cold);
        assert!((&c.u - &cold.u).abs().max() < 1e-9);
        assert!((&c.v - &cold.v).abs().max() < 1e-9);
        svd_pair_update_into(&a2, &b, &mut pa, &mut pb);
        check(&a2, &pa);
        check(&b, &pb);
        // a corrupted previous V falls back to a cold start
        let mut bad = sa.clone();
        bad.v.fill(f64::NAN);
        svd_update_into(&a2, &mut bad);
        check(&a2, &bad);
    }
}

#[test]
fn reused_buffers_of_another_shape_are_resized() {
    let mut s = Svd::new(6, 6);
    let a = DMatrix::from_fn(3, 5, |i, j| (i + 2 * j) as f64 - 2.5);
    svd_into(&a, &mut s);
    check(&a, &s);
}

#[test]
fn align_signs_follows_a_reference() {
    let mut rng = Rng(37);
    let a = rng.matrix(6, 6);
    let mut s = Svd::new(6, 6);
    svd_into(&a, &mut s);
    let reference = s.clone();
    // flip two pairs (still a valid SVD), then align back
    s.u.column_mut(1).neg_mut();
    s.v.column_mut(1).neg_mut();
    s.u.column_mut(4).neg_mut();
    s.v.column_mut(4).neg_mut();
    s.align_signs(&reference);
    assert_eq!(s.u, reference.u);
    assert_eq!(s.v, reference.v);
}

#[test]
fn cold_analysis_is_a_pure_function_of_j() {
    use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
    let model = ntu();
    let params = AnalysisParams::for_model(&model);
    let q = dv(&[0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
    let (_, fresh) = analysis(&model, TaskSpace::full(), &q);
    // another history before the same q
    let mut kin = KinematicsData::new(&model);
    let mut data = SingularityData::new(&model, TaskSpace::full());
    data.warm_start = false;
    let mut rng = Rng(41);
    for _ in 0..20 {
        forward_kinematics(&model, &mut kin, &rng.q(&model));
        tip_jacobian(&model, &mut kin);
        analyze(&model, &kin, &params, &mut data);
    }
    forward_kinematics(&model, &mut kin, &q);
    tip_jacobian(&model, &mut kin);
    analyze(&model, &kin, &params, &mut data);
    assert_eq!(data.report.raw.u, fresh.report.raw.u);
    assert_eq!(data.report.scaled.v, fresh.report.scaled.v);
    assert_eq!(data.report.raw.sigma, fresh.report.raw.sigma);
}
