//! Pins where `ArmJoints::for_model` puts the shoulder, elbow and wrist: at the 3-1-2 arms'
//! shoulder and wrist centres (the nearest joint origins), by the number of joints elsewhere.

mod common;

use common::*;
use nalgebra::DVector;
use singular_analysis::{ArmJoints, ArmStructure};
use singular_kinematics::{forward_kinematics, KinematicsData};

#[test]
fn a_312_arm_gets_the_joint_origins_nearest_its_centres() {
    for model in [ntu(), ntu_ideal()] {
        let name = model.name().to_string();
        let Some(arm) = ArmStructure::detect(&model) else {
            panic!("{name}: a 3-1-2 arm");
        };
        let j = ArmJoints::for_model(&model);
        let mut kin = KinematicsData::new(&model);
        forward_kinematics(&model, &mut kin, &DVector::zeros(model.dof()));
        let d = |k: usize, c: nalgebra::Vector3<f64>| (kin.body_pos[k] - c).norm();
        for k in 0..=2 {
            assert!(
                d(j.shoulder, arm.shoulder_centre) <= d(k, arm.shoulder_centre),
                "{name}"
            );
        }
        for k in 4..=5 {
            assert!(
                d(j.wrist, arm.wrist_centre) <= d(k, arm.wrist_centre),
                "{name}"
            );
        }
        assert_eq!(j.elbow, 3, "{name}");
        // the wrist centre is where axes 4 and 5 meet: W lies on both lines
        for k in 4..=5 {
            let z = kin.axis_world[k].normalize();
            let r = arm.wrist_centre - kin.body_pos[k];
            assert!(
                (r - z * r.dot(&z)).norm() < 1e-9 * model.reach(),
                "{name} axis {k}"
            );
        }
    }
}

#[test]
fn the_stand_in_arms_keep_their_documented_joints() {
    // joints 1–3 share their origin with S (the first is taken), joint 6 sits at W
    let expected = ArmJoints {
        shoulder: 0,
        elbow: 3,
        wrist: 5,
    };
    assert_eq!(ArmJoints::for_model(&ntu()), expected);
    assert_eq!(ArmJoints::for_model(&ntu_ideal()), expected);
}

#[test]
fn other_arms_fall_back_to_the_layout_by_dof() {
    for n in 1..=9 {
        let model = singular_model::sample::serial_chain(n);
        if ArmStructure::detect(&model).is_none() {
            assert_eq!(
                ArmJoints::for_model(&model),
                ArmJoints::by_dof(n),
                "n = {n}"
            );
        }
    }
    let planar = planar_3r();
    assert_eq!(ArmJoints::for_model(&planar), ArmJoints::by_dof(3));
}
