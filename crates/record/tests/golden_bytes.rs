//! Pins the exact bytes of a recording: the shared fake run, recorded every step and at 100 Hz,
//! must equal the committed files in `tests/fixtures/` byte for byte. A deliberate format change
//! re-blesses them with `SINGULAR_BLESS=1 cargo test -p record --test golden_bytes` (and bumps
//! `schemas::SCHEMA_VERSION` when a topic, series or unit changed).

mod common;

use std::path::PathBuf;

use common::*;
use record::{McapOptions, RecordRate};

fn check(name: &str, options: McapOptions) {
    let bytes = record_to_vec(&run(240, 0.001), options);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name);
    if std::env::var_os("SINGULAR_BLESS").is_some() {
        std::fs::write(&path, &bytes).unwrap();
        eprintln!("blessed {} ({} bytes)", path.display(), bytes.len());
        return;
    }
    let golden = std::fs::read(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with SINGULAR_BLESS=1)", path.display()));
    let first_diff = bytes.iter().zip(&golden).position(|(a, b)| a != b);
    assert!(
        bytes == golden,
        "{name}: {} bytes recorded vs {} committed, first difference at byte {first_diff:?}",
        bytes.len(),
        golden.len()
    );
}

#[test]
fn every_step_recording_matches_the_committed_bytes() {
    check(
        "golden_every_step.mcap",
        McapOptions {
            chunk_size: 16 * 1024,
            flush_interval_s: Some(0.1),
            ..McapOptions::default()
        },
    );
}

#[test]
fn hz_recording_matches_the_committed_bytes() {
    check(
        "golden_100hz.mcap",
        McapOptions {
            rate: RecordRate::Hz(100.0),
            ..McapOptions::default()
        },
    );
}
