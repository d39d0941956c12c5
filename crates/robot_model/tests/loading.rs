//! Pins URDF compilation: every robot in robots/ loads, rotated inertials are rotated, fixed
//! joints fold into bodies, a named tip selects one branch of a tree (the others welded to it),
//! limits are read.

use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Vector3};
use singular_model::{sample, JointKind, ModelOptions, RobotModel};

fn robots() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

#[test]
fn every_shipped_robot_loads() {
    for (rel, dof) in [
        ("ntu_arm/ntu_arm.urdf", 6),
        ("ntu_arm/ntu_arm_ideal.urdf", 6),
        ("planar_3r/planar_3r.urdf", 3),
        ("puma560/puma560.urdf", 6),
    ] {
        let m = RobotModel::from_file(robots().join(rel), &ModelOptions::default())
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.dof(), dof, "{rel}");
        assert_eq!(m.link(m.tip()).name, "tool", "{rel}");
        assert_eq!(m.link(m.root()).name, "world", "{rel}");
    }
}

#[test]
fn ntu_arm_limits_and_reach_follow_the_math_spec() {
    let m = RobotModel::from_file(
        robots().join("ntu_arm/ntu_arm_ideal.urdf"),
        &ModelOptions::default(),
    )
    .unwrap();
    let eff: Vec<f64> = m.joints().iter().map(|j| j.limits.effort).collect();
    assert_eq!(eff, vec![40.0, 40.0, 20.0, 20.0, 5.0, 5.0]);
    assert!(m
        .joints()
        .iter()
        .all(|j| j.limits.velocity == 3.0 && j.kind == JointKind::Revolute));
    let j4 = &m.joints()[3].limits;
    assert!((j4.lower + 150f64.to_radians()).abs() < 1e-9 && j4.upper.abs() < 1e-12);
    assert!((m.reach() - 0.55).abs() < 1e-12, "reach {}", m.reach());
}

fn one_link(inertial_rpy: &str) -> String {
    format!(
        r#"<robot name="r"><link name="world"/>
        <link name="a"><inertial><origin xyz="0.1 0.2 0.3" rpy="{inertial_rpy}"/><mass value="2"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
        <joint name="j" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#
    )
}

#[test]
fn rotated_inertial_origin_rotates_the_tensor() {
    let (r, p, y) = (0.3, -0.5, 1.1);
    let m = RobotModel::from_urdf_str(
        &one_link(&format!("{r} {p} {y}")),
        "t",
        &ModelOptions::default(),
    )
    .unwrap();
    let b = m.bodies()[0];
    let rot = Rotation3::from_euler_angles(r, p, y);
    let expected = rot.matrix()
        * Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03))
        * rot.matrix().transpose();
    assert!((b.inertia_about_com - expected).norm() < 1e-15);
    assert!((b.com - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
    assert_eq!(b.mass, 2.0);
    // and it differs from the unrotated one (the test can fail)
    let m0 = RobotModel::from_urdf_str(&one_link("0 0 0"), "t", &ModelOptions::default()).unwrap();
    assert!((m0.bodies()[0].inertia_about_com - expected).norm() > 1e-3);
}

#[test]
fn named_tip_selects_a_branch_and_fixed_links_merge() {
    let urdf = r#"<robot name="tree"><link name="world"/>
      <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <link name="b"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <link name="c"><inertial><origin xyz="0 0 0.5"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <link name="d"/>
      <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 1"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="j3" type="fixed"><parent link="a"/><child link="c"/><origin xyz="1 0 0"/></joint>
      <joint name="j4" type="fixed"><parent link="c"/><child link="d"/></joint>
    </robot>"#;
    let err = RobotModel::from_urdf_str(urdf, "tree.urdf", &ModelOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("candidate tips"), "{err}");
    let m = RobotModel::from_urdf_str(
        urdf,
        "tree.urdf",
        &ModelOptions {
            tip: Some("d".into()),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(m.dof(), 1);
    assert_eq!(
        m.links()
            .iter()
            .map(|l| l.name.as_str())
            .collect::<Vec<_>>(),
        ["world", "a", "c", "d"]
    );
    // body of j1 = a (1 kg at 0) + c (3 kg at (1,0,0.5)) + the off-chain branch b welded at
    // j2 = 0 (1 kg at (0,0,1))
    let b = m.bodies()[0];
    assert!((b.mass - 5.0).abs() < 1e-15);
    assert!((b.com - Vector3::new(0.6, 0.0, 0.5)).norm() < 1e-15);
    assert_eq!(m.locked_joints()[0].name, "j2");
    let m2 = RobotModel::from_urdf_str(
        urdf,
        "tree.urdf",
        &ModelOptions {
            tip: Some("b".into()),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(m2.dof(), 2);
    assert_eq!(m2.joints()[1].kind, JointKind::Prismatic);
}

#[test]
fn generated_chains_of_many_sizes_compile() {
    for n in [2, 3, 6, 7, 12, 24] {
        assert_eq!(sample::serial_chain(n).dof(), n);
    }
    assert_eq!(sample::planar(&[1.0, 1.0, 1.0]).dof(), 3);
}
