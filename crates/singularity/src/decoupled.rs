//! Mamunuzzaman and Mareczek's (2023) decoupled single-integrator representation at a singular configuration
//! (theory §11).
//!
//! With the SVD J = U Σ Vᵀ of rank r (n − r vanishing singular values in the seed's notation,
//! here `rank` nonvanishing), S = diag(σ_1 … σ_rank, 1 … 1) and the virtual control
//! `q̇ = V S⁻¹ ζ`, the new states `ż_i = u_iᵀ ẋ` (i < rank) obey `ż_i = ζ_i` (decoupled single
//! integrators) and the remaining `ż_i = v_iᵀ q̇ = ζ_i` drive the null motion.
//!
//! Proposition 3.2 builds the same decoupling without an SVD: an orthonormal
//! W* = [w_1 … w_r, n_1 … n_{m−r}] (range, then left null space) and K* with
//! `W*ᵀ J K* = diag(1 … 1, 0 … 0)`; see [`decoupling`]. The printed K* of the seed's planar 3R
//! example has a sign error (k22 = −c3/b, not +c3/b); the construction here gives the
//! corrected matrix.

use nalgebra::{DMatrix, DVector};

use crate::Svd;

/// `(V, σ, ζ) => q̇ = V S⁻¹ ζ`, S = diag(σ_1 … σ_rank, 1 … 1) (Mamunuzzaman and Mareczek (2023) eq. 12): the joint
/// velocity of the virtual control ζ (n entries) into `qd` (n). Singular values at or below
/// zero are also replaced by 1. No allocation, no panic: entries of `zeta` beyond n are
/// ignored, missing ones read as 0, and `qd` is filled as far as it goes.
pub fn decoupled_velocity(svd: &Svd, rank: usize, zeta: &DVector<f64>, qd: &mut DVector<f64>) {
    qd.fill(0.0);
    for (i, vi) in svd.v.column_iter().enumerate() {
        let z = zeta.get(i).copied().unwrap_or(0.0);
        if z == 0.0 {
            continue;
        }
        let s = match svd.sigma.get(i) {
            Some(&s) if i < rank && s > 0.0 => s,
            _ => 1.0,
        };
        let f = z / s;
        for (o, v) in qd.iter_mut().zip(vi.iter()) {
            *o += v * f;
        }
    }
}

/// `(U, V, ẋ, q̇) => ż`: the decoupled states' rates, `ż_i = u_iᵀ ẋ` for i < rank (task rate
/// `task_rate`, m entries) and `ż_i = v_iᵀ q̇` for i ≥ rank (joint rate `qd`), into `z_rate`
/// (n entries). With `qd` from [`decoupled_velocity`] and ẋ = J q̇ this returns ζ. No
/// allocation, no panic.
pub fn decoupled_rates(
    svd: &Svd,
    rank: usize,
    task_rate: &DVector<f64>,
    qd: &DVector<f64>,
    z_rate: &mut DVector<f64>,
) {
    z_rate.fill(0.0);
    for (i, z) in z_rate.iter_mut().enumerate() {
        *z = if i < rank && i < svd.u.ncols() {
            svd.u
                .column(i)
                .iter()
                .zip(task_rate.iter())
                .map(|(a, b)| a * b)
                .sum()
        } else if i < svd.v.ncols() {
            svd.v
                .column(i)
                .iter()
                .zip(qd.iter())
                .map(|(a, b)| a * b)
                .sum()
        } else {
            0.0
        };
    }
}

/// The SVD-free decoupling of Proposition 3.2 (Mamunuzzaman and Mareczek (2023)).
#[derive(Debug, Clone, PartialEq)]
pub struct Decoupling {
    /// W* (m×m, orthonormal): columns 0..rank span R(J), the rest span N(Jᵀ).
    pub w: DMatrix<f64>,
    /// K* (n×n): columns 0..rank are the rows `basis_columns` of (W₁ᵀ J_B)⁻¹ (zero elsewhere);
    /// columns rank.. span N(J), one per free joint f, with entry 1 at f.
    pub k: DMatrix<f64>,
    /// Numerical rank r of J.
    pub rank: usize,
    /// The joints whose columns of J form the independent set B (the seed's first n − r joints
    /// when those are independent), in order.
    pub basis_columns: Vec<usize>,
}

/// `(J) => (W*, K*)` without an SVD (Proposition 3.2): Gram–Schmidt over the columns of J in
/// joint order picks the independent set B and the range basis W₁ (a column counts as
/// independent when its residual exceeds `tolerance`·max(1, max column norm)); W₁ is completed
/// to W* by the left null space; K* from [`k_star`]. Then `W*ᵀ J K* = diag(1 … 1, 0 … 0)`.
/// Allocates (analysis-time).
pub fn decoupling(j: &DMatrix<f64>, tolerance: f64) -> Decoupling {
    let (m, n) = j.shape();
    let scale = j.column_iter().map(|c| c.norm()).fold(1.0f64, f64::max);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut basis_columns = Vec::new();
    for c in 0..n {
        if basis.len() == m {
            break;
        }
        let mut r: DVector<f64> = j.column(c).into_owned();
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&r);
                r -= b * d;
            }
        }
        let nr = r.norm();
        if nr > tolerance * scale {
            basis.push(r / nr);
            basis_columns.push(c);
        }
    }
    let rank = basis.len();
    // complete with the left null space (unit vectors least covered so far)
    while basis.len() < m {
        let mut best = (0, f64::INFINITY);
        for t in 0..m {
            let cover: f64 = basis.iter().map(|b| b[t] * b[t]).sum();
            if cover < best.1 - 1e-12 {
                best = (t, cover);
            }
        }
        let mut r = DVector::zeros(m);
        r[best.0] = 1.0;
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&r);
                r -= b * d;
            }
        }
        let nr = r.norm();
        basis.push(if nr > 0.0 { r / nr } else { r });
    }
    let w = DMatrix::from_columns(&basis);
    let k = k_star(j, &w, &basis_columns).unwrap_or_else(|| DMatrix::zeros(n, n));
    Decoupling {
        w,
        k,
        rank,
        basis_columns,
    }
}

/// `(J, W*, B) => K*` for a given orthonormal W* whose first |B| columns span R(J) and the
/// independent joint set B (Proposition 3.2 with the seed's E generalised to any B): columns
/// 0..|B| are (W₁ᵀ J_B)⁻¹ placed in the rows B; each free joint f ∉ B gives the null column
/// `e_f − Σ_{b∈B} e_b ((W₁ᵀ J_B)⁻¹ W₁ᵀ J_f)_b`. `None` when W₁ᵀ J_B is singular or shapes
/// disagree. Allocates.
pub fn k_star(j: &DMatrix<f64>, w: &DMatrix<f64>, basis_columns: &[usize]) -> Option<DMatrix<f64>> {
    let (m, n) = j.shape();
    let r = basis_columns.len();
    if w.shape() != (m, m) || r > m || basis_columns.iter().any(|&c| c >= n) {
        return None;
    }
    let w1 = w.columns(0, r);
    let jb = DMatrix::from_fn(m, r, |row, c| j[(row, basis_columns[c])]);
    let mb = w1.transpose() * jb;
    let inv = mb.try_inverse()?;
    let mut k = DMatrix::zeros(n, n);
    for c in 0..r {
        for (i, &b) in basis_columns.iter().enumerate() {
            k[(b, c)] = inv[(i, c)];
        }
    }
    let free: Vec<usize> = (0..n).filter(|c| !basis_columns.contains(c)).collect();
    for (idx, &f) in free.iter().enumerate() {
        let col = r + idx;
        if col >= n {
            break;
        }
        let x = &inv * (w1.transpose() * j.column(f));
        k[(f, col)] = 1.0;
        for (i, &b) in basis_columns.iter().enumerate() {
            k[(b, col)] = -x[i];
        }
    }
    Some(k)
}
