//! Pins: contact forces are physical — a loose box resting on a table reports a summed normal
//! force equal to its weight (within 2 %), pointing up — and an arm that falls onto a table
//! reports contacts on its own links, by link name, with the table as the other body.

mod common;

use std::collections::BTreeSet;

use common::{load, ntu_over_table, NTU};
use nalgebra::{Isometry3, Vector3};
use singular_sim::{
    ContactBody, DynamicObject, Environment, Obstacle, RapierEnv, RapierOptions, Shape,
};

#[test]
fn box_on_table_normal_force_equals_weight() {
    let (src, model) = load(NTU);
    let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    // hold the arm still so it stays out of the way (it is far from the table anyway)
    let table = env
        .add_obstacle(&Obstacle::cuboid(
            Vector3::new(0.3, 0.3, 0.05),
            Isometry3::translation(1.5, 0.0, 0.05),
        ))
        .unwrap();
    let mass = 2.0;
    let boxed = env
        .add_dynamic_object(&DynamicObject::new(
            Shape::Box {
                half_extents: Vector3::new(0.05, 0.04, 0.03),
            },
            Isometry3::translation(1.5, 0.0, 0.1 + 0.03 + 0.005),
            mass,
        ))
        .unwrap();
    let weight = mass * 9.81;
    // settle, then average over 100 steps
    for _ in 0..500 {
        env.step().unwrap();
    }
    let mut sum = 0.0;
    let mut max_depth = 0.0_f64;
    for _ in 0..100 {
        env.step().unwrap();
        let mut fz = 0.0;
        for c in env.contacts() {
            if c.body == ContactBody::Object(boxed) && c.other == ContactBody::Obstacle(table) {
                assert!(c.normal_world.z > 0.999, "normal {:?}", c.normal_world);
                fz += c.force * c.normal_world.z;
                max_depth = max_depth.max(c.depth);
            }
        }
        sum += fz;
    }
    let mean = sum / 100.0;
    eprintln!("box on table: mean normal force {mean:.4} N, weight {weight:.4} N, max depth {max_depth:.1e} m");
    assert!(
        (mean - weight).abs() <= 0.02 * weight,
        "{mean} N vs {weight} N"
    );
    // the box rests on the table top (z = 0.1) within the solver's penetration
    let z = env.object_pose(boxed).unwrap().translation.z;
    assert!((z - 0.13).abs() < 2e-3, "box centre at z = {z}");
    assert!(max_depth < 2e-3);
}

#[test]
fn falling_arm_reports_contacts_by_link_name() {
    let (_, model) = load(NTU);
    let options = RapierOptions {
        arm: singular_sim::ArmOptions {
            joint_limits: true,
            ..Default::default()
        },
        ..Default::default()
    };
    // no torque: the arm falls from a raised pose onto the table (top at z = -0.3)
    let (mut env, table) = ntu_over_table(&options);
    let mut touched = BTreeSet::new();
    let mut first = None;
    for k in 0..1500 {
        env.step().unwrap();
        for c in env.contacts() {
            let link = c.link().expect("every contact here involves the arm");
            assert_eq!(c.other, ContactBody::Obstacle(table));
            assert!(
                c.normal_world.z > 0.99,
                "normal on the arm points up: {:?}",
                c.normal_world
            );
            assert!(c.depth < 0.01, "penetration {} m", c.depth);
            touched.insert(model.link(link).name.clone());
            first.get_or_insert(k);
        }
    }
    eprintln!("arm touched the table with {touched:?}, first at step {first:?}");
    assert!(first.is_some(), "the arm never reached the table");
    let arm_links: BTreeSet<String> = model.links()[1..].iter().map(|l| l.name.clone()).collect();
    assert!(touched.is_subset(&arm_links));
    // at rest the table carries part of the arm's weight
    let fz: f64 = env
        .contacts()
        .iter()
        .map(|c| c.force * c.normal_world.z)
        .sum();
    let arm_weight: f64 = model.bodies().iter().map(|b| b.mass).sum::<f64>() * 9.81;
    eprintln!("resting contact force {fz:.2} N of the arm's {arm_weight:.2} N weight");
    assert!(fz > 0.05 * arm_weight && fz < arm_weight);
}
