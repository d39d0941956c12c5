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
}

impl Family {
    /// Every family, in report order.
    pub const ALL: [Family; 10] = [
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
        }
    }

    /// By name.
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.iter().copied().find(|f| f.name() == name)
    }

    /// Engine.
    pub fn engine(self) -> Engine {
        match self {
            Family::BoundaryRadialRapier | Family::ShoulderRestRapier | Family::ContactWipe => {
                Engine::Rapier
            }
            _ => Engine::Ideal,
        }
    }

    /// URDF, relative to the robots directory.
    pub fn robot(self) -> &'static str {
        match self {
            Family::ElbowOffset | Family::ContactWipe => "ntu_arm/ntu_arm.urdf",
            _ => "ntu_arm/ntu_arm_ideal.urdf",
        }
    }

    /// Whether the path leaves (or grazes) the workspace, so an unavoidable error is reported.
    pub fn is_boundary(self) -> bool {
        matches!(
            self,
            Family::BoundaryRadial
                | Family::BoundaryGraze
                | Family::BoundaryRadialRapier
                | Family::ElbowOffset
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
    /// Its geometry.
    pub geo: &'a ArmGeometry,
    /// Random stream.
    pub rng: SplitMix64,
    kin: KinematicsData,
}

impl<'a> Draw<'a> {
    /// A draw on `model` from `rng`.
    pub fn new(model: &'a RobotModel, geo: &'a ArmGeometry, rng: SplitMix64) -> Self {
        Draw {
            model,
            geo,
            rng,
            kin: KinematicsData::new(model),
        }
    }

    fn deg(&mut self, lo: f64, hi: f64) -> f64 {
        self.rng.range(lo, hi).to_radians()
    }

    fn sign(&mut self) -> f64 {
        if self.rng.uniform() < 0.5 {
            -1.0
        } else {
            1.0
        }
    }

    /// A configuration away from every singular set: shoulder and wrist factors ≥ 30 % of
    /// their amplitude, elbow in `elbow_deg`.
    fn regular_q(&mut self, elbow_deg: (f64, f64)) -> DVector<f64> {
        let st = &self.geo.structure;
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

    fn pose(&mut self, q: &DVector<f64>) -> Isometry3<f64> {
        tip_pose(self.model, &mut self.kin, q)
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

    fn perpendicular(&mut self, to: &Vector3<f64>) -> Vector3<f64> {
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

    fn draft(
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
        match family {
            Family::BoundaryRadial | Family::BoundaryRadialRapier => self.boundary_radial(),
            Family::BoundaryGraze => self.boundary_graze(),
            Family::ShoulderRest | Family::ShoulderRestRapier => self.shoulder_rest(),
            Family::ShoulderSpeed => self.shoulder_speed(),
            Family::Wrist => self.chord(false, true),
            Family::ShoulderWrist => self.chord(true, true),
            Family::ElbowOffset => self.elbow_offset(),
            Family::ContactWipe => self.contact_wipe(),
        }
    }

    fn boundary_radial(&mut self) -> Option<CaseDraft> {
        let q = self.regular_q((-100.0, -40.0));
        let t = self.pose(&q);
        let (p0, w) = (t.translation.vector, self.wrist_centre());
        let s = self.geo.structure.shoulder_centre;
        let u = (w - s).normalize();
        let overshoot = self.rng.range(0.0, 0.08);
        let w_out = s + u * (self.geo.wrist_reach + overshoot);
        let p_out = p0 + (w_out - w);
        let durations = vec![self.rng.range(0.6, 1.2), self.rng.range(0.6, 1.2)];
        Some(self.draft(
            &q,
            t.rotation,
            GoalDraft::Waypoints {
                points: vec![p0, p_out, p0],
                durations,
            },
        ))
    }

    fn boundary_graze(&mut self) -> Option<CaseDraft> {
        let q = self.regular_q((-70.0, -40.0));
        let t = self.pose(&q);
        let (p0, w) = (t.translation.vector, self.wrist_centre());
        let s = self.geo.structure.shoulder_centre;
        let u = (w - s).normalize();
        let tangent = self.perpendicular(&u);
        let m = s + u * (self.geo.wrist_reach + self.rng.range(-0.03, 0.03));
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
    fn shoulder_singular_q(&mut self) -> Option<DVector<f64>> {
        let mut q = self.regular_q((-120.0, -40.0));
        let f = self.geo.structure.shoulder;
        self.on_zero(&mut q, 1, f)?;
        Some(q)
    }

    fn shoulder_rest(&mut self) -> Option<CaseDraft> {
        let q = self.shoulder_singular_q()?;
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

    fn line_through(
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
            },
        )
    }

    fn shoulder_speed(&mut self) -> Option<CaseDraft> {
        let q = self.shoulder_singular_q()?;
        let t = self.pose(&q);
        let dir = if self.rng.uniform() < 0.5 {
            self.singular_direction()
        } else {
            self.rng.unit3()
        };
        Some(self.line_through(&q, t.translation.vector, dir, (0.2, 0.6), t.rotation))
    }

    fn chord(&mut self, shoulder: bool, wrist: bool) -> Option<CaseDraft> {
        let mut q = self.regular_q((-120.0, -40.0));
        if shoulder {
            let f = self.geo.structure.shoulder;
            self.on_zero(&mut q, 1, f)?;
        }
        if wrist {
            let f = self.geo.structure.wrist;
            self.on_zero(&mut q, 4, f)?;
        }
        let t = self.pose(&q);
        let dir = self.rng.unit3();
        Some(self.line_through(&q, t.translation.vector, dir, (0.1, 0.4), t.rotation))
    }

    fn elbow_offset(&mut self) -> Option<CaseDraft> {
        let mut q = self.regular_q((-60.0, -40.0));
        q[3] = self.deg(-8.0, -1.0);
        let t = self.pose(&q);
        let (p, w) = (t.translation.vector, self.wrist_centre());
        let u = (w - self.geo.structure.shoulder_centre).normalize();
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

    fn contact_wipe(&mut self) -> Option<CaseDraft> {
        let q = self.shoulder_singular_q()?;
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
