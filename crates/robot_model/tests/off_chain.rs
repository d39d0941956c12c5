//! Pins the reduced model of a tree: massless frame links load, bodies off the chain are
//! welded at the lock configuration with their mass merged into the chain body, and
//! `package://` URIs resolve through the documented search path.

use std::path::PathBuf;

use nalgebra::Vector3;
use singular_model::{resolve_uri, ModelOptions, PackagePath, RobotModel, UrdfSource};

const TREE: &str = r#"<robot name="gripper_arm">
  <link name="world"/>
  <link name="a"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool0"><inertial><mass value="0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="finger"><inertial><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="fingertip"><inertial><mass value="0.1"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="10"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="a"/><child link="tool0"/>
    <origin xyz="0 0 0.2"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="a"/><child link="finger"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="1" effort="10"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="finger"/><child link="fingertip"/>
    <origin xyz="0 0 0.05"/></joint>
</robot>"#;

fn load(lock: &[(&str, f64)]) -> RobotModel {
    RobotModel::from_urdf_str(
        TREE,
        "tree.urdf",
        &ModelOptions {
            tip: Some("tool0".into()),
            lock: lock.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn off_chain_bodies_weigh_on_the_chain_body_at_the_lock_configuration() {
    let m = load(&[]);
    assert_eq!(m.dof(), 1);
    assert_eq!(m.link(m.tip()).name, "tool0");
    let welded: Vec<&str> = m.welded_links().iter().map(|w| w.name.as_str()).collect();
    assert_eq!(welded, ["finger", "fingertip"]);
    assert_eq!(m.locked_joints().len(), 1);
    assert_eq!(m.locked_joints()[0].value, 0.0);
    let b = m.bodies()[0];
    assert!((b.mass - 1.6).abs() < 1e-15, "mass {}", b.mass);
    // first moment: 1·0.1 + 0.5·0.2 + 0.1·0.25 along z
    let com_z = (0.1 + 0.5 * 0.2 + 0.1 * 0.25) / 1.6;
    assert!(
        (b.com - Vector3::new(0.0, 0.0, com_z)).norm() < 1e-15,
        "com {:?}",
        b.com
    );

    // opening the finger by 0.02 m moves 0.6 kg along y
    let open = load(&[("finger_joint", 0.02)]);
    let c = open.bodies()[0].com;
    assert!((c.y - 0.6 * 0.02 / 1.6).abs() < 1e-15, "com {c:?}");
    assert_eq!(
        open.welded_links()[1].body_from_link.translation.vector.y,
        0.02
    );
    // the lock changes the inertia about the centre of mass, too
    let di = (open.bodies()[0].inertia_about_com - b.inertia_about_com).norm();
    assert!(di > 1e-5, "inertia unchanged by the lock ({di})");
}

#[test]
fn massless_frame_links_are_accepted_on_the_chain_and_at_the_tip() {
    let m = load(&[]);
    // tool0 is massless and fixed to body 0: the chain link exists, nothing is added
    let tool = m.link(m.tip());
    assert_eq!(tool.body.map(|b| b.index()), Some(0));
    assert_eq!(tool.body_from_link.translation.vector.z, 0.2);
}

#[test]
fn locks_that_cannot_apply_are_errors_naming_the_joint() {
    for (lock, expected) in [
        (("j1", 0.1), "joint \"j1\": lock: the joint is on the chain"),
        (
            ("tip_joint", 0.1),
            "only revolute, continuous and prismatic",
        ),
        (("finger_joint", 0.5), "outside the limits [0, 0.04]"),
        (("finger_joint", f64::NAN), "not finite"),
        (("nowhere", 0.0), "lock: no joint named \"nowhere\""),
    ] {
        let err = RobotModel::from_urdf_str(
            TREE,
            "tree.urdf",
            &ModelOptions {
                tip: Some("tool0".into()),
                lock: vec![(lock.0.to_string(), lock.1)],
            },
        )
        .expect_err("must be rejected")
        .to_string();
        assert!(err.contains(expected), "{lock:?}: {err}");
        assert!(err.starts_with("tree.urdf:"), "{err}");
    }
}

fn temp_tree(name: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("singular_pkg_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("my_robot/urdf")).unwrap();
    std::fs::create_dir_all(root.join("my_robot/meshes")).unwrap();
    std::fs::create_dir_all(root.join("elsewhere/other_pkg/meshes")).unwrap();
    std::fs::write(root.join("my_robot/meshes/a.stl"), "solid a\nendsolid a\n").unwrap();
    std::fs::write(
        root.join("elsewhere/other_pkg/meshes/b.stl"),
        "solid b\nendsolid b\n",
    )
    .unwrap();
    root
}

#[test]
fn package_uris_resolve_through_the_urdf_parents_then_the_package_path() {
    let root = temp_tree("resolve");
    let urdf = root.join("my_robot/urdf/r.urdf");
    let none = PackagePath {
        dirs: Vec::new(),
        ros_package_path: false,
    };
    // a parent of the URDF is named like the package
    let a = resolve_uri("package://my_robot/meshes/a.stl", Some(&urdf), &none).unwrap();
    assert!(a.ends_with("my_robot/meshes/a.stl"), "{}", a.display());
    // relative and file:// paths are relative to the URDF's directory
    let rel = resolve_uri("../meshes/a.stl", Some(&urdf), &none).unwrap();
    assert!(rel.is_file());
    let abs = format!("file://{}", root.join("my_robot/meshes/a.stl").display());
    assert!(resolve_uri(&abs, Some(&urdf), &none).unwrap().is_file());
    // another package only through the explicit list
    let uri = "package://other_pkg/meshes/b.stl";
    let err = resolve_uri(uri, Some(&urdf), &none).unwrap_err();
    assert!(err.contains("package \"other_pkg\""), "{err}");
    let listed = PackagePath {
        dirs: vec![root.join("elsewhere")],
        ros_package_path: false,
    };
    assert!(resolve_uri(uri, Some(&urdf), &listed).unwrap().is_file());
    // or an entry that is the package directory itself
    let itself = PackagePath {
        dirs: vec![root.join("elsewhere/other_pkg")],
        ros_package_path: false,
    };
    assert!(resolve_uri(uri, Some(&urdf), &itself).unwrap().is_file());
    assert_eq!(
        PackagePath::parse("/x:/y").dirs,
        vec![PathBuf::from("/x"), PathBuf::from("/y")]
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn collision_meshes_are_resolved_in_the_parse_and_left_alone_in_the_text() {
    let root = temp_tree("meshes");
    let urdf = root.join("my_robot/urdf/r.urdf");
    let text = TREE.replace(
        "<link name=\"finger\">",
        "<link name=\"finger\"><collision><geometry><mesh filename=\"package://my_robot/meshes/a.stl\" scale=\"0.001 0.001 0.001\"/></geometry></collision>",
    );
    std::fs::write(&urdf, &text).unwrap();
    let mut src = UrdfSource::from_file(&urdf).unwrap();
    assert_eq!(
        src.resolve_collision_meshes(&PackagePath::default())
            .unwrap(),
        1
    );
    let finger = src.robot.links.iter().find(|l| l.name == "finger").unwrap();
    match &finger.collision[0].geometry {
        singular_model::urdf_rs::Geometry::Mesh { filename, .. } => {
            assert!(std::path::Path::new(filename).is_file(), "{filename}")
        }
        other => panic!("{other:?}"),
    }
    assert!(src.text.contains("package://my_robot/meshes/a.stl"));
    let _ = std::fs::remove_dir_all(&root);
}
