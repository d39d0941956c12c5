//! Per-step time series of one run, preallocated for the whole run, and its summary metrics.

use serde::Serialize;

/// One mode change of the controller status.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ModeChange {
    /// Simulation time (s).
    pub t: f64,
    /// Status before ([`singular_control::solution::Status::name`]).
    pub from: &'static str,
    /// Status after.
    pub to: &'static str,
}

/// Time series of one run (one entry per control step).
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Time (s).
    pub t: Vec<f64>,
    /// Position error p_d − p (m), world frame.
    pub position_error: Vec<[f64; 3]>,
    /// Orientation error (rad), world frame.
    pub orientation_error: Vec<[f64; 3]>,
    /// Scaled σ_min.
    pub sigma_min_scaled: Vec<f64>,
    /// Joint positions, per joint.
    pub q: Vec<Vec<f64>>,
    /// Joint velocities, per joint.
    pub qd: Vec<Vec<f64>>,
    /// Applied joint torque (or commanded joint velocity for velocity controllers), per joint.
    pub effort: Vec<Vec<f64>>,
    /// The controller's status code (`singular_control::solution::Status::code`).
    pub status: Vec<u8>,
    /// Whether the configuration was in a near-singular or singular region.
    pub in_singular_region: Vec<bool>,
    /// Whether the configuration was in the boundary region (see
    /// [`RunSummary::time_in_boundary_region`]).
    pub in_boundary_region: Vec<bool>,
    /// Whether the controller was in a singularity-handling mode.
    pub handling: Vec<bool>,
}

impl Trace {
    /// Preallocates for `steps` steps of an arm with `dof` joints.
    pub fn with_capacity(steps: usize, dof: usize) -> Self {
        Trace {
            t: Vec::with_capacity(steps),
            position_error: Vec::with_capacity(steps),
            orientation_error: Vec::with_capacity(steps),
            sigma_min_scaled: Vec::with_capacity(steps),
            q: (0..dof).map(|_| Vec::with_capacity(steps)).collect(),
            qd: (0..dof).map(|_| Vec::with_capacity(steps)).collect(),
            effort: (0..dof).map(|_| Vec::with_capacity(steps)).collect(),
            status: Vec::with_capacity(steps),
            in_singular_region: Vec::with_capacity(steps),
            in_boundary_region: Vec::with_capacity(steps),
            handling: Vec::with_capacity(steps),
        }
    }
}

/// The metrics of one run under one controller (the JSON of `run` and `compare`).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Controller name (its `kind`, or the scenario's label for it).
    pub controller: String,
    /// RMS of ‖p_d − p‖ over the run (m).
    pub rms_position_error: f64,
    /// Max of ‖p_d − p‖ (m).
    pub max_position_error: f64,
    /// RMS of the orientation error norm (rad).
    pub rms_orientation_error: f64,
    /// Max orientation error norm (rad).
    pub max_orientation_error: f64,
    /// Smallest scaled σ_min seen.
    pub min_sigma: f64,
    /// Time spent in a near-singular or singular region (s): the analysis classifies the
    /// configuration as not regular (σ̃_min below its near-singular threshold, 0.035 by default,
    /// or, on a 3-1-2 arm, a determinant factor near zero, or the boundary indicator below its
    /// boundary threshold).
    pub time_in_singular_region: f64,
    /// Time spent in the boundary region (s): the part of `time_in_singular_region` the
    /// analysis classifies as a boundary singularity, i.e. with the boundary indicator below
    /// its boundary threshold (sin 5° by default: |s4| < sin 5° on the ideal 3-1-2 arm, the
    /// elbow within 5° of straight).
    pub time_in_boundary_region: f64,
    /// Max |q̇_i| (rad/s).
    pub max_joint_velocity: f64,
    /// Max |τ_i| applied (N·m).
    pub max_torque: f64,
    /// Non-finite values met in q, q̇, τ (the run stops at the first).
    pub nan_count: u64,
    /// Steps at which a joint was beyond a position or velocity limit, or a command was clamped
    /// to a limit.
    pub limit_violations: u64,
    /// Steps at which a joint was within 1e-3 (rad or m) of a position limit, or beyond it.
    pub joint_limit_steps: u64,
    /// Status transitions.
    pub mode_changes: Vec<ModeChange>,
    /// Status at the end.
    pub final_status: String,
    /// Steps run.
    pub steps: u64,
    /// Whether the run was interrupted (SIGINT/SIGTERM) before the end.
    pub interrupted: bool,
    /// Wall-clock seconds the run took (not part of any recording).
    pub wall_time_s: f64,
    /// Position error at the exit of each singularity-handling window (m).
    pub exit_errors: Vec<f64>,
    /// The initial joint positions actually used (after `start_on_goal` IK), rad.
    pub initial_q: Vec<f64>,
    /// Fraction of the steps with at least one arm contact (0 without obstacles).
    pub contact_fraction: f64,
    /// Mean summed normal force on the arm over the steps in contact (N).
    pub mean_contact_force: f64,
    /// Max summed normal force on the arm (N).
    pub max_contact_force: f64,
    /// Max distance of the tip from the goal's geometric path, timing ignored (m); see
    /// [`crate::path_metrics`].
    pub max_path_deviation: f64,
    /// RMS distance of the tip from the goal's geometric path (m).
    pub rms_path_deviation: f64,
    /// Max angle of the tip's orientation from the path's (rad).
    pub max_path_orientation_deviation: f64,
    /// Fraction of the path's arc length passed, 0..1.
    pub path_completion: f64,
    /// First time (s) the tip was within 1 mm of the path's end having passed the rest of it,
    /// or null.
    pub completion_time: Option<f64>,
    /// Time (s) the controller reported `self_motion` (joints moving, the tip held): the time
    /// the path's completion may take beyond the goal's end.
    pub self_motion_time: f64,
}

/// Accumulates the summary while the run goes (no allocation per step except mode changes).
#[derive(Debug, Clone)]
pub struct SummaryAccumulator {
    sum_p2: f64,
    sum_o2: f64,
    n: u64,
    /// The summary so far.
    pub summary: RunSummary,
}

impl SummaryAccumulator {
    /// Starts a summary for `controller`.
    pub fn new(controller: &str) -> Self {
        SummaryAccumulator {
            sum_p2: 0.0,
            sum_o2: 0.0,
            n: 0,
            summary: RunSummary {
                controller: controller.to_string(),
                rms_position_error: 0.0,
                max_position_error: 0.0,
                rms_orientation_error: 0.0,
                max_orientation_error: 0.0,
                min_sigma: f64::INFINITY,
                time_in_singular_region: 0.0,
                time_in_boundary_region: 0.0,
                max_joint_velocity: 0.0,
                max_torque: 0.0,
                nan_count: 0,
                limit_violations: 0,
                joint_limit_steps: 0,
                mode_changes: Vec::new(),
                final_status: String::new(),
                steps: 0,
                interrupted: false,
                wall_time_s: 0.0,
                exit_errors: Vec::new(),
                initial_q: Vec::new(),
                contact_fraction: 0.0,
                mean_contact_force: 0.0,
                max_contact_force: 0.0,
                max_path_deviation: 0.0,
                rms_path_deviation: 0.0,
                max_path_orientation_deviation: 0.0,
                path_completion: 0.0,
                completion_time: None,
                self_motion_time: 0.0,
            },
        }
    }

    /// Adds one step's errors and measures.
    pub fn add(
        &mut self,
        pos_err: f64,
        ori_err: f64,
        sigma_min_scaled: f64,
        (in_region, in_boundary): (bool, bool),
        dt: f64,
    ) {
        let s = &mut self.summary;
        self.n += 1;
        self.sum_p2 += pos_err * pos_err;
        self.sum_o2 += ori_err * ori_err;
        s.max_position_error = s.max_position_error.max(pos_err);
        s.max_orientation_error = s.max_orientation_error.max(ori_err);
        s.min_sigma = s.min_sigma.min(sigma_min_scaled);
        if in_region {
            s.time_in_singular_region += dt;
        }
        if in_boundary {
            s.time_in_boundary_region += dt;
        }
        s.steps = self.n;
    }

    /// Finalises the RMS values.
    pub fn finish(mut self) -> RunSummary {
        if self.n > 0 {
            self.summary.rms_position_error = (self.sum_p2 / self.n as f64).sqrt();
            self.summary.rms_orientation_error = (self.sum_o2 / self.n as f64).sqrt();
        }
        if !self.summary.min_sigma.is_finite() {
            self.summary.min_sigma = 0.0;
        }
        self.summary
    }
}
