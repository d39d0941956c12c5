//! [`McapRecorder`]: the MCAP implementation of [`Recorder`](crate::Recorder).
//!
//! One file per concern: the options, the durable-file finaliser, the run header (metadata,
//! attachments, robot descriptions), channel registration, and one module per topic (or family
//! of topics sharing one encoder). `recorder.rs` holds the state machine that ties them together.

mod channels;
mod durable;
mod options;
mod pb;
mod pb_tf;
mod recorder;
mod run_header;
mod sample_path;
mod topic_contacts;
mod topic_joint_states;
mod topic_log;
mod topic_meshes;
mod topic_series;
mod topic_tf;
mod writer_thread;

pub use durable::partial_path;
pub use options::{McapOptions, RecordRate};
pub use recorder::McapRecorder;
