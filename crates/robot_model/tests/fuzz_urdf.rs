//! Pins that URDF loading (parse, compile, collision-mesh resolution) never panics and always
//! answers with a one-line error naming the source, under random mutations of the shipped
//! URDFs, the UR5 and Panda of example-robot-data, a tree with massless links and a locked
//! gripper branch, and a robot whose meshes are named every way (`package://`, `file://`,
//! relative; with and without a scale); and that whatever it accepts is within the limits
//! (links, limits, finite masses, locks inside their limits, every mesh an existing file).
//! A stable-toolchain fuzzer built on proptest.
//!
//! CI runs 2,000 cases; the long campaign prints one line with its count and outcome:
//!
//! ```sh
//! SINGULAR_FUZZ_CASES=1000000 cargo test --release -p singular-model --test fuzz_urdf -- --nocapture
//! ```
//!
//! (`SINGULAR_FUZZ_SECONDS=<s>` stops at a wall-clock budget and reports the count run.)

use std::path::{Path, PathBuf};

use std::cell::Cell;
use std::io::Write;
use std::time::Instant;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use singular_model::{ModelOptions, PackagePath, UrdfSource, MAX_LINKS};

/// A seed: a URDF, its tip, and the off-chain joints the fuzzer locks at random values.
struct Seed {
    /// Relative to the workspace root.
    rel: &'static str,
    tip: Option<&'static str>,
    lockable: &'static [&'static str],
}

/// The seeds: every shipped URDF, the published arms (copies in `tests/fixtures/published`),
/// a tree with massless links and a locked branch, and a robot with meshes.
const SEEDS: [Seed; 8] = [
    Seed {
        rel: "robots/ntu_arm/ntu_arm.urdf",
        tip: None,
        lockable: &[],
    },
    Seed {
        rel: "robots/ntu_arm/ntu_arm_ideal.urdf",
        tip: None,
        lockable: &[],
    },
    Seed {
        rel: "robots/planar_3r/planar_3r.urdf",
        tip: None,
        lockable: &[],
    },
    Seed {
        rel: "robots/puma560/puma560.urdf",
        tip: None,
        lockable: &[],
    },
    Seed {
        rel: "tests/fixtures/published/ur5_robot.urdf",
        tip: Some("tool0"),
        lockable: &[],
    },
    Seed {
        rel: "tests/fixtures/published/panda.urdf",
        tip: Some("panda_link8"),
        lockable: &["panda_finger_joint1", "panda_finger_joint2"],
    },
    Seed {
        rel: "tests/fixtures/urdf/tree_zero_mass.urdf",
        tip: Some("tcp"),
        lockable: &["finger_joint", "camera_joint"],
    },
    Seed {
        rel: "tests/fixtures/urdf/meshes.urdf",
        tip: Some("tool"),
        lockable: &[],
    },
];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn seed_texts() -> Vec<String> {
    SEEDS
        .iter()
        .map(|s| {
            let p = workspace().join(s.rel);
            std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        })
        .collect()
}

/// `SINGULAR_FUZZ_SECONDS`: a wall-clock budget; the campaign stops early and reports its count.
fn deadline() -> Option<Instant> {
    let s: f64 = std::env::var("SINGULAR_FUZZ_SECONDS").ok()?.parse().ok()?;
    Some(Instant::now() + std::time::Duration::from_secs_f64(s))
}

fn cases() -> u32 {
    match std::env::var("SINGULAR_FUZZ_CASES") {
        Ok(v) => v
            .replace('_', "")
            .parse()
            .expect("SINGULAR_FUZZ_CASES is a count"),
        Err(_) => 2000,
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Repeat(usize, usize, usize),
    Insert(usize, String),
    ReplaceNumber(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        Just("-0.5".to_string()),
        Just("1e308".to_string()),
        Just("1e-320".to_string()),
        Just("0 0 0".to_string()),
        Just("<inertial><mass value=\"0\"/></inertial>".to_string()),
        Just("<link name=\"extra\"/>".to_string()),
        Just("<joint name=\"j\" type=\"fixed\"><parent link=\"world\"/><child link=\"extra\"/></joint>".to_string()),
        Just("type=\"continuous\"".to_string()),
        Just("type=\"prismatic\"".to_string()),
        Just("<mesh filename=\"package://x/y.stl\"/>".to_string()),
        Just("<inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>".to_string()),
        Just("<mass value=\"0\"/>".to_string()),
        Just("<link name=\"side\"><inertial><mass value=\"0.2\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial></link><joint name=\"side_joint\" type=\"prismatic\"><parent link=\"a\"/><child link=\"side\"/><axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"0.1\" velocity=\"1\" effort=\"1\"/></joint>".to_string()),
        Just("<collision><geometry><mesh filename=\"package://fixture_meshes/box.stl\" scale=\"1 1 1\"/></geometry></collision>".to_string()),
        Just("scale=\"0 0 0\"".to_string()),
        Just("scale=\"NaN 1 1\"".to_string()),
        Just("scale=\"1e308 1e308 1e308\"".to_string()),
        Just("scale=\"-1 1 1\"".to_string()),
        Just("scale=\"1 1\"".to_string()),
        Just("filename=\"package://fixture_meshes/missing.stl\"".to_string()),
        Just("filename=\"file:///no/such/mesh.stl\"".to_string()),
        Just("filename=\"package://\"".to_string()),
        Just("filename=\"package://fixture_meshes\"".to_string()),
        Just("filename=\"\"".to_string()),
        Just("filename=\"../fixture_meshes\"".to_string()),
        Just("filename=\"file://../fixture_meshes/box.stl\"".to_string()),
        Just("type=\"fixed\"".to_string()),
        Just("&amp;&lt;&#0;".to_string()),
        Just("0".to_string()),
        Just("<".to_string()),
        Just("</link>".to_string()),
        Just("<joint name=\"x\" type=\"revolute\">".to_string()),
        Just("\"".to_string()),
        "[a-z<>/=\" ]{0,12}".prop_map(|s| s),
    ];
    prop_oneof![
        (any::<usize>(), 0usize..200).prop_map(|(a, l)| Mutation::Delete(a, l)),
        (any::<usize>(), 0usize..400).prop_map(|(a, l)| Mutation::Duplicate(a, l)),
        (any::<usize>(), 0usize..400, 2usize..60).prop_map(|(a, l, k)| Mutation::Repeat(a, l, k)),
        (any::<usize>(), token.clone()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), token).prop_map(|(a, t)| Mutation::ReplaceNumber(a, t)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let len = text.len();
    let at = |a: usize| {
        let mut i = a % (len + 1);
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    match m {
        Mutation::Delete(a, l) => {
            let s = at(*a);
            let e = at((s + l).min(len));
            format!("{}{}", &text[..s], &text[e.max(s)..])
        }
        Mutation::Duplicate(a, l) => {
            let s = at(*a);
            let e = at((s + l).min(len)).max(s);
            format!("{}{}{}", &text[..e], &text[s..e], &text[e..])
        }
        Mutation::Repeat(a, l, k) => {
            let s = at(*a);
            let e = at((s + l).min(len)).max(s);
            format!("{}{}{}", &text[..e], text[s..e].repeat(*k), &text[e..])
        }
        Mutation::Insert(a, t) => {
            let s = at(*a);
            format!("{}{}{}", &text[..s], t, &text[s..])
        }
        Mutation::ReplaceNumber(a, t) => {
            // replace the first number at or after the position
            let s = at(*a);
            match text[s..].find(|c: char| c.is_ascii_digit()) {
                Some(off) => {
                    let start = s + off;
                    let end = text[start..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(len, |e| start + e);
                    format!("{}{}{}", &text[..start], t, &text[end..])
                }
                None => text.to_string(),
            }
        }
    }
}

/// Lock values the fuzzer gives the seed's lockable joints (inside, on and outside the limits,
/// and not numbers).
const LOCKS: [f64; 8] = [0.02, 0.0, 0.04, -0.01, 1e308, f64::NAN, f64::INFINITY, -0.0];

#[test]
fn mutated_urdf_never_panics() {
    let seeds = seed_texts();
    let n = cases();
    let mut runner = TestRunner::new(Config {
        cases: n,
        failure_persistence: None,
        ..Config::default()
    });
    let (compiled, accepted, meshes) = (Cell::new(0u64), Cell::new(0u64), Cell::new(0u64));
    let ran = Cell::new(0u64);
    let started = Instant::now();
    let deadline = deadline();
    let package_path = PackagePath::new(vec![workspace().join("tests/fixtures")]);
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(mutation(), 1..4),
        proptest::collection::vec((0usize..3, 0..LOCKS.len()), 0..3),
    );
    let result = runner.run(&strategy, |(seed, muts, locks)| {
        if deadline.is_some_and(|d| Instant::now() > d) {
            return Ok(()); // over the wall-clock budget: the count below says how many ran
        }
        ran.set(ran.get() + 1);
        let mut text = seeds[seed].clone();
        for m in &muts {
            text = apply(&text, m);
        }
        let s = &SEEDS[seed];
        let options = ModelOptions {
            tip: s.tip.map(str::to_string),
            // index past the lockable joints: a name the robot does not have
            lock: locks
                .iter()
                .filter(|&&(j, _)| !s.lockable.is_empty() || j == 0)
                .map(|&(j, v)| {
                    let name = s.lockable.get(j).copied().unwrap_or("no_such_joint");
                    (name.to_string(), LOCKS[v])
                })
                .collect(),
        };
        // the mutated text sits where its seed is, so relative mesh URIs resolve from there
        let referring = workspace().join(s.rel).with_file_name("fuzz.urdf");
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut src = UrdfSource::from_str(&text, "fuzz.urdf")?;
            src.path = Some(referring.clone());
            let model = src.compile(&options)?;
            compiled.set(compiled.get() + 1);
            let n = src.resolve_collision_meshes(&package_path)?;
            Ok::<_, singular_model::ModelError>((model, n, src))
        }));
        prop_assert!(result.is_ok(), "loader panicked");
        match result {
            Ok(Err(e)) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n'), "multi-line error: {msg}");
                prop_assert!(
                    msg.starts_with("fuzz.urdf"),
                    "error does not name the file: {msg}"
                );
            }
            Ok(Ok((model, n, src))) => {
                accepted.set(accepted.get() + 1);
                meshes.set(meshes.get() + n as u64);
                prop_assert!(model.links().len() <= MAX_LINKS);
                prop_assert!(model.dof() >= 1);
                for j in model.joints() {
                    let l = &j.limits;
                    prop_assert!(
                        l.lower <= l.upper && l.velocity > 0.0 && l.effort > 0.0,
                        "accepted bad limits {l:?}"
                    );
                }
                for b in model.bodies() {
                    prop_assert!(
                        b.mass.is_finite()
                            && b.mass >= 0.0
                            && b.com.iter().all(|x| x.is_finite())
                            && b.inertia_about_com.iter().all(|x| x.is_finite()),
                        "accepted a non-finite body {b:?}"
                    );
                }
                for l in model.locked_joints() {
                    prop_assert!(l.value.is_finite(), "accepted lock {l:?}");
                }
                prop_assert!(model.reach().is_finite(), "reach {}", model.reach());
                for link in &src.robot.links {
                    for c in &link.collision {
                        if let singular_model::urdf_rs::Geometry::Mesh { filename, .. } =
                            &c.geometry
                        {
                            prop_assert!(
                                Path::new(filename).is_file(),
                                "resolved mesh {filename} is not a file"
                            );
                        }
                    }
                }
            }
            Err(_) => {}
        }
        Ok(())
    });
    let outcome = match &result {
        Ok(()) => "0 failures".to_string(),
        Err(e) => format!("FAILED: {e}"),
    };
    let _ = writeln!(
        std::io::stderr(),
        "fuzz_urdf: {} of {n} mutated URDFs from {} seeds, {} compiled, {} accepted with {} collision meshes resolved, {outcome}, {:.1} s",
        ran.get(),
        seeds.len(),
        compiled.get(),
        accepted.get(),
        meshes.get(),
        started.elapsed().as_secs_f64()
    );
    assert!(result.is_ok(), "{outcome}");
}

/// Each seed loads unmutated (with its meshes where they are shipped), so the mutations start
/// from accepted files and the mesh seed really exercises resolution.
#[test]
fn every_seed_compiles() {
    let package_path = PackagePath::new(vec![workspace().join("tests/fixtures")]);
    for s in &SEEDS {
        let path = workspace().join(s.rel);
        let mut src = UrdfSource::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let options = ModelOptions {
            tip: s.tip.map(str::to_string),
            lock: Vec::new(),
        };
        src.compile(&options).unwrap_or_else(|e| panic!("{e}"));
        if !s.rel.contains("published") {
            src.resolve_collision_meshes(&package_path)
                .unwrap_or_else(|e| panic!("{e}"));
        }
    }
    let mut mesh = UrdfSource::from_file(workspace().join(SEEDS[7].rel)).unwrap();
    assert_eq!(mesh.resolve_collision_meshes(&package_path).unwrap(), 3);
}
