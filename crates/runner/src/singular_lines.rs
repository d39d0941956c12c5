//! Straight paths exactly through a singular pose of an arm, drawn at random from a seed:
//! `(model, singular set, motion, seed) => SingularLine` (start q, the line's end poses, the
//! singular configuration it passes), and `SingularLine => scenario TOML` to run it.
//!
//! * A configuration q* on the singular set is drawn uniformly in the joint limits and then put
//!   on the set: one joint set to a value ([`SingularSet::Joint`]: a gimbal lock such as the
//!   PUMA wrist q5 = 0), or Newton on det J over chosen joints ([`SingularSet::DetZero`]).
//! * The line passes X* = FK(q*) along a random unit direction d (the position moves with the
//!   orientation held, or the orientation turns about d with the position held), `half_length`
//!   either side.
//! * [`LineStart::Through`]: the start q is the continuation of q* back along the line (damped
//!   Newton in small steps), kept only if it is regular, inside the joint limits, and the forward
//!   continuation from it reaches the line's end passing within `through_tolerance` (σ̃_min) of
//!   the singular set. [`LineStart::AtSingular`]: the run starts at q* on the singular pose and
//!   the line leaves it along d.
//!
//! Setup only: allocates. Deterministic for a given seed.

use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use singular_kinematics::{forward_kinematics, solve_ik, tip_jacobian, KinematicsData};
use singular_model::RobotModel;

/// Where the singular configuration is put.
#[derive(Debug, Clone, PartialEq)]
pub enum SingularSet {
    /// Joint `index` (0-based) set to `value` (rad): a gimbal lock of two aligned axes.
    Joint {
        /// 0-based joint index.
        index: usize,
        /// Joint value on the singular set (rad).
        value: f64,
    },
    /// det J = 0 by Newton over the listed joints (0-based) from the random draw.
    DetZero {
        /// Joints moved by the projection.
        joints: Vec<usize>,
    },
}

/// What the line commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineMotion {
    /// The position moves along d; the orientation is held.
    Translation,
    /// The orientation turns about d; the position is held.
    Rotation,
}

/// Where the run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineStart {
    /// On the line, `half_length` before the singular pose (regular), passing it midway.
    Through,
    /// On the singular pose itself; the line leaves it along d.
    AtSingular,
}

/// A request for [`singular_line`].
#[derive(Debug, Clone, PartialEq)]
pub struct SingularLineRequest {
    /// The singular set.
    pub set: SingularSet,
    /// Translation or rotation.
    pub motion: LineMotion,
    /// Start on the line or on the singular pose.
    pub start: LineStart,
    /// Length either side of the singular pose (m for translation, rad for rotation).
    pub half_length: f64,
    /// Draws tried before giving up.
    pub attempts: usize,
    /// σ̃_min below which the forward continuation counts as passing the singular set.
    pub through_tolerance: f64,
    /// σ̃_min the start must keep (`Through`), and the second-smallest σ̃ at q* must exceed (a
    /// single singularity, not a double one).
    pub regular_sigma: f64,
    /// Draw d in range J at q*: the random direction loses its part along the vanishing left
    /// singular vector (its linear rows for a translation, its angular rows for a rotation),
    /// so the command is feasible at the singular pose (the pass pattern). Off: d uniform on
    /// the sphere.
    pub in_range: bool,
}

impl SingularLineRequest {
    /// Defaults: 5 cm or 0.3 rad either side, 200 attempts, through within σ̃ 0.02, regular
    /// above σ̃ 0.04.
    pub fn new(set: SingularSet, motion: LineMotion, start: LineStart) -> Self {
        let half_length = match motion {
            LineMotion::Translation => 0.05,
            LineMotion::Rotation => 0.3,
        };
        SingularLineRequest {
            set,
            motion,
            start,
            half_length,
            attempts: 200,
            through_tolerance: 0.02,
            regular_sigma: 0.04,
            in_range: false,
        }
    }
}

/// A line through a singular pose.
#[derive(Debug, Clone, PartialEq)]
pub struct SingularLine {
    /// The singular configuration the line was drawn through.
    pub q_singular: Vec<f64>,
    /// Start configuration of the run.
    pub q_start: Vec<f64>,
    /// Start pose (world frame).
    pub from: Isometry3<f64>,
    /// End pose (world frame).
    pub to: Isometry3<f64>,
    /// Unit direction d (world frame).
    pub direction: Vector3<f64>,
    /// Fraction of the unit command along the smallest singular direction at q* (1: blocked
    /// there, 0: in range J).
    pub blocked_fraction: f64,
    /// Smallest σ̃_min along the forward continuation (`Through`), 0 for `AtSingular`.
    pub min_sigma_on_line: f64,
}

/// `(model, q) => σ̃` (descending): singular values of J with its linear rows divided by the
/// model's reach (dimensionless).
pub fn scaled_sigma(model: &RobotModel, kin: &mut KinematicsData, q: &[f64]) -> Vec<f64> {
    let j = scaled_jacobian(model, kin, q);
    let mut s: Vec<f64> = j.singular_values().iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

fn scaled_jacobian(model: &RobotModel, kin: &mut KinematicsData, q: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    forward_kinematics(model, kin, &DVector::from_column_slice(q));
    tip_jacobian(model, kin);
    let l = model.reach().max(1e-3);
    DMatrix::from_fn(6, n, |r, c| {
        let v = kin.jacobian[(r, c)];
        if r < 3 {
            v / l
        } else {
            v
        }
    })
}

fn pose(model: &RobotModel, kin: &mut KinematicsData, q: &[f64]) -> Isometry3<f64> {
    forward_kinematics(model, kin, &DVector::from_column_slice(q));
    kin.world_from_tip
}

fn within_limits(model: &RobotModel, q: &[f64]) -> bool {
    model
        .joints()
        .iter()
        .zip(q)
        .all(|(j, v)| *v >= j.limits.lower - 1e-9 && *v <= j.limits.upper + 1e-9)
}

/// xorshift64* in [0, 1).
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                2.0 * self.uniform() - 1.0,
                2.0 * self.uniform() - 1.0,
                2.0 * self.uniform() - 1.0,
            );
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
}

/// The pose at signed arc `s` along the line through `x` in direction `d`.
fn along(x: &Isometry3<f64>, d: &Vector3<f64>, motion: LineMotion, s: f64) -> Isometry3<f64> {
    match motion {
        LineMotion::Translation => {
            Isometry3::from_parts(Translation3::from(x.translation.vector + d * s), x.rotation)
        }
        LineMotion::Rotation => Isometry3::from_parts(
            x.translation,
            UnitQuaternion::from_scaled_axis(d * s) * x.rotation,
        ),
    }
}

/// Follows the line from `q` between arcs `s0` and `s1` in `steps` damped-Newton steps; the
/// final q and the smallest σ̃_min met, or `None` when a step does not converge.
fn continue_along(
    model: &RobotModel,
    kin: &mut KinematicsData,
    x: &Isometry3<f64>,
    d: &Vector3<f64>,
    motion: LineMotion,
    q: &[f64],
    (s0, s1): (f64, f64),
    steps: usize,
) -> Option<(Vec<f64>, f64)> {
    let mut q = DVector::from_column_slice(q);
    let mut min_sigma = f64::INFINITY;
    for k in 1..=steps {
        let s = s0 + (s1 - s0) * k as f64 / steps as f64;
        let (next, r) = solve_ik(model, &along(x, d, motion, s), &q, [true; 6]);
        let jump = if k == 1 { 3.0 } else { 0.5 };
        if r > 1e-9 || (&next - &q).norm() > jump {
            return None;
        }
        q = next;
        let sig = scaled_sigma(model, kin, q.as_slice());
        min_sigma = min_sigma.min(*sig.last().unwrap_or(&0.0));
    }
    Some((q.as_slice().to_vec(), min_sigma))
}

/// Puts `q` on the singular set; `None` when the projection does not converge.
fn project(
    model: &RobotModel,
    kin: &mut KinematicsData,
    set: &SingularSet,
    q: &mut [f64],
) -> Option<()> {
    match set {
        SingularSet::Joint { index, value } => {
            *q.get_mut(*index)? = *value;
            Some(())
        }
        SingularSet::DetZero { joints } => {
            let det = |kin: &mut KinematicsData, q: &[f64]| {
                let j = scaled_jacobian(model, kin, q);
                if j.nrows() == j.ncols() {
                    j.determinant()
                } else {
                    let s = j.singular_values();
                    s.iter().product()
                }
            };
            for _ in 0..60 {
                let f = det(kin, q);
                if f.abs() < 1e-13 {
                    return Some(());
                }
                // gradient over the listed joints by central differences
                let h = 1e-6;
                let mut g = vec![0.0; joints.len()];
                for (gi, &j) in g.iter_mut().zip(joints) {
                    let v = *q.get(j)?;
                    q[j] = v + h;
                    let fp = det(kin, q);
                    q[j] = v - h;
                    let fm = det(kin, q);
                    q[j] = v;
                    *gi = (fp - fm) / (2.0 * h);
                }
                let g2: f64 = g.iter().map(|v| v * v).sum();
                if !(g2 > 1e-20) {
                    return None;
                }
                let mut step = 0.0f64;
                for (gi, &j) in g.iter().zip(joints) {
                    let dq = -f * gi / g2;
                    step = step.max(dq.abs());
                    q[j] += dq;
                }
                if step > 0.3 {
                    return None;
                }
            }
            None
        }
    }
}

/// `(model, request, seed) => SingularLine`, or `None` when no draw of `request.attempts`
/// gave a usable line.
pub fn singular_line(
    model: &RobotModel,
    request: &SingularLineRequest,
    seed: u64,
) -> Option<SingularLine> {
    let n = model.dof();
    let mut kin = KinematicsData::new(model);
    let mut rng = Rng::new(seed);
    for _ in 0..request.attempts {
        let mut q: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| {
                let lo = j.limits.lower.max(-std::f64::consts::PI);
                let hi = j.limits.upper.min(std::f64::consts::PI);
                lo + (hi - lo) * rng.uniform()
            })
            .collect();
        let mut d = rng.unit_vector();
        if project(model, &mut kin, &request.set, &mut q).is_none() || !within_limits(model, &q) {
            continue;
        }
        let sig = scaled_sigma(model, &mut kin, &q);
        if sig.len() < n || n < 2 {
            continue;
        }
        if sig[n - 1] > 1e-6 || sig[n - 2] < request.regular_sigma {
            continue;
        }
        // blocked fraction: the command along the smallest left singular vector at q*
        let j = scaled_jacobian(model, &mut kin, &q);
        let svd = j.clone().svd(true, false);
        let Some(u) = svd.u else { continue };
        let imin = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(i, _)| i);
        let l = model.reach().max(1e-3);
        if request.in_range {
            let rows = match request.motion {
                LineMotion::Translation => 0..3,
                LineMotion::Rotation => 3..6,
            };
            let mut w = Vector3::zeros();
            for (k, r) in rows.enumerate() {
                w[k] = u[(r, imin)];
            }
            let wn = w.norm();
            if wn > 1e-9 {
                let w = w / wn;
                d -= w * d.dot(&w);
            }
            let dn = d.norm();
            if !(dn > 1e-6) {
                continue;
            }
            d /= dn;
        }
        let cmd = match request.motion {
            LineMotion::Translation => [d.x / l, d.y / l, d.z / l, 0.0, 0.0, 0.0],
            LineMotion::Rotation => [0.0, 0.0, 0.0, d.x, d.y, d.z],
        };
        let cn = (cmd.iter().map(|v| v * v).sum::<f64>()).sqrt();
        let blocked = (0..6).map(|r| u[(r, imin)] * cmd[r]).sum::<f64>().abs() / cn;
        let x = pose(model, &mut kin, &q);
        let h = request.half_length;
        let line = match request.start {
            LineStart::AtSingular => {
                // the end must be reachable (from any branch)
                let (_, r) = singular_kinematics::solve_ik_multistart(
                    model,
                    &along(&x, &d, request.motion, 2.0 * h),
                    &DVector::from_column_slice(&q),
                    [true; 6],
                );
                if r > 1e-9 {
                    continue;
                }
                SingularLine {
                    q_singular: q.clone(),
                    q_start: q.clone(),
                    from: x,
                    to: along(&x, &d, request.motion, 2.0 * h),
                    direction: d,
                    blocked_fraction: blocked,
                    min_sigma_on_line: 0.0,
                }
            }
            LineStart::Through => {
                let Some((q0, _)) =
                    continue_along(model, &mut kin, &x, &d, request.motion, &q, (0.0, -h), 100)
                else {
                    continue;
                };
                if !within_limits(model, &q0) {
                    continue;
                }
                let s0 = scaled_sigma(model, &mut kin, &q0);
                if s0.last().is_none_or(|s| *s < request.regular_sigma) {
                    continue;
                }
                let Some((q1, min_sigma)) =
                    continue_along(model, &mut kin, &x, &d, request.motion, &q0, (-h, h), 400)
                else {
                    continue;
                };
                if min_sigma > request.through_tolerance || !within_limits(model, &q1) {
                    continue;
                }
                SingularLine {
                    q_singular: q.clone(),
                    q_start: q0,
                    from: along(&x, &d, request.motion, -h),
                    to: along(&x, &d, request.motion, h),
                    direction: d,
                    blocked_fraction: blocked,
                    min_sigma_on_line: min_sigma,
                }
            }
        };
        return Some(line);
    }
    None
}

fn matrix_toml(r: &UnitQuaternion<f64>) -> String {
    let m = r.to_rotation_matrix();
    let m = m.matrix();
    format!(
        "{{ matrix = [[{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}]] }}",
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)]
    )
}

impl SingularLine {
    /// A scenario TOML for this line: the ideal engine at 1 kHz, the run starting at
    /// `q_start`, a `line` goal (world frame) from `start_time` over `duration`, the run lasting
    /// `tail` seconds past the goal's end, and `controllers` (`(label, TOML body)`, e.g.
    /// `("sc_adjoint", "kind = \"sc_adjoint\"")`).
    pub fn scenario_toml(
        &self,
        urdf: &str,
        start_time: f64,
        duration: f64,
        tail: f64,
        controllers: &[(&str, &str)],
    ) -> String {
        let p0 = self.from.translation.vector;
        let p1 = self.to.translation.vector;
        let mut s = format!(
            "version = 1\nname = \"singular_line\"\n[robot]\nurdf = {urdf:?}\n\
             [sim]\nengine = \"ideal\"\ndt = 0.001\nduration = {:?}\ninitial_q = {:?}\n\
             [goal]\nkind = \"line\"\nfrom = [{:?}, {:?}, {:?}]\nto = [{:?}, {:?}, {:?}]\n\
             duration = {duration:?}\nstart_time = {start_time:?}\norientation = {}\n\
             to_orientation = {}\n",
            start_time + duration + tail,
            self.q_start,
            p0.x,
            p0.y,
            p0.z,
            p1.x,
            p1.y,
            p1.z,
            matrix_toml(&self.from.rotation),
            matrix_toml(&self.to.rotation),
        );
        for (label, body) in controllers {
            s += &format!("[controllers.{label}]\n{body}\n");
        }
        s
    }
}
