//! The rate of a mode's singular value along its own null direction (`fold_rate`): the
//! Type-1/Type-2 test of Mamunuzzaman and Mareczek's Lemma 4.2 in the scaled metric, used by
//! the controllers that decide between self-motion and escape.

use nalgebra::{DVector, Matrix6xX, Vector3};
use singular_kinematics::jacobian_directional;

/// Buffers of [`fold_rate`], sized for n joints.
#[derive(Debug, Clone)]
pub struct FoldRateWorkspace {
    /// ṽ_s of the last call.
    pub v_s: DVector<f64>,
    dj: Matrix6xX<f64>,
    rotational: Vec<bool>,
}

impl FoldRateWorkspace {
    /// For a model whose joints are revolute where `rotational[k]`.
    pub fn new(rotational: Vec<bool>) -> Self {
        let n = rotational.len();
        FoldRateWorkspace {
            v_s: DVector::zeros(n),
            dj: Matrix6xX::zeros(n),
            rotational,
        }
    }
}

/// `(J, axes, SVD of J̃, mode s) => c = ∂σ̃_s/∂s = ũ_sᵀ W dJ[ṽ_s] ṽ_s`: the rate of the mode's
/// singular value along its own null direction (Mamunuzzaman and Mareczek (2023), Lemma 4.2, in the scaled metric).
/// `c ≈ 0`: the null motion stays singular (Type-1, self-motion); `c ≠ 0`: it leaves the
/// singular set (Type-2), and the tip moves by `σ̃_s s + ½ c s²` along ũ_s. `rows` are the
/// task rows (6-vector indices) and `weights` their W entries.
pub fn fold_rate(
    jac: &Matrix6xX<f64>,
    axes: &[Vector3<f64>],
    svd: &singular_analysis::Svd,
    mode: usize,
    rows: &[usize],
    weight: impl Fn(usize) -> f64,
    ws: &mut FoldRateWorkspace,
) -> f64 {
    if mode >= svd.v.ncols() || mode >= svd.u.ncols() {
        return 0.0;
    }
    for (j, v) in ws.v_s.iter_mut().enumerate() {
        *v = svd.v[(j, mode)];
    }
    jacobian_directional(jac, axes, &ws.rotational, &ws.v_s, &mut ws.dj);
    let mut c = 0.0;
    for (i, &r) in rows.iter().enumerate().take(svd.u.nrows()) {
        let mut row = 0.0;
        for j in 0..ws.v_s.len() {
            row += ws.dj[(r, j)] * ws.v_s[j];
        }
        c += svd.u[(i, mode)] * row * weight(i);
    }
    c
}
