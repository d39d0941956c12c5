//! Pins failure behaviour: a sink that fails after N bytes (a full disk) yields `Err` naming the
//! target and topic, never a panic, at every possible N; later calls and drop stay quiet.

mod common;

use std::panic::{catch_unwind, AssertUnwindSafe};

use common::*;
use singular_record::{McapOptions, McapRecorder, RecordError, Recorder};

fn opts() -> McapOptions {
    McapOptions {
        chunk_size: 2048, // chunks close during record(), so failures hit every phase
        flush_interval_s: Some(0.01),
        ..McapOptions::default()
    }
}

/// Runs a whole recording into a sink limited to `limit` bytes. Returns the first error, if any.
fn attempt(limit: usize, steps: &[Step]) -> Option<RecordError> {
    let mut rec = match McapRecorder::new(FailingWriter::new(limit), opts()) {
        Ok(r) => r,
        Err(e) => return Some(e),
    };
    let first = match drive(&mut rec, steps) {
        Err(e) => Some(e),
        Ok(()) => rec.finish().err(),
    };
    if first.is_some() {
        // Every later call is an error too, and none panics.
        let s = steps[0].sample();
        assert!(rec.record(&s).is_err());
        assert!(rec
            .log(0.0, singular_record::LogLevel::Info, "after")
            .is_err());
        assert!(rec.finish().is_err());
    }
    drop(rec);
    first
}

#[test]
fn full_disk_is_an_error_at_every_byte_count() {
    let steps = run(60, 0.001);
    let full = record_to_vec(&steps, opts()).len();
    assert!(full > 4096);

    // Every limit in the first 600 bytes (magic, header, metadata, attachments, schemas), then a
    // stride through the rest, and the last 200 bytes (summary, footer).
    let limits = (0..600)
        .chain((600..full).step_by(97))
        .chain(full.saturating_sub(200)..full);
    let mut phases = std::collections::BTreeSet::new();
    for limit in limits {
        let res = catch_unwind(AssertUnwindSafe(|| attempt(limit, &steps)));
        let err = match res {
            Ok(e) => e,
            Err(_) => panic!("panicked with a sink limited to {limit} bytes"),
        };
        let err = err
            .unwrap_or_else(|| panic!("no error with a sink limited to {limit} of {full} bytes"));
        match &err {
            RecordError::Mcap {
                target,
                what,
                source,
            } => {
                assert_eq!(target, "<writer>");
                assert!(!what.is_empty());
                phases.insert(what.clone());
                // mcap reports the sink's error as `Io`, or as `Parse` when binrw was writing;
                // either way the sink's own error is inside.
                let mut chain = String::new();
                let mut e: Option<&dyn std::error::Error> = Some(source);
                while let Some(x) = e {
                    chain.push_str(&format!("{x} / {x:?}; "));
                    e = x.source();
                }
                assert!(
                    chain.contains("no space left on device (test)"),
                    "limit {limit}: unexpected source {chain}"
                );
                assert!(err.to_string().contains("<writer>"));
            }
            other => panic!("limit {limit}: unexpected error {other:?}"),
        }
    }
    // Failures were observed while writing the header, the run description, samples and the summary.
    for p in ["header", "metadata", "summary"] {
        assert!(phases.contains(p), "no failure seen in {p}: {phases:?}");
    }
    assert!(
        phases.iter().any(|p| p.starts_with('/')),
        "no failure on a topic: {phases:?}"
    );
}

#[test]
fn enough_space_is_fine() {
    let steps = run(60, 0.001);
    // The writer seeks back to patch chunk headers, so it writes somewhat more than the file size.
    let full = record_to_vec(&steps, opts()).len();
    assert!(attempt(2 * full, &steps).is_none());
}

#[test]
fn dropping_unfinished_after_failure_does_not_panic() {
    let steps = run(60, 0.001);
    for limit in [0, 10, 700, 3000, 9000] {
        let mut rec = match McapRecorder::new(FailingWriter::new(limit), opts()) {
            Ok(r) => r,
            Err(_) => continue,
        };
        let _ = drive(&mut rec, &steps);
        drop(rec); // no finish
    }
}
