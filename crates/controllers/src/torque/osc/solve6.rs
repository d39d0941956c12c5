//! The fixed-size 6×6 path of the OSC core (nalgebra stack matrices, no eigen-decomposition
//! unless Λ⁻¹ is ill conditioned).

use super::*;

/// Cap on the iterations of the 6×6 eigen-decomposition (it converges in tens).
const EIGEN_MAX_ITER: usize = 10_000;

/// Fixed-size 6×6 path of [`super::solve`] (nalgebra stack matrices): `A = L⁻¹ Jᵀ`, `Λ⁻¹ = Aᵀ A`,
/// `M⁻¹ Jᵀ = L⁻ᵀ A`; Λ by Cholesky where Λ⁻¹ is well conditioned, the damped law by the
/// Cholesky of `Λ⁻² + λ² I` (`Λ_λ = (Λ⁻² + λ²I)⁻¹ Λ⁻¹ = Q diag(e/(e² + λ²)) Qᵀ`), and the
/// eigen-decomposition only for the pseudo-inverse of an ill-conditioned Λ⁻¹.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve6(
    j: &DMatrix<f64>,
    chol_m: &DMatrix<f64>,
    joint_bias: &DVector<f64>,
    task_accel: &Vector6<f64>,
    law: LambdaInverse,
    tau0: Option<&DVector<f64>>,
    ws: &mut OscWorkspace,
    tau: &mut DVector<f64>,
) -> OscInfo {
    let mut info = OscInfo::default();
    ws.rows = 6;
    let jm = Matrix6::from_column_slice(j.as_slice());
    let l = Matrix6::from_column_slice(chol_m.as_slice()).lower_triangle();
    let jt = jm.transpose();
    let Some(a) = l.solve_lower_triangular(&jt) else {
        tau.fill(0.0);
        return info;
    };
    let lam_inv = a.transpose() * a;
    ws.lambda_inv = lam_inv;
    let full = ws.full_outputs || tau0.is_some();
    if full {
        if let Some(minv_jt) = l.transpose().solve_upper_triangular(&a) {
            for c in 0..6 {
                for r in 0..6 {
                    ws.minv_jt[(r, c)] = minv_jt[(r, c)];
                }
            }
        }
    }
    // fast path: Λ a by one Cholesky solve, Λ itself not formed
    if !full {
        let direct = match law {
            LambdaInverse::Cholesky => {
                nalgebra::Cholesky::new(lam_inv).map(|ch| ch.solve(task_accel))
            }
            LambdaInverse::Damped { lambda_sq } => {
                nalgebra::Cholesky::new(lam_inv * lam_inv + Matrix6::identity() * lambda_sq)
                    .map(|ch| ch.solve(&(lam_inv * task_accel)))
            }
            // well-conditioned Λ⁻¹ (smallest pivot² far above the floor): the pseudo-inverse is
            // the inverse
            LambdaInverse::Pseudo { rel_tol } => nalgebra::Cholesky::new(lam_inv).and_then(|ch| {
                let lf = ch.l_dirty();
                let max_diag = (0..6).map(|i| lam_inv[(i, i)]).fold(0.0, f64::max);
                let pmin = (0..6)
                    .map(|i| lf[(i, i)] * lf[(i, i)])
                    .fold(f64::INFINITY, f64::min);
                (pmin > 1e4 * rel_tol.max(1e-16) * max_diag).then(|| ch.solve(task_accel))
            }),
        };
        if let Some(y) = direct {
            info.rank = 6;
            let t = jt * y + Vector6::from_column_slice(joint_bias.as_slice());
            tau.copy_from_slice(t.as_slice());
            return info;
        }
    }
    let max_diag = (0..6).map(|i| lam_inv[(i, i)]).fold(0.0, f64::max);
    let chol_lambda = |m: &Matrix6<f64>, info: &mut OscInfo| -> Option<Matrix6<f64>> {
        let ch = nalgebra::Cholesky::new(*m)?;
        let lf = ch.l_dirty();
        info.e_min = (0..6)
            .map(|i| lf[(i, i)] * lf[(i, i)])
            .fold(f64::INFINITY, f64::min);
        Some(ch.inverse())
    };
    let lambda = match law {
        LambdaInverse::Cholesky => chol_lambda(&lam_inv, &mut info).inspect(|_x| {
            info.rank = 6;
        }),
        LambdaInverse::Pseudo { rel_tol } => match chol_lambda(&lam_inv, &mut info) {
            // well conditioned: plain inverse (pivots ≥ a safe multiple of the floor)
            Some(x) if info.e_min > 1e4 * rel_tol.max(1e-16) * max_diag => {
                info.rank = 6;
                Some(x)
            }
            _ => None,
        },
        LambdaInverse::Damped { lambda_sq } => {
            let s = lam_inv * lam_inv + Matrix6::identity() * lambda_sq;
            nalgebra::Cholesky::new(s).map(|ch| {
                info.rank = 6;
                ch.solve(&lam_inv)
            })
        }
    };
    let lambda = match lambda {
        Some(x) => x,
        None => {
            info.fell_back = true;
            // bounded: `SymmetricEigen::new` iterates without limit, and never returns on some
            // inputs (nalgebra issue 1528); the same algorithm and tolerance, capped, with no
            // direction kept when it does not converge
            match nalgebra::SymmetricEigen::try_new(lam_inv, f64::EPSILON, EIGEN_MAX_ITER) {
                None => {
                    info.rank = 0;
                    info.e_min = 0.0;
                    Matrix6::zeros()
                }
                Some(eig) => pseudo_lambda(&eig, law, &mut info),
            }
        }
    };
    ws.lambda = lambda;
    let y = lambda * task_accel;
    let bias = Vector6::from_column_slice(joint_bias.as_slice());
    let mut t = jt * y + bias;
    if let Some(t0) = tau0 {
        let t0v = Vector6::from_column_slice(t0.as_slice());
        // Nᵀ τ_0 = τ_0 − Jᵀ Λ J M⁻¹ τ_0, with M⁻¹ τ_0 = L⁻ᵀ L⁻¹ τ_0
        if let Some(z) = l
            .solve_lower_triangular(&t0v)
            .and_then(|z| l.transpose().solve_upper_triangular(&z))
        {
            let proj = t0v - jt * (lambda * (jm * z));
            info.null_torque_norm = proj.norm();
            t += proj;
        }
    }
    tau.copy_from_slice(t.as_slice());
    info
}

/// Pseudo-inverse (or damped inverse) of Λ⁻¹ from its eigen-decomposition: the gains by `law`,
/// with `info.rank` and `info.e_min` set.
fn pseudo_lambda(
    eig: &nalgebra::SymmetricEigen<f64, nalgebra::U6>,
    law: LambdaInverse,
    info: &mut OscInfo,
) -> Matrix6<f64> {
    let e_max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    let mut f = Vector6::zeros();
    let mut rank = 0;
    let mut e_min = f64::INFINITY;
    for i in 0..6 {
        let e = eig.eigenvalues[i];
        e_min = e_min.min(e);
        f[i] = eigen_gain(law, e, e_max);
        if f[i] > 0.0 {
            rank += 1;
        }
    }
    info.rank = rank;
    info.e_min = e_min;
    eig.eigenvectors * Matrix6::from_diagonal(&f) * eig.eigenvectors.transpose()
}
