//! The parameters of `kind = "osc_type2"` (both variants) and their validation.

use super::*;

/// Which Jacobian generates the fold-back force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryJacobian {
    /// J1 and Λ1 of the last configuration before the region (the type-II paper (IJARS 2019)).
    #[default]
    LastFullRank,
    /// The current J̃ with the radial singular direction removed (theory §6.2 alternative).
    RadialCollapsed,
}

/// Which type-II law `kind = "osc_type2"` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Type2Variant {
    /// Handling on need (default): the reference is bent inside the reachable shell, and each
    /// singular direction is collapsed only as far as the joint velocity and torque limits
    /// require (`osc_type2_need.rs`).
    #[default]
    Need,
    /// The literal reconstruction of the type-II paper (IJARS 2019): σ-band state machine with fold-back and
    /// collapsed-Jacobian modes (this module).
    Paper,
}

/// Parameters of `kind = "osc_type2"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OscType2Params {
    /// Which law. Default `need`; `paper` is the type-II paper's state machine. Fields marked
    /// *(paper)* are read only by `paper`, fields marked *(need)* only by `need`.
    pub variant: Type2Variant,
    /// *(need)* Width w of the soft knee of the reach projection (m). Default 0.001 [tuned on
    /// our own random paths].
    pub reach_knee: f64,
    /// *(need)* Elbow indicator ι (|sin| of the elbow angle) the reach projection keeps the
    /// desired wrist at. Default 0.07 [tuned on the suite's seeds 11 and 12: at 0.02 the
    /// Panda's wrist overshot its offset elbow's fold onto the branch where joint 4 soon meets
    /// its stop, and stayed there after the goal came back (a 156 mm case where SVF has 7.8);
    /// 0.07 takes the Panda family from 22.7 to 8.9 mm (seed 11) and moves the NTU families by
    /// −6 % to +2.5 %; `bench/RESULTS.md`, "Randomized suite", has the command].
    pub reach_indicator: f64,
    /// *(need)* Absolute floor of the filtered singular values h_i (scaled σ units).
    /// Default 0.005 [tuned; the SVF baseline's σ0].
    pub sigma_floor: f64,
    /// *(need)* Share s of each joint's velocity limit one singular direction may demand
    /// before it is collapsed. Default 1.2 [tuned: the velocity barrier is soft, a little
    /// overdrive pays].
    pub limit_share: f64,
    /// *(need)* Share s_τ of each joint's available torque `τ_max − |b + g|` one singular
    /// direction may demand before it is collapsed. Default 10 [tuned on the suite's seeds 11
    /// and 12: with 1.2 (the velocity share) the xArm 7, whose joints spend much of their effort
    /// on the URDF damping and gravity, had its directions cut far below what the effort clip
    /// allows (`xarm7_elbow` 140 and 89 mm); 10 gives 25 and 20 mm and leaves the NTU families
    /// within 1 %; the effort clip after the law still bounds every torque].
    pub torque_share: f64,
    /// *(need)* Leave a collapsed Type-2 direction along ±ṽ_s when the demand lies on the side
    /// the fold opens to, and damp the motion along it. Default true.
    pub escape: bool,
    /// *(need)* |∂σ̃_s/∂s| above which the smallest direction counts as Type-2 (scaled σ per
    /// rad) and is escaped and damped; at or below it the direction has no fold (a
    /// self-motion, or a cut by the limits alone) and is left alone. Default 0.1 [STAND-IN].
    pub escape_rate: f64,
    /// *(need)* Largest joint step of the escape target (rad). Default 0.3 [STAND-IN].
    pub escape_step: f64,
    /// Task-space PD gains (`[gains]`).
    pub gains: OscGains,
    /// *(paper)* ε_b: boundary region when the analysis' boundary indicator drops below it.
    /// Default sin 5° = 0.0872 [STAND-IN, theory §6.1].
    pub epsilon_boundary: f64,
    /// ε_i: internal region when the scaled σ̃_min drops below it. Default 0.035
    /// [STAND-IN, §6.1].
    pub epsilon_internal: f64,
    /// Exit hysteresis factor on both borders. Default 1.2 [STAND-IN, §6.1].
    pub hysteresis: f64,
    /// "Boundary excluded" for the internal test: σ̃_min < ε_i only counts as internal when the
    /// boundary indicator is ≥ this multiple of ε_b, or an internal determinant factor is
    /// flagged by the analysis. Default 3 [STAND-IN: on the stand-in arms σ̃_min falls below
    /// ε_i = 0.035 with the elbow about 10° from straight, so an exclusion of 2 (≈ 10°) let the
    /// straightening arm be taken for an internal singularity just before the boundary test
    /// could fire; 3 (≈ 15°) keeps the nearly straight arm on the boundary side of the test].
    pub boundary_exclusion: f64,
    /// Time-to-boundary look-ahead (s): the boundary test also fires when the indicator,
    /// extrapolated with its current rate of decrease, would drop below ε_b within this time
    /// (our addition: the arm may reach the boundary faster than it can brake). Default 0, the
    /// type-II paper's pure threshold: the fold-back starts once the arm is inside the region.
    pub boundary_lookahead: f64,
    /// Fold-back force Jacobian. Default `last_full_rank`.
    pub boundary_jacobian: BoundaryJacobian,
    /// V_max of the saturated fold-back law (m/s). Default 0.2 [STAND-IN].
    pub fold_back_speed: f64,
    /// Target of the fold-back: the first desired point whose elbow indicator is ≥ this
    /// multiple of ε_b. Default 2 [STAND-IN].
    pub fold_back_target: f64,
    /// How far ahead the t2 search looks (s). Default 5.
    pub fold_back_horizon: f64,
    /// Blend time from the path law back to the trajectory (s). Default 0.05 [theory §6.2].
    pub resume_blend: f64,
    /// Joint whose origin is the shoulder centre S. Default: read from the arm
    /// (`singular_analysis::ArmJoints::for_model`: the 3-1-2 geometry, else by the number of joints).
    pub shoulder_joint: Option<usize>,
    /// Joint whose origin is the elbow. Default: read from the arm, as `shoulder_joint`.
    pub elbow_joint: Option<usize>,
    /// Joint whose origin is the wrist centre W. Default: read from the arm, as
    /// `shoulder_joint`.
    pub wrist_joint: Option<usize>,
    /// Null-space potential torque on (switch off to see the difference). Default true.
    pub null_space_motion: bool,
    /// k_V of τ_0 = −k_V ∇V (N·m per unit gradient). Default 2 [STAND-IN].
    pub k_potential: f64,
    /// κ of the symmetry-breaking term `−k_V κ V sign(∇V·ṽ_s) ṽ_s` added to τ_0 (see
    /// [`crate::potential::symmetry_breaking`]); 0 = the pure gradient. Default 1 [STAND-IN].
    pub symmetry_breaking: f64,
    /// K_d of τ_0 = −K_d q̇ in the internal mode (N·m·s/rad). Default 0.15 [STAND-IN: about
    /// critical for the stand-in arm's light q1/q3 null motion].
    pub null_damping: f64,
    /// Blend the full-rank and collapsed torques in the internal mode. Default false.
    pub blend: bool,
    /// Lower end of the blend band as a fraction of ε_i. Default 0.6 [STAND-IN].
    pub blend_low: f64,
    /// Relative eigenvalue floor of the pseudo-inverses. Default 1e-10.
    pub eigen_tolerance: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for OscType2Params {
    fn default() -> Self {
        OscType2Params {
            variant: Type2Variant::Need,
            reach_knee: 0.001,
            reach_indicator: 0.07,
            sigma_floor: 0.005,
            limit_share: 1.2,
            torque_share: 10.0,
            escape: true,
            escape_rate: 0.1,
            escape_step: 0.3,
            gains: OscGains::default(),
            epsilon_boundary: 5f64.to_radians().sin(),
            epsilon_internal: 0.035,
            hysteresis: 1.2,
            boundary_exclusion: 3.0,
            boundary_lookahead: 0.0,
            boundary_jacobian: BoundaryJacobian::LastFullRank,
            fold_back_speed: 0.2,
            fold_back_target: 2.0,
            fold_back_horizon: 5.0,
            resume_blend: 0.05,
            shoulder_joint: None,
            elbow_joint: None,
            wrist_joint: None,
            null_space_motion: true,
            k_potential: 2.0,
            symmetry_breaking: 1.0,
            null_damping: 0.15,
            blend: false,
            blend_low: 0.6,
            eigen_tolerance: 1e-10,
            task: TaskSelection::Full,
        }
    }
}

impl HasGains for OscType2Params {
    fn gains_mut(&mut self) -> &mut OscGains {
        &mut self.gains
    }
}

impl OscType2Params {
    /// The shoulder, elbow and wrist joints: the named ones, the others from `detected`
    /// (`singular_analysis::ArmJoints::for_model`).
    pub fn arm_joints(&self, detected: ArmJoints) -> ArmJoints {
        ArmJoints {
            shoulder: self.shoulder_joint.unwrap_or(detected.shoulder),
            elbow: self.elbow_joint.unwrap_or(detected.elbow),
            wrist: self.wrist_joint.unwrap_or(detected.wrist),
        }
    }

    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field (joint indices against the model in [`OscType2::new`]).
    pub fn validate(&self) -> Result<(), ControllerError> {
        self.osc().validate()?;
        positive("reach_knee", self.reach_knee)?;
        unit_interval("reach_indicator", self.reach_indicator)?;
        positive("sigma_floor", self.sigma_floor)?;
        positive("limit_share", self.limit_share)?;
        positive("torque_share", self.torque_share)?;
        non_negative("escape_rate", self.escape_rate)?;
        positive("escape_step", self.escape_step)?;
        positive("epsilon_boundary", self.epsilon_boundary)?;
        positive("epsilon_internal", self.epsilon_internal)?;
        at_least_one("hysteresis", self.hysteresis)?;
        at_least_one("boundary_exclusion", self.boundary_exclusion)?;
        non_negative("boundary_lookahead", self.boundary_lookahead)?;
        positive("fold_back_speed", self.fold_back_speed)?;
        at_least_one("fold_back_target", self.fold_back_target)?;
        positive("fold_back_horizon", self.fold_back_horizon)?;
        non_negative("resume_blend", self.resume_blend)?;
        non_negative("k_potential", self.k_potential)?;
        non_negative("null_damping", self.null_damping)?;
        non_negative("symmetry_breaking", self.symmetry_breaking)?;
        unit_interval("blend_low", self.blend_low)?;
        Ok(())
    }

    /// The OSC gains part.
    pub fn osc(&self) -> OscParams {
        OscParams {
            gains: self.gains,
            null_damping: self.null_damping,
            eigen_tolerance: self.eigen_tolerance,
            task: self.task,
        }
    }
}
