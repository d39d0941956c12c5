//! The SC core over plain matrices: `(SVD of J̃, ẋ̃_r, metric, factors) => q̇`, its inputs
//! and what it reports.

use super::*;

/// Inputs of the SC core (all in the scaled metric of the analysis, `J̃ = W J`).
pub struct ScInput<'a> {
    /// SVD of the square scaled task Jacobian J̃.
    pub svd: &'a Svd,
    /// Scaled reference `ẋ̃_r = W ẋ_r`.
    pub xdot_scaled: &'a DVector<f64>,
    /// Diagonal of `D = T_u W⁻¹` (so `ẋ̂ = D ẋ̃`, `Ĵ = D J̃`), one per task row.
    pub hat_from_scaled: &'a [f64],
    /// Closed-form split `det J̃ = φ ψ` (φ the vanishing factor), when known.
    pub factors: Option<(f64, f64)>,
    /// q̇_max of the b rule (rad/s).
    pub qd_max: f64,
    /// Signed det J̃ when known (e.g. det(W)·`report.det`); fixes the adjugate sign
    /// det(Ũ)det(Ṽ) without an LU when it is clearly nonzero.
    pub det_scaled: Option<f64>,
}

/// What the SC core did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScOutput {
    /// Branch used.
    pub branch: ScBranch,
    /// The scalar a·b (or a_c·b).
    pub speed_scale: f64,
    /// Signed vanishing factor φ (cancelled branch), else det J̃.
    pub phi: f64,
    /// det Ĵ.
    pub det_hat: f64,
    /// Achieved fraction of the commanded speed (1 = exact, 0 = end effector stopped).
    pub speed_ratio: f64,
    /// Fraction of the scaled command along the vanishing singular directions.
    pub singular_fraction: f64,
    /// The b rule was capped by q̇_max.
    pub capped: bool,
    /// Natural form with `a·sign(det Ĵ) < 0`: the end effector moves against the command
    /// (it retraces its way after crossing the singular set with `a` held).
    pub reflecting: bool,
}

fn sign_or(x: f64, fallback: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        fallback
    }
}

/// det of an orthogonal k×k (k ≤ 6) matrix stored in a DMatrix (±1), by LU on a stack copy.
fn orthogonal_det(m: &nalgebra::DMatrix<f64>) -> f64 {
    let k = m.nrows().min(m.ncols()).min(6);
    let mut a = Matrix6::identity();
    for i in 0..k {
        for j in 0..k {
            a[(i, j)] = m[(i, j)];
        }
    }
    sign_or(a.determinant(), 1.0)
}

/// The SC core: `(SVD of J̃, ẋ̃_r, metric, factors) => q̇`. Writes `qd` (n). Never allocates.
pub fn solve(
    input: &ScInput<'_>,
    params: &ScAdjointParams,
    state: &mut ScState,
    qd: &mut DVector<f64>,
) -> ScOutput {
    let svd = input.svd;
    // square task (checked at build): σ, q̇ and ẋ̃ all have n entries
    let n = svd.sigma.len();
    debug_assert_eq!(qd.len(), n, "q̇ buffer");
    debug_assert_eq!(input.xdot_scaled.len(), n, "ẋ̃");
    debug_assert!(input.hat_from_scaled.len() >= n, "D");
    let mut out = ScOutput::default();
    qd.fill(0.0);
    let x = input.xdot_scaled;
    let xnorm = x.rows(0, n).norm();
    // metric: ẋ̂ = D ẋ̃, v_r = ‖ẋ̂‖
    let mut vr2 = 0.0;
    let mut det_d = 1.0;
    for i in 0..n {
        let d = input.hat_from_scaled[i];
        vr2 += (d * x[i]) * (d * x[i]);
        det_d *= d;
    }
    let vr = vr2.sqrt();
    // determinant and adjugate weights from the SVD
    let mut prod = 1.0;
    for i in 0..n {
        prod *= svd.sigma[i];
    }
    let s = match input.det_scaled {
        Some(d) if d.is_finite() && prod > 0.0 && (d.abs() - prod).abs() <= 1e-6 * prod => {
            sign_or(d, 1.0)
        }
        _ => orthogonal_det(&svd.u) * orthogonal_det(&svd.v),
    };
    let det = s * prod;
    let det_hat = det_d * det;
    out.det_hat = det_hat;
    let smin = if n > 0 { svd.sigma[n - 1] } else { 0.0 };
    // vicinity with hysteresis; the sign is refreshed outside
    if state.in_vicinity {
        if smin > params.vicinity * params.hysteresis {
            state.in_vicinity = false;
        }
    } else if smin < params.vicinity {
        state.in_vicinity = true;
        state.resumed = false;
        state.self_motion_path = 0.0;
        state.a = sign_or(det, sign_or(state.a, 1.0));
        state.branch = ScBranch::Regular;
    }
    if !state.in_vicinity {
        state.a = sign_or(det, sign_or(state.a, 1.0));
        state.resumed = false;
    }
    // a command at round-off level (the arm on a goal at rest) has no direction: on the
    // singular set the b rule would turn it into self-motion at the joint-speed bound
    if !(vr > params.command_floor.max(1e-300)) || !(xnorm > 1e-300) || n == 0 {
        out.branch = if state.in_vicinity {
            ScBranch::Natural
        } else {
            ScBranch::Regular
        };
        out.speed_ratio = 1.0;
        out.phi = det;
        return out;
    }
    // command components along the singular vectors, vanishing set V
    let mut c = [0.0f64; 6];
    for i in 0..n {
        let mut acc = 0.0;
        for r in 0..n {
            acc += svd.u[(r, i)] * x[r];
        }
        c[i] = acc;
    }
    let vanish_level = params.vicinity * params.hysteresis;
    let mut in_v = [false; 6];
    let mut sing2 = 0.0;
    for i in 0..n {
        in_v[i] = svd.sigma[i] < vanish_level || i == n - 1;
        if in_v[i] {
            sing2 += c[i] * c[i];
        }
    }
    out.singular_fraction = sing2.sqrt() / xnorm;
    let branch = if !state.in_vicinity {
        ScBranch::Regular
    } else if params.cancel && (state.resumed || out.singular_fraction <= params.range_tolerance) {
        ScBranch::Cancelled
    } else {
        ScBranch::Natural
    };
    // φ, ψ of det J̃ = φ ψ
    let (phi, psi) = match input.factors {
        Some((p, q)) if (p * q - det).abs() <= 1e-6 * (1.0 + det.abs()) + 1e-12 => (p, q),
        _ => {
            let mut pv = 1.0;
            let mut po = 1.0;
            for i in 0..n {
                if in_v[i] {
                    pv *= svd.sigma[i];
                } else {
                    po *= svd.sigma[i];
                }
            }
            (sign_or(det, 1.0) * pv, po)
        }
    };
    // sign continuity between the two forms inside the vicinity: the natural form moves along
    // a·sign(det)·J̃⁻¹ẋ̃, the cancelled one along a_cancel·J̃⁻¹ẋ̃
    match (state.branch, branch) {
        (ScBranch::Cancelled, ScBranch::Cancelled) => {}
        // exactly on the singular set det J̃ is round-off and its sign says nothing: the natural
        // form was a self-motion (the tip at rest), so the cancelled form starts forward
        (_, ScBranch::Cancelled) if smin <= params.singular_floor => state.a_cancel = 1.0,
        (_, ScBranch::Cancelled) => {
            state.a_cancel = state.a * sign_or(det, sign_or(state.a_cancel, 1.0))
        }
        (ScBranch::Cancelled, ScBranch::Natural) => state.a = state.a_cancel * sign_or(det, 1.0),
        _ => {}
    }
    state.branch = branch;
    out.branch = branch;
    let q_max = input.qd_max;
    match branch {
        ScBranch::Regular | ScBranch::Natural => {
            // adj(Ĵ) û = det(D) adj(J̃) ẋ̃ / v_r, adj(J̃) = s Ṽ diag(Π_{j≠i} σ̃_j) Ũᵀ
            for i in 0..n {
                let mut pi = 1.0;
                for j in 0..n {
                    if j != i {
                        pi *= svd.sigma[j];
                    }
                }
                let g = s * pi * c[i] * det_d / vr;
                for r in 0..n {
                    qd[r] += svd.v[(r, i)] * g;
                }
            }
            let adj_norm = qd.rows(0, n).norm();
            let b1 = if det_hat != 0.0 {
                vr / det_hat.abs()
            } else {
                f64::INFINITY
            };
            let b2 = if adj_norm > 0.0 {
                q_max / adj_norm
            } else {
                f64::INFINITY
            };
            let b = b1.min(b2);
            let b = if b.is_finite() { b } else { 0.0 };
            out.capped = b2 < b1;
            let a = state.a;
            for r in 0..n {
                qd[r] *= a * b;
            }
            out.speed_scale = a * b;
            out.speed_ratio = (b * det_hat.abs() / vr).min(1.0);
            out.phi = det;
            out.reflecting = a * det_hat < 0.0;
            // self-motion at the velocity bound along the null vector
            if params.null_self_motion
                && out.speed_ratio < params.self_motion_ratio
                && smin < 0.1 * params.vicinity
                && n > 0
                && c[n - 1] != 0.0
            {
                let sgn = sign_or(a * s * c[n - 1], 1.0);
                for r in 0..n {
                    qd[r] = sgn * q_max * svd.v[(r, n - 1)];
                }
                out.capped = true;
            }
        }
        ScBranch::Cancelled => {
            // ŵ = (det D / v_r) ψ J̃⁻¹ ẋ̃ (= adj(Ĵ) û / φ), modes below the floor dropped; its
            // sign is carried by a_cancel (q̇ = a_c b ŵ = a_cancel b |ŵ|-direction). With
            // `fade_residue`, what the in-range command has along a vanishing direction (in
            // closed loop: the error feedback's residue) is faded by (σ̃/σ̃_v)²: the exact inverse
            // amplifies it by 1/σ̃ into a self-motion that keeps the arm from ever reaching the
            // singular set, the tip stalling short of it while the path goes on
            let scale = det_d * psi.abs() / vr;
            for i in 0..n {
                let si = svd.sigma[i];
                if si <= params.singular_floor {
                    continue;
                }
                let fade = if params.fade_residue && in_v[i] {
                    (si / vanish_level).min(1.0).powi(2)
                } else {
                    1.0
                };
                let g = fade * scale * c[i] / si;
                for r in 0..n {
                    qd[r] += svd.v[(r, i)] * g;
                }
            }
            let w_norm = qd.rows(0, n).norm();
            let psi_hat = det_d * psi;
            let b1 = if psi_hat != 0.0 {
                vr / psi_hat.abs()
            } else {
                f64::INFINITY
            };
            let b2 = if w_norm > 0.0 {
                q_max / w_norm
            } else {
                f64::INFINITY
            };
            let b = b1.min(b2);
            let b = if b.is_finite() { b } else { 0.0 };
            out.capped = b2 < b1;
            let a = state.a_cancel;
            for r in 0..n {
                qd[r] *= a * b;
            }
            out.speed_scale = a * b;
            out.speed_ratio = (b * psi_hat.abs() / vr).min(1.0);
            out.phi = phi;
        }
    }
    out
}
