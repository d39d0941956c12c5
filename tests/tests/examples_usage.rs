//! Pins that every example which needs arguments prints its usage and exits non-zero when they
//! are missing or wrong, and never panics (`cargo test` builds the examples beside this test).

use std::path::PathBuf;
use std::process::Command;

/// `target/<profile>/examples/<name>`, built by `cargo test` with the examples of each crate.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let profile_dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>");
    profile_dir
        .join("examples")
        .join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
}

#[test]
fn examples_print_usage_and_exit_nonzero_without_panicking() {
    let cases: &[(&str, &[&str])] = &[
        ("tick_instructions", &[]),
        ("tick_instructions", &["many"]),
        ("tick_instructions", &["10", "osc_type2"]),
        ("tick_instructions", &["10", "osc_type2", "sideways"]),
        ("tick_instructions", &["10", "no_such_kind", "fixed"]),
        ("check_urdf", &[]),
    ];
    for (name, args) in cases {
        let path = example(name);
        assert!(
            path.is_file(),
            "{} was not built (cargo test builds every example)",
            path.display()
        );
        let o = Command::new(&path)
            .args(*args)
            .output()
            .expect("spawn example");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            matches!(o.status.code(), Some(c) if c != 0 && c != 101),
            "{name} {args:?}: exit {:?} (101 is a panic): {err}",
            o.status.code()
        );
        assert!(err.contains("usage"), "{name} {args:?}: no usage: {err}");
        assert!(!err.contains("panicked"), "{name} {args:?}: {err}");
    }
}
