//! Classification of one configuration: regular / near-singular / singular, boundary vs
//! internal, and the named 3-1-2 factors (theory §4.2, §6.1).
//!
//! Order of tests (theory §6.1): the boundary indicator first, then the internal test.
//! * Region: `Singular` when the scaled rank is below min(m, n); else `NearSingular` when
//!   σ̃_min < ε_i, the boundary indicator < ε_b, or (3-1-2 arms) a normalised factor < ε_b;
//!   else `Regular`.
//! * Kind (not regular): `Boundary` when the boundary indicator < ε_b, else `Internal`.
//! * Boundary indicator: 3-1-2 arms `|f2| / hypot(d3 d5 + a3 a4, a4 d3 − a3 d5)` (= |s4| for the
//!   ideal arm); other arms the reach test `sqrt(1 − (d/d_max)²)` of [`ReachModel`].

use nalgebra::{DVector, Matrix3, Vector3};
use singular_kinematics::{body_poses_upto, forward_kinematics, KinematicsData};
use singular_model::RobotModel;

use crate::structure312::{ArmStructure, FactorValues};
use crate::{AnalysisParams, TaskSpace};

/// Region of a configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    /// Away from every singular set.
    Regular,
    /// Inside a threshold region, not exactly singular.
    NearSingular,
    /// Rank deficient (numerically).
    Singular,
}

/// Kind of singularity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingularityKind {
    /// Workspace boundary (arm stretched; singular direction radial).
    Boundary,
    /// Inside the workspace.
    Internal,
}

/// Named determinant factors of the 3-1-2 arm (theory §4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factor {
    /// s2 (shoulder gimbal lock).
    Shoulder,
    /// c5 (wrist).
    Wrist,
    /// f2 (arm straight, boundary).
    ElbowBoundary,
    /// f1 (forearm axis through the shoulder, internal).
    ElbowInternal,
}

/// The classification of one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    /// Regular, near-singular or singular.
    pub region: Region,
    /// Boundary or internal when not regular.
    pub kind: Option<SingularityKind>,
    /// Factors near zero: normalised value (|factor|/amplitude, see
    /// [`ArmStructure::normalized`]) below `boundary_threshold`, i.e. within about 5° of the
    /// factor's zero set, for factors that can vanish within the joint limits
    /// ([`ArmStructure::zero_within_limits`]); filled from the front in the order ElbowBoundary,
    /// Shoulder, Wrist, ElbowInternal (fixed capacity; `None` entries unused). Always empty for
    /// other arms.
    pub factors: [Option<Factor>; 4],
    /// Factor values (3-1-2 arms only; all `None` otherwise), raw units (s2, c5 dimensionless,
    /// f1 in m, f2 in m²), order Shoulder, Wrist, ElbowBoundary, ElbowInternal; their product is
    /// det J.
    pub det_factors: [Option<(Factor, f64)>; 4],
    /// Boundary indicator ∈ [0, 1]: 3-1-2: |f2|/hypot(d3 d5 + a3 a4, a4 d3 − a3 d5)
    /// (= |f2|/(d3 d5 + a3 a4) for the stand-in arms, = |s4| ideal); generic: the reach test
    /// sqrt(1 − (d/d_max)²) of [`ReachModel`]. Small = near the boundary.
    pub boundary_indicator: f64,
}

impl Classification {
    /// A regular configuration with no factor information (boundary indicator 1).
    pub fn regular() -> Self {
        Classification {
            region: Region::Regular,
            kind: None,
            factors: [None; 4],
            det_factors: [None; 4],
            boundary_indicator: 1.0,
        }
    }

    /// True when `factor` is among the factors near zero.
    pub fn names(&self, factor: Factor) -> bool {
        self.factors.contains(&Some(factor))
    }

    /// The value of `factor` (3-1-2 arms).
    pub fn factor_value(&self, factor: Factor) -> Option<f64> {
        self.det_factors
            .iter()
            .flatten()
            .find(|(f, _)| *f == factor)
            .map(|(_, v)| *v)
    }
}

/// Generic reach test for arms without the 3-1-2 structure: the distance d from a base point to a
/// wrist point against its maximum d_max over all joint values.
///
/// * Base: the foot on the first axis of the common normal with the second (the shoulder of a
///   PUMA-type arm), or the first joint origin when the two are parallel.
/// * Wrist: with r the number of angular task rows (less the rows in excess of the DOF), the
///   point where the last r axes meet (least squares, if they meet within 1e-6·reach) or else
///   the origin of the first of those joints; the tip origin when r = 0.
/// * `d_max`: found at construction by sampling and pattern search over the joints that move
///   the wrist (revolute joints over [−π, π], limits ignored: the boundary is kinematic).
///
/// Indicator `sqrt(1 − (d/d_max)²)` ∈ [0, 1] (|sin(θ/2)| for a two-link arm with equal links at
/// elbow angle θ).
#[derive(Debug, Clone, PartialEq)]
pub struct ReachModel {
    base: Vector3<f64>,
    /// Body the wrist point is fixed to (`None`: the root).
    body: Option<usize>,
    wrist_in_body: Vector3<f64>,
    max_distance: f64,
}

impl ReachModel {
    /// Builds the reach model for `model` and `task` (allocates; part of the 0.26 ms a
    /// six-joint control stack takes to build, `bench/RESULTS.md`, "Throughput of experiments").
    pub fn new(model: &RobotModel, task: TaskSpace) -> Self {
        let n = model.dof();
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &mut kin, &DVector::zeros(n));
        let reach = model.reach().max(1e-3);
        let axes: Vec<Vector3<f64>> = kin.axis_world.clone();
        let orig: Vec<Vector3<f64>> = kin.body_pos.clone();
        let rot = |i: usize| {
            kin.body_rot
                .get(i)
                .copied()
                .unwrap_or_else(Matrix3::identity)
        };
        let rotational = |i: usize| {
            model
                .joints()
                .get(i)
                .is_some_and(|j| j.kind.is_rotational())
        };

        let base = match (orig.first(), axes.first(), orig.get(1), axes.get(1)) {
            (Some(o0), Some(z0), Some(o1), Some(z1)) if rotational(0) && rotational(1) => {
                let n01 = z0.cross(z1);
                let nn = n01.norm_squared();
                if nn > 1e-12 {
                    let t = (o1 - o0).cross(z1).dot(&n01) / nn;
                    o0 + z0 * t
                } else {
                    *o0
                }
            }
            (Some(o0), ..) => *o0,
            _ => Vector3::zeros(),
        };

        let excess = task.dim().saturating_sub(n);
        let wrist_joints = task
            .angular_dim()
            .saturating_sub(excess)
            .min(n.saturating_sub(1));
        let (body, point_world) = if wrist_joints == 0 || n == 0 {
            let tip = model.link(model.tip());
            let b = tip.body.map(|b| b.index());
            (b, kin.tip_position())
        } else {
            let w = n - wrist_joints;
            let ow = orig.get(w).copied().unwrap_or_else(Vector3::zeros);
            let mut p = ow;
            if wrist_joints >= 2 && (w..n).all(rotational) {
                let mut m = Matrix3::zeros();
                let mut rhs = Vector3::zeros();
                for i in w..n {
                    if let (Some(z), Some(o)) = (axes.get(i), orig.get(i)) {
                        let pr = Matrix3::identity() - z * z.transpose();
                        m += pr;
                        rhs += pr * o;
                    }
                }
                if let Some(inv) = m.try_inverse() {
                    let x = inv * rhs;
                    let meets = (w..n).all(|i| match (axes.get(i), orig.get(i)) {
                        (Some(z), Some(o)) => {
                            let r = x - o;
                            (r - z * r.dot(z)).norm() <= 1e-6 * reach
                        }
                        _ => false,
                    });
                    if meets {
                        p = x;
                    }
                }
            }
            (Some(w - 1), p)
        };
        let wrist_in_body = match body {
            Some(b) => {
                rot(b).transpose() * (point_world - orig.get(b).copied().unwrap_or_default())
            }
            None => point_world,
        };
        let mut rm = ReachModel {
            base,
            body,
            wrist_in_body,
            max_distance: 0.0,
        };
        rm.max_distance = rm.search_max_distance(model, &mut kin);
        rm
    }

    /// `(poses) => wrist point` in the world frame. Prerequisite: `forward_kinematics`.
    pub fn wrist_point(&self, kin: &KinematicsData) -> Vector3<f64> {
        match self.body {
            Some(b) => match (kin.body_rot.get(b), kin.body_pos.get(b)) {
                (Some(r), Some(p)) => r * self.wrist_in_body + p,
                _ => self.wrist_in_body,
            },
            None => self.wrist_in_body,
        }
    }

    /// The base point (world frame).
    pub fn base_point(&self) -> Vector3<f64> {
        self.base
    }

    /// d_max (m).
    pub fn max_distance(&self) -> f64 {
        self.max_distance
    }

    /// `(poses) => sqrt(1 − (d/d_max)²)` ∈ [0, 1]; 1 when the wrist cannot move away from the
    /// base (d_max ≈ 0). No allocation.
    pub fn indicator(&self, kin: &KinematicsData) -> f64 {
        if self.max_distance.is_nan() || self.max_distance <= 1e-9 {
            return 1.0;
        }
        let d = (self.wrist_point(kin) - self.base).norm();
        let r = (d / self.max_distance).clamp(0.0, 1.0);
        if r.is_finite() {
            (1.0 - r * r).max(0.0).sqrt()
        } else {
            1.0
        }
    }

    /// Wrist-to-base distance at `q`: the poses up to the wrist's body only (the search varies
    /// no joint past it), the same bits as a full forward kinematics.
    fn distance(&self, model: &RobotModel, kin: &mut KinematicsData, q: &DVector<f64>) -> f64 {
        match self.body {
            Some(b) if b < model.dof() => body_poses_upto(model, kin, q, b),
            _ => forward_kinematics(model, kin, q),
        }
        (self.wrist_point(kin) - self.base).norm()
    }

    fn search_max_distance(&self, model: &RobotModel, kin: &mut KinematicsData) -> f64 {
        let n = model.dof();
        let active = match self.body {
            Some(b) => (b + 1).min(n),
            None => return 0.0,
        };
        if active == 0 {
            return 0.0;
        }
        let range = |i: usize| -> (f64, f64) {
            match model.joints().get(i) {
                Some(j) if j.kind.is_rotational() => (-std::f64::consts::PI, std::f64::consts::PI),
                Some(j) => {
                    let lo = if j.limits.lower.is_finite() {
                        j.limits.lower
                    } else {
                        -1.0
                    };
                    let hi = if j.limits.upper.is_finite() {
                        j.limits.upper
                    } else {
                        1.0
                    };
                    (lo, hi)
                }
                None => (0.0, 0.0),
            }
        };
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // samples, keeping the best few as starts: the first four of a stable descending sort
        // by distance (`total_cmp`), kept on the way instead of storing every sample
        let samples = (256 * active).min(4096);
        let mut starts: Vec<(f64, DVector<f64>)> = Vec::with_capacity(5);
        let mut q = DVector::zeros(n);
        for s in 0..=samples {
            if s > 0 {
                for i in 0..active {
                    let (lo, hi) = range(i);
                    q[i] = lo + (hi - lo) * uniform();
                }
            }
            let d = self.distance(model, kin, &q);
            let at = starts
                .iter()
                .position(|(e, _)| d.total_cmp(e) == std::cmp::Ordering::Greater)
                .unwrap_or(starts.len());
            if at < 4 {
                starts.insert(at, (d, q.clone()));
                starts.truncate(4);
            }
        }
        // pattern search (coordinate steps, halving)
        let mut best = 0.0f64;
        for (d0, q0) in starts {
            let mut q = q0;
            let mut d = d0;
            let mut step = 0.2;
            while step > 1e-10 {
                let mut improved = false;
                for i in 0..active {
                    let (lo, hi) = range(i);
                    let rotational = model
                        .joints()
                        .get(i)
                        .is_some_and(|j| j.kind.is_rotational());
                    for sgn in [1.0, -1.0] {
                        let old = q[i];
                        let mut x = old + sgn * step;
                        if !rotational {
                            x = x.clamp(lo, hi);
                        }
                        q[i] = x;
                        let dn = self.distance(model, kin, &q);
                        // a real improvement, not rounding along a flat direction
                        if dn > d + 1e-14 * d.max(1e-3) {
                            d = dn;
                            improved = true;
                        } else {
                            q[i] = old;
                        }
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            best = best.max(d);
        }
        best
    }
}

/// `(factors, σ̃_min, rank) => Classification` for a 3-1-2 arm.
pub(crate) fn classify_312(
    arm: &ArmStructure,
    f: &FactorValues,
    sigma_min_scaled: f64,
    rank_deficient: bool,
    params: &AnalysisParams,
) -> Classification {
    let nf = arm.normalized(f);
    let eps_b = params.boundary_threshold;
    let boundary_indicator = nf.elbow_boundary;
    let boundary = boundary_indicator < eps_b;
    let mut factors = [None; 4];
    let mut count = 0;
    let [sh, wr, ei, eb] = arm.zero_within_limits;
    for (value, factor, reachable) in [
        (nf.elbow_boundary, Factor::ElbowBoundary, eb),
        (nf.shoulder, Factor::Shoulder, sh),
        (nf.wrist, Factor::Wrist, wr),
        (nf.elbow_internal, Factor::ElbowInternal, ei),
    ] {
        if reachable && value < eps_b {
            if let Some(slot) = factors.get_mut(count) {
                *slot = Some(factor);
            }
            count += 1;
        }
    }
    let near = sigma_min_scaled < params.near_singular_threshold || count > 0;
    let region = if rank_deficient {
        Region::Singular
    } else if near {
        Region::NearSingular
    } else {
        Region::Regular
    };
    Classification {
        region,
        kind: kind_of(region, boundary),
        factors,
        det_factors: [
            Some((Factor::Shoulder, f.shoulder)),
            Some((Factor::Wrist, f.wrist)),
            Some((Factor::ElbowBoundary, f.elbow_boundary)),
            Some((Factor::ElbowInternal, f.elbow_internal)),
        ],
        boundary_indicator,
    }
}

/// `(reach indicator, σ̃_min, rank) => Classification` for any other arm.
pub(crate) fn classify_generic(
    boundary_indicator: f64,
    sigma_min_scaled: f64,
    rank_deficient: bool,
    params: &AnalysisParams,
) -> Classification {
    let boundary = boundary_indicator < params.boundary_threshold;
    let region = if rank_deficient {
        Region::Singular
    } else if boundary || sigma_min_scaled < params.near_singular_threshold {
        Region::NearSingular
    } else {
        Region::Regular
    };
    Classification {
        region,
        kind: kind_of(region, boundary),
        factors: [None; 4],
        det_factors: [None; 4],
        boundary_indicator,
    }
}

fn kind_of(region: Region, boundary: bool) -> Option<SingularityKind> {
    match region {
        Region::Regular => None,
        _ if boundary => Some(SingularityKind::Boundary),
        _ => Some(SingularityKind::Internal),
    }
}
