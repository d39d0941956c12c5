//! Pins that every URDF in `tests/bad_inputs/` is rejected with a one-line error naming the file
//! and the offending element, and that nothing panics.

use std::path::Path;

use singular_model::{ModelOptions, PackagePath, UrdfSource};

#[test]
fn every_bad_urdf_is_rejected_with_a_named_one_line_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad_inputs");
    let table = std::fs::read_to_string(dir.join("expected.tsv")).expect("expected.tsv");
    let mut checked = 0;
    for line in table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let cols: Vec<&str> = line.split('\t').collect();
        let (file, option, expected) = (cols[0], cols[1], cols[2]);
        if !file.ends_with(".urdf") {
            continue;
        }
        let mut opts = ModelOptions::default();
        let mut simulator_only = false;
        for o in option.split(';') {
            if let Some(tip) = o.strip_prefix("tip=") {
                opts.tip = Some(tip.to_string());
            } else if let Some(list) = o.strip_prefix("lock=") {
                for kv in list.split(',') {
                    let (k, v) = kv.split_once('=').expect("lock=joint=value");
                    opts.lock
                        .push((k.to_string(), v.parse().expect("lock value")));
                }
            }
            simulator_only |= o == "sim";
        }
        if simulator_only {
            continue;
        }
        let path = dir.join(file);
        let result = std::panic::catch_unwind(|| {
            let mut src = UrdfSource::from_file(&path)?;
            let model = src.compile(&opts)?;
            src.resolve_collision_meshes(&PackagePath::default())?;
            Ok::<_, singular_model::ModelError>(model)
        });
        let err = match result {
            Err(_) => panic!("{file}: loader panicked"),
            Ok(Ok(_)) => panic!("{file}: accepted, expected an error containing {expected:?}"),
            Ok(Err(e)) => e.to_string(),
        };
        assert!(
            !err.contains('\n'),
            "{file}: message is not one line: {err}"
        );
        assert!(
            err.contains(file),
            "{file}: message does not name the file: {err}"
        );
        assert!(
            err.contains(expected),
            "{file}: message {err:?} does not contain {expected:?}"
        );
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} fixtures checked");
}
