//! Pins the limits on hostile scenario values: 10⁹ steps, a huge comparison, too many obstacles,
//! an endless or oversized scenario file, and a scenario naming a 100 MB or a 10,000-link URDF
//! are each refused with one line naming the file and the field, before any memory is committed
//! to them; a run at exactly the step limit is accepted; and a recording estimated larger than
//! the free space of its filesystem (a small tmpfs) is refused before the run, while one that
//! fits starts and its file stays within the estimate.
//!
//! The free-space test mounts a tmpfs, so it needs root; elsewhere it prints `SKIPPED` loudly,
//! and with `SINGULAR_REQUIRE_MOUNT=1` (set by `.ci/run`, which runs as root) it fails instead.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use singular_runner::{Scenario, MAX_COMPARE_STEPS, MAX_OBSTACLES, MAX_STEPS};
use singular_tests::{mount_tmpfs, target_dir, workspace_root};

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
        .and_then(|s| singular_runner::check_buildable(&s).map(|_| s))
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

#[test]
fn a_recording_larger_than_the_free_disk_is_refused_up_front() {
    let test = "a_recording_larger_than_the_free_disk_is_refused_up_front";
    let mnt = scratch("free-space");
    let Some(_mounted) = mount_tmpfs(&mnt, "2m", test) else {
        return;
    };
    let free = singular_runner::available_bytes(&mnt.join("run.mcap")).expect("statvfs");
    assert!(free <= 2 << 20, "{free} bytes free: not the 2 MiB tmpfs");
    // ten minutes at 1 kHz: 600,001 samples, hundreds of MB
    let text = base("dt = 0.001\nduration = 600.0", &ntu());
    let s = Scenario::from_str(&text, Path::new("big_recording.toml")).expect("valid");
    let p = singular_runner::prepare(&s).expect("loads");
    let out = mnt.join("run.mcap");
    let e = singular_runner::check_recording_fits(&s, &p.model, &out, 1)
        .expect_err("600 s at 1 kHz accepted on 2 MiB")
        .to_string();
    assert!(!e.contains('\n'), "not one line: {e}");
    assert!(e.starts_with("big_recording.toml: recording to "), "{e}");
    assert!(
        e.contains(&out.display().to_string()),
        "does not name the output: {e}"
    );
    assert!(e.contains("600001 samples"), "{e}");
    assert!(
        e.contains("recording.rate_hz") && e.contains("sim.duration"),
        "{e}"
    );
    // the same at 1 Hz fits (the rate counts), and so does one second at 1 kHz
    let slow = Scenario::from_str(
        &format!("{text}[recording]\npath = \"x.mcap\"\nrate_hz = 1.0\n"),
        Path::new("slow.toml"),
    )
    .expect("valid");
    let est = singular_runner::check_recording_fits(&slow, &p.model, &out, 1)
        .expect("600 s at 1 Hz fits");
    assert_eq!(est.samples, 601);
    // two recordings of a comparison count twice
    let short = Scenario::from_str(
        &base("dt = 0.001\nduration = 1.0", &ntu()),
        Path::new("short.toml"),
    )
    .expect("valid");
    let est = singular_runner::check_recording_fits(&short, &p.model, &out, 1).expect("1 s fits");
    let many = (free / est.bytes) as usize + 1;
    assert!(singular_runner::check_recording_fits(&short, &p.model, &out, many).is_err());
    // the estimate bounds the file the run really writes
    let opts = singular_runner::RunOptions {
        out: Some(out.clone()),
        ..Default::default()
    };
    singular_runner::run_one(&short, "dls", &opts).expect("one second records");
    let real = std::fs::metadata(&out).expect("recording").len();
    assert!(
        real <= est.bytes,
        "estimate {} B below the real {real} B",
        est.bytes
    );
    eprintln!(
        "free-space check: {} samples × {} B = {} B estimated, {real} B written ({:.2} of the estimate); 600 s refused on {free} B free",
        est.samples,
        est.bytes_per_sample,
        est.bytes,
        real as f64 / est.bytes as f64
    );
}
