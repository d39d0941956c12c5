//! Pins the hostile-size limits of URDF loading: a 100 MB file, an endless device, a
//! 10,000-link robot and deep nesting are refused with one line naming the file and the limit,
//! without reading more than the limit; a robot at exactly the link limit still loads.

use std::fmt::Write as _;
use std::path::PathBuf;

use singular_model::{ModelError, ModelOptions, RobotModel, MAX_DEPTH, MAX_LINKS, MAX_URDF_BYTES};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robot-model-limits-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A serial chain of `links` links joined by revolute joints.
fn chain(links: usize) -> String {
    let mut s = String::from("<robot name=\"long\">\n");
    for i in 0..links {
        let _ = writeln!(
            s,
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
        );
        if i > 0 {
            let _ = writeln!(
                s,
                "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>",
                i - 1
            );
        }
    }
    s + "</robot>\n"
}

fn one_line_naming(e: &ModelError, file: &str, what: &str) {
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "not one line: {msg}");
    assert!(msg.starts_with(file), "does not name {file}: {msg}");
    assert!(msg.contains(what), "{msg:?} lacks {what:?}");
}

#[test]
fn a_100_mb_urdf_is_refused_before_it_is_read() {
    let path = scratch("big.urdf");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(100 << 20).unwrap(); // sparse: nothing is written, nothing need be read
    drop(f);
    let e = RobotModel::from_file(&path, &ModelOptions::default()).unwrap_err();
    assert!(matches!(e, ModelError::Limit { .. }), "{e}");
    one_line_naming(
        &e,
        &path.display().to_string(),
        "above the limit of 33554432 bytes",
    );
    std::fs::remove_file(&path).unwrap();
    // the same text handed over in memory
    let text = " ".repeat(MAX_URDF_BYTES as usize + 1);
    let e = RobotModel::from_urdf_str(&text, "mem.urdf", &ModelOptions::default()).unwrap_err();
    one_line_naming(&e, "mem.urdf", "above the limit");
}

#[test]
fn an_endless_device_is_read_only_up_to_the_limit() {
    // /dev/zero reports size 0 and never ends; the bounded read stops after the limit
    let e = RobotModel::from_file("/dev/zero", &ModelOptions::default()).unwrap_err();
    one_line_naming(&e, "/dev/zero", "above the limit");
}

#[test]
fn ten_thousand_links_are_refused_and_the_limit_itself_loads() {
    let e = RobotModel::from_urdf_str(&chain(10_000), "huge.urdf", &ModelOptions::default())
        .unwrap_err();
    one_line_naming(&e, "huge.urdf", &format!("more than {MAX_LINKS}"));
    let m = RobotModel::from_urdf_str(&chain(MAX_LINKS), "max.urdf", &ModelOptions::default())
        .expect("a chain at the limit loads");
    assert_eq!(m.dof(), MAX_LINKS - 1);
    // an already parsed robot is held to the same limit
    let robot = singular_model::urdf_rs::read_from_string(&chain(MAX_LINKS + 1)).unwrap();
    let e = RobotModel::from_urdf(&robot, "parsed.urdf", &ModelOptions::default()).unwrap_err();
    one_line_naming(&e, "parsed.urdf", "more than the limit");
}

#[test]
fn deep_nesting_is_refused() {
    let depth = 100_000;
    let text = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    );
    let e = RobotModel::from_urdf_str(&text, "deep.urdf", &ModelOptions::default()).unwrap_err();
    one_line_naming(&e, "deep.urdf", &format!("nested deeper than {MAX_DEPTH}"));
}
