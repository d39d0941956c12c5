//! Pins our FK, tip Jacobian, mass matrix and gravity torque against Pinocchio (an independent
//! implementation, installed with pip) on every robot in robots/ at random q, to 1e-9.

use std::io::Write;
use std::process::{Command, Stdio};

use kinematics::*;
use nalgebra::DVector;
use robot_model::{ModelOptions, RobotModel};
use serde_json::{json, Value};
use singular_tests::{python_with, workspace_root};

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn fk_jacobian_mass_matrix_and_gravity_agree_with_pinocchio() {
    let Some(python) = python_with(&["pinocchio", "numpy"], "pinocchio_crosscheck") else {
        return;
    };
    let script = workspace_root().join("tests/py/pinocchio_check.py");
    let mut seed = 1234u64;
    for rel in [
        "ntu_arm/ntu_arm.urdf",
        "ntu_arm/ntu_arm_ideal.urdf",
        "planar_3r/planar_3r.urdf",
        "puma560/puma560.urdf",
    ] {
        let path = workspace_root().join("robots").join(rel);
        let model = RobotModel::from_file(&path, &ModelOptions::default()).expect("robot loads");
        let qs: Vec<Vec<f64>> = (0..25)
            .map(|_| {
                model
                    .joints()
                    .iter()
                    .map(|j| {
                        let lo = j.limits.lower.max(-3.0);
                        let hi = j.limits.upper.min(3.0); // continuous joints: ±3 rad
                        lo + (hi - lo) * lcg(&mut seed)
                    })
                    .collect()
            })
            .collect();
        let req = json!({"urdf": path, "tip": "tool", "qs": qs});
        let mut child = Command::new(&python)
            .arg(&script)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("spawn python");
        child
            .stdin
            .take()
            .expect("stdin")
            .write_all(req.to_string().as_bytes())
            .expect("write request");
        let out = child.wait_with_output().expect("python output");
        assert!(out.status.success(), "pinocchio script failed on {rel}");
        let reply: Value = serde_json::from_slice(&out.stdout).expect("json");
        let names: Vec<&str> = reply["joint_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(
            names,
            model.joint_names().collect::<Vec<_>>(),
            "{rel}: joint order"
        );

        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        let n = model.dof();
        for (q, st) in qs.iter().zip(reply["states"].as_array().unwrap()) {
            let qv = DVector::from_column_slice(q);
            forward_kinematics(&model, &mut kin, &qv);
            tip_jacobian(&model, &mut kin);
            mass_matrix(&model, &kin, &mut dy);
            coriolis_and_gravity(&model, &kin, &mut dy, &DVector::zeros(n));
            let get = |v: &Value, i: usize, j: usize| v[i][j].as_f64().unwrap();
            let mut err: f64 = 0.0;
            for i in 0..3 {
                err = err.max(
                    (kin.world_from_tip.translation.vector[i]
                        - st["position"][i].as_f64().unwrap())
                    .abs(),
                );
                let r = kin.world_from_tip.rotation.to_rotation_matrix();
                for j in 0..3 {
                    err = err.max((r[(i, j)] - get(&st["rotation"], i, j)).abs());
                }
            }
            assert!(err < 1e-9, "{rel} q={q:?}: FK differs by {err}");
            for i in 0..6 {
                for j in 0..n {
                    let d = (kin.jacobian[(i, j)] - get(&st["jacobian"], i, j)).abs();
                    assert!(d < 1e-9, "{rel} q={q:?}: J[{i}][{j}] differs by {d}");
                }
            }
            for i in 0..n {
                for j in 0..n {
                    let d = (dy.mass_matrix[(i, j)] - get(&st["mass_matrix"], i, j)).abs();
                    assert!(d < 1e-9, "{rel} q={q:?}: M[{i}][{j}] differs by {d}");
                }
                let d = (dy.gravity[i] - st["gravity"][i].as_f64().unwrap()).abs();
                assert!(d < 1e-9, "{rel} q={q:?}: g[{i}] differs by {d}");
            }
        }
        eprintln!("pinocchio agrees on {rel} at {} random q", qs.len());
    }
}
