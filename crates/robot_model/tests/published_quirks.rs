//! Pins what published URDFs carry and Pinocchio loads: empty `<texture />` elements, degenerate
//! inertias on links that never move, and rounded inertias inside a physical composite body;
//! `package:///` URIs with an extra slash, and binary STL meshes with a `solid` header (in the sim
//! crate); while unphysical moving bodies stay errors that name the link.

use singular_model::{ModelOptions, RobotModel};

fn arm(base_inertia: &str, a_inertia: &str, sensor_inertia: &str, material: &str) -> String {
    format!(
        r#"<robot name="quirks">
  <material name="grey">{material}</material>
  <link name="base"><inertial><mass value="1"/>{base_inertia}</inertial></link>
  <link name="a"><inertial><mass value="2"/>{a_inertia}</inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry><material name="grey"/></visual></link>
  <link name="sensor"><inertial><origin xyz="0 0 0.1"/><mass value="0.05"/>{sensor_inertia}</inertial></link>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="10"/></joint>
  <joint name="sensor_joint" type="fixed"><parent link="a"/><child link="sensor"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1" effort="10"/></joint>
</robot>"#
    )
}

const GOOD: &str = r#"<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>"#;
/// Principal moments 1e-3 + 1e-3 < 1e-2: no mass distribution has them.
const OFF_TRIANGLE: &str =
    r#"<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.01"/>"#;
/// Next to nothing: the sensor adds almost no inertia to the body it is welded to.
const TINY: &str = r#"<inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>"#;
/// A negative moment.
const NOT_PSD: &str = r#"<inertia ixx="-0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>"#;

fn load(text: &str) -> Result<RobotModel, String> {
    let options = ModelOptions {
        tip: Some("b".into()),
        ..ModelOptions::default()
    };
    RobotModel::from_urdf_str(text, "quirks.urdf", &options).map_err(|e| e.to_string())
}

#[test]
fn empty_texture_elements_are_ignored_as_urdfdom_does() {
    for material in [
        "<texture />",
        "<texture/>",
        "<texture></texture>",
        "<color rgba=\"0.5 0.5 0.5 1\"/><texture />",
    ] {
        let m =
            load(&arm(GOOD, GOOD, GOOD, material)).unwrap_or_else(|e| panic!("{material}: {e}"));
        assert_eq!(m.dof(), 2);
    }
    // a texture with a file name is left for urdf-rs to read
    assert!(load(&arm(GOOD, GOOD, GOOD, r#"<texture filename="grey.png"/>"#)).is_ok());
}

#[test]
fn a_link_that_never_moves_is_not_judged() {
    for bad in [NOT_PSD, OFF_TRIANGLE] {
        let m = load(&arm(bad, GOOD, GOOD, "")).expect("the root's inertia is not used");
        assert!(m.notes().is_empty());
    }
}

#[test]
fn a_rounded_welded_link_inside_a_physical_body_loads_with_a_note() {
    let m = load(&arm(GOOD, GOOD, OFF_TRIANGLE, "")).expect("body of j1 is physical");
    assert_eq!(m.notes().len(), 1, "{:?}", m.notes());
    assert!(m.notes()[0].contains("link \"sensor\""), "{:?}", m.notes());
    assert!(m.notes()[0].contains("\"j1\""), "{:?}", m.notes());
}

#[test]
fn unphysical_moving_bodies_stay_errors_naming_the_link() {
    // a negative moment on a moving link, even one welded into a good body
    let e = load(&arm(GOOD, GOOD, NOT_PSD, "")).unwrap_err();
    assert!(
        e.contains("link \"sensor\"") && e.contains("not positive semidefinite"),
        "{e}"
    );
    // the triangle inequality missed by the body itself (a, plus a sensor that adds next to
    // nothing)
    let e = load(&arm(GOOD, OFF_TRIANGLE, TINY, "")).unwrap_err();
    assert!(
        e.contains("link \"a\"") && e.contains("triangle inequality"),
        "{e}"
    );
    assert!(e.contains("rigid body of joint \"j1\""), "{e}");
}

#[test]
fn a_package_uri_with_an_extra_slash_resolves_like_the_plain_one() {
    let root = std::env::temp_dir().join(format!("singular-quirks-{}", std::process::id()));
    std::fs::create_dir_all(root.join("my_robot/meshes")).unwrap();
    std::fs::create_dir_all(root.join("my_robot/urdf")).unwrap();
    std::fs::write(root.join("my_robot/meshes/a.stl"), "solid a\nendsolid a\n").unwrap();
    let urdf = root.join("my_robot/urdf/r.urdf");
    let none = singular_model::PackagePath {
        dirs: Vec::new(),
        ros_package_path: false,
    };
    let plain = singular_model::resolve_uri("package://my_robot/meshes/a.stl", Some(&urdf), &none);
    let extra = singular_model::resolve_uri("package:///my_robot/meshes/a.stl", Some(&urdf), &none);
    assert_eq!(plain.clone().unwrap(), extra.unwrap());
    assert!(plain.unwrap().is_file());
    // still no package name at all is an error
    let err = singular_model::resolve_uri("package:///", Some(&urdf), &none).unwrap_err();
    assert!(err.contains("not of the form package://name/path"), "{err}");
    std::fs::remove_dir_all(&root).ok();
}
