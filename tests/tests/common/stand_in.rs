//! The stand-in scenarios of the type-II paper's comparison on the NTU arm (ideal variant;
//! positions given in D-H frame 0 = link `base` and mapped to the world): B (boundary), I
//! (internal, two readings) and I' (internal, easy), as `docs/theory.md` §6.5 states them.

use nalgebra::{
    DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use singular_model::RobotModel;

use singular_control::goal::{Goal, Line, MinJerk, OrientationProfile, Waypoints};

/// A scenario: goal, start state and duration.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name (`"B"`, `"I"`, `"I'"`).
    pub name: &'static str,
    /// The desired trajectory (world frame).
    pub goal: Goal,
    /// Start configuration (at rest).
    pub q0: DVector<f64>,
    /// Suggested duration (s).
    pub duration: f64,
}

fn frame0(model: &RobotModel) -> Result<Isometry3<f64>, String> {
    singular_control::frames::world_from_fixed_link(model, "base").map_err(|e| e.to_string())
}

fn p0(w: &Isometry3<f64>, p: [f64; 3]) -> Vector3<f64> {
    (w * Point3::new(p[0], p[1], p[2])).coords
}

fn r0(w: &Isometry3<f64>, rows: [[f64; 3]; 3]) -> Rotation3<f64> {
    w.rotation.to_rotation_matrix()
        * Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| rows[i][j]))
}

fn ik(
    model: &RobotModel,
    p: Vector3<f64>,
    r: Rotation3<f64>,
    seed_deg: [f64; 6],
) -> Result<DVector<f64>, String> {
    let target = Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_rotation_matrix(&r),
    );
    let seed = DVector::from_iterator(6, seed_deg.iter().map(|d| d.to_radians()));
    let (q, residual) = singular_kinematics::solve_ik(model, &target, &seed, [true; 6]);
    if residual < 1e-12 {
        Ok(q)
    } else {
        Err(format!(
            "stand-in scenario: IK did not converge (residual {residual:.1e})"
        ))
    }
}

/// The min-jerk line `a → b` over `duration` seconds at the fixed orientation `r`.
fn line_fixed(a: Vector3<f64>, b: Vector3<f64>, duration: f64, r: Rotation3<f64>) -> Goal {
    Goal::Line(Line {
        from: a,
        to: b,
        timing: MinJerk {
            start: 0.0,
            duration,
        },
        orientation: OrientationProfile::Fixed(r),
    })
}

/// **B (boundary)**: from p0 = p* − 0.15 r̂ (q0 = (0, 128.625°, 0, −87.134°, 0, 48.509°)) out
/// to the unreachable p* + `overshoot`·r̂ in 0.8 s and back in 0.8 s, at fixed
/// R* = `[[1,0,0],[0,0,1],[0,−1,0]]` (frame 0); p* = (0.65, 0, 0), r̂ = x0. theory default
/// overshoot 0.05 m.
pub fn boundary(model: &RobotModel, overshoot: f64) -> Result<Scenario, String> {
    let w = frame0(model)?;
    let r = r0(&w, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]);
    let start = p0(&w, [0.5, 0.0, 0.0]);
    let out = p0(&w, [0.65 + overshoot, 0.0, 0.0]);
    let q0 = ik(model, start, r, [0.0, 128.625, 0.0, -87.134, 0.0, 48.509])?;
    Ok(Scenario {
        name: "B",
        goal: Goal::Waypoints(Waypoints::new(&[start, out], &[0.8], 0.0, true, 0.0, r)),
        q0,
        duration: 2.0,
    })
}

/// **I (internal, along y0)**: the y0 line through p* = (−0.35, 0, 0.3) from y = −0.1 to
/// +0.1 in 1.5 s at fixed R* = `[[−1,0,0],[0,0,1],[0,1,0]]` (frame 0). Start: the IK solution
/// at y = −0.1, q ≈ (89.66°, −19.47°, −91.0°, −86.18°, 19.52°, −3.94°) (every solution of
/// this line has q1 ≈ ±90°: the singular direction has already been turned ⟂ y0 there).
pub fn internal_y(model: &RobotModel) -> Result<Scenario, String> {
    let w = frame0(model)?;
    let r = r0(&w, [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
    let a = p0(&w, [-0.35, -0.1, 0.3]);
    let b = p0(&w, [-0.35, 0.1, 0.3]);
    let q0 = ik(model, a, r, [89.66, -19.47, -91.0, -86.18, 19.52, -3.94])?;
    Ok(Scenario {
        name: "I",
        goal: line_fixed(a, b, 1.5, r),
        q0,
        duration: 2.0,
    })
}

/// **I (internal, from the q1 = q3 = 0 branch)**: arrive along x0 at the shoulder singularity
/// p* = (−0.35, 0, 0.3) on the q1 = q3 = 0 branch (from x = −0.40, q ≈ (0, −9.6°, 0,
/// −79.44°, 0, −0.96°), 0.75 s), then leave along y0 to y = +0.1 (0.75 s), fixed R*. At p*
/// the singular direction u_s (v_y with ω_z) is aligned with the second leg: the null motion
/// must turn it by 90° (q1 → 90°, q3 → −90°; V from 0.4455 to 0, theory §6.3). Our
/// reconstruction of "starting from the q1 = q3 = 0 branch" (no IK solution of the y0 line
/// itself lies on that branch).
pub fn internal_aligned(model: &RobotModel) -> Result<Scenario, String> {
    let w = frame0(model)?;
    let r = r0(&w, [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
    let a = p0(&w, [-0.40, 0.0, 0.3]);
    let s = p0(&w, [-0.35, 0.0, 0.3]);
    let b = p0(&w, [-0.35, 0.1, 0.3]);
    let q0 = ik(model, a, r, [0.0, -9.6, 0.0, -79.44, 0.0, -0.96])?;
    Ok(Scenario {
        name: "I",
        goal: Goal::Waypoints(Waypoints::new(
            &[a, s, b],
            &[0.75, 0.75],
            0.0,
            false,
            0.0,
            r,
        )),
        q0,
        duration: 2.0,
    })
}

/// **I' (internal, easy)**: the x0 line from x = −0.40 to −0.30 through p*, fixed R*, 1.5 s;
/// q1 = q3 = 0 and q2 passes through 0 (u_s ⟂ motion).
pub fn internal_x(model: &RobotModel) -> Result<Scenario, String> {
    let w = frame0(model)?;
    let r = r0(&w, [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
    let a = p0(&w, [-0.40, 0.0, 0.3]);
    let b = p0(&w, [-0.30, 0.0, 0.3]);
    let q0 = ik(model, a, r, [0.0, -9.6, 0.0, -79.44, 0.0, -0.96])?;
    Ok(Scenario {
        name: "I'",
        goal: line_fixed(a, b, 1.5, r),
        q0,
        duration: 2.0,
    })
}
