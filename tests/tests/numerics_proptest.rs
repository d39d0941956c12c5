//! Pins numerical health under random states, including exact singular configurations (each
//! 3-1-2 factor's zero set, q = 0 of the NTU arm with rank 3, the planar 3R at θ2 = 0 and π):
//! every controller returns finite commands within the joint limits, and the analysis returns
//! finite values (only the condition number may be infinite).

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::DVector;
use proptest::prelude::*;
use singular_analysis::{analyze, AnalysisParams, SingularityData, TaskSpace};
use singular_control::{
    goal::GoalSpec, solution::CommandKind, spec::ControllerSpec, stack::ControlStack,
};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::{ModelOptions, RobotModel};
use singular_tests::workspace_root;

fn model(rel: &str) -> RobotModel {
    RobotModel::from_file(
        workspace_root().join("robots").join(rel),
        &ModelOptions::default(),
    )
    .unwrap()
}

fn check_state(
    model: &RobotModel,
    task_toml: &str,
    task: TaskSpace,
    q: &[f64],
    qd: &[f64],
    goal_offset: [f64; 3],
) -> Result<(), TestCaseError> {
    let n = model.dof();
    let q = DVector::from_column_slice(q);
    let qd = DVector::from_column_slice(qd);
    let params = AnalysisParams::for_model(model);
    let mut kin = KinematicsData::new(model);
    update_kinematics(model, &mut kin, &q, &qd);
    let mut sdata = SingularityData::new(model, task);
    analyze(model, &kin, &params, &mut sdata);
    let r = &sdata.report;
    let finite = [
        r.sigma_min,
        r.sigma_min_scaled,
        r.manipulability,
        r.manipulability_scaled,
        r.inverse_condition_scaled,
    ];
    prop_assert!(
        finite.iter().all(|x| x.is_finite()),
        "analysis not finite at {q:?}"
    );
    prop_assert!(r
        .raw
        .sigma
        .iter()
        .chain(r.scaled.sigma.iter())
        .all(|x| x.is_finite()));
    prop_assert!(r.raw.u.iter().chain(r.raw.v.iter()).all(|x| x.is_finite()));
    prop_assert!(r.det.is_none_or(|d| d.is_finite()));
    prop_assert!(!r.condition_number.is_nan());
    let p = kin.world_from_tip.translation.vector;
    let goal_spec: GoalSpec = toml::from_str(&format!(
        "kind = \"line\"\nto = [{}, {}, {}]\nduration = 0.5",
        p.x + goal_offset[0],
        p.y + goal_offset[1],
        p.z + goal_offset[2]
    ))
    .unwrap();
    let goal = goal_spec.build(model, &kin.world_from_tip).unwrap();
    for kind in ControllerSpec::KINDS {
        let spec: ControllerSpec =
            toml::from_str(&format!("kind = \"{kind}\"\n{task_toml}")).unwrap();
        let Ok(ctrl) = spec.build(model) else {
            continue;
        };
        let mut stack = ControlStack::new(model, ctrl, goal.clone(), 1e-3).unwrap();
        stack.tick(0.0, &q, &qd);
        for k in 0..3 {
            let sol = stack.step_controller(0.1 * k as f64);
            prop_assert!(
                sol.command.iter().all(|x| x.is_finite()),
                "{kind}: non-finite command at {q:?}"
            );
            for (j, c) in sol.command.iter().enumerate() {
                let l = &model.joints()[j].limits;
                let lim = match sol.kind {
                    CommandKind::JointTorque => l.effort,
                    CommandKind::JointVelocity => l.velocity,
                };
                prop_assert!(
                    c.abs() <= lim * (1.0 + 1e-9),
                    "{kind}: joint {j} command {c} beyond limit {lim} at {q:?}"
                );
            }
        }
        let _ = n;
    }
    Ok(())
}

fn angle() -> impl Strategy<Value = f64> {
    -PI..PI
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn ntu_arm_on_each_factor_zero_set(which in 0usize..5, a in angle(), b in -2.3f64..2.3, c in angle(), d in -2.6f64..0.0, e in angle(), f in -1.5f64..1.5,
                                       qd in proptest::collection::vec(-1.0f64..1.0, 6), off in proptest::array::uniform3(-0.1f64..0.1)) {
        let m = model("ntu_arm/ntu_arm.urdf");
        let q = match which {
            0 => [a, 0.0, c, d, e, f],              // shoulder s2 = 0
            1 => [a, b, c, d, FRAC_PI_2, f],        // wrist c5 = 0
            2 => [a, b, c, d, -FRAC_PI_2, f],
            3 => [a, b, c, 0.0, e, f],              // elbow boundary f2 = 0 (straight)
            _ => [0.0; 6],                          // q = 0: rank 3 on the ideal arm
        };
        check_state(&m, "", TaskSpace::full(), &q, &qd, off)?;
        let ideal = model("ntu_arm/ntu_arm_ideal.urdf");
        check_state(&ideal, "", TaskSpace::full(), &q, &qd, off)?;
    }

    #[test]
    fn planar_3r_at_theta2_zero_and_pi(pi_case in any::<bool>(), a in angle(), c in angle(), qd in proptest::collection::vec(-1.0f64..1.0, 3), off in proptest::array::uniform3(-0.2f64..0.2)) {
        let m = model("planar_3r/planar_3r.urdf");
        let q = [a, if pi_case { PI } else { 0.0 }, c];
        check_state(&m, "task = \"planar\"", TaskSpace::planar(), &q, &qd, [off[0], off[1], 0.0])?;
    }
}
