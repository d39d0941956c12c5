//! The singular-direction alignment potential of the type-II paper (IJARS 2019) (theory §6.3, \[REC\]) and its
//! analytic gradient.
//!
//! `(J̃ = ŨΣ̃Ṽᵀ, S, d̂) => V = ½ Σ_{s∈S} (ũ_sᵀ d̂)² = ½ ‖d̂ − U_c U_cᵀ d̂‖², ∇_q V`.
//!
//! V is 0 when the removed (singular) directions are orthogonal to the desired motion
//! direction d̂ (scaled metric, unit length); squaring removes the SVD sign ambiguity and the
//! projector form makes V independent of rotations inside the singular subspace. The gradient
//! uses first-order SVD perturbation with the closed-form `∂J/∂q_k`
//! ([`singular_kinematics::jacobian_partial`]):
//!
//! `∂V/∂q_k = Σ_{s∈S} Σ_{j∉S} c_sj (d̂ᵀũ_j)(ũ_sᵀd̂)`,
//! `c_sj = (σ̃_s ũ_jᵀ ∂J̃ ṽ_s + σ̃_j ũ_sᵀ ∂J̃ ṽ_j)/(σ̃_s² − σ̃_j²)`.
//!
//! The rotation of U_c itself (the U̇_cᵀ J term) is not needed here. Never allocates.

use nalgebra::{DVector, Matrix6xX, Vector6};
use singular_analysis::Svd;

use crate::task::TaskMap;
use singular_kinematics::jacobian_partial;

/// Buffers for [`alignment_potential`].
#[derive(Debug, Clone)]
pub struct PotentialWorkspace {
    partial: Matrix6xX<f64>,
    /// ∇_q V (n), valid after [`alignment_potential`].
    pub gradient: DVector<f64>,
}

impl PotentialWorkspace {
    /// For n joints.
    pub fn new(n: usize) -> Self {
        PotentialWorkspace {
            partial: Matrix6xX::zeros(n),
            gradient: DVector::zeros(n),
        }
    }
}

/// `(J, SVD of J̃, S, d̂) => (V = ½ Σ_{s∈S}(ũ_sᵀ d̂)², ∇V)`, ∇V into `ws.gradient`.
///
/// * `jac`, `axes`, `rotational`: world Jacobian, world joint axes, joint kinds (same state as
///   the SVD);
/// * `svd`: SVD of the scaled task Jacobian `J̃ = W J` (task rows of `map`, length `length`);
/// * `singular[i]`: task mode i (column i of Ũ) belongs to S;
/// * `d_hat`: desired motion direction in the scaled task space (length m, unit).
#[allow(clippy::too_many_arguments)]
pub fn alignment_potential(
    jac: &Matrix6xX<f64>,
    axes: &[nalgebra::Vector3<f64>],
    rotational: &[bool],
    map: &TaskMap,
    length: f64,
    svd: &Svd,
    singular: &[bool; 6],
    d_hat: &Vector6<f64>,
    ws: &mut PotentialWorkspace,
) -> f64 {
    let m = map.dim();
    let n = jac.ncols();
    debug_assert_eq!(svd.u.nrows(), m, "U has one row per task row");
    debug_assert_eq!(svd.v.nrows(), n, "V has one row per joint");
    debug_assert_eq!(ws.gradient.len(), n, "gradient buffer");
    let kmin = svd.sigma.len().min(m);
    ws.gradient.fill(0.0);
    // projections p_i = ũ_iᵀ d̂
    let mut p = [0.0f64; 6];
    let mut v = 0.0;
    for i in 0..m {
        let mut acc = 0.0;
        for r in 0..m {
            acc += svd.u[(r, i)] * d_hat[r];
        }
        p[i] = acc;
        if singular[i] {
            v += 0.5 * acc * acc;
        }
    }
    let sigma = |i: usize| if i < kmin { svd.sigma[i] } else { 0.0 };
    for k in 0..n {
        jacobian_partial(jac, axes, rotational, k, &mut ws.partial);
        // dJ̃ ṽ_c for every column c of Ṽ that we need (c < kmin), rows scaled by W
        let mut djv = [[0.0f64; 6]; 6];
        for c in 0..kmin {
            for (i, &r) in map.rows().iter().enumerate().take(m) {
                let w = map.weight(i, length);
                let mut acc = 0.0;
                for col in 0..n {
                    acc += ws.partial[(r, col)] * svd.v[(col, c)];
                }
                djv[c][i] = acc * w;
            }
        }
        let dot_u = |row: usize, c: usize| {
            let mut acc = 0.0;
            for i in 0..m {
                acc += svd.u[(i, row)] * djv[c][i];
            }
            acc
        };
        let mut g = 0.0;
        for s in 0..m {
            if !singular[s] || p[s] == 0.0 {
                continue;
            }
            for j in 0..m {
                if singular[j] || p[j] == 0.0 {
                    continue;
                }
                let (ss, sj) = (sigma(s), sigma(j));
                let den = ss * ss - sj * sj;
                if den.abs() < 1e-12 {
                    continue;
                }
                let a_js = if s < kmin { dot_u(j, s) } else { 0.0 };
                let a_sj = if j < kmin { dot_u(s, j) } else { 0.0 };
                let c = (ss * a_js + sj * a_sj) / den;
                g += c * p[j] * p[s];
            }
        }
        ws.gradient[k] = g;
    }
    v
}

/// Symmetry breaking at an alignment maximum: the extra descent term along the null joint
/// direction ṽ_s, `κ V sign(∇V·ṽ_s) ṽ_s` (sign +1 when ∇V·ṽ_s = 0).
///
/// V is even in the rotation of the singular direction, so at exact alignment (the arm arrives
/// on the q1 = q3 = 0 branch of the 3-1-2 arm, V = ½(u_s·ŷ)² = 0.4455 raw) its gradient is zero
/// and the null motion would only start from noise. Adding this term (which vanishes with V)
/// picks a rotation sense deterministically and follows the gradient's sense as soon as it has
/// one. Returns the coefficient to add along `v_null`.
pub fn symmetry_breaking(
    gradient: &DVector<f64>,
    v_null: nalgebra::DVectorView<'_, f64>,
    potential: f64,
    kappa: f64,
) -> f64 {
    let mut g = 0.0;
    for (a, b) in gradient.iter().zip(v_null.iter()) {
        g += a * b;
    }
    let s = if g < 0.0 { -1.0 } else { 1.0 };
    kappa * potential * s
}
