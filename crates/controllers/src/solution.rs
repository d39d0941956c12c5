//! What a step returns: the command, a status and diagnostics (`Solution`), plus a mode-change
//! detector for the recorder.

use nalgebra::DVector;
use singular_analysis::Region;

/// What the command vector means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandKind {
    /// Joint velocities q̇ (rad/s or m/s); velocity-level (resolved-rate) controllers.
    JointVelocity,
    /// Joint torques τ (N·m or N); torque-level (operational-space) controllers.
    JointTorque,
}

impl CommandKind {
    /// Stable lower-case name (`joint_velocity`, `joint_torque`).
    pub fn name(self) -> &'static str {
        match self {
            CommandKind::JointVelocity => "joint_velocity",
            CommandKind::JointTorque => "joint_torque",
        }
    }
}

/// The mode a step ended in. Reaching a singularity is a status, never an error.
///
/// [`Status::name`] gives a stable snake-case string for logs and recordings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Status {
    /// Regular region, the task is followed as commanded.
    #[default]
    Tracking,
    /// Inside a method's singular region (damping/filtering/collapse active or σ small).
    NearSingular,
    /// Regular tracking, but a joint velocity or torque limit scaled or clipped the command.
    Saturated,
    /// Type-II boundary handling: the trajectory was replaced by a geometric path back into
    /// the regular region (theory §6.2).
    BoundaryFoldBack,
    /// Type-II: fold-back finished, blending back onto the time-parametrised trajectory.
    Resuming,
    /// Type-II internal handling: OSC on the collapsed Jacobian `J_c = U_cᵀ J̃` plus the
    /// null-space torque (theory §6.3).
    InternalCollapsed,
    /// SC / virtual control at the singular point: joints move, the end effector does not
    /// (or the command's singular component is realised by self-motion).
    SelfMotion,
    /// SC: the common zero of `det J` and `adj(J) u` was cancelled; the arm moves through
    /// (or escapes) the singular set.
    EscapeThrough,
    /// SC: cancelled common zero with `∇φ · w ≈ 0`: the end effector moves while the arm stays
    /// on the singular set.
    BoundaryMotion,
    /// The inputs (q, q̇, J, goal) were not finite or had the wrong size: zero command.
    InvalidInput,
    /// SC natural motion with the end effector moving against the command: after crossing
    /// the singular set with the sign held, the end effector retraces its way (the paper's
    /// reflection at the singular set).
    Reflect,
}

impl Status {
    /// Every status, in declaration order.
    pub const ALL: [Status; 11] = [
        Status::Tracking,
        Status::NearSingular,
        Status::Saturated,
        Status::BoundaryFoldBack,
        Status::Resuming,
        Status::InternalCollapsed,
        Status::SelfMotion,
        Status::EscapeThrough,
        Status::BoundaryMotion,
        Status::InvalidInput,
        Status::Reflect,
    ];

    /// Stable snake-case name, e.g. `"boundary_fold_back"`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Tracking => "tracking",
            Status::NearSingular => "near_singular",
            Status::Saturated => "saturated",
            Status::BoundaryFoldBack => "boundary_fold_back",
            Status::Resuming => "resuming",
            Status::InternalCollapsed => "internal_collapsed",
            Status::SelfMotion => "self_motion",
            Status::EscapeThrough => "escape_through",
            Status::BoundaryMotion => "boundary_motion",
            Status::InvalidInput => "invalid_input",
            Status::Reflect => "reflect",
        }
    }

    /// Small stable integer code (index in [`Status::ALL`]) for compact recordings.
    pub fn code(self) -> u8 {
        match self {
            Status::Tracking => 0,
            Status::NearSingular => 1,
            Status::Saturated => 2,
            Status::BoundaryFoldBack => 3,
            Status::Resuming => 4,
            Status::InternalCollapsed => 5,
            Status::SelfMotion => 6,
            Status::EscapeThrough => 7,
            Status::BoundaryMotion => 8,
            Status::InvalidInput => 9,
            Status::Reflect => 10,
        }
    }

    /// The mode without the saturation flag: [`Status::Saturated`] counts as
    /// [`Status::Tracking`]. Mode changes are changes of this value.
    pub fn mode(self) -> Status {
        match self {
            Status::Saturated => Status::Tracking,
            s => s,
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Per-step diagnostics: what the method actually applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// Damping actually applied: λ (DLS family, scaled units; OSC-DLS: on Λ̃⁻¹ eigenvalues),
    /// k (SR-inverse), 0 when none.
    pub damping: f64,
    /// Filtered smallest singular value h(σ̃_min) (SVF), or the singular value floor used;
    /// 0 when no filter.
    pub filter: f64,
    /// The σ the decision was based on (scaled σ̃_min unless the method says otherwise).
    pub sigma_used: f64,
    /// Region of the analysis at this step.
    pub region: Region,
    /// Boundary indicator of the analysis (∈ [0, 1], small = stretched).
    pub boundary_indicator: f64,
    /// Rank of the task actually controlled (m, or k < m when collapsed/truncated).
    pub task_rank: usize,
    /// ‖N_cᵀ τ_0‖ (N·m): null-space torque norm (torque controllers), 0 otherwise.
    pub null_torque_norm: f64,
    /// Null-space potential V (type-II internal mode), 0 otherwise.
    pub potential: f64,
    /// ‖p_d − p‖ (m).
    pub position_error: f64,
    /// ‖e_o‖ (rad), log-map orientation error.
    pub orientation_error: f64,
    /// A joint velocity or torque limit was active.
    pub saturated: bool,
    /// Factor the command was scaled by to meet the limits (1 = untouched).
    pub saturation_scale: f64,
    /// SC: the signed vanishing factor φ used for cancellation (0 when none); type-II: the
    /// blending weight of the full-rank solution.
    pub phi: f64,
    /// SC: the speed scalar a·b; 0 elsewhere.
    pub speed_scale: f64,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Diagnostics {
            damping: 0.0,
            filter: 0.0,
            sigma_used: 0.0,
            region: Region::Regular,
            boundary_indicator: 1.0,
            task_rank: 0,
            null_torque_norm: 0.0,
            potential: 0.0,
            position_error: 0.0,
            orientation_error: 0.0,
            saturated: false,
            saturation_scale: 1.0,
            phi: 0.0,
            speed_scale: 0.0,
        }
    }
}

/// The result of one step: the command (preallocated, length n), its kind, status and
/// diagnostics.
#[derive(Debug, Clone)]
pub struct Solution {
    /// q̇ or τ, length n (see [`Solution::kind`]).
    pub command: DVector<f64>,
    /// What `command` means.
    pub kind: CommandKind,
    /// The mode of this step.
    pub status: Status,
    /// What was applied.
    pub diagnostics: Diagnostics,
}

impl Solution {
    /// A zero command of length `dof`.
    pub fn new(dof: usize, kind: CommandKind) -> Self {
        Solution {
            command: DVector::zeros(dof),
            kind,
            status: Status::Tracking,
            diagnostics: Diagnostics::default(),
        }
    }

    /// Zero command, [`Status::InvalidInput`].
    pub(crate) fn set_invalid(&mut self) {
        self.command.fill(0.0);
        self.status = Status::InvalidInput;
    }

    /// Resets status and diagnostics before a step (command kept).
    pub(crate) fn begin(&mut self) {
        self.status = Status::Tracking;
        self.diagnostics = Diagnostics::default();
    }
}

/// A change of [`Status::mode`] between two steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// Previous mode (`None` at the first step).
    pub from: Option<Status>,
    /// New mode.
    pub to: Status,
}

/// Detects mode changes for the recorder: feed it every step's status.
///
/// ```
/// use singular_control::{solution::ModeTracker, solution::Status};
/// let mut m = ModeTracker::default();
/// assert!(m.update(Status::Tracking).is_some()); // the first step is a change
/// assert!(m.update(Status::Saturated).is_none()); // saturation is not a mode change
/// let t = m.update(Status::BoundaryFoldBack).unwrap();
/// assert_eq!(t.from, Some(Status::Tracking));
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct ModeTracker {
    last: Option<Status>,
}

impl ModeTracker {
    /// Returns the transition when the mode of `status` differs from the previous one.
    pub fn update(&mut self, status: Status) -> Option<Transition> {
        let mode = status.mode();
        if self.last == Some(mode) {
            return None;
        }
        let t = Transition {
            from: self.last,
            to: mode,
        };
        self.last = Some(mode);
        Some(t)
    }

    /// The current mode.
    pub fn current(&self) -> Option<Status> {
        self.last
    }
}
