//! Observe-only recorder for `singular` runs: MCAP files that Foxglove and Rerun both open.
//!
//! The run loop hands a [`RecordingHeader`] once and a borrowed [`Sample`] after every step to a
//! [`Recorder`]. The recorder never changes the simulation, never paces it and never reads the
//! wall clock: MCAP `log_time = publish_time =` simulation time in ns, so the same run gives a
//! byte-identical file. `()` is the no-op recorder; [`McapRecorder`] writes MCAP.
//!
//! This crate depends on no other workspace crate: it takes plain `f64` slices and nalgebra
//! types.
//!
//! ```no_run
//! use singular_record::{McapOptions, McapRecorder, Recorder, RecordingHeader, Sample, FrameEdge};
//! # fn main() -> Result<(), singular_record::RecordError> {
//! let header = RecordingHeader {
//!     urdf_text: std::fs::read_to_string("arm.urdf").unwrap_or_default(),
//!     joint_names: vec!["j1".into()],
//!     link_names: vec!["base_link".into(), "link1".into()],
//!     frames: vec![FrameEdge::new("world", "base_link"), FrameEdge::new("base_link", "link1")],
//!     ..RecordingHeader::default()
//! };
//! let mut rec = McapRecorder::create("run.mcap", McapOptions::default())?;
//! rec.begin(&header)?;
//! let tf = [nalgebra::Isometry3::identity(); 2];
//! rec.record(&Sample { t: 0.0, q: &[0.0], qd: &[0.0], tau: &[0.0], frame_transforms: &tf,
//!                      ..Sample::default() })?;
//! let summary = rec.finish()?; // check it: errors are lost if the recorder is only dropped
//! # let _ = summary; Ok(()) }
//! ```
//!
//! # Topics
//!
//! See [`schemas`] for the exact names and `README.md` for what each viewer shows.
//!
//! | topic | schema (encoding) | content |
//! |---|---|---|
//! | `/robot_description` | `std_msgs/msg/String` (ros2msg / cdr), t = 0 | robot URDF text |
//! | `/env/robot_description` | same, optional | environment URDF |
//! | `/tf` | `foxglove.FrameTransforms` (protobuf) | `parent_from_child` per frame edge, plus `world → tool_desired` |
//! | `/joint_states` | `sensor_msgs/msg/JointState` (ros2msg / cdr) | q, q̇, τ |
//! | `/singularity` | JointState-shaped named series | σ₁..σₘ, σ_min, manipulability, κ, det J, region |
//! | `/singularity/scaled` | JointState-shaped named series | scaled σ₁..σₘ, σ_min |
//! | `/tracking_error` | JointState-shaped named series | position/orientation error and norms |
//! | `/contacts/force` | JointState-shaped named series | normal force per link, total, count |
//! | `/contacts/markers` | `foxglove.SceneUpdate` (protobuf) | one arrow per contact (Foxglove) |
//! | `/contacts/points` | `foxglove.PointCloud` (protobuf) | contact points with force, depth (both viewers) |
//! | `/health` | JointState-shaped named series | non-finite and saturation counters |
//! | `/log` | `foxglove.Log` (protobuf) | region changes and [`Recorder::log`] lines |
//! | `/robot_meshes/visual` | `foxglove.SceneUpdate` (protobuf), t = 0, only with meshes | one entity per link: its visual meshes as embedded binary STL |
//! | `/robot_meshes/collision` | same, only with collision meshes | the collision meshes |
//!
//! "JointState-shaped named series": a `sensor_msgs/msg/JointState` whose `name[]` holds the
//! series names and `position[]` the values (`velocity[]`, `effort[]` empty). Rerun turns it into
//! named `Scalars`; Foxglove plots `position[i]`. Plain `Float64MultiArray` would lose the names.
//!
//! Besides messages, each file carries an MCAP metadata record `singular` (scenario text,
//! controller, its parameters, program version, joint/link/frame names,
//! [`schemas::SCHEMA_VERSION`]) and the URDF(s) as attachments `robot.urdf` / `env.urdf`
//! (log and create time 0).
//!
//! # Compression
//!
//! Chunks are zstd-compressed: zstd compresses this kind of data markedly better than lz4, both
//! Foxglove and Rerun read it, and the `zstd` C library is already needed, whereas lz4 would add
//! a second C build. Compression is single-threaded, because multi-threaded zstd output depends
//! on the worker count (and the two cores belong to the simulation).
//!
//! # The writer thread
//!
//! From [`Recorder::begin`] to [`Recorder::finish`], the MCAP writer (chunking, zstd, CRCs, the
//! sink's I/O) runs on a thread of its own. `record` only encodes the sample's messages into a
//! batch buffer and hands full batches over through a bounded ring of reused buffers, so the
//! calling thread allocates nothing per sample after warm-up, and the file is byte-identical to a
//! single-threaded recording (the writer thread makes the same calls in the same order). A full
//! ring makes `record` wait for the writer (nothing is dropped). The sink therefore has to be
//! `Send + 'static`. An error on the writer thread is returned by the next call (`record`, `log`,
//! `flush` or `finish`), naming the topic whose message failed.
//!
//! # Durability and recovering a killed run
//!
//! [`McapRecorder::create`] writes to `<path>.partial` and renames it to `<path>` only when
//! [`Recorder::finish`] succeeds (after `fsync`), so a file under the final name is always
//! complete. `finish` reports every error; a recorder dropped without `finish` completes the
//! file on a best-effort basis, ignoring errors, and leaves it named `.partial`.
//!
//! A chunk is closed at least every [`McapOptions::flush_interval_s`] of simulation time
//! (default 1 s) and the sink flushed (the `record` call that triggers it waits for the writer
//! thread to finish that flush), so a killed run loses at most that much. To recover
//! `run.mcap.partial`:
//!
//! - `mcap recover run.mcap.partial -o run.mcap` (the `mcap` CLI) rewrites every complete chunk
//!   into a valid, indexed file;
//! - `rerun mcap convert --recover run.mcap -o run.rrd` (copy the file to a `.mcap` name first)
//!   rebuilds the summary in memory;
//! - or read it sequentially: Python
//!   `mcap.reader.NonSeekingReader(f).iter_messages(log_time_order=False)` yields messages chunk
//!   by chunk until the damaged tail (with the default `log_time_order=True` it reads to the end
//!   first and yields nothing); in Rust,
//!   `mcap::MessageStream::new_with_options(buf, mcap::read::Options::IgnoreEndMagic.into())`
//!   does the same.
//! - A `.partial` file left by a drop (not a kill) is already complete: rename it.
//!
//! A full disk or any failing writer gives an `Err` ([`RecordError::Mcap`] naming the file and
//! topic), never a panic; later calls return [`RecordError::AfterFailure`].
#![warn(missing_docs)]

mod cdr;
mod data;
mod error;
mod mcap_recorder;
mod recorder;
pub mod schemas;
mod tap;
pub mod viewers;

pub use data::{
    ContactSample, FrameEdge, HealthCounters, LinkMesh, MeshRole, RecordingHeader, Sample,
    SingularitySample, TrackingError,
};
pub use error::RecordError;
pub use mcap_recorder::{partial_path, McapOptions, McapRecorder, RecordRate};
pub use recorder::{LogLevel, RecordSummary, Recorder};
pub use tap::{MessageTap, TapChannel};

/// The names a recording uses: `use singular_record::prelude::*;`.
pub mod prelude {
    pub use crate::{
        McapOptions, McapRecorder, RecordError, RecordRate, Recorder, RecordingHeader, Sample,
    };
}
