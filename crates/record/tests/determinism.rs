//! Pins determinism: the same samples give byte-identical MCAP, in memory and on disk, with no
//! wall-clock time anywhere in the file.

mod common;

use common::*;
use singular_record::{McapOptions, McapRecorder, Recorder};

#[test]
fn same_samples_give_identical_bytes() {
    let steps = run(300, 0.001);
    let opts = McapOptions {
        chunk_size: 16 * 1024, // several chunks
        flush_interval_s: Some(0.1),
        ..McapOptions::default()
    };
    let a = record_to_vec(&steps, opts.clone());
    let b = record_to_vec(&steps, opts);
    assert!(
        mcap::Summary::read(&a)
            .unwrap()
            .unwrap()
            .chunk_indexes
            .len()
            > 1
    );
    assert_eq!(a.len(), b.len());
    assert!(a == b, "recordings differ");
}

#[test]
fn files_on_disk_are_identical_and_time_free() {
    let dir = std::env::temp_dir().join(format!("record-determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let steps = run(120, 0.001);
    let mut files = Vec::new();
    for (i, name) in ["a.mcap", "b.mcap"].into_iter().enumerate() {
        if i > 0 {
            // Any wall-clock stamp, even in whole seconds, would now differ.
            std::thread::sleep(std::time::Duration::from_millis(1100));
        }
        let path = dir.join(name);
        let mut rec = McapRecorder::create(&path, McapOptions::default()).unwrap();
        drive(&mut rec, &steps).unwrap();
        let sum = rec.finish().unwrap();
        assert_eq!(sum.path.as_deref(), Some(path.as_path()));
        files.push(std::fs::read(&path).unwrap());
    }
    assert!(files[0] == files[1], "files differ");
    assert!(
        files[0] == record_to_vec(&steps, McapOptions::default()),
        "file differs from memory"
    );

    // No record carries a time that is not simulation time: messages, attachments and metadata
    // all lie in [0, t_end].
    let bytes = &files[0];
    let t_end = (119.0_f64 * 0.001 * 1e9).round() as u64;
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        assert!(m.log_time <= t_end && m.publish_time <= t_end);
    }
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    for a in &summary.attachment_indexes {
        assert_eq!((a.log_time, a.create_time), (0, 0));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
