//! Path metrics: how far the tip is from the goal's geometric path, ignoring its timing, and
//! how much of the path it has passed.
//!
//! `(goal) => PathObserver` (the path's geometry, sized once); then per step
//! `(t, world_from_tip) => deviations, progress` (no allocation); `finish => PathSummary`.
//!
//! - The path of a line is its segment, of waypoints the polyline of its legs (in order), of a
//!   circle the arc it sweeps, of a hold the held point.
//! - Deviation is the distance from the tip to the nearest point of the path; orientation
//!   deviation the angle to the nearest orientation of the path (the fixed one, or the nearest
//!   of a line's slerp).
//! - Progress is the arc length of the tip's nearest point, never decreasing. Legs are passed in
//!   order: the next leg is taken when the tip reaches the end of the current one (within
//!   [`END_TOLERANCE`]) or is clearly nearer to the next leg. A line that only rotates measures
//!   its progress on the slerp. A circle unwinds the tip's angle in its plane.
//! - Completion is the first time the tip is within [`END_TOLERANCE`] of the path's end (and,
//!   for a slerped orientation, within [`END_ANGLE_TOLERANCE`] of the end orientation) after
//!   having passed the rest of the path; `path_completion` is then 1.

use nalgebra::{Isometry3, Rotation3, Vector3};
use singular_control::goal::{Goal, OrientationProfile, Trajectory};

/// Distance (m) from the path's end within which the tip has completed the path.
pub const END_TOLERANCE: f64 = 1e-3;
/// Angle (rad) from the end orientation within which a slerped path is completed.
pub const END_ANGLE_TOLERANCE: f64 = 1e-3;
/// The next leg is taken when it is nearer than the current one by this much (m).
const LEG_SWITCH_MARGIN: f64 = 1e-4;
/// Paths shorter than this (m, rad) have no length.
const ZERO_LENGTH: f64 = 1e-12;

/// The path metrics of one run (fields of [`crate::RunSummary`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSummary {
    /// Max distance of the tip from the path (m).
    pub max_path_deviation: f64,
    /// RMS distance of the tip from the path (m).
    pub rms_path_deviation: f64,
    /// Max angle of the tip's orientation from the path's (rad).
    pub max_path_orientation_deviation: f64,
    /// Fraction of the path passed, 0..1.
    pub path_completion: f64,
    /// First time (s) the path was completed, if it was.
    pub completion_time: Option<f64>,
}

/// One straight leg of the path.
#[derive(Debug, Clone, Copy)]
struct Leg {
    from: Vector3<f64>,
    to: Vector3<f64>,
    length: f64,
    /// Arc length at `from`.
    offset: f64,
}

impl Leg {
    /// `x => (distance, fraction of the leg 0..1)`.
    fn nearest(&self, x: &Vector3<f64>) -> (f64, f64) {
        let d = self.to - self.from;
        let s = if self.length > ZERO_LENGTH {
            ((x - self.from).dot(&d) / (self.length * self.length)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((self.from + d * s - x).norm(), s)
    }
}

/// The geometric path of a goal.
#[derive(Debug, Clone)]
enum Shape {
    /// Legs in order (a line has one; never empty).
    Polyline(Vec<Leg>),
    /// The arc `c + r (cos θ e1 + sin θ e2)`, θ from `start` over `span`.
    Arc {
        center: Vector3<f64>,
        radius: f64,
        e1: Vector3<f64>,
        e2: Vector3<f64>,
        start: f64,
        span: f64,
    },
}

/// The orientation along the path.
#[derive(Debug, Clone, Copy)]
enum Orientation {
    Fixed(Rotation3<f64>),
    Slerp {
        from: Rotation3<f64>,
        body_rotvec: Vector3<f64>,
    },
}

/// Angle (rad) of `aᵀ b`, as `atan2(‖vee(M − Mᵀ)‖/2, (tr M − 1)/2)`: well defined at the
/// identity, where an arccosine of the trace rounds past 1 to NaN.
fn angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    let m = a.transpose() * b;
    let m = m.matrix();
    let sin = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        )
        .norm();
    let cos = 0.5 * (m.trace() - 1.0);
    sin.atan2(cos)
}

impl Orientation {
    fn at(&self, s: f64) -> Rotation3<f64> {
        match self {
            Orientation::Fixed(r) => *r,
            Orientation::Slerp { from, body_rotvec } => from * Rotation3::new(body_rotvec * s),
        }
    }

    /// `r => (angle to the nearest orientation of the path, its fraction 0..1)`: sampled, then
    /// refined by golden section around the best sample.
    fn nearest(&self, r: &Rotation3<f64>) -> (f64, f64) {
        const SAMPLES: usize = 16;
        let angle = |s: f64| angle_between(&self.at(s), r);
        if let Orientation::Fixed(f) = self {
            return (angle_between(f, r), 0.0);
        }
        let (mut best_s, mut best) = (0.0, angle(0.0));
        for i in 1..=SAMPLES {
            let s = i as f64 / SAMPLES as f64;
            let a = angle(s);
            if a < best {
                (best_s, best) = (s, a);
            }
        }
        let h = 1.0 / SAMPLES as f64;
        let (mut lo, mut hi) = ((best_s - h).max(0.0), (best_s + h).min(1.0));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if angle(a) < angle(b) {
                hi = b;
            } else {
                lo = a;
            }
        }
        let s = 0.5 * (lo + hi);
        let a = angle(s);
        if a < best {
            (a, s)
        } else {
            (best, best_s)
        }
    }

    fn rotates(&self) -> bool {
        matches!(self, Orientation::Slerp { body_rotvec, .. } if body_rotvec.norm() > ZERO_LENGTH)
    }
}

/// Path metrics of one run, accumulated step by step.
#[derive(Debug, Clone)]
pub struct PathObserver {
    shape: Shape,
    orientation: Orientation,
    length: f64,
    end: Vector3<f64>,
    end_rotation: Rotation3<f64>,
    // running state
    leg: usize,
    unwound: Option<(f64, f64)>,
    progress: f64,
    sum_sq: f64,
    n: u64,
    max_dev: f64,
    max_ori: f64,
    completed_at: Option<f64>,
}

fn polyline(lines: impl Iterator<Item = (Vector3<f64>, Vector3<f64>)>) -> Vec<Leg> {
    let mut legs = Vec::new();
    let mut offset = 0.0;
    for (from, to) in lines {
        let length = (to - from).norm();
        if length > ZERO_LENGTH || legs.is_empty() {
            legs.push(Leg {
                from,
                to,
                length,
                offset,
            });
            offset += length;
        }
    }
    // a first zero-length leg stays only if nothing else does
    if legs.len() > 1 && legs[0].length <= ZERO_LENGTH {
        legs.remove(0);
    }
    legs
}

fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

impl PathObserver {
    /// `goal => observer` (the path's geometry; allocates once, for the legs of waypoints).
    pub fn new(goal: &Goal) -> Self {
        let end_ref = goal.sample(goal.end_time());
        let (shape, orientation) = match goal {
            Goal::Line(l) => (
                Shape::Polyline(polyline(std::iter::once((l.from, l.to)))),
                match l.orientation {
                    OrientationProfile::Fixed(r) => Orientation::Fixed(r),
                    OrientationProfile::Slerp { from, body_rotvec } => {
                        Orientation::Slerp { from, body_rotvec }
                    }
                },
            ),
            Goal::Waypoints(w) => (
                Shape::Polyline(polyline(
                    w.segments().iter().map(|s| (s.line.from, s.line.to)),
                )),
                Orientation::Fixed(end_ref.rotation),
            ),
            Goal::Circle(c) => (
                Shape::Arc {
                    center: c.center,
                    radius: c.radius,
                    e1: c.e1,
                    e2: c.e2,
                    start: c.start_angle,
                    span: std::f64::consts::TAU * c.revolutions,
                },
                Orientation::Fixed(c.rotation),
            ),
            Goal::Hold(h) => (
                Shape::Polyline(polyline(std::iter::once((
                    h.reference.position,
                    h.reference.position,
                )))),
                Orientation::Fixed(h.reference.rotation),
            ),
        };
        let length = match &shape {
            Shape::Polyline(legs) => legs.iter().map(|l| l.length).sum(),
            Shape::Arc { radius, span, .. } => radius * span.abs(),
        };
        PathObserver {
            shape,
            orientation,
            length,
            end: end_ref.position,
            end_rotation: end_ref.rotation,
            leg: 0,
            unwound: None,
            progress: 0.0,
            sum_sq: 0.0,
            n: 0,
            max_dev: 0.0,
            max_ori: 0.0,
            completed_at: None,
        }
    }

    /// Whether progress is measured on the orientation (a line that only rotates).
    fn on_rotation(&self) -> bool {
        self.length <= ZERO_LENGTH && self.orientation.rotates()
    }

    /// `(x) => (distance to the path, arc length of the tracked nearest point)`.
    fn locate(&mut self, x: &Vector3<f64>) -> (f64, f64) {
        match &self.shape {
            Shape::Polyline(legs) => {
                let deviation = legs
                    .iter()
                    .map(|l| l.nearest(x).0)
                    .fold(f64::INFINITY, f64::min);
                while self.leg + 1 < legs.len() {
                    let cur = &legs[self.leg];
                    let (d_cur, s_cur) = cur.nearest(x);
                    let (d_next, _) = legs[self.leg + 1].nearest(x);
                    let at_end = (1.0 - s_cur) * cur.length <= END_TOLERANCE;
                    if at_end || d_next + LEG_SWITCH_MARGIN < d_cur {
                        self.progress = self.progress.max(cur.offset + cur.length * s_cur);
                        self.leg += 1;
                    } else {
                        break;
                    }
                }
                let cur = &legs[self.leg];
                let (_, s) = cur.nearest(x);
                (deviation, cur.offset + cur.length * s)
            }
            Shape::Arc {
                center,
                radius,
                e1,
                e2,
                start,
                span,
            } => {
                let d = x - center;
                let (u, v) = (d.dot(e1), d.dot(e2));
                let rho = u.hypot(v);
                let normal = (d - e1 * u - e2 * v).norm();
                let on_circle = (rho - radius).hypot(normal);
                let angle = v.atan2(u);
                if rho > ZERO_LENGTH {
                    self.unwound = Some(match self.unwound {
                        None => (angle, start + wrap(angle - start)),
                        Some((prev, acc)) => (angle, acc + wrap(angle - prev)),
                    });
                }
                let swept = self.unwound.map_or(0.0, |(_, acc)| acc - start);
                let fraction = if span.abs() > ZERO_LENGTH {
                    (swept / span).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let within = span.abs() >= std::f64::consts::TAU || {
                    let rel = (angle - start).rem_euclid(std::f64::consts::TAU);
                    let rel = if *span < 0.0 {
                        (std::f64::consts::TAU - rel) % std::f64::consts::TAU
                    } else {
                        rel
                    };
                    rel <= span.abs()
                };
                let deviation = if within {
                    on_circle
                } else {
                    let point = |th: f64| center + (e1 * th.cos() + e2 * th.sin()) * *radius;
                    (point(*start) - x)
                        .norm()
                        .min((point(start + span) - x).norm())
                };
                (deviation, fraction * radius * span.abs())
            }
        }
    }

    /// `(t, world_from_tip) => deviations, progress, completion` (allocates nothing).
    pub fn observe(&mut self, t: f64, world_from_tip: &Isometry3<f64>) {
        let x = world_from_tip.translation.vector;
        let r = world_from_tip.rotation.to_rotation_matrix();
        let (deviation, arc) = self.locate(&x);
        let (angle, s_rot) = self.orientation.nearest(&r);
        let progress = if self.on_rotation() { s_rot } else { arc };
        self.progress = self.progress.max(progress);
        self.n += 1;
        self.sum_sq += deviation * deviation;
        self.max_dev = self.max_dev.max(deviation);
        self.max_ori = self.max_ori.max(angle);
        if self.completed_at.is_none() {
            let total = if self.on_rotation() { 1.0 } else { self.length };
            let last_leg = match &self.shape {
                Shape::Polyline(legs) => self.leg + 1 == legs.len(),
                Shape::Arc { .. } => true,
            };
            let near_end = (x - self.end).norm() <= END_TOLERANCE
                && (!self.orientation.rotates()
                    || angle_between(&self.end_rotation, &r) <= END_ANGLE_TOLERANCE);
            let rest_passed = total - self.progress
                <= if self.on_rotation() {
                    END_ANGLE_TOLERANCE / self.orientation_span()
                } else {
                    END_TOLERANCE
                };
            if near_end && last_leg && rest_passed {
                self.completed_at = Some(t);
            }
        }
    }

    /// Angle (rad) a slerped orientation sweeps (1 for a fixed one, never 0).
    fn orientation_span(&self) -> f64 {
        match self.orientation {
            Orientation::Slerp { body_rotvec, .. } => body_rotvec.norm().max(ZERO_LENGTH),
            Orientation::Fixed(_) => 1.0,
        }
    }

    /// The metrics so far.
    pub fn finish(&self) -> PathSummary {
        let total = if self.on_rotation() { 1.0 } else { self.length };
        let path_completion = if self.completed_at.is_some() {
            1.0
        } else if total > ZERO_LENGTH {
            (self.progress / total).clamp(0.0, 1.0)
        } else {
            0.0
        };
        PathSummary {
            max_path_deviation: self.max_dev,
            rms_path_deviation: if self.n > 0 {
                (self.sum_sq / self.n as f64).sqrt()
            } else {
                0.0
            },
            max_path_orientation_deviation: self.max_ori,
            path_completion,
            completion_time: self.completed_at,
        }
    }
}

impl PathSummary {
    /// Sets the path fields of `summary`.
    pub fn write_into(&self, summary: &mut crate::RunSummary) {
        summary.max_path_deviation = self.max_path_deviation;
        summary.rms_path_deviation = self.rms_path_deviation;
        summary.max_path_orientation_deviation = self.max_path_orientation_deviation;
        summary.path_completion = self.path_completion;
        summary.completion_time = self.completion_time;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, Unit, UnitQuaternion};
    use singular_control::{
        goal::Circle, goal::Hold, goal::Line, goal::MinJerk, goal::Reference, goal::Waypoints,
    };

    fn pose(p: Vector3<f64>, r: Rotation3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(p),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }

    fn line(orientation: OrientationProfile, to: Vector3<f64>) -> Goal {
        Goal::Line(Line {
            from: Vector3::zeros(),
            to,
            timing: MinJerk {
                start: 0.0,
                duration: 1.0,
            },
            orientation,
        })
    }

    /// Feeds the goal's own reference at `t − lag`, offset by `offset`, for `t` in 0..`until`.
    fn follow(goal: &Goal, lag: f64, offset: Vector3<f64>, until: f64) -> (PathSummary, f64) {
        let mut obs = PathObserver::new(goal);
        let mut max_timed = 0.0f64;
        let dt = 1e-3;
        for k in 0..=(until / dt).round() as usize {
            let t = k as f64 * dt;
            let r = goal.sample(t - lag);
            let tip = r.position + offset;
            max_timed = max_timed.max((goal.sample(t).position - tip).norm());
            obs.observe(t, &pose(tip, r.rotation));
        }
        (obs.finish(), max_timed)
    }

    #[test]
    fn a_late_tip_on_the_line_has_no_path_deviation_but_a_timed_error() {
        let goal = line(
            OrientationProfile::Fixed(Rotation3::identity()),
            Vector3::x(),
        );
        let (m, timed) = follow(&goal, 0.3, Vector3::zeros(), 2.0);
        assert!(timed > 0.3, "timed error {timed}");
        assert!(m.max_path_deviation < 1e-12, "{m:?}");
        assert!(m.max_path_orientation_deviation < 1e-12, "{m:?}");
        assert_eq!(m.path_completion, 1.0);
        let done = m.completion_time.expect("completed");
        // the lagged min-jerk line is within 1 mm of its end shortly before t = 1.3 s
        assert!(done > 1.1 && done <= 1.3, "completed at {done}");
    }

    #[test]
    fn a_tip_beside_the_line_has_the_deviation_and_never_completes() {
        let goal = line(
            OrientationProfile::Fixed(Rotation3::identity()),
            Vector3::x(),
        );
        let (m, _) = follow(&goal, 0.0, Vector3::new(0.0, 0.01, 0.0), 2.0);
        assert!((m.max_path_deviation - 0.01).abs() < 1e-12, "{m:?}");
        assert!((m.rms_path_deviation - 0.01).abs() < 1e-12, "{m:?}");
        // its nearest point passed the whole line, but it never reached the end
        assert_eq!(m.path_completion, 1.0);
        assert_eq!(m.completion_time, None);
    }

    #[test]
    fn a_tip_that_stops_halfway_has_passed_half() {
        let goal = line(
            OrientationProfile::Fixed(Rotation3::identity()),
            Vector3::x(),
        );
        let mut obs = PathObserver::new(&goal);
        for k in 0..=500 {
            let t = k as f64 * 1e-3;
            let x = goal.sample(t).position.x.min(0.5);
            obs.observe(t, &pose(Vector3::new(x, 0.0, 0.0), Rotation3::identity()));
        }
        let m = obs.finish();
        assert!((m.path_completion - 0.5).abs() < 1e-3, "{m:?}");
        assert_eq!(m.completion_time, None);
        assert!(m.max_path_deviation < 1e-12);
    }

    #[test]
    fn orientation_deviation_is_to_the_nearest_slerped_orientation() {
        let to = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.0);
        let goal = line(
            OrientationProfile::slerp(Rotation3::identity(), to),
            Vector3::zeros(),
        );
        let mut obs = PathObserver::new(&goal);
        // a rotation about z (on the slerp) then one tilted 0.02 rad off it
        obs.observe(
            0.0,
            &pose(
                Vector3::zeros(),
                Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4),
            ),
        );
        let m = obs.finish();
        assert!(m.max_path_orientation_deviation < 1e-9, "{m:?}");
        assert!((m.path_completion - 0.4).abs() < 1e-6, "{m:?}");
        let off = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.02);
        obs.observe(0.1, &pose(Vector3::zeros(), off));
        let m = obs.finish();
        assert!(
            (m.max_path_orientation_deviation - 0.02).abs() < 1e-6,
            "{m:?}"
        );
        assert_eq!(m.completion_time, None);
        obs.observe(0.2, &pose(Vector3::zeros(), to));
        assert_eq!(obs.finish().completion_time, Some(0.2));
    }

    #[test]
    fn every_orientation_of_a_slerp_is_on_it() {
        let from = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let to = from * Rotation3::new(axis * 0.4);
        let path = Orientation::Slerp {
            from,
            body_rotvec: (from.transpose() * to).scaled_axis(),
        };
        for k in 0..=100 {
            let s = k as f64 / 100.0;
            // the exact path orientations, and each nudged by 1e-12 rad (round-off at the ends)
            let (angle, at) = path.nearest(&path.at(s));
            assert!(
                angle < 1e-7 && (at - s).abs() < 1e-6,
                "s {s}: {angle} at {at}"
            );
            let nudged = path.at(s) * Rotation3::new(Vector3::new(1e-12, -1e-12, 0.0));
            let (angle, at) = path.nearest(&nudged);
            assert!(
                angle < 1e-7 && (at - s).abs() < 1e-6,
                "s {s}: {angle} at {at}"
            );
        }
    }

    #[test]
    fn out_and_back_completes_only_back_at_the_start() {
        let pts = [Vector3::zeros(), Vector3::new(0.2, 0.0, 0.0)];
        let goal = Goal::Waypoints(Waypoints::new(
            &pts,
            &[1.0],
            0.2,
            true,
            0.0,
            Rotation3::identity(),
        ));
        let (m, _) = follow(&goal, 0.0, Vector3::zeros(), 1.1);
        assert!((m.path_completion - 0.5).abs() < 0.01, "{m:?}");
        assert_eq!(m.completion_time, None);
        let (m, _) = follow(&goal, 0.0, Vector3::zeros(), 3.0);
        assert_eq!(m.path_completion, 1.0);
        let done = m.completion_time.expect("completed");
        assert!(done > 2.0 && done <= 2.2, "completed at {done}");
    }

    #[test]
    fn a_circle_is_passed_by_its_angle_and_deviation_is_radial() {
        let goal = Goal::Circle(Circle::new(
            Vector3::zeros(),
            0.1,
            Unit::new_normalize(Vector3::z()),
            Vector3::x(),
            0.0,
            1.0,
            MinJerk {
                start: 0.0,
                duration: 2.0,
            },
            Rotation3::identity(),
        ));
        let (m, _) = follow(&goal, 0.0, Vector3::zeros(), 1.0);
        assert!((m.path_completion - 0.5).abs() < 1e-3, "{m:?}");
        assert!(m.max_path_deviation < 1e-12, "{m:?}");
        assert_eq!(m.completion_time, None);
        let (m, _) = follow(&goal, 0.0, Vector3::new(0.0, 0.0, 0.003), 2.5);
        assert!((m.max_path_deviation - 0.003).abs() < 1e-12, "{m:?}");
        assert_eq!(
            m.completion_time, None,
            "3 mm above the end is not at the end"
        );
        let (m, _) = follow(&goal, 0.0, Vector3::zeros(), 2.5);
        assert_eq!(m.path_completion, 1.0);
        assert!(m.completion_time.expect("completed") > 1.8);
    }

    #[test]
    fn a_hold_measures_the_distance_to_the_held_pose() {
        let goal = Goal::Hold(Hold {
            reference: Reference::at_rest(Vector3::x(), Rotation3::identity()),
        });
        let mut obs = PathObserver::new(&goal);
        obs.observe(
            0.0,
            &pose(Vector3::new(1.0, 0.02, 0.0), Rotation3::identity()),
        );
        let m = obs.finish();
        assert!((m.max_path_deviation - 0.02).abs() < 1e-12);
        assert_eq!((m.path_completion, m.completion_time), (0.0, None));
        obs.observe(
            0.5,
            &pose(
                Vector3::x(),
                Rotation3::from_axis_angle(&Vector3::y_axis(), 0.1),
            ),
        );
        let m = obs.finish();
        assert!((m.max_path_orientation_deviation - 0.1).abs() < 1e-12);
        assert_eq!((m.path_completion, m.completion_time), (1.0, Some(0.5)));
    }
}
