//! Pins that the mesh stage of loading a published arm never panics: the UR5 and the Panda of
//! example-robot-data and the fixture robot with meshes, with their `<mesh>` filenames and
//! scales mutated (missing files, directories, a file that is not a mesh, zero, negative,
//! non-finite, tiny and huge scales) and their numbers replaced, go through parse, compile,
//! `package://` resolution and `singular_sim::mesh_shape` (convex hull and triangle mesh). Every
//! refusal is one line; every accepted mesh is a shape with a finite bounding box.
//!
//! CI runs 300 cases; `SINGULAR_FUZZ_CASES=<n>` runs more. Prints one line with its count and
//! outcome. Needs example-robot-data (pip): a loud `SKIPPED` line without it, a failure under
//! `SINGULAR_REQUIRE_PY=1`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use singular_model::{ModelOptions, PackagePath, UrdfSource};
use singular_sim::{mesh_shape, MeshCollision};
use singular_tests::{
    example_robot_data_share, fuzz_cases, fuzz_seed, python_with, workspace_root, SplitMix,
};

/// What replaces a `filename="..."` attribute.
const FILENAMES: [&str; 7] = [
    "package://fixture_meshes/box.stl",
    "package://fixture_meshes/missing.stl",
    "package://example-robot-data/robots/ur_description/meshes/ur5/collision/wrist3.stl",
    "package://example-robot-data/robots/panda_description/meshes/collision/hand.stl",
    "file:///dev/null",
    "../../bad_inputs/not_a_mesh.stl",
    "package://fixture_meshes",
];

/// What replaces a `scale="..."` attribute (or is added to a `<mesh>`).
const SCALES: [&str; 10] = [
    "1 1 1",
    "0 1 1",
    "-1 1 1",
    "NaN 1 1",
    "inf 1 1",
    "1e-300 1e-300 1e-300",
    "1e300 1e300 1e300",
    "1e-3 1e-3 1e-3",
    "1 1",
    "x",
];

fn replace_nth_attr(text: &str, attr: &str, k: usize, value: &str) -> String {
    let key = format!("{attr}=\"");
    let hits: Vec<usize> = text.match_indices(&key).map(|(i, _)| i).collect();
    let Some(&at) = hits.get(k % hits.len().max(1)) else {
        return text.to_string();
    };
    let start = at + key.len();
    let Some(len) = text[start..].find('"') else {
        return text.to_string();
    };
    format!("{}{value}{}", &text[..start], &text[start + len..])
}

fn mutate(rng: &mut SplitMix, text: &str) -> String {
    let mut t = text.to_string();
    for _ in 0..1 + rng.below(3) {
        t = match rng.below(4) {
            0 => replace_nth_attr(&t, "filename", rng.below(64), FILENAMES[rng.below(7)]),
            1 => replace_nth_attr(&t, "scale", rng.below(64), SCALES[rng.below(10)]),
            2 => t.replacen(
                "<mesh filename=",
                &format!("<mesh scale=\"{}\" filename=", SCALES[rng.below(10)]),
                1 + rng.below(4),
            ),
            // a number somewhere in a collision element
            _ => {
                let hits: Vec<usize> = t.match_indices("<collision").map(|(i, _)| i).collect();
                if hits.is_empty() {
                    t
                } else {
                    let at = hits[rng.below(hits.len())];
                    match t[at..].find(|c: char| c.is_ascii_digit()) {
                        Some(off) => {
                            let s = at + off;
                            let e = t[s..]
                                .find(|c: char| !(c.is_ascii_digit() || ".e-".contains(c)))
                                .map_or(t.len(), |e| s + e);
                            let v = ["0", "-1", "NaN", "1e308", "1e-308"][rng.below(5)];
                            format!("{}{v}{}", &t[..s], &t[e..])
                        }
                        None => t,
                    }
                }
            }
        };
    }
    t
}

#[test]
fn mutated_meshes_of_published_arms_never_panic() {
    let what = "fuzz_urdf_arms";
    let Some(share) = python_with(&[], what).and_then(|py| example_robot_data_share(&py, what))
    else {
        return;
    };
    let robots = share.join("example-robot-data/robots");
    let seeds: Vec<(PathBuf, &str)> = vec![
        (robots.join("ur_description/urdf/ur5_robot.urdf"), "tool0"),
        (
            robots.join("panda_description/urdf/panda.urdf"),
            "panda_link8",
        ),
        (
            workspace_root().join("tests/fixtures/urdf/meshes.urdf"),
            "tool",
        ),
    ];
    let texts: Vec<String> = seeds
        .iter()
        .map(|(p, _)| std::fs::read_to_string(p).expect("seed"))
        .collect();
    let package_path =
        PackagePath::new(vec![share.clone(), workspace_root().join("tests/fixtures")]);
    let cases = fuzz_cases(300);
    let mut rng = SplitMix(fuzz_seed() ^ 0xa125);
    // mesh loads are the cost: the same (file, scale, mode) is loaded once
    let mut shapes: HashMap<(PathBuf, [u64; 3], bool), Result<bool, String>> = HashMap::new();
    let mut accepted = 0u64;
    let mut failures: Vec<String> = Vec::new();
    let started = Instant::now();
    for case in 0..cases {
        let which = case % seeds.len();
        let (path, tip) = &seeds[which];
        let text = mutate(&mut rng, &texts[which]);
        let trimesh = rng.below(2) == 0;
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut src = UrdfSource::from_str(&text, "fuzz.urdf").map_err(|e| e.to_string())?;
            src.path = Some(path.clone());
            src.compile(&ModelOptions {
                tip: Some(tip.to_string()),
                ..Default::default()
            })
            .map_err(|e| e.to_string())?;
            src.resolve_collision_meshes(&package_path)
                .map_err(|e| e.to_string())?;
            let mut meshes = Vec::new();
            for link in &src.robot.links {
                for c in &link.collision {
                    if let singular_model::urdf_rs::Geometry::Mesh { filename, scale } = &c.geometry
                    {
                        let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
                        meshes.push((PathBuf::from(filename), scale));
                    }
                }
            }
            Ok::<_, String>(meshes)
        }));
        let meshes = match outcome {
            Err(_) => {
                failures.push(format!("case {case}: loader panicked"));
                continue;
            }
            Ok(Err(msg)) => {
                if msg.contains('\n') || !msg.starts_with("fuzz.urdf") {
                    failures.push(format!("case {case}: bad message {msg:?}"));
                }
                continue;
            }
            Ok(Ok(m)) => m,
        };
        accepted += 1;
        for (file, scale) in meshes {
            let key = (file.clone(), scale.map(f64::to_bits), trimesh);
            let r = shapes.entry(key).or_insert_with(|| {
                let mode = if trimesh {
                    MeshCollision::TriMesh
                } else {
                    MeshCollision::ConvexHull
                };
                match std::panic::catch_unwind(|| mesh_shape(&file, scale, mode)) {
                    Err(_) => Err(format!(
                        "mesh_shape panicked on {} at {scale:?}",
                        file.display()
                    )),
                    Ok(Err(m)) if m.contains('\n') => Err(format!("multi-line: {m}")),
                    Ok(Err(_)) => Ok(false),
                    Ok(Ok(shape)) => {
                        let aabb = shape.compute_local_aabb();
                        let finite = [
                            aabb.mins.x,
                            aabb.mins.y,
                            aabb.mins.z,
                            aabb.maxs.x,
                            aabb.maxs.y,
                            aabb.maxs.z,
                        ]
                        .iter()
                        .all(|v| v.is_finite());
                        if finite {
                            Ok(true)
                        } else {
                            Err(format!(
                                "{} at {scale:?}: non-finite bounding box",
                                file.display()
                            ))
                        }
                    }
                }
            });
            if let Err(m) = r {
                failures.push(format!("case {case}: {m}"));
            }
        }
    }
    let built = shapes.values().filter(|r| matches!(r, Ok(true))).count();
    eprintln!(
        "fuzz_urdf_arms: {cases} mutated published URDFs from {} seeds, {accepted} accepted, {} distinct (mesh, scale, mode) loads of which {built} built a shape, {} failures, {:.1} s",
        seeds.len(),
        shapes.len(),
        failures.len(),
        started.elapsed().as_secs_f64()
    );
    failures.dedup();
    assert!(
        failures.is_empty(),
        "{} failures; first: {}",
        failures.len(),
        failures
            .iter()
            .take(3)
            .cloned()
            .collect::<Vec<_>>()
            .join(" | ")
    );
    assert!(accepted > 0, "no mutated URDF got to the mesh stage");
    assert!(built > 0, "no mesh was built");
}
