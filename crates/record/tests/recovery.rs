//! Pins durability: `create` writes `<path>.partial` and renames only on a successful finish; a
//! dropped recorder leaves a complete `.partial`; a killed run (no drop at all) keeps every chunk
//! closed before the kill readable by a sequential reader.

mod common;

use common::*;
use singular_record::{partial_path, McapOptions, McapRecorder, Recorder};

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("record-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn partial_file_is_renamed_only_by_finish() {
    let dir = tmpdir("rename");
    let path = dir.join("run.mcap");
    let partial = partial_path(&path);
    assert_eq!(partial, dir.join("run.mcap.partial"));
    let steps = run(50, 0.001);
    let mut rec = McapRecorder::create(&path, McapOptions::default()).unwrap();
    assert_eq!(rec.target(), partial.display().to_string());
    drive(&mut rec, &steps).unwrap();
    assert!(partial.exists() && !path.exists());
    rec.finish().unwrap();
    assert!(path.exists() && !partial.exists());
    let bytes = std::fs::read(&path).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dropped_recorder_leaves_a_complete_partial() {
    let dir = tmpdir("drop");
    let path = dir.join("run.mcap");
    let steps = run(50, 0.001);
    {
        let mut rec = McapRecorder::create(&path, McapOptions::default()).unwrap();
        drive(&mut rec, &steps).unwrap();
    } // dropped without finish
    assert!(!path.exists());
    let bytes = std::fs::read(partial_path(&path)).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("indexed");
    assert_eq!(summary.stats.unwrap().channel_message_counts.len(), 12);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_directory_is_an_io_error() {
    let path = std::env::temp_dir().join("record-no-such-dir-xyz/run.mcap");
    match McapRecorder::create(&path, McapOptions::default()) {
        Err(singular_record::RecordError::Io { op, path: p, .. }) => {
            assert_eq!(op, "create");
            assert_eq!(p, partial_path(&path));
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("created a file in a missing directory"),
    }
}

#[test]
fn killed_run_keeps_closed_chunks() {
    let steps = run(1000, 0.001);
    let sink = SharedBuf::default();
    let bytes_handle = sink.bytes.clone();
    let opts = McapOptions {
        flush_interval_s: Some(0.1),
        ..McapOptions::default()
    };
    let mut rec = McapRecorder::new(sink, opts).unwrap();
    drive(&mut rec, &steps[..750]).unwrap();
    // Simulate SIGKILL: no finish, no drop.
    std::mem::forget(rec);
    let bytes = bytes_handle.lock().unwrap().clone();
    assert!(mcap::Summary::read(&bytes).is_err() || mcap::Summary::read(&bytes).unwrap().is_none());

    let mut last_joint_state = None;
    let mut n = 0;
    let stream =
        mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
            .unwrap();
    for m in stream {
        let Ok(m) = m else { break }; // the damaged tail
        n += 1;
        if m.channel.topic == "/joint_states" {
            let js = decode_joint_state(&m.data);
            last_joint_state = Some((m.log_time, js.position));
        }
    }
    // Chunks close every 0.1 s of sim time: everything up to t = 0.7 s is there.
    let (t, q) = last_joint_state.expect("no joint state recovered");
    assert!(
        t >= 700_000_000,
        "recovered only up to {t} ns ({n} messages)"
    );
    let k = (t / 1_000_000) as usize;
    assert_eq!(q, steps[k].q);
}
