//! Small allocation-free linear algebra on task-space matrices (m ≤ 6) stored in fixed 6×6
//! buffers, plus the joint-space products the controllers need.
//!
//! Every function works on the leading k×k (or m×n) block and never indexes outside it.
//!
//! Which Cholesky runs where: the reduced (k < 6) task blocks here use the workspace's
//! hand-written kernel, [`singular_kinematics::cholesky_lower`], which also factorises M; the OSC's 6×6
//! path (`osc/solve6.rs`) uses nalgebra's fixed-size `Cholesky` and `SymmetricEigen` on stack
//! matrices; and [`damped_solve6`], the constant-damping DLS hot path, fuses `J Jᵀ + λ² I`, its
//! factor and both solves on stack arrays. nalgebra's `Cholesky` measured 9–37 % slower than
//! that fused kernel and 100 ns slower on M (`bench/RESULTS.md`, "The dynamics terms of a torque
//! tick"), so those two stay hand-written. None of them allocates.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

/// Largest task dimension.
pub const MAX_TASK: usize = 6;

/// `(J m×n) => out = J Jᵀ` (leading m×m block of `out`).
pub fn jjt(j: &DMatrix<f64>, out: &mut Matrix6<f64>) {
    let m = j.nrows().min(MAX_TASK);
    let n = j.ncols();
    for r in 0..m {
        for c in 0..=r {
            let mut s = 0.0;
            for k in 0..n {
                s += j[(r, k)] * j[(c, k)];
            }
            out[(r, c)] = s;
            out[(c, r)] = s;
        }
    }
}

/// `A => L` in place: Cholesky `A = L Lᵀ` of the leading k×k block (lower triangle written, upper
/// zeroed) by the hand-written kernel shared with M, [`singular_kinematics::cholesky_lower`]. Returns
/// false when A is not positive definite (A is then garbage).
pub fn cholesky(a: &mut Matrix6<f64>, k: usize) -> bool {
    debug_assert!(k <= MAX_TASK, "at most 6 task rows");
    singular_kinematics::cholesky_lower(a, k).is_ok()
}

/// Solves `L Lᵀ x = b` in place (leading k entries) with the factor of [`cholesky`].
pub fn cholesky_solve(l: &Matrix6<f64>, k: usize, b: &mut Vector6<f64>) {
    debug_assert!(k <= MAX_TASK, "at most 6 task rows");
    singular_kinematics::cholesky_solve_lower(l, k, b);
}

/// `(A sym.) => (vals, vecs)`: eigen-decomposition of the leading k×k block by cyclic Jacobi:
/// `A = Q diag(vals) Qᵀ`, eigenvalues sorted descending, eigenvectors in the columns of `vecs`.
/// Accurate to machine precision relative to ‖A‖; at most 30 sweeps.
pub fn sym_eigen(a: &Matrix6<f64>, k: usize, vals: &mut Vector6<f64>, vecs: &mut Matrix6<f64>) {
    let k = k.min(MAX_TASK);
    let mut m = *a;
    *vecs = Matrix6::identity();
    let scale: f64 = (0..k)
        .map(|i| m[(i, i)].abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    for _sweep in 0..30 {
        let mut off = 0.0;
        for p in 0..k {
            for q in (p + 1)..k {
                off += m[(p, q)] * m[(p, q)];
            }
        }
        if off.sqrt() <= 1e-15 * scale {
            break;
        }
        for p in 0..k {
            for q in (p + 1)..k {
                let apq = m[(p, q)];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let app = m[(p, p)];
                let aqq = m[(q, q)];
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for r in 0..k {
                    let mrp = m[(r, p)];
                    let mrq = m[(r, q)];
                    m[(r, p)] = c * mrp - s * mrq;
                    m[(r, q)] = s * mrp + c * mrq;
                }
                for r in 0..k {
                    let mpr = m[(p, r)];
                    let mqr = m[(q, r)];
                    m[(p, r)] = c * mpr - s * mqr;
                    m[(q, r)] = s * mpr + c * mqr;
                }
                for r in 0..k {
                    let vrp = vecs[(r, p)];
                    let vrq = vecs[(r, q)];
                    vecs[(r, p)] = c * vrp - s * vrq;
                    vecs[(r, q)] = s * vrp + c * vrq;
                }
            }
        }
    }
    for i in 0..k {
        vals[i] = m[(i, i)];
    }
    // selection sort, descending
    for i in 0..k {
        let mut best = i;
        for j in (i + 1)..k {
            if vals[j] > vals[best] {
                best = j;
            }
        }
        if best != i {
            vals.swap_rows(i, best);
            vecs.swap_columns(i, best);
        }
    }
}

/// `(L, J m×n) => out = M⁻¹ Jᵀ` (n×m) column by column with the Cholesky factor L of M;
/// `scratch` has length n.
pub fn minv_jt(
    l: &DMatrix<f64>,
    j: &DMatrix<f64>,
    rows: usize,
    out: &mut DMatrix<f64>,
    scratch: &mut DVector<f64>,
) {
    let (n, m) = (j.ncols(), rows);
    debug_assert!(m <= j.nrows() && m <= out.ncols(), "rows");
    debug_assert_eq!(out.nrows(), n, "M⁻¹Jᵀ buffer");
    debug_assert_eq!(scratch.len(), n, "scratch");
    for r in 0..m {
        for c in 0..n {
            scratch[c] = j[(r, c)];
        }
        singular_kinematics::cholesky_solve_in_place(l, scratch);
        for c in 0..n {
            out[(c, r)] = scratch[c];
        }
    }
}

/// `(J m×n, X n×m) => out = J X` (leading m×m block).
pub fn mul_j_x(j: &DMatrix<f64>, x: &DMatrix<f64>, rows: usize, out: &mut Matrix6<f64>) {
    let (m, n) = (rows, j.ncols());
    debug_assert!(m <= j.nrows() && m <= x.ncols() && m <= MAX_TASK, "rows");
    debug_assert_eq!(x.nrows(), n, "X");
    for r in 0..m {
        for c in 0..m {
            let mut s = 0.0;
            for k in 0..n {
                s += j[(r, k)] * x[(k, c)];
            }
            out[(r, c)] = s;
        }
    }
}

/// `out = Jᵀ y` (n), first `rows` rows of J.
pub fn jt_y(j: &DMatrix<f64>, rows: usize, y: &Vector6<f64>, out: &mut DVector<f64>) {
    let (m, n) = (rows, j.ncols());
    debug_assert!(m <= j.nrows() && m <= MAX_TASK, "rows");
    debug_assert_eq!(out.len(), n, "Jᵀy buffer");
    for c in 0..n {
        let mut s = 0.0;
        for r in 0..m {
            s += j[(r, c)] * y[r];
        }
        out[c] = s;
    }
}

/// `(SVD, gain, x) => q̇ = Σ_i g(i, σ_i) v_i (u_iᵀ x)` over the singular triplets of an SVD (k = min(m, n)),
/// with `x` of length m. Writes `out` (n).
pub fn svd_apply(
    svd: &singular_analysis::Svd,
    gain: impl Fn(usize, f64) -> f64,
    x: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let (m, n) = (svd.u.nrows(), svd.v.nrows());
    debug_assert_eq!(x.len(), m, "x has one entry per task row");
    debug_assert_eq!(out.len(), n, "out has one entry per joint");
    let k = svd.sigma.len().min(svd.u.ncols()).min(svd.v.ncols());
    out.fill(0.0);
    for i in 0..k {
        let mut c = 0.0;
        for r in 0..m {
            c += svd.u[(r, i)] * x[r];
        }
        let g = gain(i, svd.sigma[i]);
        if g == 0.0 || c == 0.0 {
            continue;
        }
        let w = g * c;
        for r in 0..n {
            out[r] += svd.v[(r, i)] * w;
        }
    }
}

/// `(J 6×6 column-major, ẋ, λ²) => q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ ẋ` on stack arrays (hand-rolled
/// Cholesky; the hot path of the constant-damping DLS). Returns false (q̇ untouched) when
/// `J Jᵀ + λ² I` is not positive definite.
pub fn damped_solve6(j: &[f64; 36], x: &[f64; 6], lambda_sq: f64, out: &mut [f64; 6]) -> bool {
    // A = J Jᵀ + λ² I, lower triangle (J column-major: J[r, k] = j[6k + r])
    let mut a = [[0.0f64; 6]; 6];
    for k in 0..6 {
        let col = &j[6 * k..6 * k + 6];
        for r in 0..6 {
            let jr = col[r];
            for c in 0..=r {
                a[r][c] += jr * col[c];
            }
        }
    }
    for (r, row) in a.iter_mut().enumerate() {
        row[r] += lambda_sq;
    }
    // Cholesky A = L Lᵀ in place
    for c in 0..6 {
        let mut d = a[c][c];
        for k in 0..c {
            d -= a[c][k] * a[c][k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[c][c] = d;
        let inv = 1.0 / d;
        for r in (c + 1)..6 {
            let mut s = a[r][c];
            for k in 0..c {
                s -= a[r][k] * a[c][k];
            }
            a[r][c] = s * inv;
        }
    }
    // L y = x, Lᵀ z = y
    let mut y = *x;
    for r in 0..6 {
        let mut s = y[r];
        for k in 0..r {
            s -= a[r][k] * y[k];
        }
        y[r] = s / a[r][r];
    }
    for r in (0..6).rev() {
        let mut s = y[r];
        for k in (r + 1)..6 {
            s -= a[k][r] * y[k];
        }
        y[r] = s / a[r][r];
    }
    // q̇ = Jᵀ z
    for (k, o) in out.iter_mut().enumerate() {
        let col = &j[6 * k..6 * k + 6];
        let mut s = 0.0;
        for r in 0..6 {
            s += col[r] * y[r];
        }
        *o = s;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_eigen_matches_reconstruction() {
        let b = Matrix6::from_fn(|i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 1.7 + if i == j { 0.3 } else { 0.0 }
        });
        let a = b * b.transpose();
        let mut vals = Vector6::zeros();
        let mut vecs = Matrix6::zeros();
        sym_eigen(&a, 6, &mut vals, &mut vecs);
        let rec = vecs * Matrix6::from_diagonal(&vals) * vecs.transpose();
        assert!((rec - a).norm() < 1e-12 * a.norm());
        for i in 1..6 {
            assert!(vals[i - 1] >= vals[i]);
        }
        // k < 6 block
        let mut v4 = Vector6::zeros();
        sym_eigen(&a, 4, &mut v4, &mut vecs);
        let blk = a.fixed_view::<4, 4>(0, 0).into_owned();
        let q = vecs.fixed_view::<4, 4>(0, 0).into_owned();
        let rec = q
            * nalgebra::Matrix4::from_diagonal(&v4.fixed_rows::<4>(0).into_owned())
            * q.transpose();
        assert!((rec - blk).norm() < 1e-12 * blk.norm());
    }

    #[test]
    fn cholesky_solves() {
        let b = Matrix6::from_fn(|i, j| {
            ((i * 5 + j * 2) % 7) as f64 * 0.3 + if i == j { 2.0 } else { 0.0 }
        });
        let a = b * b.transpose();
        let mut l = a;
        assert!(cholesky(&mut l, 6));
        let x = Vector6::new(1.0, -2.0, 0.5, 3.0, 0.1, -0.7);
        let mut y = a * x;
        cholesky_solve(&l, 6, &mut y);
        assert!((y - x).norm() < 1e-10);
    }
}
