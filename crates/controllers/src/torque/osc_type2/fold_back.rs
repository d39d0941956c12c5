//! The boundary mode of the type-II law: entering the fold-back (J1, Λ1, t2 and the goal
//! point x_d(t2)), the saturated goal law toward it, the radially collapsed task, and the
//! elbow-triangle indicator the t2 search reads.

use super::*;

impl OscType2 {
    /// Start of the fold-back (t1 = `t`): store J1/Λ1, find t2 and the goal point x_d(t2).
    pub(super) fn enter_boundary(&mut self, ctx: &StepContext<'_>) {
        let p = &self.params;
        let m = self.common.map.dim();
        // J1: the last full-rank configuration (or the current one if none)
        if self.have_last {
            self.j1.copy_from(&self.j_last);
        } else {
            self.j1.copy_from(&self.common.j_scaled);
        }
        let c = &mut self.common;
        let zero = Vector6::zeros();
        // Λ1 itself is needed: ask the core for its full outputs
        c.ws.full_outputs = true;
        solve(
            &self.j1,
            m,
            &c.dynamics.chol,
            &c.bias,
            &zero,
            LambdaInverse::Pseudo {
                rel_tol: p.eigen_tolerance,
            },
            None,
            &mut c.ws,
            &mut c.sol.command,
        );
        c.ws.full_outputs = false;
        self.lambda1 = c.ws.lambda;
        // elbow triangle from the current FK
        let kin = ctx.kin;
        let s = kin
            .body_pos
            .get(self.joints.shoulder)
            .copied()
            .unwrap_or_else(Vector3::zeros);
        let e = kin
            .body_pos
            .get(self.joints.elbow)
            .copied()
            .unwrap_or_else(Vector3::zeros);
        let w = kin
            .body_pos
            .get(self.joints.wrist)
            .copied()
            .unwrap_or_else(Vector3::zeros);
        let (l_u, l_f) = ((e - s).norm(), (w - e).norm());
        let tip = kin.world_from_tip;
        let r_tip = tip.rotation.to_rotation_matrix();
        let c_w = r_tip.transpose() * (w - tip.translation.vector);
        let target = (p.fold_back_target * p.epsilon_boundary).min(1.0);
        let dt = ctx.dt.max(1e-4);
        let steps = (p.fold_back_horizon / dt).ceil().min(1e6) as usize;
        self.t2 = f64::INFINITY;
        for i in 1..=steps {
            let t = ctx.t + i as f64 * dt;
            let r = ctx.goal.sample(t);
            let wd = r.position + r.rotation * c_w;
            if l_u > 0.0 && l_f > 0.0 && triangle_indicator((wd - s).norm(), l_u, l_f) >= target {
                self.t2 = t;
                self.x_goal = r.position;
                break;
            }
            if t > ctx.goal.end_time() + dt {
                break;
            }
        }
        if !self.t2.is_finite() {
            // nothing ahead comes back: fold back radially to the target indicator and hold
            let cos_t = (1.0 - target * target).max(0.0).sqrt();
            let d_t = (l_u * l_u + l_f * l_f + 2.0 * l_u * l_f * cos_t).sqrt();
            let sw = w - s;
            let dist = sw.norm();
            let shift = if dist > 0.0 {
                sw * ((d_t - dist) / dist)
            } else {
                Vector3::zeros()
            };
            self.x_goal = tip.translation.vector + shift;
        }
        self.fold_back_path = LinePath {
            from: tip.translation.vector,
            to: self.x_goal,
        };
    }

    /// t2 of the current/last fold-back (s; `inf` when the desired trajectory never comes back).
    pub fn fold_back_resume_time(&self) -> f64 {
        self.t2
    }

    /// Saturated goal law toward `x_goal` for the linear rows, trajectory tracking for the
    /// angular rows (6, world).
    pub(super) fn fold_back_fstar(
        &self,
        ctx: &StepContext<'_>,
        tracking: &Vector6<f64>,
    ) -> Vector6<f64> {
        let p = &self.params;
        let x = ctx.kin.world_from_tip.translation.vector;
        let v = ctx.kin.tip_twist.fixed_rows::<3>(0).into_owned();
        let f = saturated_goal_law(
            &x,
            &v,
            &self.x_goal,
            p.gains.k_p,
            p.gains.k_v,
            p.fold_back_speed,
        );
        Vector6::new(f.x, f.y, f.z, tracking[3], tracking[4], tracking[5])
    }
}

/// Radially collapsed task for the fold-back: `J_c = U_rᵀ J̃` with U_r an orthonormal basis of
/// the complement of the scaled boundary direction `ũ_r ∝ W⁻¹ (r̂; r̂ × (p − W))`
/// (r̂ = (W − S)/‖W − S‖). Writes `j_c` (leading m−1 rows) and `U_rᵀ a` into `a_out[..m−1]`;
/// returns m − 1.
pub(super) fn radial_complement(
    ctx: &StepContext<'_>,
    joints: ArmJoints,
    c: &TorqueCommon,
    j_c: &mut DMatrix<f64>,
    a: &Vector6<f64>,
    a_out: &mut DVector<f64>,
) -> usize {
    let kin = ctx.kin;
    let length = ctx.analysis_params.length();
    let s = kin
        .body_pos
        .get(joints.shoulder)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let w = kin
        .body_pos
        .get(joints.wrist)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let tip = kin.world_from_tip.translation.vector;
    let rhat = (w - s).try_normalize(1e-12).unwrap_or_else(Vector3::x);
    let u6 = Vector6::new(rhat.x, rhat.y, rhat.z, 0.0, 0.0, 0.0);
    let tw = rhat.cross(&(tip - w));
    let u6 = u6 + Vector6::new(0.0, 0.0, 0.0, tw.x, tw.y, tw.z);
    // scaled metric, task rows: ũ = W⁻¹ u
    let m = c.map.dim();
    let mut ut = Vector6::zeros();
    for (i, &r) in c.map.rows().iter().enumerate() {
        ut[i] = u6[r] / c.map.weight(i, length);
    }
    let nrm = ut.rows(0, m).norm();
    if nrm > 0.0 {
        ut /= nrm;
    } else {
        ut[m - 1] = 1.0;
    }
    // Householder H = I − 2 v vᵀ/(vᵀv) with v = ũ − e_m maps ũ to e_m; columns 0..m−1 of H
    // span the complement
    let mut v = ut;
    v[m - 1] -= 1.0;
    let vv = v.rows(0, m).norm_squared();
    let mut basis = Matrix6::zeros();
    for col in 0..m {
        for row in 0..m {
            let id = if row == col { 1.0 } else { 0.0 };
            basis[(row, col)] = if vv > 1e-24 {
                id - 2.0 * v[row] * v[col] / vv
            } else {
                id
            };
        }
    }
    let k = m - 1;
    let n = c.j_scaled.ncols();
    for col in 0..k {
        for j in 0..n {
            let mut acc = 0.0;
            for r in 0..m {
                acc += basis[(r, col)] * c.j_scaled[(r, j)];
            }
            j_c[(col, j)] = acc;
        }
        let mut acc = 0.0;
        for r in 0..m {
            acc += basis[(r, col)] * a[r];
        }
        if let Some(o) = a_out.get_mut(col) {
            *o = acc;
        }
    }
    k
}

/// The elbow-triangle boundary indicator `|sin θ|` of a wrist point W at distance d from S
/// (`d² = l_u² + l_f² + 2 l_u l_f cos θ`, θ = 0 straight). 0 when unreachable.
pub(crate) fn triangle_indicator(d: f64, l_u: f64, l_f: f64) -> f64 {
    let c = (d * d - l_u * l_u - l_f * l_f) / (2.0 * l_u * l_f);
    if !(-1.0..=1.0).contains(&c) {
        0.0
    } else {
        (1.0 - c * c).max(0.0).sqrt()
    }
}
