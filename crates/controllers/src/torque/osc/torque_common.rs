//! The joint-space plumbing every torque controller shares: dynamics of the measured state,
//! task Jacobians, the OSC workspace, the joint-velocity barrier, limits and the solution.

use super::*;
use crate::limits::joint_stops::JointStops;

/// Gain of the joint-velocity barrier of the torque controllers (N·m·s/rad). [STAND-IN]
pub const VELOCITY_GUARD_GAIN: f64 = 2.0;

/// Joint-space plumbing shared by the torque controllers: dynamics of the state, task
/// Jacobians, the OSC workspace, limits and the solution.
#[derive(Debug, Clone)]
pub(crate) struct TorqueCommon {
    pub map: TaskMap,
    pub limits: JointLimitSet,
    pub stops: JointStops,
    /// q and q̇ of the prepared step.
    pub q: DVector<f64>,
    pub qd: DVector<f64>,
    pub dynamics: DynamicsData,
    pub j_raw: DMatrix<f64>,
    pub j_scaled: DMatrix<f64>,
    pub bias: DVector<f64>,
    pub ws: OscWorkspace,
    pub sol: Solution,
}

/// One prepared step: `F*`, `J̇q̇` and the length used.
pub(crate) struct Prepared {
    /// `F*` (6, world).
    pub fstar: Vector6<f64>,
    /// `J̇q̇` (6, world).
    pub jdqd: Vector6<f64>,
    pub length: f64,
    /// The reference sampled at t.
    pub reference: Reference,
    /// The tracking error against it.
    pub error: TrackingError,
}

impl TorqueCommon {
    pub fn new(model: &RobotModel, task: TaskSpace) -> Result<Self, ControllerError> {
        let map = TaskMap::new(task);
        let (m, n) = (map.dim(), model.dof());
        if m == 0 || n == 0 {
            return Err(ControllerError::Unsupported {
                reason: format!("task dimension {m}, dof {n}"),
            });
        }
        Ok(TorqueCommon {
            map,
            limits: JointLimitSet::from_model(model),
            stops: JointStops::from_model(model),
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            dynamics: DynamicsData::new(model),
            j_raw: DMatrix::zeros(m, n),
            j_scaled: DMatrix::zeros(m, n),
            bias: DVector::zeros(n),
            ws: OscWorkspace {
                full_outputs: false,
                ..OscWorkspace::new(n)
            },
            sol: Solution::new(n, CommandKind::JointTorque),
        })
    }

    /// `(q, q̇) => (M, chol M, b, g, J, J̃, e, F*)`. Returns `None` (and marks the solution
    /// invalid) when the inputs are unusable.
    pub fn prepare(
        &mut self,
        ctx: &StepContext<'_>,
        k_p: &Vector6<f64>,
        k_v: &Vector6<f64>,
    ) -> Option<Prepared> {
        self.sol.begin();
        let length = ctx.analysis_params.length();
        self.map.jacobian(&ctx.kin.jacobian, None, &mut self.j_raw);
        self.map
            .jacobian(&ctx.kin.jacobian, Some(length), &mut self.j_scaled);
        if !(length > 0.0)
            || !analysis_matches(ctx, &self.map, &self.j_raw)
            || !all_finite(&ctx.kin.qd)
            || !all_finite(&ctx.kin.q)
        {
            self.sol.set_invalid();
            return None;
        }
        self.q.copy_from(&ctx.kin.q);
        self.qd.copy_from(&ctx.kin.qd);
        singular_kinematics::dynamics_terms(ctx.model, ctx.kin, &mut self.dynamics, &ctx.kin.qd);
        if singular_kinematics::cholesky_factor(&mut self.dynamics).is_err() {
            self.sol.set_invalid();
            return None;
        }
        for i in 0..self.bias.len() {
            self.bias[i] = self.dynamics.coriolis[i] + self.dynamics.gravity[i];
        }
        // b += D q̇: the URDF's viscous joint damping is part of the model and both engines
        // apply it, so it is compensated like the Coriolis terms (dry friction is not; see the
        // controllers README). Arms without damping keep b bit for bit.
        for ((b, j), v) in self
            .bias
            .iter_mut()
            .zip(ctx.model.joints())
            .zip(ctx.kin.qd.iter())
        {
            if j.damping != 0.0 {
                *b += j.damping * v;
            }
        }
        let reference = ctx.goal.sample(ctx.t);
        let (p, rot, twist) = tip_state(ctx.kin);
        let error = TrackingError::new(&p, &rot, &twist, &reference);
        let fstar = task_acceleration(&reference, &error, k_p, k_v);
        let rep = &ctx.analysis.report;
        let d = &mut self.sol.diagnostics;
        d.region = rep.classification.region;
        d.boundary_indicator = rep.classification.boundary_indicator;
        d.sigma_used = rep.sigma_min_scaled;
        let (ep, eo) = error.task_norms(&self.map);
        d.position_error = ep;
        d.orientation_error = eo;
        Some(Prepared {
            fstar,
            jdqd: ctx.kin.bias_acceleration,
            length,
            reference,
            error,
        })
    }

    /// `W (v6)` restricted to the task rows, as a 6-vector with the leading m entries used.
    pub fn scaled_task(&self, v: &Vector6<f64>, length: f64) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for (i, &r) in self.map.rows().iter().enumerate() {
            out[i] = v[r] * self.map.weight(i, length);
        }
        out
    }

    /// Joint position limits, velocity guard, torque limits and health; sets `Saturated` on a
    /// `Tracking` status.
    ///
    /// The position limits hold the joint accelerations the torque produces on the model within
    /// the bounds of `joint_stops.rs` (the task acceleration the held joints lose is re-solved in
    /// the others).
    ///
    /// A torque controller cannot command a velocity, so the joint velocity limits are enforced
    /// by a viscous barrier: beyond `|q̇_i| > v_i` the torque `−k_g (|q̇_i| − v_i) sign q̇_i` is
    /// added (k_g = [`VELOCITY_GUARD_GAIN`]), then torques are clipped to the effort limits.
    pub fn finish(&mut self, qd: &DVector<f64>) {
        if !all_finite(&self.sol.command) {
            self.sol.set_invalid();
            return;
        }
        // the hold predicts q̈ from the torque the joints can give: clip first, hold, clip again
        let s_first = clip_to_limits(&mut self.sol.command, &self.limits.effort);
        let held = self.stops.hold_torque(
            &self.q,
            &self.qd,
            &mut self.sol.command,
            &self.bias,
            &self.dynamics.mass_matrix,
            &self.dynamics.chol,
            &self.j_scaled,
            &self.limits.tight_velocity,
        );
        let mut guarded = held > 0;
        for ((t, v), lim) in self
            .sol
            .command
            .iter_mut()
            .zip(qd.iter())
            .zip(&self.limits.velocity)
        {
            let excess = v.abs() - lim;
            if excess > 0.0 {
                *t -= VELOCITY_GUARD_GAIN * excess * v.signum();
                guarded = true;
            }
        }
        if guarded {
            self.sol.diagnostics.saturated = true;
            if self.sol.status == Status::Tracking {
                self.sol.status = Status::Saturated;
            }
        }
        let s = s_first.min(clip_to_limits(&mut self.sol.command, &self.limits.effort));
        self.sol.diagnostics.saturation_scale = s;
        if s < 1.0 {
            self.sol.diagnostics.saturated = true;
            if self.sol.status == Status::Tracking {
                self.sol.status = Status::Saturated;
            }
        }
    }
}
