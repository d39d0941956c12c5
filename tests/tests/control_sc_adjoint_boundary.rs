//! Pins the adjoint method's boundary motion on random singular poses: started on a gimbal-lock
//! pose (the PUMA 560's wrist, q5 = 0; the NTU arm's shoulder, s2 = 0) and commanded to turn
//! its tool, position held, about the one axis the arm can turn it about with the locking joint
//! held, it reports `boundary_motion`, never `self_motion`, keeps the path's direction and
//! completes it.

use nalgebra::{DMatrix, DVector, Isometry3, UnitQuaternion, Vector3};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::{ModelOptions, RobotModel};
use singular_runner::singular_lines::{scaled_sigma, SingularLine};
use singular_runner::{run_one, status_time, RunOptions, Scenario};
use singular_tests::{workspace_root, SplitMix};

const START: f64 = 0.2;
const DURATION: f64 = 1.5;
const TAIL: f64 = 1.0;

struct Arm {
    name: &'static str,
    urdf: &'static str,
    /// The locking joint (0-based) and its value on the singular set.
    joint: usize,
    value: f64,
}

/// The unit axis about which the tool turns with its position held and joint `lock` still:
/// the angular image of the null space of J's linear rows without column `lock`, when that
/// image is one-dimensional.
fn boundary_axis(j: &DMatrix<f64>, lock: usize) -> Option<Vector3<f64>> {
    let n = j.ncols();
    let keep: Vec<usize> = (0..n).filter(|&c| c != lock).collect();
    let lin = DMatrix::from_fn(3, keep.len(), |r, c| j[(r, keep[c])]);
    let full = DMatrix::from_fn(keep.len(), keep.len(), |a, b| {
        (0..3).map(|r| lin[(r, a)] * lin[(r, b)]).sum::<f64>()
    });
    let eig = full.symmetric_eigen();
    let mut image = Vec::new();
    for (k, lambda) in eig.eigenvalues.iter().enumerate() {
        if lambda.abs() < 1e-12 {
            let v = eig.eigenvectors.column(k);
            let w: Vector3<f64> = Vector3::from_fn(|r, _| {
                keep.iter()
                    .enumerate()
                    .map(|(c, &jc)| j[(3 + r, jc)] * v[c])
                    .sum()
            });
            if w.norm() > 1e-6 {
                image.push(w);
            }
        }
    }
    let first = image.first()?.normalize();
    // one-dimensional: every image vector parallel to the first
    image
        .iter()
        .all(|w| w.normalize().cross(&first).norm() < 1e-6)
        .then_some(first)
}

/// A boundary rotation of `arm` from a random pose of its singular set, or `None` for an
/// unusable draw.
fn draw(arm: &Arm, model: &RobotModel, rng: &mut SplitMix) -> Option<SingularLine> {
    let mut q: Vec<f64> = model
        .joints()
        .iter()
        .map(|jt| {
            let lo = jt.limits.lower.max(-std::f64::consts::PI) + 0.1;
            let hi = jt.limits.upper.min(std::f64::consts::PI) - 0.1;
            lo + (hi - lo) * rng.unit()
        })
        .collect();
    q[arm.joint] = arm.value;
    let mut kin = KinematicsData::new(model);
    let sig = scaled_sigma(model, &mut kin, &q);
    let n = sig.len();
    if sig[n - 1] > 1e-9 || sig[n - 2] < 0.04 {
        return None;
    }
    forward_kinematics(model, &mut kin, &DVector::from_column_slice(&q));
    tip_jacobian(model, &mut kin);
    let j = DMatrix::from_fn(6, model.dof(), |r, c| kin.jacobian[(r, c)]);
    let axis = boundary_axis(&j, arm.joint)?;
    let from = kin.world_from_tip;
    let angle = (0.3 + 0.5 * rng.unit()) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
    let to = Isometry3::from_parts(
        from.translation,
        UnitQuaternion::from_scaled_axis(axis * angle) * from.rotation,
    );
    Some(SingularLine {
        q_singular: q.clone(),
        q_start: q,
        from,
        to,
        direction: axis,
        blocked_fraction: 0.0,
        min_sigma_on_line: 0.0,
    })
}

#[test]
fn boundary_rotations_on_random_singular_poses_keep_to_the_set_and_complete() {
    let arms = [
        Arm {
            name: "puma_wrist",
            urdf: "puma560/puma560.urdf",
            joint: 4,
            value: 0.0,
        },
        Arm {
            name: "ntu_shoulder",
            urdf: "ntu_arm/ntu_arm_ideal.urdf",
            joint: 1,
            value: 0.0,
        },
    ];
    let mut fails = vec![];
    for arm in &arms {
        let urdf = workspace_root().join("robots").join(arm.urdf);
        let model = RobotModel::from_file(&urdf, &ModelOptions::default()).expect("robot");
        let mut rng = SplitMix(0x5eed_b0da + arm.joint as u64);
        let mut ran = 0;
        for _ in 0..200 {
            if ran == 6 {
                break;
            }
            let Some(line) = draw(arm, &model, &mut rng) else {
                continue;
            };
            ran += 1;
            let toml = line.scenario_toml(
                &urdf.display().to_string(),
                START,
                DURATION,
                TAIL,
                &[("sc_adjoint", "kind = \"sc_adjoint\"")],
            );
            let s = Scenario::from_str(&toml, std::path::Path::new("boundary_line.toml"))
                .expect("scenario");
            let sm = run_one(&s, "sc_adjoint", &RunOptions::default())
                .expect("run")
                .summary;
            let dur = START + DURATION + TAIL;
            let boundary = status_time(&sm, dur, "boundary_motion");
            let self_motion = status_time(&sm, dur, "self_motion");
            let tag = format!("{} draw {ran}", arm.name);
            println!(
                "{tag}: boundary {boundary:.3} s, self-motion {self_motion:.3} s, path {:.2e} m, \
                 {:.2e} rad, completed {:?}",
                sm.max_path_deviation, sm.max_path_orientation_deviation, sm.completion_time
            );
            // the whole motion on the set: from the goal's start to its end at least
            if boundary < DURATION {
                fails.push(format!("{tag}: boundary motion only {boundary:.3} s"));
            }
            if self_motion > 0.0 {
                fails.push(format!("{tag}: self-motion {self_motion:.3} s"));
            }
            if !(sm.max_path_deviation <= 1e-3 && sm.max_path_orientation_deviation <= 1e-3) {
                fails.push(format!(
                    "{tag}: off the path by {:.2e} m, {:.2e} rad",
                    sm.max_path_deviation, sm.max_path_orientation_deviation
                ));
            }
            if !sm
                .completion_time
                .is_some_and(|t| t <= START + DURATION + 0.1)
            {
                fails.push(format!("{tag}: completed at {:?}", sm.completion_time));
            }
        }
        assert_eq!(ran, 6, "{}: six usable draws", arm.name);
    }
    assert!(fails.is_empty(), "{fails:#?}");
}
