//! The free-disk check of a recording: a run whose MCAP would not fit in the free space of its
//! output filesystem is refused before it starts, instead of filling the disk after an hour.
//!
//! The estimate is `fixed + samples × bytes per sample`, with `samples = duration · rate + 1`
//! (the rate is `recording.rate_hz`, else every step), `fixed` for the schemas, the URDF text
//! and the summary ([`RECORDING_FIXED_BYTES`]), and a per-sample size that grows with the links
//! (one `/tf` transform each) and the joints (joint states, singular values, errors):
//! [`bytes_per_sample`]. The recorder compresses its chunks with zstd; the constants are set
//! above the compressed sizes measured on recordings of the NTU arm (6 joints, 9 links: 256 B
//! per sample holding still, up to ~470 B per sample moving in rapier with contacts; the
//! estimate gives 608 B), so the estimate errs on the side of refusing. Contacts add a few
//! bytes per contact point and are not counted.

use std::path::{Path, PathBuf};

use singular_model::RobotModel;

use crate::{RunnerError, Scenario};

/// Bytes of a recording besides its samples (schemas, URDF text, summary), at most.
pub const RECORDING_FIXED_BYTES: u64 = 64 << 10;
/// Fixed bytes of every sample (headers, timestamps, the health and error channels).
pub const SAMPLE_BASE_BYTES: u64 = 128;
/// Bytes of every sample per link (its `/tf` transform).
pub const SAMPLE_BYTES_PER_LINK: u64 = 32;
/// Bytes of every sample per joint (joint state, singular values, limits).
pub const SAMPLE_BYTES_PER_JOINT: u64 = 32;

/// What a recording of a scenario is expected to take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingEstimate {
    /// Samples written.
    pub samples: u64,
    /// Estimated bytes per sample.
    pub bytes_per_sample: u64,
    /// Recording rate (Hz).
    pub rate_hz: f64,
    /// `RECORDING_FIXED_BYTES + samples × bytes_per_sample`.
    pub bytes: u64,
}

/// `(links, joints) => estimated bytes per recorded sample` (see the module doc).
pub fn bytes_per_sample(links: usize, joints: usize) -> u64 {
    SAMPLE_BASE_BYTES
        + SAMPLE_BYTES_PER_LINK * links as u64
        + SAMPLE_BYTES_PER_JOINT * joints as u64
}

/// `(scenario, model) => the size of one run's recording`.
pub fn estimate_recording(s: &Scenario, model: &RobotModel) -> RecordingEstimate {
    let step_rate = 1.0 / s.sim.dt;
    let rate_hz = s
        .recording
        .as_ref()
        .and_then(|r| r.rate_hz)
        .map_or(step_rate, |r| r.min(step_rate));
    // validated scenarios have a finite duration and rate; saturate anyway
    let samples = ((s.sim.duration * rate_hz).ceil().max(0.0) as u64).saturating_add(1);
    let bytes_per_sample = bytes_per_sample(model.links().len(), model.dof());
    RecordingEstimate {
        samples,
        bytes_per_sample,
        rate_hz,
        bytes: samples
            .saturating_mul(bytes_per_sample)
            .saturating_add(RECORDING_FIXED_BYTES),
    }
}

/// Bytes available to an unprivileged writer on the filesystem that would hold `path` (the
/// nearest existing ancestor is asked), or `None` where that cannot be known.
pub fn available_bytes(path: &Path) -> Option<u64> {
    let dir = existing_ancestor(path)?;
    statvfs_available(&dir)
}

fn existing_ancestor(path: &Path) -> Option<PathBuf> {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    abs.ancestors()
        .skip(1) // the file itself need not exist; its directory is what counts
        .find(|a| a.is_dir())
        .map(Path::to_path_buf)
}

#[cfg(unix)]
fn statvfs_available(dir: &Path) -> Option<u64> {
    let st = rustix::fs::statvfs(dir).ok()?;
    Some(st.f_bavail.saturating_mul(st.f_frsize))
}

#[cfg(not(unix))]
fn statvfs_available(_dir: &Path) -> Option<u64> {
    None
}

fn megabytes(b: u64) -> String {
    format!("{:.1} MB", b as f64 / 1e6)
}

/// Refuses a recording of `recordings` runs of `s` to `out` that is estimated larger than
/// the free space of its filesystem, with one line naming the scenario, the output, the
/// estimate and the fields to change. Passes when the free space cannot be known.
pub fn check_recording_fits(
    s: &Scenario,
    model: &RobotModel,
    out: &Path,
    recordings: usize,
) -> Result<RecordingEstimate, RunnerError> {
    let e = estimate_recording(s, model);
    let need = e.bytes.saturating_mul(recordings as u64);
    match available_bytes(out) {
        Some(free) if need > free => Err(RunnerError::Scenario {
            file: s.source.display().to_string(),
            message: format!(
                "recording to {}: needs about {} ({} × {} samples at {} Hz × {} B) but only {} are free there; lower recording.rate_hz or sim.duration, or record elsewhere",
                out.display(),
                megabytes(need),
                recordings,
                e.samples,
                e.rate_hz,
                e.bytes_per_sample,
                megabytes(free)
            ),
        }),
        _ => Ok(e),
    }
}
