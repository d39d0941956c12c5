//! Pins Mamunuzzaman and Mareczek's (2023) decoupling (theory §11): q̇ = V S⁻¹ ζ makes ż = ζ (decoupled single
//! integrators plus null motion), and the SVD-free (W*, K*) of Proposition 3.2 gives
//! W*ᵀ J K* = diag(1, …, 1, 0, …, 0) on the planar 3R at θ2 = π and θ2 = 0, with the corrected K*
//! of the erratum for the seed's own W*.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use singular_analysis::*;

#[test]
fn virtual_control_decouples() {
    let mut rng = Rng(3);
    for (model, task, q) in [
        (
            planar_3r(),
            TaskSpace::planar(),
            dv(&[0.3, std::f64::consts::PI, 0.5]),
        ),
        (planar_3r(), TaskSpace::planar(), dv(&[0.3, 0.0, 0.5])),
        (
            ntu(),
            TaskSpace::full(),
            dv(&[0.2, 0.0, 0.1, -1.5, 0.3, 0.1]),
        ),
        (
            ntu(),
            TaskSpace::full(),
            dv(&[0.3, 0.7, -0.4, -1.2, 0.5, 0.2]),
        ),
    ] {
        let (_, data) = analysis(&model, task, &q);
        let n = model.dof();
        let rank = data.report.rank;
        let zeta = DVector::from_fn(n, |_, _| rng.range(-1.0, 1.0));
        let mut qd = DVector::zeros(n);
        decoupled_velocity(&data.report.raw, rank, &zeta, &mut qd);
        let xdot = &data.task_jacobian * &qd;
        let mut z = DVector::zeros(n);
        decoupled_rates(&data.report.raw, rank, &xdot, &qd, &mut z);
        assert!((&z - &zeta).norm() < 1e-12, "ż = ζ");
        // the null part of ζ produces no task motion
        let mut null_only = zeta.clone();
        for i in 0..rank {
            null_only[i] = 0.0;
        }
        decoupled_velocity(&data.report.raw, rank, &null_only, &mut qd);
        assert!((&data.task_jacobian * &qd).norm() < 1e-12);
    }
}

/// W* of the seed for the planar 3R: rows w1ᵀ, w2ᵀ with W₁ᵀ J = `d` (2×3), n = the normal.
fn seed_w_star(j: &DMatrix<f64>, d: DMatrix<f64>, normal: DVector<f64>) -> DMatrix<f64> {
    let pinv = j.clone().pseudo_inverse(1e-12).expect("pinv");
    let w1t = d * pinv;
    let mut w = DMatrix::zeros(3, 3);
    w.set_column(0, &w1t.row(0).transpose());
    w.set_column(1, &w1t.row(1).transpose());
    w.set_column(2, &normal.normalize());
    w
}

#[test]
fn proposition_3_2_planar_3r() {
    let model = planar_3r();
    let (c3, s3) = (0.5f64.cos(), 0.5f64.sin());
    let (c1, s1) = (0.3f64.cos(), 0.3f64.sin());
    let b = (1.0 + s3 * s3).sqrt();
    for (theta2, null, paper) in [
        (std::f64::consts::PI, [-1.0, 0.0, 1.0], true),
        (0.0, [1.0, -2.0, 1.0], false),
    ] {
        let (_, data) = analysis(&model, TaskSpace::planar(), &dv(&[0.3, theta2, 0.5]));
        let j = data.task_jacobian.clone();
        let dec = decoupling(&j, 1e-9);
        assert_eq!(dec.rank, 2);
        assert_eq!(dec.basis_columns, vec![0, 1]);
        let mut want = DMatrix::zeros(3, 3);
        want[(0, 0)] = 1.0;
        want[(1, 1)] = 1.0;
        assert!((dec.w.transpose() * &j * &dec.k - &want).norm() < 1e-12);
        assert!((dec.w.transpose() * &dec.w - DMatrix::identity(3, 3)).norm() < 1e-12);
        // the null column of K* is the seed's null vector with k_33 = 1
        assert!((dec.k.column(2) - dv(&null)).norm() < 1e-12);

        // the seed's own W*: K* must be the corrected matrix
        let (d, normal, k_want) = if paper {
            (
                DMatrix::from_row_slice(2, 3, &[c3, 1.0 + c3, c3, b, b, b]),
                dv(&[-c1, -s1, s3]),
                DMatrix::from_row_slice(
                    3,
                    3,
                    &[-1.0, (1.0 + c3) / b, -1.0, 1.0, -c3 / b, 0.0, 0.0, 0.0, 1.0],
                ),
            )
        } else {
            (
                DMatrix::from_row_slice(2, 3, &[-(2.0 + c3), -(1.0 + c3), -c3, -b, -b, -b]),
                dv(&[c1, s1, s3]),
                DMatrix::from_row_slice(
                    3,
                    3,
                    &[
                        -1.0,
                        (1.0 + c3) / b,
                        1.0,
                        1.0,
                        -(2.0 + c3) / b,
                        -2.0,
                        0.0,
                        0.0,
                        1.0,
                    ],
                ),
            )
        };
        let w = seed_w_star(&j, d, normal);
        assert!(
            (w.transpose() * &w - DMatrix::identity(3, 3)).norm() < 1e-9,
            "seed W* orthonormal"
        );
        let k = k_star(&j, &w, &[0, 1]).expect("K*");
        assert!((&k - &k_want).abs().max() < 1e-9, "{k}");
        assert!((w.transpose() * &j * &k - &want).norm() < 1e-9);
        // the printed K* (k22 = +c3/b) fails the check
        if paper {
            let mut printed = k_want.clone();
            printed[(1, 1)] = c3 / b;
            assert!((w.transpose() * &j * &printed - &want).norm() > 0.5);
        }
    }
}
