//! Pins the limits on hostile scenario values: 10⁹ steps, a huge comparison, too many obstacles,
//! an endless or oversized scenario file, and a scenario naming a 100 MB or a 10,000-link URDF
//! are each refused with one line naming the file and the field, before any memory is committed
//! to them; a run at exactly the step limit is accepted.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use runner::{Scenario, MAX_COMPARE_STEPS, MAX_OBSTACLES, MAX_STEPS};
use singular_tests::{target_dir, workspace_root};

fn base(sim: &str, urdf: &Path) -> String {
    format!(
        "version = 1\nname = \"hostile\"\n[robot]\nurdf = \"{}\"\n[sim]\nengine = \"ideal\"\n{sim}\n[goal]\nkind = \"hold\"\n[controllers.dls]\nkind = \"dls\"\n[controllers.pinv]\nkind = \"pinv\"\n",
        urdf.display()
    )
}

fn ntu() -> PathBuf {
    workspace_root().join("robots/ntu_arm/ntu_arm_ideal.urdf")
}

fn scratch(name: &str) -> PathBuf {
    let d = target_dir().join("hostile-values");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn refused(text: &str, field: &str) -> String {
    let e = Scenario::from_str(text, Path::new("hostile.toml"))
        .and_then(|s| runner::check_buildable(&s).map(|_| s))
        .err()
        .unwrap_or_else(|| panic!("accepted; expected an error on {field}"))
        .to_string();
    assert!(!e.contains('\n'), "not one line: {e}");
    assert!(e.starts_with("hostile.toml"), "does not name the file: {e}");
    assert!(e.contains(field), "{e:?} does not name {field:?}");
    e
}

#[test]
fn a_billion_steps_are_refused_and_the_limit_is_accepted() {
    let e = refused(
        &base("dt = 1e-6\nduration = 1000.0", &ntu()),
        "sim.duration",
    );
    assert!(e.contains("1.000e9 steps"), "{e}");
    assert!(e.contains(&MAX_STEPS.to_string()), "{e}");
    // an hour at 1 kHz is exactly the limit
    let s = Scenario::from_str(
        &base("dt = 0.001\nduration = 3600.0", &ntu()),
        Path::new("ok.toml"),
    )
    .expect("an hour at 1 kHz is accepted");
    assert_eq!(s.steps(), MAX_STEPS);
    // ... but not five of them compared side by side
    let e = s
        .check_compare(MAX_COMPARE_STEPS / MAX_STEPS + 1)
        .unwrap_err();
    let e = e.to_string();
    assert!(e.starts_with("ok.toml: controllers:"), "{e}");
    assert!(s.check_compare(MAX_COMPARE_STEPS / MAX_STEPS).is_ok());
}

#[test]
fn too_many_obstacles_are_refused() {
    let mut text = base("dt = 0.001\nduration = 1.0", &ntu())
        .replace("engine = \"ideal\"", "engine = \"rapier\"");
    for _ in 0..=MAX_OBSTACLES {
        text +=
            "[[obstacles]]\nshape = { kind = \"sphere\", radius = 0.01 }\nposition = [2, 2, 2]\n";
    }
    let e = refused(&text, "obstacles");
    assert!(e.contains(&format!("limit of {MAX_OBSTACLES}")), "{e}");
}

#[test]
fn endless_and_oversized_scenario_files_are_refused() {
    let e = Scenario::from_file(Path::new("/dev/zero"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/dev/zero: "), "{e}");
    assert!(e.contains("larger than the limit"), "{e}");
    let big = scratch("big.toml");
    let mut text = base("dt = 0.001\nduration = 1.0", &ntu());
    while text.len() <= 1 << 20 {
        text += "# padding padding padding padding padding padding padding padding padding\n";
    }
    std::fs::write(&big, &text).unwrap();
    let e = Scenario::from_file(&big).unwrap_err().to_string();
    assert!(e.starts_with(&big.display().to_string()), "{e}");
    assert!(e.contains("1 MiB"), "{e}");
}

#[test]
fn a_100_mb_or_10000_link_urdf_named_by_a_scenario_is_refused() {
    let huge = scratch("huge.urdf");
    let f = std::fs::File::create(&huge).unwrap();
    f.set_len(100 << 20).unwrap(); // sparse
    drop(f);
    let e = refused(&base("dt = 0.001\nduration = 1.0", &huge), "huge.urdf");
    assert!(e.contains("above the limit"), "{e}");
    std::fs::remove_file(&huge).unwrap();

    let many = scratch("many.urdf");
    let mut s = String::from("<robot name=\"many\">\n");
    for i in 0..10_000 {
        let _ = writeln!(s, "<link name=\"l{i}\"/>");
    }
    s += "</robot>\n";
    std::fs::write(&many, s).unwrap();
    let e = refused(&base("dt = 0.001\nduration = 1.0", &many), "many.urdf");
    assert!(e.contains("more than 1000"), "{e}");
}
