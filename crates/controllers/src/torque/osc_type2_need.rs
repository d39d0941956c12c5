//! The default `osc_type2` law (`variant = "need"`): type-II handling that acts only when the
//! demand cannot be met, for 3-1-2 arms.
//!
//! Every tick `(q, q̇, J, J̇q̇, M, b, g, SVD of J̃ = Σ σ̃_i ũ_i ṽ_iᵀ, x_d(t)) => τ`:
//!
//! ```text
//! boundary:  the desired wrist centre W_d = p_d + R_d c_W is kept inside the reachable shell:
//!            d = ‖W_d − S‖ is replaced by d' = d_k + w tanh((d − d_k)/w) above the knee
//!            d_k = d(ι) − w (d(ι): the shoulder–wrist distance whose elbow indicator is ι = ε_b),
//!            with ṗ_d and p̈_d mapped by the same function (continuous fold-back of the goal)
//! internal:  per singular direction, the smallest h_i that keeps the commanded motion along it
//!            within the joint limits:
//!              velocity  |ũ_iᵀ W ẋ_r| / h_i · |ṽ_ij| ≤ s q̇_max,j   (ẋ_r = ẋ_d' + (K_p/K_v) e)
//!              torque    |ũ_iᵀ W (F* − J̇q̇)| / h_i · |(M ṽ_i)_j| ≤ s_τ (τ_max,j − |b_j + g_j|)
//!            h_i = (σ̃_i⁴ + need_i⁴ + σ_floor⁴)^¼   (continuous blend: σ̃_i/h_i = 1 full,
//!                                                   → 0 collapsed)
//! torque:    J̃_h = Σ h_i ũ_i ṽ_iᵀ,  τ = J̃_hᵀ Λ̃_h W(F*' − J̇q̇) + b + g,  Λ̃_h = (J̃_h M⁻¹ J̃_hᵀ)⁻¹
//! ```
//!
//! Where the demand is feasible, h_i = σ̃_i and the law is plain OSC (no damping error at all),
//! unlike SVF, whose filter lowers the gain below σ̃ ≈ νσ0 whatever the demand. There is no
//! state machine and no symmetry-breaking push: the collapsed direction simply receives no
//! command, and the arm leaves it as the reference moves on. The task acceleration along ũ_i is
//! `(σ̃_i/h_i)` times the demanded one (the torque-level filter argument of the SVF baseline).
//!
//! References: O. Khatib, "A unified approach for motion and force control of robot
//! manipulators: the operational space formulation", 1987; A. Colomé and C. Torras,
//! "Closed-loop inverse kinematics for redundant robots: comparative assessment and two
//! enhancements", 2015 (the filtered-Jacobian OSC this generalises).

use nalgebra::{DMatrix, Vector3, Vector6};

use crate::controller::StepContext;
use crate::fold_rate::{fold_rate, FoldRateWorkspace};
use crate::solution::Status;
use crate::torque::osc::{solve, LambdaInverse, Prepared, TorqueCommon};

/// A collapsed direction is reported as a singularity (`internal_collapsed`,
/// `boundary_fold_back`) only while its σ̃ is below this multiple of the analysis's
/// near-singular threshold (0.035 by default: σ̃ ≤ 0.105); a direction cut with a larger σ̃ is
/// cut by the limits alone and reported `saturated`. [STAND-IN]
pub const COLLAPSE_SPAN: f64 = 3.0;

/// What the boundary projection of one tick did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ReachProjection {
    /// Shift of the reference position (m, world).
    pub dp: Vector3<f64>,
    /// Change of the reference velocity (m/s, world).
    pub dv: Vector3<f64>,
    /// Change of the reference acceleration (m/s², world).
    pub da: Vector3<f64>,
    /// ‖W_d − S‖ − d(ι) (m): > 0 when the desired wrist lies beyond the kept shell.
    pub excess: f64,
    /// The knee is active (the reference is being bent).
    pub active: bool,
}

/// The elbow-triangle distance ‖W − S‖ at elbow indicator ι = |sin θ| (θ small, arm nearly
/// straight): `√(l_u² + l_f² + 2 l_u l_f cos θ)`.
pub(crate) fn shell_distance(l_u: f64, l_f: f64, indicator: f64) -> f64 {
    let c = (1.0 - indicator.clamp(0.0, 1.0).powi(2)).sqrt();
    (l_u * l_u + l_f * l_f + 2.0 * l_u * l_f * c)
        .max(0.0)
        .sqrt()
}

/// `(S, W_d, Ẇ_d, Ẅ_d, d_max, knee w) => ReachProjection`: soft radial saturation of the
/// desired wrist distance, `d' = d_k + w tanh((d − d_k)/w)` above `d_k = d_max − w`.
pub(crate) fn project_reach(
    s: &Vector3<f64>,
    w_d: &Vector3<f64>,
    v_w: &Vector3<f64>,
    a_w: &Vector3<f64>,
    d_max: f64,
    knee: f64,
) -> ReachProjection {
    let r = w_d - s;
    let d = r.norm();
    let d_k = d_max - knee;
    let mut out = ReachProjection {
        excess: d - d_max,
        ..Default::default()
    };
    if !(d > d_k) || !(knee > 0.0) || d <= 0.0 {
        return out;
    }
    let rhat = r / d;
    let x = (d - d_k) / knee;
    let th = x.tanh();
    let sech2 = 1.0 - th * th;
    let d_new = d_k + knee * th;
    let vr = rhat.dot(v_w);
    let ar = rhat.dot(a_w);
    // d/dt d' = sech² ḋ, d²/dt² d' = sech² d̈ − 2 sech² tanh ḋ²/w
    let vr_new = sech2 * vr;
    let ar_new = sech2 * ar - 2.0 * sech2 * th * vr * vr / knee;
    out.dp = rhat * (d_new - d);
    out.dv = rhat * (vr_new - vr);
    out.da = rhat * (ar_new - ar);
    out.active = true;
    out
}

/// Buffers and state of the need-based law.
#[derive(Debug, Clone)]
pub(crate) struct NeedState {
    j_h: DMatrix<f64>,
    /// Per joint, this tick: the velocity share `s q̇_max,j` (0: no velocity limit) and the
    /// torque available `max(s (τ_max,j − |b_j + g_j|), 0.05 τ_max,j)` (NaN: no torque limit).
    qd_avail: Vec<f64>,
    tau_avail: Vec<f64>,
    fold: FoldRateWorkspace,
    /// The status hysteresis: a direction counts as collapsed below `σ̃/h < 0.5`, and stops
    /// counting above 0.6.
    collapsed: bool,
    /// The reference was bent by the boundary projection on the last tick.
    pub folding: bool,
}

impl NeedState {
    pub fn new(m: usize, n: usize, rotational: Vec<bool>) -> Self {
        NeedState {
            j_h: DMatrix::zeros(m, n),
            qd_avail: vec![0.0; n],
            tau_avail: vec![f64::NAN; n],
            fold: FoldRateWorkspace::new(rotational),
            collapsed: false,
            folding: false,
        }
    }

    pub fn reset(&mut self) {
        self.collapsed = false;
        self.folding = false;
    }
}

/// The parameters the need-based law reads (a view of `OscType2Params`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NeedParams {
    pub k_p: Vector6<f64>,
    pub k_v: Vector6<f64>,
    pub indicator: f64,
    pub knee: f64,
    pub sigma_floor: f64,
    pub limit_share: f64,
    pub torque_share: f64,
    pub escape: bool,
    pub escape_rate: f64,
    pub escape_step: f64,
    pub joints: [usize; 3],
}

/// The boundary stage's output: the task acceleration, pose error and reference velocity
/// with the reference bent inside the reachable shell.
struct FoldedReference {
    fstar: Vector6<f64>,
    pose_err: Vector6<f64>,
    vel_ref: Vector6<f64>,
}

/// The internal stage's output: the gain `h_i` of each singular direction.
struct DirectionGains {
    h: [f64; 6],
    /// Directions the SVD has: min(m, n).
    k: usize,
    /// The smallest σ̃_i/h_i (1: nothing cut).
    min_ratio: f64,
    /// σ̃ of the direction with the smallest σ̃_i/h_i.
    sigma_limiting: f64,
}

/// One tick of the need-based law into `common.sol` (status and diagnostics set; the caller
/// runs `common.finish`), as named stages: [`fold_reference`] → [`joint_allowance`] →
/// [`direction_gains`] → [`escape_push`] → [`blended_jacobian`] → OSC solve →
/// [`report_status`].
pub(crate) fn need_step(
    common: &mut TorqueCommon,
    st: &mut NeedState,
    p: &NeedParams,
    ctx: &StepContext<'_>,
    prep: &Prepared,
) {
    let folded = fold_reference(st, p, ctx, prep);
    let length = prep.length;
    let a = common.scaled_task(&(folded.fstar - prep.jdqd), length);
    let mut xr = folded.vel_ref;
    for i in 0..6 {
        if p.k_v[i] > 0.0 {
            xr[i] += p.k_p[i] / p.k_v[i] * folded.pose_err[i];
        }
    }
    let xr = common.scaled_task(&xr, length);
    joint_allowance(common, st, p.limit_share, p.torque_share);
    let gains = direction_gains(common, st, p, ctx, &xr, &a);
    let mut a = a;
    escape_push(common, st, p, ctx, &gains, &folded.pose_err, length, &mut a);
    blended_jacobian(st, ctx, &gains);
    let m = common.map.dim();
    let info = solve(
        &st.j_h,
        m,
        &common.dynamics.chol,
        &common.bias,
        &a,
        // J̃_h has rank < m when the arm has fewer joints than task rows
        if gains.k == m {
            LambdaInverse::Cholesky
        } else {
            LambdaInverse::Pseudo { rel_tol: 1e-10 }
        },
        None,
        &mut common.ws,
        &mut common.sol.command,
    );
    report_status(common, st, p, ctx, &gains);
    common.sol.diagnostics.task_rank = info.rank;
}

/// Boundary: `(shoulder, elbow, wrist positions, x_d(t), ẋ_d, ẍ_d, F*) => F*', e', ẋ_d'` with
/// the desired wrist centre kept inside the reachable shell (sets `st.folding`).
fn fold_reference(
    st: &mut NeedState,
    p: &NeedParams,
    ctx: &StepContext<'_>,
    prep: &Prepared,
) -> FoldedReference {
    let kin = ctx.kin;
    let body = |i: usize| kin.body_pos.get(i).copied().unwrap_or_else(Vector3::zeros);
    let (s, e, w) = (body(p.joints[0]), body(p.joints[1]), body(p.joints[2]));
    let (l_u, l_f) = ((e - s).norm(), (w - e).norm());
    let r = &prep.reference;
    let tip = kin.world_from_tip;
    let c_w_tip = tip.rotation.to_rotation_matrix().transpose() * (w - tip.translation.vector);
    let arm = r.rotation * c_w_tip;
    let w_d = r.position + arm;
    let om = r.angular_velocity;
    let v_w = r.velocity + om.cross(&arm);
    let a_w = r.acceleration + r.angular_acceleration.cross(&arm) + om.cross(&om.cross(&arm));
    let proj = if l_u > 0.0 && l_f > 0.0 {
        project_reach(
            &s,
            &w_d,
            &v_w,
            &a_w,
            shell_distance(l_u, l_f, p.indicator),
            p.knee,
        )
    } else {
        ReachProjection::default()
    };
    let mut out = FoldedReference {
        fstar: prep.fstar,
        pose_err: prep.error.pose,
        vel_ref: r.twist(),
    };
    for i in 0..3 {
        out.fstar[i] += p.k_p[i] * proj.dp[i] + p.k_v[i] * proj.dv[i] + proj.da[i];
        out.pose_err[i] += proj.dp[i];
        out.vel_ref[i] += proj.dv[i];
    }
    st.folding = proj.active && proj.excess > -0.5 * p.knee;
    out
}

/// `(q̇_max, τ_max, b + g, shares s, s_τ) => per joint: s q̇_max,j (0: none) and
/// max(s_τ (τ_max,j − |b_j + g_j|), 0.05 τ_max,j) (NaN: none)`, once per tick.
fn joint_allowance(common: &TorqueCommon, st: &mut NeedState, share: f64, torque_share: f64) {
    let n = common.j_scaled.ncols();
    debug_assert!(st.qd_avail.len() == n && st.tau_avail.len() == n);
    for j in 0..n {
        let qd_max = share * common.limits.velocity[j];
        st.qd_avail[j] = if qd_max.is_finite() && qd_max > 0.0 {
            qd_max
        } else {
            0.0
        };
        let effort = common.limits.effort[j];
        st.tau_avail[j] = if effort.is_finite() {
            (torque_share * (effort - common.bias[j].abs())).max(0.05 * effort)
        } else {
            f64::NAN
        };
    }
}

/// Internal: `(SVD of J̃, W ẋ_r, W (F* − J̇q̇), M, joint allowances) => h_i =
/// (σ̃_i⁴ + need_i⁴ + σ_floor⁴)^¼`, the smallest gain per direction that the limits allow.
fn direction_gains(
    common: &TorqueCommon,
    st: &NeedState,
    p: &NeedParams,
    ctx: &StepContext<'_>,
    xr: &Vector6<f64>,
    a: &Vector6<f64>,
) -> DirectionGains {
    let m = common.map.dim();
    let svd = &ctx.analysis.report.scaled;
    let n = common.j_scaled.ncols();
    let mut out = DirectionGains {
        h: [0.0; 6],
        // an arm with fewer joints than task rows (a 5-joint arm on the full task) has no
        // joint direction for the others: they get no gain, and are not a singularity (they
        // are structural)
        k: m.min(svd.sigma.len()).min(svd.u.ncols()).min(svd.v.ncols()),
        min_ratio: 1.0,
        sigma_limiting: f64::INFINITY,
    };
    let dyn_ = &common.dynamics;
    let m_data = dyn_.mass_matrix.as_slice();
    let m_col = |j: usize| &m_data[j * n..(j + 1) * n];
    debug_assert!(dyn_.mass_matrix.nrows() == n && svd.v.nrows() == n && svd.u.nrows() == m);
    let (u_data, v_data) = (svd.u.as_slice(), svd.v.as_slice());
    for (i, hi) in out.h.iter_mut().enumerate().take(out.k) {
        let sigma = svd.sigma[i];
        let u_col = &u_data[i * m..(i + 1) * m];
        let v_col = &v_data[i * n..(i + 1) * n];
        let (mut dem_v, mut dem_a) = (0.0, 0.0);
        for (row, u) in u_col.iter().enumerate() {
            dem_v += u * xr[row];
            dem_a += u * a[row];
        }
        let mut need = 0.0f64;
        for (j, v_ji) in v_col.iter().enumerate() {
            let vj = v_ji.abs();
            let qd_max = st.qd_avail[j];
            if qd_max > 0.0 {
                need = need.max(dem_v.abs() * vj / qd_max);
            }
            let avail = st.tau_avail[j];
            if !avail.is_nan() {
                // (M ṽ_i)_j, summed over k in order; M is stored symmetric (CRBA writes both
                // halves), so its column j is row j, read contiguously
                let mv = dot_in_order(m_col(j), v_col);
                need = need.max(dem_a.abs() * mv.abs() / avail);
            }
        }
        let f = p.sigma_floor;
        *hi = (sigma.powi(4) + need.powi(4) + f.powi(4)).sqrt().sqrt();
        if *hi > 0.0 && sigma / *hi < out.min_ratio {
            out.min_ratio = sigma / *hi;
            out.sigma_limiting = sigma;
        }
    }
    out
}

/// Escape from a collapsed Type-2 direction, and damping of it: `(fold rate c of the last
/// direction, e along ũ_s, ṽ_sᵀ q̇, 1 − σ̃_s/h_s) => a += ũ_s h_s w (K_p s* − K_v ṡ)`; nothing
/// for a direction without a fold (|c| ≤ `escape_rate`).
#[allow(clippy::too_many_arguments)]
fn escape_push(
    common: &TorqueCommon,
    st: &mut NeedState,
    p: &NeedParams,
    ctx: &StepContext<'_>,
    gains: &DirectionGains,
    pose_err: &Vector6<f64>,
    length: f64,
    a: &mut Vector6<f64>,
) {
    let (k, h) = (gains.k, &gains.h);
    let kin = ctx.kin;
    let svd = &ctx.analysis.report.scaled;
    let m = common.map.dim();
    let last = k.saturating_sub(1);
    let sigma_s = svd.sigma.get(last).copied().unwrap_or(0.0);
    let collapse = if k > 0 && h[last] > 0.0 {
        1.0 - sigma_s / h[last]
    } else {
        0.0
    };
    if !(p.escape && collapse > 0.0) {
        return;
    }
    let map = common.map;
    let c = fold_rate(
        &kin.jacobian,
        &kin.axis_world,
        svd,
        last,
        map.rows(),
        |i| map.weight(i, length),
        &mut st.fold,
    );
    if c.abs() <= p.escape_rate {
        // no fold: a self-motion direction (collinear joint axes), or one cut by the limits
        // alone. It is neither pushed nor damped: damping it held back the very joints that
        // must turn to bring the lost direction back into range when the goal leaves a
        // shoulder-singular pose
        return;
    }
    let mut e_s = 0.0;
    for (i, &r) in map.rows().iter().enumerate() {
        e_s += svd.u[(i, last)] * pose_err[r] * map.weight(i, length);
    }
    let sd: f64 = st
        .fold
        .v_s
        .iter()
        .zip(kin.qd.iter())
        .map(|(v, q)| v * q)
        .sum();
    // the tip moves by σ̃ s + ½ c s² along ũ_s: leave along sign(e_s) when the demand lies
    // on the side the fold opens to
    let target = if c * e_s > 0.0 {
        e_s.signum() * (2.0 * e_s.abs() / c.abs()).sqrt().min(p.escape_step)
    } else {
        0.0
    };
    let w = collapse * collapse;
    let s_acc = w * (p.k_p[0] * target - p.k_v[0] * sd);
    for row in 0..m {
        a[row] += svd.u[(row, last)] * h[last] * s_acc;
    }
}

/// `(h_i, ũ_i, ṽ_i) => J̃_h = Σ h_i ũ_i ṽ_iᵀ` (the same products summed in the same order of i
/// as entry by entry, on contiguous columns: J̃_h, ũ and ṽ are column-major).
fn blended_jacobian(st: &mut NeedState, ctx: &StepContext<'_>, gains: &DirectionGains) {
    let svd = &ctx.analysis.report.scaled;
    let (m, n) = (st.j_h.nrows(), st.j_h.ncols());
    let (u_data, v_data) = (svd.u.as_slice(), svd.v.as_slice());
    st.j_h.fill(0.0);
    debug_assert!(svd.u.nrows() == m);
    for (i, hi) in gains.h.iter().enumerate().take(gains.k) {
        let mut uh = [0.0f64; 6];
        for (o, u) in uh.iter_mut().zip(&u_data[i * m..(i + 1) * m]) {
            *o = u * hi;
        }
        let v_col = &v_data[i * n..(i + 1) * n];
        add_outer(st.j_h.as_mut_slice(), &uh[..m.min(6)], v_col);
    }
}

/// `(min σ̃_i/h_i with hysteresis, its σ̃, boundary indicator, folding) => status, φ`: a
/// direction cut by the limits is a singularity only where its σ̃ is small; elsewhere the
/// limits bind (torque or velocity limits, a joint held short of its stop): `saturated`.
fn report_status(
    common: &mut TorqueCommon,
    st: &mut NeedState,
    p: &NeedParams,
    ctx: &StepContext<'_>,
    gains: &DirectionGains,
) {
    let min_ratio = gains.min_ratio;
    st.collapsed = if st.collapsed {
        min_ratio < 0.6
    } else {
        min_ratio < 0.5
    };
    let near_boundary = ctx.analysis.report.classification.boundary_indicator < 2.0 * p.indicator;
    let singular =
        gains.sigma_limiting <= COLLAPSE_SPAN * ctx.analysis_params.near_singular_threshold;
    common.sol.status = if st.folding || (st.collapsed && singular && near_boundary) {
        Status::BoundaryFoldBack
    } else if st.collapsed && singular {
        Status::InternalCollapsed
    } else if st.collapsed {
        Status::Saturated
    } else {
        Status::Tracking
    };
    let d = &mut common.sol.diagnostics;
    d.phi = min_ratio;
    d.filter = min_ratio;
}

/// `J += x yᵀ` on a column-major `J` with `x.len()` rows (column j gains `x · y_j`); unrolled
/// for six rows (the full task), with the same products and sums either way.
#[inline]
fn add_outer(j: &mut [f64], x: &[f64], y: &[f64]) {
    if let Ok(x6) = <&[f64; 6]>::try_from(x) {
        for (col, yj) in j.chunks_exact_mut(6).zip(y) {
            for (o, xi) in col.iter_mut().zip(x6) {
                *o += xi * yj;
            }
        }
        return;
    }
    for (col, yj) in j.chunks_exact_mut(x.len().max(1)).zip(y) {
        for (o, xi) in col.iter_mut().zip(x) {
            *o += xi * yj;
        }
    }
}

/// `Σ_k a_k b_k`, summed in k order; unrolled for six entries (the six-joint arms), with the
/// same products and sums either way.
#[inline]
fn dot_in_order(a: &[f64], b: &[f64]) -> f64 {
    if let (Ok(a6), Ok(b6)) = (<&[f64; 6]>::try_from(a), <&[f64; 6]>::try_from(b)) {
        let mut s = 0.0;
        for k in 0..6 {
            s += a6[k] * b6[k];
        }
        return s;
    }
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        s += x * y;
    }
    s
}
