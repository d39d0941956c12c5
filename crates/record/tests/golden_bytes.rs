//! Pins the exact bytes of a recording: the shared fake run, recorded every step and at 100 Hz,
//! must equal the committed files in `tests/fixtures/` byte for byte, and a long run in 1 MiB
//! chunks (each larger than the vendored mcap's 128 KiB zstd staging buffer) must have the
//! committed length and FNV-1a digest. A deliberate format change
//! re-blesses them with `SINGULAR_BLESS=1 cargo test -p singular-record --test golden_bytes` (and bumps
//! `schemas::SCHEMA_VERSION` when a topic, series or unit changed).

mod common;

use std::path::PathBuf;

use common::*;
use singular_record::{McapOptions, RecordRate};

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

/// FNV-1a, 64 bit: enough to tell two recordings apart without committing a large file.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn long_recording_in_large_chunks_matches_the_committed_digest() {
    // Recorded with the unpatched mcap 0.26.0 (no staging buffer) and the recorder before the
    // writer thread (commit a393153).
    const EXPECTED: (usize, u64) = (4_216_699, 2_383_140_683_466_009_817);
    let options = McapOptions {
        flush_interval_s: None,
        ..McapOptions::default()
    };
    let bytes = record_to_vec(&run(12_000, 0.001), options);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let got = (bytes.len(), fnv1a(&bytes));
    if std::env::var_os("SINGULAR_BLESS").is_some() {
        eprintln!("long recording: length {} fnv {:#018x}", got.0, got.1);
        return;
    }
    // At least one chunk compressed more than the staging buffer holds.
    assert!(
        summary
            .chunk_indexes
            .iter()
            .any(|c| c.uncompressed_size > 128 * 1024),
        "no chunk above 128 KiB"
    );
    assert_eq!(got, EXPECTED, "(length, FNV-1a) of the long recording");
}
