//! The [`McapRecorder`] state machine: open → begun → finished (or failed), and the hand-over
//! of the MCAP writer to its thread (see `sample_path.rs` for one sample's path).

use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use super::channels::{register, Tee};
use super::durable::{file_finalizer, partial_path, Finalizer};
use super::run_header::{validate_header, write_descriptions, write_run_description};
use super::sample_path::{check_shape, is_input_error, keep, to_ns, write_sample, Run};
use super::topic_contacts::ContactTopics;
use super::topic_joint_states::JointStatesTopic;
use super::topic_log::LogTopic;
use super::topic_series::SeriesTopic;
use super::topic_tf::TfTopic;
use super::writer_thread::WriterThread;
use super::McapOptions;
use crate::schemas::LIBRARY;
use crate::{LogLevel, MessageTap, RecordError, RecordSummary, Recorder, RecordingHeader, Sample};

enum Phase {
    Open,
    Begun(Box<Run>),
    Finished,
    Failed,
}

/// Records a run into an MCAP file readable by Foxglove and Rerun (see the crate docs for the
/// topics).
///
/// Chunked, zstd-compressed (single-threaded, so output is byte-identical across machines),
/// `log_time = publish_time =` simulation time in ns. Nothing in the file depends on the wall
/// clock.
pub struct McapRecorder<W: Write + Seek> {
    /// The MCAP writer while the recorder is open and after the writer thread handed it back.
    writer: Option<mcap::Writer<W>>,
    /// From `begin` to `finish`: the thread that owns the writer.
    pipe: Option<WriterThread<W>>,
    sink: Option<W>,
    finalizer: Option<Finalizer<W>>,
    target: String,
    final_path: Option<PathBuf>,
    options: McapOptions,
    phase: Phase,
    samples_offered: u64,
    samples_recorded: u64,
    /// Sees every channel and message as it is written ([`McapRecorder::set_tap`]).
    tap: Option<Box<dyn MessageTap>>,
}

impl McapRecorder<BufWriter<File>> {
    /// Records to the file `path`. Data goes to [`partial_path`]`(path)` first; only a successful
    /// [`Recorder::finish`] syncs it and renames it to `path`, so a file at `path` is always
    /// complete. Missing parent directories are an error.
    pub fn create(path: impl AsRef<Path>, options: McapOptions) -> Result<Self, RecordError> {
        let final_path = path.as_ref().to_path_buf();
        let partial = partial_path(&final_path);
        let file = File::create(&partial).map_err(|source| RecordError::Io {
            op: "create",
            path: partial.clone(),
            source,
        })?;
        let sink = BufWriter::with_capacity(1 << 16, file);
        let target = partial.display().to_string();
        let finalizer = file_finalizer(partial, final_path.clone());
        let mut rec = Self::with_target(sink, target, options)?;
        rec.finalizer = Some(finalizer);
        rec.final_path = Some(final_path);
        Ok(rec)
    }
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Records into any seekable sink, e.g. a `Cursor<Vec<u8>>`. Writes the MCAP magic and
    /// header immediately. Get the sink back with [`into_inner`](Self::into_inner).
    pub fn new(sink: W, options: McapOptions) -> Result<Self, RecordError> {
        Self::with_target(sink, "<writer>".to_owned(), options)
    }

    fn with_target(sink: W, target: String, options: McapOptions) -> Result<Self, RecordError> {
        options.validate()?;
        let writer = mcap::WriteOptions::new()
            .profile("")
            .library(LIBRARY)
            .compression(options.compress.then_some(mcap::Compression::Zstd))
            .compression_level(options.zstd_level)
            // Multi-threaded zstd output depends on the worker count; one thread keeps files
            // byte-identical across machines and leaves the cores to the simulation.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size))
            .create(sink)
            .map_err(|source| RecordError::Mcap {
                target: target.clone(),
                what: "header".to_owned(),
                source,
            })?;
        Ok(Self {
            writer: Some(writer),
            pipe: None,
            sink: None,
            finalizer: None,
            target,
            final_path: None,
            options,
            phase: Phase::Open,
            samples_offered: 0,
            samples_recorded: 0,
            tap: None,
        })
    }

    /// Hands every channel and message of the recording to `tap` as well, as it is written (a
    /// live view). Set it before [`Recorder::begin`]; the file is the same with or without it.
    pub fn set_tap(&mut self, tap: Box<dyn MessageTap>) {
        self.tap = Some(tap);
    }

    /// The destination as named in errors: the `.partial` path, or `<writer>`.
    pub fn target(&self) -> &str {
        &self.target
    }

    /// Closes the current chunk and flushes the sink, so everything recorded so far is
    /// recoverable if the process dies. [`McapOptions::flush_interval_s`] does this
    /// automatically on simulation time.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.check_writable()?;
        if let Some(pipe) = self.pipe.as_mut() {
            pipe.push_flush();
            if !pipe.send(true) || pipe.failed() {
                return Err(self.thread_error());
            }
            return Ok(());
        }
        let res = match self.writer.as_mut() {
            Some(w) => w.flush(),
            None => return Err(self.err_finished()),
        };
        res.map_err(|source| self.fail("flush", source))
    }

    /// The sink, once [`Recorder::finish`] has succeeded; `None` otherwise.
    pub fn into_inner(mut self) -> Option<W> {
        self.sink.take()
    }

    fn err_finished(&self) -> RecordError {
        RecordError::AlreadyFinished {
            target: self.target.clone(),
        }
    }

    fn check_writable(&self) -> Result<(), RecordError> {
        match self.phase {
            Phase::Open | Phase::Begun(_) => Ok(()),
            Phase::Finished => Err(self.err_finished()),
            Phase::Failed => Err(RecordError::AfterFailure {
                target: self.target.clone(),
            }),
        }
    }

    /// Marks the recorder failed and builds the error.
    fn fail(&mut self, what: &str, source: mcap::McapError) -> RecordError {
        self.phase = Phase::Failed;
        RecordError::Mcap {
            target: self.target.clone(),
            what: what.to_owned(),
            source,
        }
    }

    /// Stops a failed (or vanished) writer thread, keeps its writer for the best-effort finish
    /// of `Drop`, marks the recorder failed and returns the thread's error.
    fn thread_error(&mut self) -> RecordError {
        self.phase = Phase::Failed;
        let (writer, error) = match self.pipe.take() {
            Some(pipe) => pipe.join(),
            None => (None, None),
        };
        if writer.is_some() {
            self.writer = writer;
        }
        error.unwrap_or_else(|| RecordError::AfterFailure {
            target: self.target.clone(),
        })
    }

    fn begin_inner(
        &mut self,
        header: &RecordingHeader,
    ) -> Result<(Box<Run>, Vec<(u16, &'static str)>), RecordError> {
        validate_header(header)?;
        let target = self.target.clone();
        let rate_text = self.options.rate_text();
        let Some(w) = self.writer.as_mut() else {
            return Err(RecordError::AlreadyFinished { target });
        };
        write_run_description(w, header, &rate_text, &target)?;
        let mut ch = register(w, header, &target)?;
        if let Some(tap) = self.tap.as_deref_mut() {
            for r in &ch.registry {
                tap.channel(&r.view());
            }
        }
        let mut buf = Vec::new();
        let mut tee = Tee {
            writer: w,
            tap: self.tap.as_deref_mut(),
        };
        write_descriptions(&mut tee, header, &mut ch, &target, &mut buf)?;
        let topics = ch.sample_topics();
        let run = Box::new(Run {
            tf: TfTopic::new(ch.tf, header),
            joint_states: JointStatesTopic::new(ch.joint_states, &header.joint_names),
            singularity: SeriesTopic::new(ch.singularity),
            singularity_scaled: SeriesTopic::new(ch.singularity_scaled),
            tracking_error: SeriesTopic::new(ch.tracking_error),
            contact_force: SeriesTopic::new(ch.contact_force),
            contacts: ContactTopics::new(
                ch.contact_markers,
                ch.contact_points,
                &header.world_frame,
            ),
            health: SeriesTopic::new(ch.health),
            log: LogTopic::new(ch.log),
            joint_count: header.joint_names.len(),
            link_count: header.link_names.len(),
            frame_count: header.frames.len(),
            sigma_count: header.singular_value_count,
            values: Vec::new(),
            buf,
            last_bucket: None,
            last_flush_ns: 0,
            decided_ns: None,
        });
        Ok((run, topics))
    }
}

impl<W: Write + Seek + Send + 'static> Recorder for McapRecorder<W> {
    fn begin(&mut self, header: &RecordingHeader) -> Result<(), RecordError> {
        self.check_writable()?;
        if matches!(self.phase, Phase::Begun(_)) {
            return Err(RecordError::AlreadyStarted {
                target: self.target.clone(),
            });
        }
        match self.begin_inner(header) {
            Ok((run, topics)) => {
                let Some(writer) = self.writer.take() else {
                    return Err(self.err_finished());
                };
                match WriterThread::spawn(writer, &self.target, topics, self.tap.take()) {
                    Ok(pipe) => {
                        self.pipe = Some(pipe);
                        self.phase = Phase::Begun(run);
                        Ok(())
                    }
                    Err(e) => {
                        self.phase = Phase::Failed;
                        Err(e)
                    }
                }
            }
            Err(e) => {
                // A header problem leaves nothing written; an I/O problem poisons the file.
                if !matches!(e, RecordError::InvalidHeader { .. }) {
                    self.phase = Phase::Failed;
                }
                Err(e)
            }
        }
    }

    fn wants(&mut self, t: f64) -> bool {
        let (Ok(t_ns), Phase::Begun(run)) = (to_ns(t), &mut self.phase) else {
            return true; // `record` reports the problem
        };
        self.samples_offered += 1;
        let keep = keep(&self.options.rate, self.samples_offered, run, t_ns);
        run.decided_ns = keep.then_some(t_ns);
        keep
    }

    fn record(&mut self, sample: &Sample<'_>) -> Result<(), RecordError> {
        self.check_writable()?;
        if self.pipe.as_ref().is_some_and(WriterThread::failed) {
            return Err(self.thread_error());
        }
        let t_ns = to_ns(sample.t)?;
        let Self {
            pipe,
            target,
            options,
            phase,
            samples_offered,
            samples_recorded,
            ..
        } = self;
        // Take the run out so it can be put back in the state the result calls for.
        let mut run = match std::mem::replace(phase, Phase::Open) {
            Phase::Begun(run) => run,
            other => {
                *phase = other;
                return Err(RecordError::NotStarted {
                    target: target.clone(),
                });
            }
        };
        let decided = run.decided_ns.take() == Some(t_ns);
        let res = check_shape(&run, sample).and_then(|()| {
            if !decided {
                *samples_offered += 1;
                if !keep(&options.rate, *samples_offered, &mut run, t_ns) {
                    return Ok(false);
                }
            }
            let Some(w) = pipe.as_mut() else {
                return Err(RecordError::AlreadyFinished {
                    target: target.clone(),
                });
            };
            write_sample(w, target, options, &mut run, sample, t_ns)?;
            let mut handed_over = true;
            if let Some(dt) = options.flush_interval_s {
                let interval_ns = (dt * 1e9).round() as u64;
                if t_ns >= run.last_flush_ns.saturating_add(interval_ns) {
                    run.last_flush_ns = t_ns;
                    // Waits until the chunk is closed and the sink flushed, so a killed run
                    // loses at most `flush_interval_s`, as with a synchronous writer.
                    w.push_flush();
                    handed_over = w.send(true);
                }
            }
            if !(handed_over && w.maybe_send()) {
                return Err(RecordError::AfterFailure {
                    target: target.clone(),
                });
            }
            Ok(true)
        });
        match res {
            Ok(kept) => {
                *samples_recorded += u64::from(kept);
                *phase = Phase::Begun(run);
                Ok(())
            }
            Err(e) if is_input_error(&e) => {
                *phase = Phase::Begun(run);
                Err(e)
            }
            Err(e) => {
                *phase = Phase::Failed;
                // The writer thread's own error says more than "gone".
                let thread = self.thread_error();
                Err(match e {
                    RecordError::AfterFailure { .. } => thread,
                    other => other,
                })
            }
        }
    }

    fn log(&mut self, t: f64, level: LogLevel, text: &str) -> Result<(), RecordError> {
        self.check_writable()?;
        let target = self.target.clone();
        let t_ns = to_ns(t)?;
        if self.pipe.as_ref().is_some_and(WriterThread::failed) {
            return Err(self.thread_error());
        }
        let (Phase::Begun(run), Some(w)) = (&mut self.phase, self.pipe.as_mut()) else {
            return Err(RecordError::NotStarted { target });
        };
        let res = run.log.write(w, &target, t_ns, level, text, &mut run.buf);
        if res.is_err() {
            self.phase = Phase::Failed;
            return res;
        }
        if !w.maybe_send() {
            return Err(self.thread_error());
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<RecordSummary, RecordError> {
        let target = self.target.clone();
        match std::mem::replace(&mut self.phase, Phase::Finished) {
            Phase::Finished => return Err(RecordError::AlreadyFinished { target }),
            Phase::Failed => {
                self.phase = Phase::Failed;
                // Dropping the mcap writer makes its own best-effort finish; the file stays partial.
                drop(self.writer.take());
                return Err(RecordError::AfterFailure { target });
            }
            Phase::Open | Phase::Begun(_) => {}
        }
        if let Some(pipe) = self.pipe.take() {
            let (writer, error) = pipe.join();
            if writer.is_some() {
                self.writer = writer;
            }
            if let Some(e) = error {
                self.phase = Phase::Failed;
                drop(self.writer.take());
                return Err(e);
            }
        }
        let Some(mut writer) = self.writer.take() else {
            return Err(RecordError::AlreadyFinished { target });
        };
        let summary = match writer.finish() {
            Ok(s) => s,
            Err(source) => {
                self.phase = Phase::Failed;
                drop(writer);
                return Err(RecordError::Mcap {
                    target,
                    what: "summary".to_owned(),
                    source,
                });
            }
        };
        let mut sink = writer.into_inner();
        let finalized = match self.finalizer.take() {
            Some(f) => f(&mut sink),
            None => sink.flush().map_err(|e| RecordError::Mcap {
                target: target.clone(),
                what: "flush".to_owned(),
                source: mcap::McapError::Io(e),
            }),
        };
        if let Err(e) = finalized {
            self.phase = Phase::Failed;
            return Err(e);
        }
        self.sink = Some(sink);
        let stats = summary.stats.unwrap_or_default();
        Ok(RecordSummary {
            samples_offered: self.samples_offered,
            samples_recorded: self.samples_recorded,
            messages: stats.message_count,
            chunks: stats.chunk_count,
            path: self.final_path.clone(),
        })
    }
}

impl<W: Write + Seek> Drop for McapRecorder<W> {
    /// Best effort for a recorder dropped without `finish` (e.g. while unwinding): completes the
    /// MCAP summary so the file is indexed, ignoring errors. The file keeps its `.partial` name,
    /// because the run did not end through `finish`.
    fn drop(&mut self) {
        if let Some(pipe) = self.pipe.take() {
            self.writer = pipe.join().0;
        }
        if let Some(mut w) = self.writer.take() {
            let _ = w.finish();
        }
    }
}
