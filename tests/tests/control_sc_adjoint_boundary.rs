//! Pins the adjoint method's boundary motion and reflection on random poses. Started on a
//! gimbal-lock pose (the PUMA 560's wrist, q5 = 0; the NTU arm's shoulder, s2 = 0) and commanded
//! to turn its tool, position held, about the one axis the arm can turn it about with the
//! locking joint held, it reports `boundary_motion`, never `self_motion`, keeps the path's
//! direction and completes it. Commanded along a line out of the PUMA's reach, its elbow crosses
//! the stretched pose and it reports `reflect` with the tip kept on its line.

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

#[test]
fn lines_out_of_reach_reflect_at_the_stretched_elbow_on_random_poses() {
    let urdf = workspace_root().join("robots/puma560/puma560.urdf");
    let model = RobotModel::from_file(&urdf, &ModelOptions::default()).expect("robot");
    let mut kin = KinematicsData::new(&model);
    let mut rng = SplitMix(0x0ef1_ec75);
    let mut fails = vec![];
    for k in 0..6 {
        // joint 3 at -1.2 rad, 0.3 rad inside the stretched elbow; the others at random
        let q = vec![
            rng.range(-1.0, 1.0),
            rng.range(-0.8, -0.2),
            -1.2,
            rng.range(-1.0, 1.0),
            rng.range(0.5, 1.2),
            rng.range(-1.0, 1.0),
        ];
        // the stretched elbow: the smallest σ̃ over joint 3 in [-2, -1.2]
        let (stretch, _) = (0..=800)
            .map(|i| {
                let mut qs = q.clone();
                qs[2] = -2.0 + 0.8 * i as f64 / 800.0;
                let s = *scaled_sigma(&model, &mut kin, &qs).last().expect("σ");
                (qs[2], s)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("scan");
        let pose = |kin: &mut KinematicsData, q: &[f64]| {
            forward_kinematics(&model, kin, &DVector::from_column_slice(q));
            kin.world_from_tip
        };
        let from = pose(&mut kin, &q);
        let mut qs = q.clone();
        qs[2] = stretch;
        let out = pose(&mut kin, &qs).translation.vector - from.translation.vector;
        let d = out.normalize();
        let line = SingularLine {
            q_singular: qs,
            q_start: q,
            from,
            to: Isometry3::from_parts((from.translation.vector + d * 0.2).into(), from.rotation),
            direction: d,
            blocked_fraction: 1.0,
            min_sigma_on_line: 0.0,
        };
        let toml = line.scenario_toml(
            &urdf.display().to_string(),
            START,
            1.0,
            2.5,
            &[("sc_adjoint", "kind = \"sc_adjoint\"")],
        );
        let s = Scenario::from_str(&toml, std::path::Path::new("reflect_line.toml")).expect("toml");
        let opts = RunOptions {
            keep_trace: true,
            ..RunOptions::default()
        };
        let run = run_one(&s, "sc_adjoint", &opts).expect("run");
        let sm = &run.summary;
        let dur = START + 1.0 + 2.5;
        let reflect = status_time(sm, dur, "reflect");
        let self_motion = status_time(sm, dur, "self_motion");
        let q3 = &run.trace.q[2];
        let crossings = q3
            .windows(2)
            .filter(|w| (w[0] - stretch).signum() != (w[1] - stretch).signum())
            .count();
        println!(
            "draw {k}: stretch {stretch:.3}, reflect {reflect:.3} s, self-motion {self_motion:.3} s, \
             {crossings} crossings, off the line {:.2} mm",
            sm.max_path_deviation * 1e3
        );
        if !(reflect > 0.5 && self_motion > 0.0 && crossings >= 2) {
            fails.push(format!(
                "draw {k}: reflect {reflect:.3} s, self-motion {self_motion:.3} s, {crossings} crossings"
            ));
        }
        if !(sm.max_path_deviation <= 2e-3) || sm.nan_count > 0 {
            fails.push(format!(
                "draw {k}: off the line by {:.2} mm",
                sm.max_path_deviation * 1e3
            ));
        }
    }
    assert!(fails.is_empty(), "{fails:#?}");
}
