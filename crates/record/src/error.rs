//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while recording. Each variant names where (file or topic).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// A file-system operation (create, flush, sync, rename) failed.
    #[error("{op} `{}`: {source}", path.display())]
    Io {
        /// What was being done, e.g. `create`, `rename`.
        op: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed (usually an I/O error such as a full disk underneath).
    #[error("writing {what} to `{target}`: {source}")]
    Mcap {
        /// The destination (a path, or `<writer>` for a caller-supplied sink).
        target: String,
        /// What was being written: a topic name, `header`, `metadata`, `summary`, ...
        what: String,
        /// The underlying error.
        #[source]
        source: mcap::McapError,
    },
    /// Encoding a protobuf message failed.
    #[error("encoding a message for `{topic}`: {message}")]
    Encode {
        /// The topic.
        topic: &'static str,
        /// The encoder's message.
        message: String,
    },
    /// A sample's slice does not have the length announced in the header.
    #[error("sample field `{field}` has length {actual}, the header announces {expected}")]
    SampleShape {
        /// The field, e.g. `q`, `frame_transforms`.
        field: &'static str,
        /// Length implied by the [`RecordingHeader`](crate::RecordingHeader).
        expected: usize,
        /// Length given.
        actual: usize,
    },
    /// A contact names a link index outside [`RecordingHeader::link_names`](crate::RecordingHeader).
    #[error("contact link index {index} is out of range ({count} links)")]
    ContactLink {
        /// The index given.
        index: usize,
        /// Number of links in the header.
        count: usize,
    },
    /// A time that cannot be an MCAP log time (negative, non-finite or beyond u64 ns).
    #[error("time {t} s is not a valid simulation time (finite, >= 0, < 2^31 s)")]
    InvalidTime {
        /// The offending time in s.
        t: f64,
    },
    /// The recorder options are inconsistent.
    #[error("invalid recorder options: {reason}")]
    InvalidOptions {
        /// What is wrong.
        reason: String,
    },
    /// The header is inconsistent.
    #[error("invalid recording header: {reason}")]
    InvalidHeader {
        /// What is wrong.
        reason: String,
    },
    /// `record`/`log` before `begin`.
    #[error("recorder `{target}` used before begin()")]
    NotStarted {
        /// The destination.
        target: String,
    },
    /// `begin` called twice.
    #[error("begin() called twice on recorder `{target}`")]
    AlreadyStarted {
        /// The destination.
        target: String,
    },
    /// Any call after `finish`.
    #[error("recorder `{target}` already finished")]
    AlreadyFinished {
        /// The destination.
        target: String,
    },
    /// A call after an earlier write failed; the file is incomplete (see the crate docs on recovery).
    #[error("recorder `{target}` failed earlier; no further writes")]
    AfterFailure {
        /// The destination.
        target: String,
    },
}
