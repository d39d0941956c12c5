//! The case families of the randomized benchmark: each draws one case (robot, engine, start
//! seed, goal, obstacles) from a random stream. Poses are drawn in joint space on or near the
//! named singular set, so every path passes where it claims to; the start is then solved by
//! inverse kinematics in [`super::generate`] and rejected when unreachable.

use nalgebra::{DVector, Isometry3, UnitQuaternion, Vector3};
use singular_kinematics::KinematicsData;
use singular_model::RobotModel;

use super::geometry::{tip_pose, zeros_in, ArmGeometry};
use super::rng::SplitMix64;
use crate::scenario::Engine;
use crate::singular_lines::SingularSet;

/// The arm a family runs, as the case file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SuiteRobot {
    /// The NTU-like arm with ideal joints (`ntu_arm/ntu_arm_ideal.urdf`).
    NtuIdeal,
    /// The NTU-like arm with its elbow offset and collision geometry (`ntu_arm/ntu_arm.urdf`).
    Ntu,
    /// Universal Robots UR5 (example-robot-data), tip `tool0`.
    Ur5,
    /// Franka Emika Panda (example-robot-data), tip `panda_link8`, fingers locked open.
    Panda,
    /// UFACTORY xArm 7 (example-robot-data), tip `link_eef`, with its URDF joint friction.
    Xarm7,
    /// The PUMA 560 (`puma560/puma560.urdf`).
    Puma560,
    /// The A-arm stand-in with its non-spherical wrist (`a_arm/a_arm.urdf`).
    AArm,
}

impl SuiteRobot {
    /// Its name in tables (`robot_<name>`).
    pub fn name(self) -> &'static str {
        match self {
            SuiteRobot::NtuIdeal | SuiteRobot::Ntu => "ntu_arm",
            SuiteRobot::Ur5 => "ur5",
            SuiteRobot::Panda => "panda",
            SuiteRobot::Xarm7 => "xarm7",
            SuiteRobot::Puma560 => "puma560",
            SuiteRobot::AArm => "a_arm",
        }
    }

    /// The URDF: a path relative to the robots directory, or a `package://` URI found through
    /// the package search path (`--package-path`, `ROS_PACKAGE_PATH`).
    pub fn urdf(self) -> &'static str {
        match self {
            SuiteRobot::NtuIdeal => "ntu_arm/ntu_arm_ideal.urdf",
            SuiteRobot::Ntu => "ntu_arm/ntu_arm.urdf",
            SuiteRobot::Puma560 => "puma560/puma560.urdf",
            SuiteRobot::AArm => "a_arm/a_arm.urdf",
            SuiteRobot::Ur5 => {
                "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
            }
            SuiteRobot::Panda => {
                "package://example-robot-data/robots/panda_description/urdf/panda.urdf"
            }
            SuiteRobot::Xarm7 => {
                "package://example-robot-data/robots/xarm_description/urdf/xarm7.urdf"
            }
        }
    }

    /// Whether the robot is a published arm found through the package path.
    pub fn is_published(self) -> bool {
        self.urdf().starts_with("package://")
    }

    /// Tip link (`None`: the end of the single chain).
    pub fn tip(self) -> Option<&'static str> {
        match self {
            SuiteRobot::NtuIdeal | SuiteRobot::Ntu | SuiteRobot::Puma560 | SuiteRobot::AArm => None,
            SuiteRobot::Ur5 => Some("tool0"),
            SuiteRobot::Panda => Some("panda_link8"),
            SuiteRobot::Xarm7 => Some("link_eef"),
        }
    }

    /// Locked off-chain joints (rad or m).
    pub fn lock(self) -> &'static [(&'static str, f64)] {
        match self {
            SuiteRobot::Panda => &[("panda_finger_joint1", 0.02), ("panda_finger_joint2", 0.02)],
            _ => &[],
        }
    }
}

/// A family of cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Family {
    /// Out past the straight-arm boundary and back, overshoot 0–8 cm.
    BoundaryRadial,
    /// Along the boundary sphere (±3 cm of it), tangentially.
    BoundaryGraze,
    /// To the shoulder-singular point (s2 = 0), rest there, leave along the singular direction.
    ShoulderRest,
    /// A straight line at speed exactly through a shoulder-singular pose.
    ShoulderSpeed,
    /// A chord through a wrist-singular pose (c5 = 0).
    Wrist,
    /// A chord through a pose singular at the shoulder and the wrist at once.
    ShoulderWrist,
    /// The offset arm to and from an almost straight elbow (q4 ∈ [−8°, −1°]), as close to the
    /// elbow-internal zero f1 (q4 = +4.2°, beyond the limit) as the joint range allows.
    ElbowOffset,
    /// [`Family::BoundaryRadial`] in rapier.
    BoundaryRadialRapier,
    /// [`Family::ShoulderRest`] in rapier.
    ShoulderRestRapier,
    /// Rapier: press 2–4 mm into a wall and wipe along it through the shoulder-singular point.
    ContactWipe,
    /// [`Family::BoundaryGraze`] in rapier.
    BoundaryGrazeRapier,
    /// [`Family::ShoulderSpeed`] in rapier.
    ShoulderSpeedRapier,
    /// [`Family::Wrist`] in rapier.
    WristRapier,
    /// [`Family::ShoulderWrist`] in rapier.
    ShoulderWristRapier,
    /// [`Family::ElbowOffset`] in rapier.
    ElbowOffsetRapier,
    /// UR5: a chord through a wrist-singular pose (wrist_2 = 0), orientation held.
    Ur5Wrist,
    /// [`Family::Ur5Wrist`] in rapier.
    Ur5WristRapier,
    /// UR5: out past its stretched elbow (elbow = 0) and back, overshoot 0–6 cm.
    Ur5Elbow,
    /// [`Family::Ur5Elbow`] in rapier.
    Ur5ElbowRapier,
    /// Panda (fingers locked): out past its stretched elbow and back, overshoot 0–6 cm.
    PandaElbow,
    /// [`Family::PandaElbow`] in rapier.
    PandaElbowRapier,
    /// xArm 7 with its URDF joint friction: out past its stretched elbow and back.
    Xarm7Elbow,
    /// [`Family::Xarm7Elbow`] in rapier.
    Xarm7ElbowRapier,
    /// Velocity-level methods on lines exactly through a PUMA 560 wrist-singular pose (q5 = 0).
    ThroughPumaWrist,
    /// The same through an NTU-arm shoulder-singular pose (s2 = 0).
    ThroughNtuShoulder,
    /// The same through an A-arm wrist-singular pose (s5 = 0).
    ThroughAArmWrist,
    /// The same through an A-arm shoulder-singular pose (φ = 0, by Newton on det J over joint 2).
    ThroughAArmShoulder,
    /// The same through an NTU-arm wrist-singular pose (c5 = 0), the line's direction drawn in
    /// range J there (from these poses the generator finds no line along a blocked direction).
    ThroughNtuWrist,
}

impl Family {
    /// Every family, in report order.
    pub const ALL: [Family; 28] = [
        Family::BoundaryRadial,
        Family::BoundaryGraze,
        Family::ShoulderRest,
        Family::ShoulderSpeed,
        Family::Wrist,
        Family::ShoulderWrist,
        Family::ElbowOffset,
        Family::BoundaryRadialRapier,
        Family::ShoulderRestRapier,
        Family::ContactWipe,
        Family::BoundaryGrazeRapier,
        Family::ShoulderSpeedRapier,
        Family::WristRapier,
        Family::ShoulderWristRapier,
        Family::ElbowOffsetRapier,
        Family::Ur5Wrist,
        Family::Ur5WristRapier,
        Family::Ur5Elbow,
        Family::Ur5ElbowRapier,
        Family::PandaElbow,
        Family::PandaElbowRapier,
        Family::Xarm7Elbow,
        Family::Xarm7ElbowRapier,
        Family::ThroughPumaWrist,
        Family::ThroughNtuShoulder,
        Family::ThroughAArmWrist,
        Family::ThroughAArmShoulder,
        Family::ThroughNtuWrist,
    ];

    /// Its name in files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Family::BoundaryRadial => "boundary_radial",
            Family::BoundaryGraze => "boundary_graze",
            Family::ShoulderRest => "shoulder_rest",
            Family::ShoulderSpeed => "shoulder_speed",
            Family::Wrist => "wrist",
            Family::ShoulderWrist => "shoulder_wrist",
            Family::ElbowOffset => "elbow_offset",
            Family::BoundaryRadialRapier => "boundary_radial_rapier",
            Family::ShoulderRestRapier => "shoulder_rest_rapier",
            Family::ContactWipe => "contact_wipe",
            Family::BoundaryGrazeRapier => "boundary_graze_rapier",
            Family::ShoulderSpeedRapier => "shoulder_speed_rapier",
            Family::WristRapier => "wrist_rapier",
            Family::ShoulderWristRapier => "shoulder_wrist_rapier",
            Family::ElbowOffsetRapier => "elbow_offset_rapier",
            Family::Ur5Wrist => "ur5_wrist",
            Family::Ur5WristRapier => "ur5_wrist_rapier",
            Family::Ur5Elbow => "ur5_elbow",
            Family::Ur5ElbowRapier => "ur5_elbow_rapier",
            Family::PandaElbow => "panda_elbow",
            Family::PandaElbowRapier => "panda_elbow_rapier",
            Family::Xarm7Elbow => "xarm7_elbow",
            Family::Xarm7ElbowRapier => "xarm7_elbow_rapier",
            Family::ThroughPumaWrist => "through_puma_wrist",
            Family::ThroughNtuShoulder => "through_ntu_shoulder",
            Family::ThroughAArmWrist => "through_a_arm_wrist",
            Family::ThroughAArmShoulder => "through_a_arm_shoulder",
            Family::ThroughNtuWrist => "through_ntu_wrist",
        }
    }

    /// By name.
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.iter().copied().find(|f| f.name() == name)
    }

    /// The ideal-engine family whose cases this rapier family re-runs (the same draws, so case
    /// `k` of both is the same path), if it is such a twin.
    pub fn twin_of(self) -> Option<Family> {
        Some(match self {
            Family::BoundaryRadialRapier => Family::BoundaryRadial,
            Family::ShoulderRestRapier => Family::ShoulderRest,
            Family::BoundaryGrazeRapier => Family::BoundaryGraze,
            Family::ShoulderSpeedRapier => Family::ShoulderSpeed,
            Family::WristRapier => Family::Wrist,
            Family::ShoulderWristRapier => Family::ShoulderWrist,
            Family::ElbowOffsetRapier => Family::ElbowOffset,
            Family::Ur5WristRapier => Family::Ur5Wrist,
            Family::Ur5ElbowRapier => Family::Ur5Elbow,
            Family::PandaElbowRapier => Family::PandaElbow,
            Family::Xarm7ElbowRapier => Family::Xarm7Elbow,
            _ => return None,
        })
    }

    /// The family whose draw this one makes (itself, or the ideal family it twins).
    pub fn draw(self) -> Family {
        self.twin_of().unwrap_or(self)
    }

    /// Engine.
    pub fn engine(self) -> Engine {
        if self == Family::ContactWipe || self.twin_of().is_some() {
            Engine::Rapier
        } else {
            Engine::Ideal
        }
    }

    /// The arm.
    pub fn robot(self) -> SuiteRobot {
        match self.draw() {
            Family::ElbowOffset | Family::ContactWipe => SuiteRobot::Ntu,
            Family::Ur5Wrist | Family::Ur5Elbow => SuiteRobot::Ur5,
            Family::PandaElbow => SuiteRobot::Panda,
            Family::Xarm7Elbow => SuiteRobot::Xarm7,
            Family::ThroughPumaWrist => SuiteRobot::Puma560,
            Family::ThroughAArmWrist | Family::ThroughAArmShoulder => SuiteRobot::AArm,
            _ => SuiteRobot::NtuIdeal,
        }
    }

    /// Whether the family runs the velocity-level methods and is judged by its path
    /// (the `through` report) rather than by the torque laws' timed error.
    pub fn velocity_level(self) -> bool {
        matches!(
            self,
            Family::ThroughPumaWrist
                | Family::ThroughNtuShoulder
                | Family::ThroughAArmWrist
                | Family::ThroughAArmShoulder
                | Family::ThroughNtuWrist
        )
    }

    /// Whether a controller of `kind` runs on this family's cases.
    pub fn runs(self, kind: &str) -> bool {
        super::through::THROUGH_KINDS.contains(&kind) == self.velocity_level()
    }

    /// Whether the path leaves (or grazes) the workspace, so an unavoidable error is reported.
    pub fn is_boundary(self) -> bool {
        matches!(
            self.draw(),
            Family::BoundaryRadial
                | Family::BoundaryGraze
                | Family::ElbowOffset
                | Family::Ur5Elbow
                | Family::PandaElbow
                | Family::Xarm7Elbow
        )
    }
}

/// A goal as the generator writes it (world frame, fixed orientation).
#[derive(Debug, Clone)]
pub enum GoalDraft {
    /// `kind = "waypoints"`, `from_start = false`.
    Waypoints {
        /// Points (m).
        points: Vec<Vector3<f64>>,
        /// One per leg (s).
        durations: Vec<f64>,
    },
    /// `kind = "line"`.
    Line {
        /// From (m).
        from: Vector3<f64>,
        /// To (m).
        to: Vector3<f64>,
        /// Duration (s).
        duration: f64,
        /// Hold before (s).
        start_time: f64,
        /// End orientation (world_from_tip), interpolated from the case's orientation; `None`:
        /// held.
        to_orientation: Option<UnitQuaternion<f64>>,
    },
}

/// A wall: a box whose face through `surface` has outward normal `-normal`.
#[derive(Debug, Clone)]
pub struct WallDraft {
    /// A point of the face the arm touches (m).
    pub surface: Vector3<f64>,
    /// Unit normal pointing into the wall.
    pub normal: Vector3<f64>,
}

/// One drawn case before its start is solved.
#[derive(Debug, Clone)]
pub struct CaseDraft {
    /// Seed configuration of the start IK (rad).
    pub seed_q: Vec<f64>,
    /// Desired orientation (world_from_tip), held fixed.
    pub orientation: UnitQuaternion<f64>,
    /// The path.
    pub goal: GoalDraft,
    /// Simulated time (s).
    pub duration: f64,
    /// Obstacles.
    pub wall: Option<WallDraft>,
}

/// Shared state of one draw.
pub struct Draw<'a> {
    /// Arm model of the family.
    pub model: &'a RobotModel,
    /// Its geometry (3-1-2 arms; `None` for the published arms).
    pub geo: Option<&'a ArmGeometry>,
    /// Random stream.
    pub rng: SplitMix64,
    kin: KinematicsData,
}

impl<'a> Draw<'a> {
    /// A draw on `model` from `rng`.
    pub fn new(model: &'a RobotModel, geo: Option<&'a ArmGeometry>, rng: SplitMix64) -> Self {
        Draw {
            model,
            geo,
            rng,
            kin: KinematicsData::new(model),
        }
    }

    pub(super) fn deg(&mut self, lo: f64, hi: f64) -> f64 {
        self.rng.range(lo, hi).to_radians()
    }

    pub(super) fn sign(&mut self) -> f64 {
        if self.rng.uniform() < 0.5 {
            -1.0
        } else {
            1.0
        }
    }

    /// A configuration away from every singular set: shoulder and wrist factors ≥ 30 % of
    /// their amplitude, elbow in `elbow_deg`.
    fn regular_q(&mut self, geo: &ArmGeometry, elbow_deg: (f64, f64)) -> DVector<f64> {
        let st = &geo.structure;
        loop {
            let q = DVector::from_vec(vec![
                self.deg(-70.0, 70.0),
                self.sign() * self.deg(25.0, 110.0),
                self.deg(-90.0, 90.0),
                self.deg(elbow_deg.0, elbow_deg.1),
                self.sign() * self.deg(20.0, 160.0),
                self.deg(-60.0, 60.0),
            ]);
            let ok =
                |f: &singular_analysis::Sinusoid, x: f64| f.eval(x).abs() >= 0.3 * f.amplitude();
            if ok(&st.shoulder, q[1]) && ok(&st.wrist, q[4]) {
                return q;
            }
        }
    }

    /// Sets joint `j` to a random zero of `factor` within its limits (None when it has none).
    fn on_zero(
        &mut self,
        q: &mut DVector<f64>,
        j: usize,
        factor: singular_analysis::Sinusoid,
    ) -> Option<()> {
        let l = &self.model.joints()[j].limits;
        let z = zeros_in(&factor, l.lower, l.upper);
        if z.is_empty() {
            return None;
        }
        let k = (self.rng.uniform() * z.len() as f64) as usize;
        q[j] = z[k.min(z.len() - 1)];
        Some(())
    }

    pub(super) fn pose(&mut self, q: &DVector<f64>) -> Isometry3<f64> {
        tip_pose(self.model, &mut self.kin, q)
    }

    /// World origin of joint `i` at the last pose (m).
    pub(super) fn body_pos(&self, i: usize) -> Vector3<f64> {
        self.kin.body_pos[i]
    }

    /// Wrist centre at the last pose (the point the two wrist axes share).
    fn wrist_centre(&self) -> Vector3<f64> {
        let (o4, z4, o5, z5) = (
            self.kin.body_pos[4],
            self.kin.axis_world[4].normalize(),
            self.kin.body_pos[5],
            self.kin.axis_world[5].normalize(),
        );
        let n = z4.cross(&z5);
        let nn = n.norm_squared().max(1e-18);
        let t4 = (o5 - o4).cross(&z5).dot(&n) / nn;
        o4 + z4 * t4
    }

    /// Linear part of the weakest output direction of the tip Jacobian at the last pose,
    /// normalised (a random direction when that mode is purely angular).
    fn singular_direction(&mut self) -> Vector3<f64> {
        let j = nalgebra::DMatrix::from_fn(6, self.model.dof(), |r, c| self.kin.jacobian[(r, c)]);
        let svd = j.svd(true, false);
        let u = svd.u.expect("requested U");
        let (k, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |b, (i, s)| if *s < b.1 { (i, *s) } else { b },
                );
        let lin = Vector3::new(u[(0, k)], u[(1, k)], u[(2, k)]);
        if lin.norm() > 0.2 {
            lin.normalize()
        } else {
            self.rng.unit3()
        }
    }

    pub(super) fn perpendicular(&mut self, to: &Vector3<f64>) -> Vector3<f64> {
        loop {
            let r = self.rng.unit3();
            let p = r - to * r.dot(to);
            if p.norm() > 0.3 {
                return p.normalize();
            }
        }
    }

    fn seed_near(&mut self, q: &DVector<f64>) -> Vec<f64> {
        q.iter().map(|x| x + self.deg(-4.0, 4.0)).collect()
    }

    pub(super) fn draft(
        &mut self,
        q: &DVector<f64>,
        orientation: UnitQuaternion<f64>,
        goal: GoalDraft,
    ) -> CaseDraft {
        let end = match &goal {
            GoalDraft::Waypoints { durations, .. } => durations.iter().sum::<f64>(),
            GoalDraft::Line {
                duration,
                start_time,
                ..
            } => duration + start_time,
        };
        CaseDraft {
            seed_q: self.seed_near(q),
            orientation,
            goal,
            duration: ((end + 0.3) * 1000.0).round() / 1000.0,
            wall: None,
        }
    }

    /// Draws one case of `family`, or `None` when this draw is unusable.
    pub fn case(&mut self, family: Family) -> Option<CaseDraft> {
        let geo = self.geo;
        match family.draw() {
            Family::Ur5Wrist => self.published_wrist(&super::published::UR5),
            Family::Ur5Elbow => self.published_stretch(&super::published::UR5),
            Family::PandaElbow => self.published_stretch(&super::published::PANDA),
            Family::Xarm7Elbow => self.published_stretch(&super::published::XARM7),
            Family::ThroughPumaWrist => self.through(
                SingularSet::Joint {
                    index: 4,
                    value: 0.0,
                },
                false,
            ),
            Family::ThroughNtuShoulder => self.through(
                SingularSet::Joint {
                    index: 1,
                    value: 0.0,
                },
                false,
            ),
            Family::ThroughAArmWrist => self.through(
                SingularSet::Joint {
                    index: 4,
                    value: 0.0,
                },
                false,
            ),
            Family::ThroughAArmShoulder => {
                self.through(SingularSet::DetZero { joints: vec![1] }, false)
            }
            Family::ThroughNtuWrist => self.through(
                SingularSet::Joint {
                    index: 4,
                    value: std::f64::consts::FRAC_PI_2,
                },
                true,
            ),
            f => {
                let geo = geo?;
                match f {
                    Family::BoundaryRadial => self.boundary_radial(geo),
                    Family::BoundaryGraze => self.boundary_graze(geo),
                    Family::ShoulderRest => self.shoulder_rest(geo),
                    Family::ShoulderSpeed => self.shoulder_speed(geo),
                    Family::Wrist => self.chord(geo, false, true),
                    Family::ShoulderWrist => self.chord(geo, true, true),
                    Family::ElbowOffset => self.elbow_offset(geo),
                    _ => self.contact_wipe(geo),
                }
            }
        }
    }

    fn boundary_radial(&mut self, geo: &ArmGeometry) -> Option<CaseDraft> {
        let q = self.regular_q(geo, (-100.0, -40.0));
        let t = self.pose(&q);
        let (p0, w) = (t.translation.vector, self.wrist_centre());
        let s = geo.structure.shoulder_centre;
        let u = (w - s).normalize();
        let overshoot = self.rng.range(0.0, 0.08);
        let w_out = s + u * (geo.wrist_reach + overshoot);
        Some(self.out_and_back(&q, t.rotation, p0, p0 + (w_out - w)))
    }

    /// `p0 → p_out → p0` at 0.6–1.2 s per leg, orientation held.
    pub(super) fn out_and_back(
        &mut self,
        q: &DVector<f64>,
        rot: UnitQuaternion<f64>,
        p0: Vector3<f64>,
        p_out: Vector3<f64>,
    ) -> CaseDraft {
        let durations = vec![self.rng.range(0.6, 1.2), self.rng.range(0.6, 1.2)];
        self.draft(
            q,
            rot,
            GoalDraft::Waypoints {
                points: vec![p0, p_out, p0],
                durations,
            },
        )
    }

    fn boundary_graze(&mut self, geo: &ArmGeometry) -> Option<CaseDraft> {
        let q = self.regular_q(geo, (-70.0, -40.0));
        let t = self.pose(&q);
        let (p0, w) = (t.translation.vector, self.wrist_centre());
        let s = geo.structure.shoulder_centre;
        let u = (w - s).normalize();
        let tangent = self.perpendicular(&u);
        let m = s + u * (geo.wrist_reach + self.rng.range(-0.03, 0.03));
        let half = self.rng.range(0.05, 0.12);
        let b = p0 + (m - tangent * half - w);
        let c = p0 + (m + tangent * half - w);
        let durations = vec![
            self.rng.range(0.6, 0.9),
            self.rng.range(0.6, 1.0),
            self.rng.range(0.6, 0.9),
        ];
        Some(self.draft(
            &q,
            t.rotation,
            GoalDraft::Waypoints {
                points: vec![p0, b, c, p0],
                durations,
            },
        ))
    }

    /// A shoulder-singular configuration (s2 = 0) with the wrist and elbow regular.
    fn shoulder_singular_q(&mut self, geo: &ArmGeometry) -> Option<DVector<f64>> {
        let mut q = self.regular_q(geo, (-120.0, -40.0));
        let f = geo.structure.shoulder;
        self.on_zero(&mut q, 1, f)?;
        Some(q)
    }

    fn shoulder_rest(&mut self, geo: &ArmGeometry) -> Option<CaseDraft> {
        let q = self.shoulder_singular_q(geo)?;
        let t = self.pose(&q);
        let p = t.translation.vector;
        let leave = self.singular_direction();
        let approach = self.perpendicular(&leave);
        let a = p - approach * self.rng.range(0.04, 0.1);
        let b = p + leave * self.sign() * self.rng.range(0.05, 0.12);
        let durations = vec![
            self.rng.range(0.6, 0.9),
            self.rng.range(0.2, 0.6),
            self.rng.range(0.6, 0.9),
        ];
        Some(self.draft(
            &q,
            t.rotation,
            GoalDraft::Waypoints {
                points: vec![a, p, p, b],
                durations,
            },
        ))
    }

    pub(super) fn line_through(
        &mut self,
        q: &DVector<f64>,
        p: Vector3<f64>,
        dir: Vector3<f64>,
        speed: (f64, f64),
        rot: UnitQuaternion<f64>,
    ) -> CaseDraft {
        let half = self.rng.range(0.06, 0.15);
        let v = self.rng.range(speed.0, speed.1);
        let duration = ((2.0 * half / v) * 1000.0).round() / 1000.0;
        self.draft(
            q,
            rot,
            GoalDraft::Line {
                from: p - dir * half,
                to: p + dir * half,
                duration,
                start_time: 0.2,
                to_orientation: None,
            },
        )
    }

    fn shoulder_speed(&mut self, geo: &ArmGeometry) -> Option<CaseDraft> {
        let q = self.shoulder_singular_q(geo)?;
        let t = self.pose(&q);
        let dir = if self.rng.uniform() < 0.5 {
            self.singular_direction()
        } else {
            self.rng.unit3()
        };
        Some(self.line_through(&q, t.translation.vector, dir, (0.2, 0.6), t.rotation))
    }

    fn chord(&mut self, geo: &ArmGeometry, shoulder: bool, wrist: bool) -> Option<CaseDraft> {
        let mut q = self.regular_q(geo, (-120.0, -40.0));
        if shoulder {
            let f = geo.structure.shoulder;
            self.on_zero(&mut q, 1, f)?;
        }
        if wrist {
            let f = geo.structure.wrist;
            self.on_zero(&mut q, 4, f)?;
        }
        let t = self.pose(&q);
        let dir = self.rng.unit3();
        Some(self.line_through(&q, t.translation.vector, dir, (0.1, 0.4), t.rotation))
    }

    fn elbow_offset(&mut self, geo: &ArmGeometry) -> Option<CaseDraft> {
        let mut q = self.regular_q(geo, (-60.0, -40.0));
        q[3] = self.deg(-8.0, -1.0);
        let t = self.pose(&q);
        let (p, w) = (t.translation.vector, self.wrist_centre());
        let u = (w - geo.structure.shoulder_centre).normalize();
        let tangent = self.perpendicular(&u);
        let alpha = self.deg(30.0, 75.0);
        let len = self.rng.range(0.05, 0.12);
        let a = p + (-u * alpha.cos() + tangent * alpha.sin()) * len;
        let b = p + (-u * alpha.cos() - tangent * alpha.sin()) * len;
        let durations = vec![
            self.rng.range(0.5, 0.9),
            self.rng.range(0.1, 0.4),
            self.rng.range(0.5, 0.9),
        ];
        Some(self.draft(
            &q,
            t.rotation,
            GoalDraft::Waypoints {
                points: vec![a, p, p, b],
                durations,
            },
        ))
    }

    fn contact_wipe(&mut self, geo: &ArmGeometry) -> Option<CaseDraft> {
        let q = self.shoulder_singular_q(geo)?;
        let t = self.pose(&q);
        let p = t.translation.vector;
        let normal = t.rotation * Vector3::x();
        // the arm must stay on the free side of the wall
        if self
            .kin
            .body_pos
            .iter()
            .any(|o| (o - p).dot(&normal) > -0.04)
        {
            return None;
        }
        let s = self.singular_direction();
        let along = s - normal * s.dot(&normal);
        if along.norm() < 0.3 {
            return None;
        }
        let along = along.normalize();
        let half = self.rng.range(0.06, 0.1);
        let depth = self.rng.range(0.002, 0.004);
        let points = vec![
            p - normal * 0.003 - along * half,
            p + normal * depth - along * half,
            p + normal * depth + along * half,
        ];
        let durations = vec![0.3, self.rng.range(1.2, 1.8)];
        let mut d = self.draft(
            &q,
            t.rotation,
            GoalDraft::Waypoints {
                points: points.clone(),
                durations,
            },
        );
        d.seed_q = q.iter().copied().collect();
        d.wall = Some(WallDraft { surface: p, normal });
        Some(d)
    }
}
