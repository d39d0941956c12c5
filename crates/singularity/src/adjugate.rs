//! Adjugate and determinant: `(U, σ, V) => adj(J)` (theory §10) and LU determinants.

use nalgebra::DMatrix;

use crate::Svd;

/// `(U, σ, V) => adj(J)`: adjugate of a square matrix from its SVD,
/// `adj(J) = det(U)·det(V) · V diag(∏_{j≠i} σ_j) Uᵀ` (theory §10), into `out` (n×n,
/// preallocated). Finite at singularities (rank n−1 gives the rank-1 `±(∏_{j<n} σ_j) v_n u_nᵀ`).
///
/// det(U) and det(V) (±1) are computed by an in-place LU of each factor, using `out` as scratch,
/// so any SVD works (also one not made by [`crate::svd_into`]). No allocation, no panic: a
/// non-square SVD or an `out` of the wrong shape gives `out` filled with zeros.
pub fn adjugate_from_svd(svd: &Svd, out: &mut DMatrix<f64>) {
    let n = svd.u.nrows();
    out.fill(0.0);
    if svd.u.shape() != (n, n) || svd.v.shape() != (n, n) || svd.sigma.len() != n {
        return;
    }
    if out.shape() != (n, n) {
        return;
    }
    if n == 0 {
        return;
    }
    out.copy_from(&svd.u);
    let det_u = determinant_in_place(out);
    out.copy_from(&svd.v);
    let det_v = determinant_in_place(out);
    let sign = if det_u * det_v < 0.0 { -1.0 } else { 1.0 };
    out.fill(0.0);
    let sigma = svd.sigma.as_slice();
    for i in 0..n {
        // ∏_{j≠i} σ_j without division (exact zeros stay exact)
        let p: f64 = sigma
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, s)| *s)
            .product();
        let w = sign * p;
        if w == 0.0 {
            continue;
        }
        let vi = svd.v.column(i);
        let ui = svd.u.column(i);
        for (c, uc) in ui.iter().enumerate() {
            let f = w * uc;
            let mut col = out.column_mut(c);
            for (o, vr) in col.iter_mut().zip(vi.iter()) {
                *o += vr * f;
            }
        }
    }
}

/// `(A) => det A` by LU with partial pivoting, destroying `a` (square; 0 for non-square).
/// No allocation, no panic.
pub fn determinant_in_place(a: &mut DMatrix<f64>) -> f64 {
    let n = a.nrows();
    if a.ncols() != n {
        return 0.0;
    }
    if n == 6 {
        if let Ok(m) = <&mut [f64; 36]>::try_from(a.as_mut_slice()) {
            return determinant6(m);
        }
    }
    let mut det = 1.0;
    for k in 0..n {
        // pivot
        let mut p = k;
        let mut best = 0.0;
        for r in k..n {
            let x = a.get((r, k)).copied().unwrap_or(0.0).abs();
            if x > best {
                best = x;
                p = r;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return if best == 0.0 { 0.0 } else { f64::NAN };
        }
        if p != k {
            a.swap_rows(p, k);
            det = -det;
        }
        let piv = a.get((k, k)).copied().unwrap_or(0.0);
        det *= piv;
        for r in (k + 1)..n {
            let l = a.get((r, k)).copied().unwrap_or(0.0) / piv;
            if l == 0.0 {
                continue;
            }
            for c in (k + 1)..n {
                let f = a.get((k, c)).copied().unwrap_or(0.0);
                if let Some(x) = a.get_mut((r, c)) {
                    *x -= l * f;
                }
            }
        }
    }
    det
}

/// Fixed-size LU with partial pivoting of a column-major 6×6 (same operations as the general
/// path, constant bounds).
fn determinant6(m: &mut [f64; 36]) -> f64 {
    let mut c = [[0.0f64; 6]; 6];
    // rows of the matrix as arrays
    for (j, col) in m.chunks_exact(6).enumerate() {
        for (i, x) in col.iter().enumerate() {
            if let Some(r) = c.get_mut(i) {
                if let Some(e) = r.get_mut(j) {
                    *e = *x;
                }
            }
        }
    }
    let mut det = 1.0;
    for k in 0..6 {
        let mut p = k;
        let mut best = 0.0;
        for (r, row) in c.iter().enumerate().skip(k) {
            let x = row[k].abs();
            if x > best {
                best = x;
                p = r;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return if best == 0.0 { 0.0 } else { f64::NAN };
        }
        if p != k {
            c.swap(p, k);
            det = -det;
        }
        let pivot_row = c[k];
        let piv = pivot_row[k];
        det *= piv;
        for row in c.iter_mut().skip(k + 1) {
            let l = row[k] / piv;
            if l == 0.0 {
                continue;
            }
            for (x, y) in row.iter_mut().zip(pivot_row.iter()).skip(k + 1) {
                *x -= l * y;
            }
        }
    }
    det
}

/// Reference adjugate by cofactors, `adj(A)_{ij} = (−1)^{i+j} det(A without row j, column i)`.
/// Allocates; for tests and offline checks (use [`adjugate_from_svd`] in a control step).
pub fn adjugate_cofactor(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut adj = DMatrix::zeros(n, a.ncols());
    if a.ncols() != n {
        return adj;
    }
    if n == 1 {
        adj.fill(1.0);
        return adj;
    }
    for i in 0..n {
        for j in 0..n {
            let mut minor = a.clone().remove_row(j).remove_column(i);
            let d = determinant_in_place(&mut minor);
            let s = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            if let Some(x) = adj.get_mut((i, j)) {
                *x = s * d;
            }
        }
    }
    adj
}
