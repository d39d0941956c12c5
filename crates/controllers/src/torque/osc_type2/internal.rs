//! The internal mode of the type-II law: the boundary-excluded trigger and the collapsed OSC
//! with the null-space potential torque.

use super::*;

impl OscType2 {
    /// Internal-mode test with the boundary excluded.
    pub(super) fn internal_triggered(&self, ctx: &StepContext<'_>, level: f64) -> bool {
        let rep = &ctx.analysis.report;
        if rep.sigma_min_scaled >= level {
            return false;
        }
        let cls = &rep.classification;
        let internal_factor = cls
            .factors
            .iter()
            .flatten()
            .any(|f| matches!(f, Factor::Shoulder | Factor::Wrist | Factor::ElbowInternal));
        cls.boundary_indicator >= self.params.boundary_exclusion * self.params.epsilon_boundary
            || internal_factor
    }

    /// The collapsed OSC of the internal mode into `self.common.sol.command`.
    pub(super) fn internal_torque(
        &mut self,
        ctx: &StepContext<'_>,
        a6: &Vector6<f64>,
    ) -> (usize, f64, f64) {
        let p = self.params;
        let length = ctx.analysis_params.length();
        let c = &mut self.common;
        let m = c.map.dim();
        let svd = &ctx.analysis.report.scaled;
        let level = p.epsilon_internal * p.hysteresis;
        let mut singular = [false; 6];
        let mut kept = [0usize; 6];
        let mut k = 0;
        let ks = svd.sigma.len().min(m);
        for i in 0..m {
            let s = if i < ks { svd.sigma[i] } else { 0.0 };
            singular[i] = s < level || i + 1 == m;
            if !singular[i] {
                kept[k] = i;
                k += 1;
            }
        }
        // J_c = U_cᵀ J̃ and a_c = U_cᵀ W(F* − J̇q̇)
        let n = c.j_scaled.ncols();
        let mut a_c = Vector6::zeros();
        for (row, &col) in kept.iter().take(k).enumerate() {
            for j in 0..n {
                let mut acc = 0.0;
                for r in 0..m {
                    acc += svd.u[(r, col)] * c.j_scaled[(r, j)];
                }
                self.j_c[(row, j)] = acc;
            }
            let mut acc = 0.0;
            for r in 0..m {
                acc += svd.u[(r, col)] * a6[r];
            }
            a_c[row] = acc;
        }
        // desired motion direction (scaled), kept when the reference is at rest
        let r = ctx.goal.sample(ctx.t);
        let xd = c.scaled_task(&r.twist(), length);
        let nx = xd.rows(0, m).norm();
        if nx > 1e-6 {
            self.d_hat = xd / nx;
        }
        let mut v = 0.0;
        if p.null_space_motion && p.k_potential > 0.0 && self.d_hat.norm() > 0.0 {
            let kin = ctx.kin;
            v = alignment_potential(
                &kin.jacobian,
                &kin.axis_world,
                &self.rotational,
                &c.map,
                length,
                svd,
                &singular,
                &self.d_hat,
                &mut self.potential,
            );
        } else {
            self.potential.gradient.fill(0.0);
        }
        // symmetry breaking along the null joint direction of the smallest mode
        let kick = if p.null_space_motion
            && v > 0.0
            && p.symmetry_breaking > 0.0
            && svd.v.ncols() >= m
            && m > 0
        {
            symmetry_breaking(
                &self.potential.gradient,
                svd.v.column(m - 1),
                v,
                p.symmetry_breaking,
            )
        } else {
            0.0
        };
        for i in 0..self.tau0.len() {
            let vn = if kick != 0.0 { svd.v[(i, m - 1)] } else { 0.0 };
            let g = self.potential.gradient[i] + kick * vn;
            let qd = ctx.kin.qd[i];
            self.tau0[i] = if p.null_space_motion {
                -p.k_potential * g
            } else {
                0.0
            } - p.null_damping * qd;
        }
        let info = solve(
            &self.j_c,
            k,
            &c.dynamics.chol,
            &c.bias,
            &a_c,
            LambdaInverse::Cholesky,
            Some(&self.tau0),
            &mut c.ws,
            &mut c.sol.command,
        );
        (k, info.null_torque_norm, v)
    }
}
