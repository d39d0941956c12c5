//! Time-parametrised references: minimum-jerk lines (fixed or slerped orientation), piecewise
//! lines through waypoints (dwell, back-and-forth), circles and holds.
//!
//! Every trajectory evaluates `t => (pose, twist, acceleration)` in the world frame, twist and
//! acceleration linear first, without allocating. Before its start time a trajectory holds its
//! first sample (zero velocity), after its end it holds its last.

use nalgebra::{Rotation3, Unit, Vector3, Vector6};

/// One sample of a reference: desired tip pose, twist and acceleration, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Desired tip position p_d (m).
    pub position: Vector3<f64>,
    /// Desired tip orientation R_d (world_from_tip).
    pub rotation: Rotation3<f64>,
    /// Desired linear velocity ṗ_d (m/s).
    pub velocity: Vector3<f64>,
    /// Desired angular velocity ω_d (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// Desired linear acceleration p̈_d (m/s²).
    pub acceleration: Vector3<f64>,
    /// Desired angular acceleration ω̇_d (rad/s²).
    pub angular_acceleration: Vector3<f64>,
}

impl Reference {
    /// A pose at rest.
    pub fn at_rest(position: Vector3<f64>, rotation: Rotation3<f64>) -> Self {
        Reference {
            position,
            rotation,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }

    /// Desired twist `(v_d; ω_d)`, linear first.
    pub fn twist(&self) -> Vector6<f64> {
        stack(&self.velocity, &self.angular_velocity)
    }

    /// Desired acceleration `(a_d; α_d)`, linear first.
    pub fn acceleration6(&self) -> Vector6<f64> {
        stack(&self.acceleration, &self.angular_acceleration)
    }
}

/// `(a; b)` as a 6-vector.
pub(crate) fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Anything that gives a reference at time t. Implementations must not allocate in `sample`.
pub trait Trajectory {
    /// `t => reference` (world frame).
    fn sample(&self, t: f64) -> Reference;
    /// Time (s) after which the reference is constant.
    fn end_time(&self) -> f64;
}

/// Minimum-jerk time scaling `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, τ = (t − t0)/T clamped to [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinJerk {
    /// Start time t0 (s).
    pub start: f64,
    /// Duration T (s), > 0.
    pub duration: f64,
}

impl MinJerk {
    /// `t => (s, ṡ, s̈)`.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let d = self.duration.max(1e-12);
        let tau = (t - self.start) / d;
        if !(tau > 0.0) {
            return (0.0, 0.0, 0.0);
        }
        if tau >= 1.0 {
            return (1.0, 0.0, 0.0);
        }
        let t2 = tau * tau;
        let t3 = t2 * tau;
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let sd = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / d;
        let sdd = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (d * d);
        (s, sd, sdd)
    }

    /// End time t0 + T.
    pub fn end(&self) -> f64 {
        self.start + self.duration
    }
}

/// Orientation along a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrientationProfile {
    /// Constant R_d.
    Fixed(Rotation3<f64>),
    /// Slerp from R0 to R1 with the same time scaling as the position:
    /// `R(s) = R0 exp(s log(R0ᵀ R1))`.
    Slerp {
        /// Start orientation.
        from: Rotation3<f64>,
        /// Rotation vector `log(R0ᵀ R1)` in the start frame (rad).
        body_rotvec: Vector3<f64>,
    },
}

impl OrientationProfile {
    /// Slerp from `from` to `to`.
    pub fn slerp(from: Rotation3<f64>, to: Rotation3<f64>) -> Self {
        let body_rotvec = (from.transpose() * to).scaled_axis();
        OrientationProfile::Slerp { from, body_rotvec }
    }

    /// `(s, ṡ, s̈) => (R, ω, ω̇)`.
    fn eval(&self, s: f64, sd: f64, sdd: f64) -> (Rotation3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            OrientationProfile::Fixed(r) => (*r, Vector3::zeros(), Vector3::zeros()),
            OrientationProfile::Slerp { from, body_rotvec } => {
                let r = from * Rotation3::new(body_rotvec * s);
                let axis_world = from * body_rotvec;
                (r, axis_world * sd, axis_world * sdd)
            }
        }
    }

    /// Orientation at the start.
    pub fn start(&self) -> Rotation3<f64> {
        self.eval(0.0, 0.0, 0.0).0
    }
}

/// Straight line `p(t) = p0 + s(t)(p1 − p0)` with minimum-jerk timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Start position (m, world).
    pub from: Vector3<f64>,
    /// End position (m, world).
    pub to: Vector3<f64>,
    /// Time scaling.
    pub timing: MinJerk,
    /// Orientation profile.
    pub orientation: OrientationProfile,
}

impl Trajectory for Line {
    fn sample(&self, t: f64) -> Reference {
        let (s, sd, sdd) = self.timing.eval(t);
        let d = self.to - self.from;
        let (r, w, wd) = self.orientation.eval(s, sd, sdd);
        Reference {
            position: self.from + d * s,
            rotation: r,
            velocity: d * sd,
            angular_velocity: w,
            acceleration: d * sdd,
            angular_acceleration: wd,
        }
    }

    fn end_time(&self) -> f64 {
        self.timing.end()
    }
}

/// One leg of a [`Waypoints`] trajectory: a minimum-jerk line, then a dwell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// The line (absolute timing).
    pub line: Line,
    /// Dwell after the line (s).
    pub dwell: f64,
}

/// Piecewise minimum-jerk lines through waypoints, each followed by a dwell; stops at every
/// waypoint (velocity and acceleration are zero there, so the pieces join smoothly).
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    segments: Vec<Segment>,
    rest: Reference,
}

impl Waypoints {
    /// Builds the legs `points[0] → points[1] → …` with `durations[i]` for leg i and `dwell`
    /// after every leg, starting at `start_time`, at fixed orientation `rotation`. With
    /// `back_and_forth` the reversed legs are appended (out and back).
    pub fn new(
        points: &[Vector3<f64>],
        durations: &[f64],
        dwell: f64,
        back_and_forth: bool,
        start_time: f64,
        rotation: Rotation3<f64>,
    ) -> Self {
        let mut legs: Vec<(Vector3<f64>, Vector3<f64>, f64)> = points
            .windows(2)
            .zip(
                durations
                    .iter()
                    .chain(std::iter::repeat(durations.last().unwrap_or(&1.0))),
            )
            .map(|(w, &d)| (w[0], w[1], d))
            .collect();
        if back_and_forth {
            let back: Vec<_> = legs.iter().rev().map(|&(a, b, d)| (b, a, d)).collect();
            legs.extend(back);
        }
        let mut t = start_time;
        let mut segments = Vec::with_capacity(legs.len());
        for (a, b, d) in legs {
            segments.push(Segment {
                line: Line {
                    from: a,
                    to: b,
                    timing: MinJerk {
                        start: t,
                        duration: d,
                    },
                    orientation: OrientationProfile::Fixed(rotation),
                },
                dwell,
            });
            t += d + dwell;
        }
        let first = points.first().copied().unwrap_or_else(Vector3::zeros);
        Waypoints {
            segments,
            rest: Reference::at_rest(first, rotation),
        }
    }

    /// The legs.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
}

impl Trajectory for Waypoints {
    fn sample(&self, t: f64) -> Reference {
        let mut out = self.rest;
        for seg in &self.segments {
            if t < seg.line.timing.start {
                break;
            }
            out = seg.line.sample(t);
        }
        out
    }

    fn end_time(&self) -> f64 {
        self.segments
            .last()
            .map(|s| s.line.timing.end() + s.dwell)
            .unwrap_or(0.0)
    }
}

/// Circle `p = c + r (cos θ e1 + sin θ e2)` with `θ(t) = θ0 + 2π·revolutions·s(t)` (minimum-jerk
/// in angle, so it starts and stops at rest), fixed orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre (m, world).
    pub center: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
    /// In-plane unit vector at θ = 0.
    pub e1: Vector3<f64>,
    /// In-plane unit vector at θ = π/2 (`normal × e1`).
    pub e2: Vector3<f64>,
    /// Start angle θ0 (rad).
    pub start_angle: f64,
    /// Number of revolutions (may be fractional or negative).
    pub revolutions: f64,
    /// Time scaling.
    pub timing: MinJerk,
    /// Fixed orientation.
    pub rotation: Rotation3<f64>,
}

impl Circle {
    /// Circle about `normal` (any direction; `e1` is chosen ⟂ to it, towards `reference_dir`
    /// when possible).
    pub fn new(
        center: Vector3<f64>,
        radius: f64,
        normal: Unit<Vector3<f64>>,
        reference_dir: Vector3<f64>,
        start_angle: f64,
        revolutions: f64,
        timing: MinJerk,
        rotation: Rotation3<f64>,
    ) -> Self {
        let n = normal.into_inner();
        let mut e1 = reference_dir - n * n.dot(&reference_dir);
        if e1.norm() < 1e-9 {
            let alt = if n.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            e1 = alt - n * n.dot(&alt);
        }
        let e1 = e1.normalize();
        let e2 = n.cross(&e1);
        Circle {
            center,
            radius,
            e1,
            e2,
            start_angle,
            revolutions,
            timing,
            rotation,
        }
    }
}

impl Trajectory for Circle {
    fn sample(&self, t: f64) -> Reference {
        let (s, sd, sdd) = self.timing.eval(t);
        let span = std::f64::consts::TAU * self.revolutions;
        let th = self.start_angle + span * s;
        let thd = span * sd;
        let thdd = span * sdd;
        let (sn, cs) = th.sin_cos();
        let radial = self.e1 * cs + self.e2 * sn;
        let tangent = self.e2 * cs - self.e1 * sn;
        Reference {
            position: self.center + radial * self.radius,
            rotation: self.rotation,
            velocity: tangent * (self.radius * thd),
            angular_velocity: Vector3::zeros(),
            acceleration: tangent * (self.radius * thdd) - radial * (self.radius * thd * thd),
            angular_acceleration: Vector3::zeros(),
        }
    }

    fn end_time(&self) -> f64 {
        self.timing.end()
    }
}

/// A constant pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// The pose held.
    pub reference: Reference,
}

impl Trajectory for Hold {
    fn sample(&self, _t: f64) -> Reference {
        self.reference
    }

    fn end_time(&self) -> f64 {
        0.0
    }
}

/// A built goal: one of the trajectory kinds (what [`crate::goal::GoalSpec::build`] returns).
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// Minimum-jerk line.
    Line(Line),
    /// Waypoints.
    Waypoints(Waypoints),
    /// Circle.
    Circle(Circle),
    /// Constant pose.
    Hold(Hold),
}

impl Trajectory for Goal {
    fn sample(&self, t: f64) -> Reference {
        match self {
            Goal::Line(g) => g.sample(t),
            Goal::Waypoints(g) => g.sample(t),
            Goal::Circle(g) => g.sample(t),
            Goal::Hold(g) => g.sample(t),
        }
    }

    fn end_time(&self) -> f64 {
        match self {
            Goal::Line(g) => g.end_time(),
            Goal::Waypoints(g) => g.end_time(),
            Goal::Circle(g) => g.end_time(),
            Goal::Hold(g) => g.end_time(),
        }
    }
}
