//! Pins two failures of the machine through the command line: a full disk under
//! `singular run --out` (a small tmpfs) gives exit 1 and one line naming the path once, with the
//! data written before readable; and SIGKILL in the middle of a long rapier run leaves
//! `<out>.partial` whose every closed chunk reads back, no message missing, at the run's rate.
//!
//! The full-disk test mounts a tmpfs, so it needs root; elsewhere it prints `SKIPPED` loudly,
//! and with `SINGULAR_REQUIRE_MOUNT=1` (set by `.ci/run`, which runs as root) it fails instead.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use singular_tests::{mount_tmpfs, python_with, target_dir, workspace_root};

fn singular() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_singular"));
    c.current_dir(workspace_root());
    c
}

fn fresh_dir(name: &str) -> PathBuf {
    let d = target_dir().join("cli-tests").join(name);
    let _ = Command::new("umount")
        .arg(&d)
        .stderr(Stdio::null())
        .status();
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Every message a sequential reader recovers from a damaged file: (topic, log time ns), and
/// the chunks it read whole as (message end time, message count).
struct Recovered {
    messages: Vec<(String, u64)>,
    chunks: Vec<u64>,
}

fn recover(bytes: &[u8]) -> Recovered {
    let opts = mcap::read::Options::IgnoreEndMagic.into();
    let mut messages = Vec::new();
    for m in mcap::MessageStream::new_with_options(bytes, opts).expect("magic") {
        let Ok(m) = m else { break }; // the torn tail
        messages.push((m.channel.topic.clone(), m.log_time));
    }
    let mut chunks = Vec::new();
    for r in mcap::read::LinearReader::new_with_options(bytes, opts).expect("magic") {
        match r {
            Ok(mcap::records::Record::Chunk { header, .. }) => chunks.push(header.message_end_time),
            Ok(_) => {}
            Err(_) => break,
        }
    }
    Recovered { messages, chunks }
}

/// Log times (ns) of `topic`.
fn times(r: &Recovered, topic: &str) -> Vec<u64> {
    r.messages
        .iter()
        .filter(|(t, _)| t == topic)
        .map(|(_, ns)| *ns)
        .collect()
}

/// Asserts the samples of `topic` are every `period_ns` from 0, none missing.
fn assert_at_rate(r: &Recovered, topic: &str, period_ns: u64) -> usize {
    let t = times(r, topic);
    assert!(!t.is_empty(), "no {topic} recovered");
    for (k, ns) in t.iter().enumerate() {
        assert_eq!(
            *ns,
            k as u64 * period_ns,
            "{topic} sample {k} is at {ns} ns"
        );
    }
    t.len()
}

/// Counts messages with the third-party Python reader that does not need the summary.
fn python_count(file: &Path, test: &str) -> Option<u64> {
    let py = python_with(&["mcap"], test)?;
    let script = "import sys\nfrom mcap.reader import NonSeekingReader\nn=0\ntry:\n    for _ in NonSeekingReader(open(sys.argv[1],'rb')).iter_messages(log_time_order=False):\n        n+=1\nexcept Exception:\n    pass\nprint(n)\n";
    let o = Command::new(py)
        .args(["-c", script])
        .arg(file)
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    Some(
        String::from_utf8_lossy(&o.stdout)
            .trim()
            .parse()
            .expect("count"),
    )
}

#[test]
fn full_disk_through_the_cli() {
    let dir = fresh_dir("full-disk");
    let mnt = dir.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let Some(_mounted) = mount_tmpfs(&mnt, "256k", "full_disk_through_the_cli") else {
        return;
    };
    // the ideal engine recording every step fills 256 KiB within a few simulated seconds
    let scenario = dir.join("fill.toml");
    let urdf = workspace_root().join("robots/ntu_arm/ntu_arm_ideal.urdf");
    std::fs::write(
        &scenario,
        format!(
            "version = 1\nname = \"fill\"\n[robot]\nurdf = \"{}\"\n[sim]\nengine = \"ideal\"\ndt = 0.001\nduration = 600.0\ninitial_q_deg = [0, 60, 0, -90, 0, 0]\n[goal]\nkind = \"hold\"\n[controllers.osc]\nkind = \"osc\"\n",
            urdf.display()
        ),
    )
    .unwrap();
    let out = mnt.join("full.mcap");
    let o = singular()
        .args(["run"])
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        // past the up-front free-space check, to fill the disk for real
        .arg("--ignore-free-space")
        .output()
        .expect("spawn");
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(
        o.status.code(),
        Some(1),
        "exit {:?}: {err}",
        o.status.code()
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    let partial = mnt.join("full.mcap.partial");
    let named = partial.display().to_string();
    assert_eq!(
        err.matches(&named).count(),
        1,
        "path not said exactly once: {err}"
    );
    assert_eq!(
        err.matches("No space left on device").count(),
        1,
        "cause not said exactly once: {err}"
    );
    assert!(!out.exists(), "an incomplete file was renamed into place");
    // the data written before the disk filled reads back
    let bytes = std::fs::read(&partial).expect("partial left behind");
    let r = recover(&bytes);
    let n = assert_at_rate(&r, "/joint_states", 1_000_000);
    assert!(n >= 500, "only {n} joint states before the disk filled");
    if let Some(py) = python_count(&partial, "full_disk_through_the_cli (python reader)") {
        assert_eq!(
            py,
            r.messages.len() as u64,
            "python and rust readers disagree"
        );
    }
    eprintln!(
        "full disk: {} bytes written, {} messages / {} chunks recovered, {n} joint states; stderr: {}",
        bytes.len(),
        r.messages.len(),
        r.chunks.len(),
        err.trim_end()
    );
}

#[test]
fn sigkill_leaves_a_partial_with_every_closed_chunk() {
    let dir = fresh_dir("sigkill");
    let out = dir.join("long.mcap");
    let partial = dir.join("long.mcap.partial");
    let mut child = singular()
        .args(["run", "tests/fixtures/long_rapier.toml", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    // wait until at least three 1 s chunks have been closed after the header
    let start = Instant::now();
    let mut chunks = 0;
    while start.elapsed() < Duration::from_secs(120) {
        if let Ok(bytes) = std::fs::read(&partial) {
            chunks = recover(&bytes).chunks.len();
            if chunks >= 4 {
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(chunks >= 4, "the run closed only {chunks} chunks in 120 s");
    child.kill().expect("SIGKILL"); // Child::kill sends SIGKILL on Unix
    let status = child.wait().expect("wait");
    assert_eq!(
        std::os::unix::process::ExitStatusExt::signal(&status),
        Some(9),
        "not killed by SIGKILL: {status:?}"
    );
    assert!(!out.exists());
    let bytes = std::fs::read(&partial).expect("partial left by the killed run");
    let r = recover(&bytes);
    // the fixture records at 100 Hz; every sample up to the last closed chunk is there
    let n = assert_at_rate(&r, "/joint_states", 10_000_000);
    let last = *times(&r, "/joint_states").last().unwrap();
    let last_chunk_end = *r.chunks.last().expect("chunks");
    assert!(
        last_chunk_end >= last,
        "messages beyond the last closed chunk?"
    );
    // nothing of a closed chunk is lost: the last message read is its last message
    let newest = r.messages.iter().map(|(_, t)| *t).max().unwrap();
    assert_eq!(newest, last_chunk_end, "a closed chunk was not read whole");
    // and the chunks close every simulated second: the recovered span is a whole number of
    // them, i.e. only the chunk still open in memory at the kill is lost
    assert_eq!(
        n as u64,
        last / 10_000_000 + 1,
        "joint states do not match the 100 Hz rate"
    );
    assert!(
        n >= 300,
        "only {n} joint states recovered from {} chunks",
        r.chunks.len()
    );
    if let Some(py) = python_count(&partial, "sigkill (python reader)") {
        assert_eq!(
            py,
            r.messages.len() as u64,
            "python and rust readers disagree"
        );
    }
    eprintln!(
        "sigkill: {} bytes, {} chunks, {} messages, {n} joint states up to t = {:.2} s",
        bytes.len(),
        r.chunks.len(),
        r.messages.len(),
        last as f64 * 1e-9
    );
}
