//! The 3-1-2 anthropomorphic structure: detection from the model geometry and the closed-form
//! determinant factors `det J = s2·c5·f1(q4)·f2(q4)` (theory §4.1).
//!
//! Geometry (joint indices 0-based, axes as lines at q = 0, root frame):
//! * joints 0, 1, 2 (shoulder) have axes through one point S, the shoulder centre;
//! * joint 3 is the elbow (axis e through E, the foot of S on it);
//! * joints 4 and 5 form the wrist: their axes f (forearm) and g (wrist pitch) meet at W;
//! * e ⟂ f, and S and W lie in one plane perpendicular to e.
//!
//! With the tip twist referred to S, `J_S = [[0, A], [B, C]]`, `B = [z0 z1 z2]`,
//! `A = [z3×(S−o3), z4×(S−o4), z5×(S−o5)]`, so `det J = −det B · det A`, `det B = −s2` and
//! `det A = c5·f1·f2`. Written in the frame (e, f, e×f) one finds
//! * `s2 = −z0·(z1×z2)`, a sinusoid of q2;
//! * `c5 = ±e·g`, a sinusoid of q5 (sign: c5 > 0 at q = 0 when possible);
//! * `f1 = ±det[e, S−W, f]`, constant + sinusoid of q4 (forearm axis through S: internal);
//! * `f2 = −½ ∂‖W−S‖²/∂q4`, a sinusoid of q4 (arm straight: boundary),
//!
//! whose coefficients are computed once from the geometry. For the D-H template of theory
//! §3.2 these are `s2 = sin q2`, `c5 = cos q5`, `f1 = a4 + a3 c4 − d3 s4`,
//! `f2 = (d3 d5 + a3 a4) s4 + (a4 d3 − a3 d5) c4`.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::RobotModel;

use crate::adjugate::determinant_in_place;

/// `constant + cos_coeff·cos θ + sin_coeff·sin θ`: one factor as a function of one joint angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    /// Constant term.
    pub constant: f64,
    /// Coefficient of cos θ.
    pub cos: f64,
    /// Coefficient of sin θ.
    pub sin: f64,
}

impl Sinusoid {
    /// Value at angle θ (rad).
    pub fn eval(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        self.eval_sin_cos(s, c)
    }
    /// Value from (sin θ, cos θ).
    pub fn eval_sin_cos(&self, s: f64, c: f64) -> f64 {
        self.constant + self.cos * c + self.sin * s
    }
    /// Derivative d/dθ at θ.
    pub fn derivative(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        self.sin * c - self.cos * s
    }
    /// Largest |value| over θ: `|constant| + hypot(cos, sin)` (normalises the factor to [0, 1]).
    pub fn amplitude(&self) -> f64 {
        self.constant.abs() + self.cos.hypot(self.sin)
    }

    /// True when the sinusoid has a zero in [lower, upper] (rad; 1e-9 rad of slack).
    pub fn has_zero_in(&self, lower: f64, upper: f64) -> bool {
        let r = self.cos.hypot(self.sin);
        if r == 0.0 {
            return self.constant == 0.0;
        }
        if self.constant.abs() > r {
            return false;
        }
        let span = upper - lower;
        if span.is_nan() || span >= 2.0 * std::f64::consts::PI {
            return true;
        }
        // cos θ·A + sin θ·B = R cos(θ − φ) = −c
        let phi = self.sin.atan2(self.cos);
        let delta = (-self.constant / r).clamp(-1.0, 1.0).acos();
        let tau = 2.0 * std::f64::consts::PI;
        [phi + delta, phi - delta].iter().any(|root| {
            // the representative of root + 2πk nearest above lower − slack
            let slack = 1e-9;
            let k = ((lower - slack - root) / tau).ceil();
            let x = root + k * tau;
            x <= upper + slack
        })
    }
}

/// Values of the four named factors at one configuration (units: s2, c5 dimensionless; f1 in m;
/// f2 in m²). `det J = shoulder · wrist · elbow_internal · elbow_boundary`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorValues {
    /// s2 (shoulder gimbal lock when 0).
    pub shoulder: f64,
    /// c5 (wrist singular when 0).
    pub wrist: f64,
    /// f1 (forearm axis through the shoulder centre when 0; internal).
    pub elbow_internal: f64,
    /// f2 (arm straight when 0; boundary).
    pub elbow_boundary: f64,
}

impl FactorValues {
    /// s2·c5·f1·f2 (= det J of the full 6×6 tip Jacobian).
    pub fn product(&self) -> f64 {
        self.shoulder * self.wrist * self.elbow_internal * self.elbow_boundary
    }
}

/// A detected 3-1-2 anthropomorphic arm (theory §3–4): D-H lengths and the closed-form
/// determinant factors. Joint indices are fixed: shoulder 0..3, elbow 3, wrist 4..6.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmStructure {
    /// d3 (m): distance from S along the upper-arm axis (joint 2) to its common normal with the
    /// elbow axis (upper-arm length; 0.30 for the NTU arm).
    pub d3: f64,
    /// d5 (m): distance along the forearm axis from its common normal with the elbow axis to W
    /// (forearm length; 0.25).
    pub d5: f64,
    /// a3 (m): length of the common normal between the upper-arm and elbow axes (0.012 / 0).
    pub a3: f64,
    /// a4 (m): length of the common normal between the elbow and forearm axes (0.010 / 0).
    pub a4: f64,
    /// Shoulder centre S in the root (world) frame.
    pub shoulder_centre: Vector3<f64>,
    /// Wrist centre W (where the axes of joints 4 and 5 meet) at q = 0, root frame.
    pub wrist_centre: Vector3<f64>,
    /// s2 as a function of q2 (`q[1]`).
    pub shoulder: Sinusoid,
    /// c5 as a function of q5 (`q[4]`).
    pub wrist: Sinusoid,
    /// f1 as a function of q4 (`q[3]`), in m.
    pub elbow_internal: Sinusoid,
    /// f2 as a function of q4 (`q[3]`), in m².
    pub elbow_boundary: Sinusoid,
    /// Whether each factor has a zero inside its joint's limits, order shoulder, wrist,
    /// elbow_internal, elbow_boundary (a factor that cannot vanish within the limits is never
    /// named by the classification; e.g. f1 of the NTU-like arm, zero at q4 = +4.2°).
    pub zero_within_limits: [bool; 4],
}

/// Joint index of the shoulder factor's angle (q2).
pub const SHOULDER_JOINT: usize = 1;
/// Joint index of the elbow factors' angle (q4).
pub const ELBOW_JOINT: usize = 3;
/// Joint index of the wrist factor's angle (q5).
pub const WRIST_JOINT: usize = 4;

/// Closest points of two lines `p1 + t1 d1`, `p2 + t2 d2`: `(t1, t2, distance)`, `None` when
/// parallel.
fn common_normal(
    p1: &Vector3<f64>,
    d1: &Vector3<f64>,
    p2: &Vector3<f64>,
    d2: &Vector3<f64>,
) -> Option<(f64, f64, f64)> {
    let n = d1.cross(d2);
    let nn = n.norm_squared();
    if nn < 1e-18 {
        return None;
    }
    let dp = p2 - p1;
    let t1 = dp.cross(d2).dot(&n) / nn;
    let t2 = dp.cross(d1).dot(&n) / nn;
    let dist = (dp.dot(&n) / nn.sqrt()).abs();
    Some((t1, t2, dist))
}

fn line_distance(x: &Vector3<f64>, p: &Vector3<f64>, d: &Vector3<f64>) -> f64 {
    let r = x - p;
    (r - d * r.dot(d)).norm()
}

impl ArmStructure {
    /// `(model geometry at q = 0) => Some(structure)` when the arm has the 3-1-2 structure of
    /// the module docs (6 rotational joints; tolerances 1e-9 relative to the reach), verified by
    /// comparing the closed form with det J of the tip Jacobian at eight pseudo-random q
    /// (relative error ≤ 1e-9). `None` otherwise (use the generic classification). Allocates.
    pub fn detect(model: &RobotModel) -> Option<Self> {
        let n = model.dof();
        if n != 6 || !model.joints().iter().all(|j| j.kind.is_rotational()) {
            return None;
        }
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &mut kin, &DVector::zeros(n));
        let o: Vec<Vector3<f64>> = kin.body_pos.clone();
        let z: Vec<Vector3<f64>> = kin.axis_world.iter().map(|a| a.normalize()).collect();
        let (o, z) = (o.get(..6)?, z.get(..6)?);
        let scale = model.reach().max(1e-3);
        let tol = 1e-9 * scale;
        let ang_tol = 1e-9;

        // shoulder centre: least-squares point of the first three axes
        let mut m = Matrix3::zeros();
        let mut rhs = Vector3::zeros();
        for i in 0..3 {
            let p = Matrix3::identity() - z[i] * z[i].transpose();
            m += p;
            rhs += p * o[i];
        }
        if z[0].cross(&z[1]).norm() < 1e-6 || z[1].cross(&z[2]).norm() < 1e-6 {
            return None;
        }
        let s = m.try_inverse()? * rhs;
        if (0..3).any(|i| line_distance(&s, &o[i], &z[i]) > tol) {
            return None;
        }
        // wrist centre: the axes of joints 4 and 5 meet
        let (t4, t5, dw) = common_normal(&o[4], &z[4], &o[5], &z[5])?;
        if dw > tol {
            return None;
        }
        let w0 = 0.5 * ((o[4] + z[4] * t4) + (o[5] + z[5] * t5));
        // elbow axis e ⟂ forearm axis f; S and W in one plane ⟂ e
        let (e, f0, g0) = (z[3], z[4], z[5]);
        if e.dot(&f0).abs() > ang_tol {
            return None;
        }
        if (w0 - s).dot(&e).abs() > tol {
            return None;
        }
        let ee = o[3] + e * (s - o[3]).dot(&e);
        let sv = s - ee;
        let wv = w0 - ee;
        if sv.norm() <= tol {
            return None;
        }

        // closed-form coefficients
        let shoulder = Sinusoid {
            constant: 0.0,
            cos: -z[0].dot(&z[1].cross(&z[2])),
            sin: z[0].dot(&z[2]) - z[0].dot(&z[1]) * z[1].dot(&z[2]),
        };
        let sw = if e.dot(&g0) < 0.0 { -1.0 } else { 1.0 };
        let ef = e.dot(&f0);
        let fg = f0.dot(&g0);
        let wrist = Sinusoid {
            constant: sw * ef * fg,
            cos: sw * (e.dot(&g0) - ef * fg),
            sin: sw * e.dot(&f0.cross(&g0)),
        };
        let elbow_boundary = Sinusoid {
            constant: 0.0,
            cos: sv.dot(&e.cross(&wv)),
            sin: -sv.dot(&wv),
        };
        let elbow_internal = Sinusoid {
            constant: -sw * e.dot(&wv.cross(&f0)),
            cos: sw * e.cross(&sv).dot(&f0),
            sin: sw * sv.dot(&f0),
        };

        // D-H lengths (magnitudes) from common normals
        let (d3, a3) = match common_normal(&s, &z[2], &o[3], &e) {
            Some((t1, _, dist)) => (t1.abs(), dist),
            None => ((o[3] - s).dot(&z[2]).abs(), line_distance(&o[3], &s, &z[2])),
        };
        let (a4, d5) = match common_normal(&o[3], &e, &o[4], &f0) {
            Some((_, t2, dist)) => (dist, (w0 - (o[4] + f0 * t2)).norm()),
            None => (line_distance(&o[4], &o[3], &e), 0.0),
        };

        let limits = |i: usize| {
            model
                .joints()
                .get(i)
                .map_or((f64::NEG_INFINITY, f64::INFINITY), |j| {
                    (j.limits.lower, j.limits.upper)
                })
        };
        let within = |f: &Sinusoid, i: usize| {
            let (lo, hi) = limits(i);
            f.has_zero_in(lo, hi)
        };
        let zero_within_limits = [
            within(&shoulder, SHOULDER_JOINT),
            within(&wrist, WRIST_JOINT),
            within(&elbow_internal, ELBOW_JOINT),
            within(&elbow_boundary, ELBOW_JOINT),
        ];
        let arm = ArmStructure {
            zero_within_limits,
            d3,
            d5,
            a3,
            a4,
            shoulder_centre: s,
            wrist_centre: w0,
            shoulder,
            wrist,
            elbow_internal,
            elbow_boundary,
        };
        arm.verify(model, &mut kin).then_some(arm)
    }

    /// Closed form against det J at eight pseudo-random configurations.
    fn verify(&self, model: &RobotModel, kin: &mut KinematicsData) -> bool {
        let bound = self.shoulder.amplitude()
            * self.wrist.amplitude()
            * self.elbow_internal.amplitude()
            * self.elbow_boundary.amplitude();
        if !(bound.is_finite() && bound > 0.0) {
            return false;
        }
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 * std::f64::consts::PI
                - std::f64::consts::PI
        };
        let mut j = DMatrix::zeros(6, 6);
        for _ in 0..8 {
            let q = DVector::from_fn(6, |_, _| next());
            forward_kinematics(model, kin, &q);
            tip_jacobian(model, kin);
            j.copy_from(&kin.jacobian);
            let det = determinant_in_place(&mut j);
            let closed = self.factors(&q).product();
            if (det - closed).abs() > 1e-9 * bound {
                return false;
            }
        }
        true
    }

    /// `(q) => (s2, c5, f1, f2)` in closed form (q of dim ≥ 5; missing entries read as 0).
    /// No allocation.
    pub fn factors(&self, q: &DVector<f64>) -> FactorValues {
        let at = |i: usize| q.get(i).copied().unwrap_or(0.0);
        self.factors_at(at(SHOULDER_JOINT), at(ELBOW_JOINT), at(WRIST_JOINT))
    }

    /// `(q2, q4, q5) => (s2, c5, f1, f2)` in closed form.
    pub fn factors_at(&self, q2: f64, q4: f64, q5: f64) -> FactorValues {
        let (s4, c4) = q4.sin_cos();
        FactorValues {
            shoulder: self.shoulder.eval(q2),
            wrist: self.wrist.eval(q5),
            elbow_internal: self.elbow_internal.eval_sin_cos(s4, c4),
            elbow_boundary: self.elbow_boundary.eval_sin_cos(s4, c4),
        }
    }

    /// `(q) => det J` of the full 6×6 tip Jacobian in closed form.
    pub fn determinant(&self, q: &DVector<f64>) -> f64 {
        self.factors(q).product()
    }

    /// `(q) => ∇_q det J` in closed form (6 entries; only q2, q4, q5 are nonzero).
    pub fn determinant_gradient(&self, q: &DVector<f64>) -> [f64; 6] {
        let at = |i: usize| q.get(i).copied().unwrap_or(0.0);
        let (q2, q4, q5) = (at(SHOULDER_JOINT), at(ELBOW_JOINT), at(WRIST_JOINT));
        let f = self.factors_at(q2, q4, q5);
        let mut g = [0.0; 6];
        g[SHOULDER_JOINT] =
            self.shoulder.derivative(q2) * f.wrist * f.elbow_internal * f.elbow_boundary;
        g[WRIST_JOINT] =
            f.shoulder * self.wrist.derivative(q5) * f.elbow_internal * f.elbow_boundary;
        g[ELBOW_JOINT] = f.shoulder
            * f.wrist
            * (self.elbow_internal.derivative(q4) * f.elbow_boundary
                + f.elbow_internal * self.elbow_boundary.derivative(q4));
        g
    }

    /// `(axes, joint origins) => (det B, det A)`: the two 3×3 determinants of the shoulder-centred
    /// block-triangular Jacobian, `det J = −det B · det A`, `det B = −s2`, `det A = c5 f1 f2`.
    /// Prerequisite: [`singular_kinematics::forward_kinematics`]. No allocation.
    pub fn shoulder_blocks(&self, kin: &KinematicsData) -> (f64, f64) {
        let axis = |i: usize| {
            kin.axis_world
                .get(i)
                .copied()
                .unwrap_or_else(Vector3::zeros)
        };
        let pos = |i: usize| kin.body_pos.get(i).copied().unwrap_or_else(Vector3::zeros);
        let det_b = axis(0).dot(&axis(1).cross(&axis(2)));
        let s = self.shoulder_centre;
        let col = |i: usize| axis(i).cross(&(s - pos(i)));
        let det_a = Matrix3::from_columns(&[col(3), col(4), col(5)]).determinant();
        (det_b, det_a)
    }

    /// `|factor| / amplitude` of each factor, each in [0, 1] (about |sin| of the angular distance
    /// to the factor's zero set for the sinusoidal ones).
    pub fn normalized(&self, f: &FactorValues) -> FactorValues {
        let norm = |x: f64, s: &Sinusoid| {
            let a = s.amplitude();
            if a > 0.0 {
                (x.abs() / a).min(1.0)
            } else {
                1.0
            }
        };
        FactorValues {
            shoulder: norm(f.shoulder, &self.shoulder),
            wrist: norm(f.wrist, &self.wrist),
            elbow_internal: norm(f.elbow_internal, &self.elbow_internal),
            elbow_boundary: norm(f.elbow_boundary, &self.elbow_boundary),
        }
    }

    /// Boundary indicator `|f2| / hypot(d3 d5 + a3 a4, a4 d3 − a3 d5)` ∈ [0, 1] (= |s4| for the
    /// ideal arm, = |f2|/(d3 d5 + a3 a4) for the NTU-like arm).
    pub fn boundary_indicator(&self, f: &FactorValues) -> f64 {
        self.normalized(f).elbow_boundary
    }
}
