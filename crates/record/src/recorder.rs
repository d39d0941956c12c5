//! The observer interface the run loop talks to.

use std::path::PathBuf;

use crate::{RecordError, RecordingHeader, Sample};

/// Severity of a [`Recorder::log`] line (maps onto `foxglove.Log.Level`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LogLevel {
    /// Debugging detail.
    Debug,
    /// Normal events, e.g. mode changes.
    Info,
    /// Something unusual but recoverable.
    Warning,
    /// An error.
    Error,
}

/// What a finished recording contains.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordSummary {
    /// Samples passed to [`Recorder::record`].
    pub samples_offered: u64,
    /// Samples actually written (after rate decimation).
    pub samples_recorded: u64,
    /// Messages written on all topics.
    pub messages: u64,
    /// Chunks in the file.
    pub chunks: u32,
    /// The final file, when recording to a path.
    pub path: Option<PathBuf>,
}

/// A side-effect-free observer of a run on simulation time.
///
/// Call order: [`begin`](Self::begin) once, then any number of [`record`](Self::record) and
/// [`log`](Self::log), then [`finish`](Self::finish), whose result must be checked (a recorder
/// that is dropped unfinished makes a best effort and loses errors). A recorder never changes
/// the simulation or its pacing and never reads the wall clock.
///
/// `()` is the no-op recorder.
pub trait Recorder {
    /// Registers the run: topics, schemas, robot description, metadata.
    fn begin(&mut self, header: &RecordingHeader) -> Result<(), RecordError>;
    /// Whether a sample at simulation time `t` (s) would be kept, so the caller can skip
    /// building samples the recorder drops. Call it at most once per step, before
    /// [`record`](Self::record): `false` counts the step as offered and dropped (do not record
    /// it); `true` means "call `record` for this `t`". Default: always `true`.
    fn wants(&mut self, t: f64) -> bool {
        let _ = t;
        true
    }
    /// Observes one step. May skip it (rate decimation).
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), RecordError>;
    /// A text line at simulation time `t` (s), e.g. a mode change.
    fn log(&mut self, t: f64, level: LogLevel, text: &str) -> Result<(), RecordError>;
    /// Completes the recording and reports what it holds.
    fn finish(&mut self) -> Result<RecordSummary, RecordError>;
}

/// The no-op recorder: accepts everything, writes nothing.
impl Recorder for () {
    fn begin(&mut self, _header: &RecordingHeader) -> Result<(), RecordError> {
        Ok(())
    }
    /// Nothing is kept, so there is nothing to build.
    fn wants(&mut self, _t: f64) -> bool {
        false
    }
    fn record(&mut self, _sample: &Sample<'_>) -> Result<(), RecordError> {
        Ok(())
    }
    fn log(&mut self, _t: f64, _level: LogLevel, _text: &str) -> Result<(), RecordError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<RecordSummary, RecordError> {
        Ok(RecordSummary::default())
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn begin(&mut self, header: &RecordingHeader) -> Result<(), RecordError> {
        (**self).begin(header)
    }
    fn wants(&mut self, t: f64) -> bool {
        (**self).wants(t)
    }
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), RecordError> {
        (**self).record(sample)
    }
    fn log(&mut self, t: f64, level: LogLevel, text: &str) -> Result<(), RecordError> {
        (**self).log(t, level, text)
    }
    fn finish(&mut self) -> Result<RecordSummary, RecordError> {
        (**self).finish()
    }
}

impl<R: Recorder + ?Sized> Recorder for Box<R> {
    fn begin(&mut self, header: &RecordingHeader) -> Result<(), RecordError> {
        (**self).begin(header)
    }
    fn wants(&mut self, t: f64) -> bool {
        (**self).wants(t)
    }
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), RecordError> {
        (**self).record(sample)
    }
    fn log(&mut self, t: f64, level: LogLevel, text: &str) -> Result<(), RecordError> {
        (**self).log(t, level, text)
    }
    fn finish(&mut self) -> Result<RecordSummary, RecordError> {
        (**self).finish()
    }
}
