//! [`McapRecorder`]: the MCAP implementation of [`Recorder`].

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::num::NonZeroU32;
use std::path::{Path, PathBuf};

use foxglove::schemas::packed_element_field::NumericType;
use foxglove::schemas::{
    ArrowPrimitive, Color, FrameTransform, FrameTransforms, Log, PackedElementField, PointCloud,
    Pose, Quaternion, SceneEntity, SceneUpdate, Timestamp, Vector3 as FgVector3,
};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use crate::cdr;
use crate::schemas::*;
use crate::{
    LogLevel, RecordError, RecordSummary, Recorder, RecordingHeader, Sample, TrackingError,
};

/// Fields of each `/contacts/points` point, all float64.
const CLOUD_FIELDS: [&str; 5] = ["x", "y", "z", "force", "depth"];

/// Largest simulation time the format can carry: ROS 2 `Time.sec` is an `i32`.
const MAX_TIME_S: f64 = i32::MAX as f64;

/// Which samples [`McapRecorder`] keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RecordRate {
    /// Every sample passed to `record`.
    EveryStep,
    /// The 1st, (k+1)-th, (2k+1)-th ... sample.
    EveryNth(NonZeroU32),
    /// The first sample in each simulation-time bucket of length `1/hz` (from t = 0).
    Hz(f64),
}

/// Options of [`McapRecorder`]. Start from [`McapOptions::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct McapOptions {
    /// Which samples to keep (default: every step).
    pub rate: RecordRate,
    /// Target uncompressed chunk size in bytes (default 1 MiB).
    pub chunk_size: u64,
    /// Close the current chunk and flush the sink at least every this many **simulation** seconds
    /// (default 1 s). A killed run then loses at most about this much. `None`: only by size.
    pub flush_interval_s: Option<f64>,
    /// zstd level; 0 means zstd's default (3).
    pub zstd_level: u32,
    /// Contact arrow length per newton of normal force (m/N, default 0.005).
    pub contact_arrow_m_per_n: f64,
    /// Longest contact arrow (m, default 0.3). The shortest is 2 cm, so that zero-force contacts show.
    pub contact_arrow_max_m: f64,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            rate: RecordRate::EveryStep,
            chunk_size: mcap::WriteOptions::DEFAULT_CHUNK_SIZE,
            flush_interval_s: Some(1.0),
            zstd_level: 0,
            contact_arrow_m_per_n: 0.005,
            contact_arrow_max_m: 0.3,
        }
    }
}

impl McapOptions {
    fn validate(&self) -> Result<(), RecordError> {
        let bad = |reason: &str| {
            Err(RecordError::InvalidOptions {
                reason: reason.to_owned(),
            })
        };
        if let RecordRate::Hz(hz) = self.rate {
            if !(hz.is_finite() && hz > 0.0) {
                return bad("rate in Hz must be finite and > 0");
            }
        }
        if self.chunk_size == 0 {
            return bad("chunk_size must be > 0");
        }
        if let Some(dt) = self.flush_interval_s {
            if !(dt.is_finite() && dt > 0.0) {
                return bad("flush_interval_s must be finite and > 0");
            }
        }
        if !(self.contact_arrow_m_per_n.is_finite() && self.contact_arrow_m_per_n >= 0.0) {
            return bad("contact_arrow_m_per_n must be finite and >= 0");
        }
        if !(self.contact_arrow_max_m.is_finite() && self.contact_arrow_max_m > 0.0) {
            return bad("contact_arrow_max_m must be finite and > 0");
        }
        Ok(())
    }

    fn rate_text(&self) -> String {
        match self.rate {
            RecordRate::EveryStep => "every step".to_owned(),
            RecordRate::EveryNth(k) => format!("every {k}th step"),
            RecordRate::Hz(hz) => format!("{hz} Hz of simulation time"),
        }
    }
}

/// The path a recording to `path` is written under until [`Recorder::finish`] succeeds:
/// `path` with `.partial` appended (`run.mcap` → `run.mcap.partial`).
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".partial");
    path.with_file_name(name)
}

type Finalizer<W> = Box<dyn FnOnce(&mut W) -> Result<(), RecordError> + Send>;

/// One registered channel and its running sequence number.
#[derive(Debug, Clone, Copy)]
struct Chan {
    id: u16,
    seq: u32,
    topic: &'static str,
}

/// Channels registered by `begin`.
struct Channels {
    tf: Chan,
    joint_states: Chan,
    singularity: Chan,
    singularity_scaled: Chan,
    tracking_error: Chan,
    contact_force: Chan,
    contact_markers: Chan,
    contact_points: Chan,
    health: Chan,
    log: Chan,
}

/// Everything fixed by `begin`, plus reusable buffers so `record` does not allocate.
struct Run {
    ch: Channels,
    joint_names: Vec<String>,
    link_count: usize,
    frame_count: usize,
    sigma_count: usize,
    singularity_names: Vec<String>,
    singularity_scaled_names: Vec<String>,
    contact_force_names: Vec<String>,
    tf_msg: FrameTransforms,
    desired_tf: Option<FrameTransform>,
    scene_msg: SceneUpdate,
    cloud_msg: PointCloud,
    cloud_data: Vec<u8>,
    values: Vec<f64>,
    buf: Vec<u8>,
    last_region: Option<(i32, String)>,
    last_bucket: Option<u64>,
    last_flush_ns: u64,
}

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
    writer: Option<mcap::Writer<W>>,
    sink: Option<W>,
    finalizer: Option<Finalizer<W>>,
    target: String,
    final_path: Option<PathBuf>,
    options: McapOptions,
    phase: Phase,
    samples_offered: u64,
    samples_recorded: u64,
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
        let (partial_c, final_c) = (partial.clone(), final_path.clone());
        let finalizer: Finalizer<BufWriter<File>> = Box::new(move |w: &mut BufWriter<File>| {
            let io = |op: &'static str, path: &Path| {
                let path = path.to_path_buf();
                move |source| RecordError::Io { op, path, source }
            };
            w.flush().map_err(io("flush", &partial_c))?;
            w.get_ref().sync_all().map_err(io("sync", &partial_c))?;
            std::fs::rename(&partial_c, &final_c).map_err(io("rename", &final_c))?;
            sync_parent_dir(&final_c).map_err(io("sync directory of", &final_c))?;
            Ok(())
        });
        let mut rec = Self::with_target(sink, target, options)?;
        rec.finalizer = Some(finalizer);
        rec.final_path = Some(final_path);
        Ok(rec)
    }
}

#[cfg(unix)]
fn sync_parent_dir(path: &Path) -> std::io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => File::open(dir)?.sync_all(),
        _ => File::open(".")?.sync_all(),
    }
}

#[cfg(not(unix))]
fn sync_parent_dir(_path: &Path) -> std::io::Result<()> {
    Ok(())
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
            .compression(Some(mcap::Compression::Zstd))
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
            sink: None,
            finalizer: None,
            target,
            final_path: None,
            options,
            phase: Phase::Open,
            samples_offered: 0,
            samples_recorded: 0,
        })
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
        // the target is cloned only into an error: this runs for every sample
        match self.phase {
            Phase::Open | Phase::Begun(_) => Ok(()),
            Phase::Finished => Err(RecordError::AlreadyFinished {
                target: self.target.clone(),
            }),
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

    fn begin_inner(&mut self, header: &RecordingHeader) -> Result<Box<Run>, RecordError> {
        validate_header(header)?;
        let target = self.target.clone();
        let rate_text = self.options.rate_text();
        let Some(w) = self.writer.as_mut() else {
            return Err(RecordError::AlreadyFinished { target });
        };
        let mcap_err = |what: &str| {
            let target = target.clone();
            let what = what.to_owned();
            move |source| RecordError::Mcap {
                target,
                what,
                source,
            }
        };

        // Run description first, so a reader finds it even in a truncated file.
        let metadata = Metadata {
            name: METADATA_NAME.to_owned(),
            metadata: run_metadata(header, &rate_text),
        };
        w.write_metadata(&metadata).map_err(mcap_err("metadata"))?;
        attach(w, "robot.urdf", &header.urdf_text).map_err(mcap_err("attachment robot.urdf"))?;
        if let Some(env) = &header.env_urdf_text {
            attach(w, "env.urdf", env).map_err(mcap_err("attachment env.urdf"))?;
        }

        // Schemas.
        let s_string = w
            .add_schema(
                ROS_STRING_NAME,
                ENCODING_ROS2MSG,
                ROS_STRING_TEXT.as_bytes(),
            )
            .map_err(mcap_err("schema std_msgs/msg/String"))?;
        let s_joint = w
            .add_schema(
                ROS_JOINT_STATE_NAME,
                ENCODING_ROS2MSG,
                ROS_JOINT_STATE_TEXT.as_bytes(),
            )
            .map_err(mcap_err("schema sensor_msgs/msg/JointState"))?;
        let s_tf = add_foxglove_schema::<FrameTransforms, W>(w, TOPIC_TF, &target)?;
        let s_scene = add_foxglove_schema::<SceneUpdate, W>(w, TOPIC_CONTACT_MARKERS, &target)?;
        let s_cloud = add_foxglove_schema::<PointCloud, W>(w, TOPIC_CONTACT_POINTS, &target)?;
        let s_log = add_foxglove_schema::<Log, W>(w, TOPIC_LOG, &target)?;

        let m = header.singular_value_count;
        let singularity_names = singularity_series_names(m);
        let singularity_scaled_names = singularity_scaled_series_names(m);
        let mut contact_force_names = header.link_names.clone();
        contact_force_names.extend(CONTACT_SUMMARY_SERIES.iter().map(|s| (*s).to_owned()));
        let tracking_names: Vec<String> = TRACKING_SERIES.iter().map(|s| (*s).to_owned()).collect();
        let health_names: Vec<String> = HEALTH_SERIES.iter().map(|s| (*s).to_owned()).collect();

        // Channels. Channel metadata documents the layout for readers that never saw this crate.
        let mut add = |topic: &'static str,
                       schema: u16,
                       encoding: &str,
                       series: Option<(&[String], &str)>|
         -> Result<Chan, RecordError> {
            let mut meta = BTreeMap::new();
            meta.insert(
                "singular.schema_version".to_owned(),
                SCHEMA_VERSION.to_string(),
            );
            if let Some((names, units)) = series {
                meta.insert("singular.series".to_owned(), json_strings(names));
                meta.insert("singular.series_field".to_owned(), "position".to_owned());
                meta.insert("singular.units".to_owned(), units.to_owned());
            }
            let id = w
                .add_channel(schema, topic, encoding, &meta)
                .map_err(mcap_err(topic))?;
            Ok(Chan { id, seq: 0, topic })
        };
        let mut robot_description = add(TOPIC_ROBOT_DESCRIPTION, s_string, ENCODING_CDR, None)?;
        let mut env_description = match header.env_urdf_text {
            Some(_) => Some(add(
                TOPIC_ENV_ROBOT_DESCRIPTION,
                s_string,
                ENCODING_CDR,
                None,
            )?),
            None => None,
        };
        let ch = Channels {
            tf: add(TOPIC_TF, s_tf, "protobuf", None)?,
            joint_states: add(TOPIC_JOINT_STATES, s_joint, ENCODING_CDR, None)?,
            singularity: add(
                TOPIC_SINGULARITY,
                s_joint,
                ENCODING_CDR,
                Some((
                    &singularity_names,
                    "sigma_*, manipulability: Jacobian units; condition_number: 1; det_j: \
                     Jacobian units; region: code",
                )),
            )?,
            singularity_scaled: add(
                TOPIC_SINGULARITY_SCALED,
                s_joint,
                ENCODING_CDR,
                Some((&singularity_scaled_names, "scaled Jacobian units")),
            )?,
            tracking_error: add(
                TOPIC_TRACKING_ERROR,
                s_joint,
                ENCODING_CDR,
                Some((&tracking_names, "pos_*: m; rot_*: rad (world frame)")),
            )?,
            contact_force: add(
                TOPIC_CONTACT_FORCE,
                s_joint,
                ENCODING_CDR,
                Some((&contact_force_names, "per link and total: N; count: 1")),
            )?,
            contact_markers: add(TOPIC_CONTACT_MARKERS, s_scene, "protobuf", None)?,
            contact_points: add(TOPIC_CONTACT_POINTS, s_cloud, "protobuf", None)?,
            health: add(
                TOPIC_HEALTH,
                s_joint,
                ENCODING_CDR,
                Some((&health_names, "counts")),
            )?,
            log: add(TOPIC_LOG, s_log, "protobuf", None)?,
        };

        // Robot descriptions at t = 0.
        let mut buf = Vec::new();
        cdr::encode_string(&mut buf, &header.urdf_text);
        write_msg(w, &target, &mut robot_description, 0, &buf)?;
        if let (Some(env), Some(chan)) = (&header.env_urdf_text, env_description.as_mut()) {
            cdr::encode_string(&mut buf, env);
            write_msg(w, &target, chan, 0, &buf)?;
        }

        // Reusable messages.
        let tf_msg = FrameTransforms {
            transforms: header
                .frames
                .iter()
                .map(|e| FrameTransform {
                    parent_frame_id: e.parent.clone(),
                    child_frame_id: e.child.clone(),
                    ..Default::default()
                })
                .collect(),
        };
        let desired_tf = header.desired_frame.as_ref().map(|child| FrameTransform {
            parent_frame_id: header.world_frame.clone(),
            child_frame_id: child.clone(),
            ..Default::default()
        });
        let scene_msg = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                frame_id: header.world_frame.clone(),
                id: "contacts".to_owned(),
                ..Default::default()
            }],
        };

        let cloud_msg = PointCloud {
            frame_id: header.world_frame.clone(),
            pose: Some(Pose {
                position: Some(FgVector3::default()),
                orientation: Some(Quaternion {
                    w: 1.0,
                    ..Default::default()
                }),
            }),
            point_stride: CLOUD_FIELDS.len() as u32 * 8,
            fields: CLOUD_FIELDS
                .iter()
                .zip(0u32..)
                .map(|(name, i)| PackedElementField {
                    name: (*name).to_owned(),
                    offset: 8 * i,
                    r#type: NumericType::Float64 as i32,
                })
                .collect(),
            ..Default::default()
        };

        Ok(Box::new(Run {
            ch,
            joint_names: header.joint_names.clone(),
            link_count: header.link_names.len(),
            frame_count: header.frames.len(),
            sigma_count: m,
            singularity_names,
            singularity_scaled_names,
            contact_force_names,
            tf_msg,
            desired_tf,
            scene_msg,
            cloud_msg,
            cloud_data: Vec::new(),
            values: Vec::new(),
            buf,
            last_region: None,
            last_bucket: None,
            last_flush_ns: 0,
        }))
    }

    /// Decides whether the sample at `t_ns` (the `offered`-th, from 1) is kept.
    fn keep(&self, run: &mut Run, t_ns: u64) -> bool {
        match self.options.rate {
            RecordRate::EveryStep => true,
            RecordRate::EveryNth(k) => (self.samples_offered - 1) % u64::from(k.get()) == 0,
            RecordRate::Hz(hz) => {
                let period_ns = ((1e9 / hz).round() as u64).max(1);
                let bucket = t_ns / period_ns;
                if run.last_bucket == Some(bucket) {
                    false
                } else {
                    run.last_bucket = Some(bucket);
                    true
                }
            }
        }
    }
}

impl<W: Write + Seek> Recorder for McapRecorder<W> {
    fn begin(&mut self, header: &RecordingHeader) -> Result<(), RecordError> {
        self.check_writable()?;
        if matches!(self.phase, Phase::Begun(_)) {
            return Err(RecordError::AlreadyStarted {
                target: self.target.clone(),
            });
        }
        match self.begin_inner(header) {
            Ok(run) => {
                self.phase = Phase::Begun(run);
                Ok(())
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

    fn record(&mut self, sample: &Sample<'_>) -> Result<(), RecordError> {
        self.check_writable()?;
        let t_ns = to_ns(sample.t)?;
        // Take the run out so `self` stays borrowable; it is put back on every path.
        let mut run = match std::mem::replace(&mut self.phase, Phase::Open) {
            Phase::Begun(run) => run,
            other => {
                self.phase = other;
                return Err(RecordError::NotStarted {
                    target: self.target.clone(),
                });
            }
        };
        let res = check_shape(&run, sample).and_then(|()| {
            self.samples_offered += 1;
            if !self.keep(&mut run, t_ns) {
                return Ok(false);
            }
            let Some(w) = self.writer.as_mut() else {
                return Err(RecordError::AlreadyFinished {
                    target: self.target.clone(),
                });
            };
            write_sample(w, &self.target, &self.options, &mut run, sample, t_ns)?;
            if let Some(dt) = self.options.flush_interval_s {
                let interval_ns = (dt * 1e9).round() as u64;
                if t_ns >= run.last_flush_ns.saturating_add(interval_ns) {
                    run.last_flush_ns = t_ns;
                    w.flush().map_err(|source| RecordError::Mcap {
                        target: self.target.clone(),
                        what: "flush".to_owned(),
                        source,
                    })?;
                }
            }
            Ok(true)
        });
        match res {
            Ok(kept) => {
                self.samples_recorded += u64::from(kept);
                self.phase = Phase::Begun(run);
                Ok(())
            }
            Err(e) => {
                self.phase = if is_input_error(&e) {
                    Phase::Begun(run)
                } else {
                    Phase::Failed
                };
                Err(e)
            }
        }
    }

    fn log(&mut self, t: f64, level: LogLevel, text: &str) -> Result<(), RecordError> {
        self.check_writable()?;
        let t_ns = to_ns(t)?;
        let (Phase::Begun(run), Some(w)) = (&mut self.phase, self.writer.as_mut()) else {
            return Err(RecordError::NotStarted {
                target: self.target.clone(),
            });
        };
        let res = write_log(w, &self.target, run, t_ns, level, text);
        if res.is_err() {
            self.phase = Phase::Failed;
        }
        res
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
        if let Some(mut w) = self.writer.take() {
            let _ = w.finish();
        }
    }
}

/// Errors caused by the caller's data: nothing was written, the recorder stays usable.
fn is_input_error(e: &RecordError) -> bool {
    matches!(
        e,
        RecordError::SampleShape { .. }
            | RecordError::ContactLink { .. }
            | RecordError::InvalidTime { .. }
    )
}

fn to_ns(t: f64) -> Result<u64, RecordError> {
    if !(t.is_finite() && t >= 0.0 && t < MAX_TIME_S) {
        return Err(RecordError::InvalidTime { t });
    }
    Ok((t * 1e9).round() as u64)
}

fn timestamp(t_ns: u64) -> Timestamp {
    let sec = u32::try_from(t_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (t_ns % 1_000_000_000) as u32)
}

/// Series values: infinities (e.g. κ at a singularity) become NaN, which both viewers show as a gap.
fn series(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::NAN
    }
}

fn json_strings(items: &[String]) -> String {
    serde_json::Value::from(items.to_vec()).to_string()
}

fn validate_header(h: &RecordingHeader) -> Result<(), RecordError> {
    let bad = |reason: String| Err(RecordError::InvalidHeader { reason });
    if h.world_frame.is_empty() {
        return bad("world_frame is empty".to_owned());
    }
    for (i, e) in h.frames.iter().enumerate() {
        if e.parent.is_empty() || e.child.is_empty() {
            return bad(format!("frame edge {i} has an empty frame id"));
        }
    }
    if let Some(d) = &h.desired_frame {
        if d.is_empty() {
            return bad("desired_frame is empty".to_owned());
        }
        if h.frames.iter().any(|e| &e.child == d) {
            return bad(format!(
                "desired_frame `{d}` is also the child of a frame edge"
            ));
        }
    }
    if !h.controller_params_json.trim().is_empty() {
        if let Err(e) = serde_json::from_str::<serde_json::Value>(&h.controller_params_json) {
            return bad(format!("controller_params_json is not JSON: {e}"));
        }
    }
    Ok(())
}

fn run_metadata(h: &RecordingHeader, rate_text: &str) -> BTreeMap<String, String> {
    let frames: Vec<serde_json::Value> = h
        .frames
        .iter()
        .map(|e| serde_json::json!([e.parent, e.child]))
        .collect();
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_owned(), v);
    };
    put("schema_version", SCHEMA_VERSION.to_string());
    put("recorder", LIBRARY.to_owned());
    put("program_version", h.program_version.clone());
    put("controller", h.controller.clone());
    put("controller_params", h.controller_params_json.clone());
    put("scenario", h.scenario_text.clone());
    put("joint_names", json_strings(&h.joint_names));
    put("link_names", json_strings(&h.link_names));
    put("frames", serde_json::Value::from(frames).to_string());
    put("world_frame", h.world_frame.clone());
    put("desired_frame", h.desired_frame.clone().unwrap_or_default());
    put("singular_value_count", h.singular_value_count.to_string());
    put("record_rate", rate_text.to_owned());
    put(
        "time_base",
        "log_time = publish_time = simulation time in ns since t = 0".to_owned(),
    );
    m
}

fn attach<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    name: &str,
    text: &str,
) -> Result<(), mcap::McapError> {
    w.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: name.to_owned(),
        media_type: "application/xml".to_owned(),
        data: Cow::Borrowed(text.as_bytes()),
    })
}

fn add_foxglove_schema<T: Encode, W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    topic: &'static str,
    target: &str,
) -> Result<u16, RecordError> {
    let Some(schema) = T::get_schema() else {
        return Err(RecordError::Encode {
            topic,
            message: "the foxglove crate gave no schema".to_owned(),
        });
    };
    w.add_schema(&schema.name, &schema.encoding, &schema.data)
        .map_err(|source| RecordError::Mcap {
            target: target.to_owned(),
            what: format!("schema {}", schema.name),
            source,
        })
}

fn write_msg<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    target: &str,
    ch: &mut Chan,
    t_ns: u64,
    data: &[u8],
) -> Result<(), RecordError> {
    let header = MessageHeader {
        channel_id: ch.id,
        sequence: ch.seq,
        log_time: t_ns,
        publish_time: t_ns,
    };
    w.write_to_known_channel(&header, data)
        .map_err(|source| RecordError::Mcap {
            target: target.to_owned(),
            what: ch.topic.to_owned(),
            source,
        })?;
    ch.seq = ch.seq.wrapping_add(1);
    Ok(())
}

fn encode_pb<T: Encode>(
    msg: &T,
    buf: &mut Vec<u8>,
    topic: &'static str,
) -> Result<(), RecordError> {
    buf.clear();
    msg.encode(buf).map_err(|e| RecordError::Encode {
        topic,
        message: e.to_string(),
    })
}

fn check_shape(run: &Run, s: &Sample<'_>) -> Result<(), RecordError> {
    let n = run.joint_names.len();
    let m = run.sigma_count;
    let checks: [(&'static str, usize, usize); 6] = [
        ("q", n, s.q.len()),
        ("qd", n, s.qd.len()),
        ("tau", n, s.tau.len()),
        (
            "frame_transforms",
            run.frame_count,
            s.frame_transforms.len(),
        ),
        (
            "singularity.singular_values",
            m,
            s.singularity.singular_values.len(),
        ),
        (
            "singularity.singular_values_scaled",
            m,
            s.singularity.singular_values_scaled.len(),
        ),
    ];
    for (field, expected, actual) in checks {
        if expected != actual {
            return Err(RecordError::SampleShape {
                field,
                expected,
                actual,
            });
        }
    }
    for c in s.contacts {
        if c.link >= run.link_count {
            return Err(RecordError::ContactLink {
                index: c.link,
                count: run.link_count,
            });
        }
    }
    Ok(())
}

fn fg_vec(v: &Vector3<f64>) -> FgVector3 {
    FgVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn fg_quat(q: &UnitQuaternion<f64>) -> Quaternion {
    let c = &q.coords; // [i, j, k, w]
    Quaternion {
        x: c.x,
        y: c.y,
        z: c.z,
        w: c.w,
    }
}

fn set_transform(tf: &mut FrameTransform, ts: Timestamp, iso: &Isometry3<f64>) {
    tf.timestamp = Some(ts);
    tf.translation = Some(fg_vec(&iso.translation.vector));
    tf.rotation = Some(fg_quat(&iso.rotation));
}

/// Rotation taking the arrow's +x axis onto `n` (identity for a degenerate normal).
fn arrow_rotation(n: &Vector3<f64>) -> UnitQuaternion<f64> {
    let norm = n.norm();
    if !(norm.is_finite() && norm > 1e-12) {
        return UnitQuaternion::identity();
    }
    let dir = n / norm;
    UnitQuaternion::rotation_between(&Vector3::x(), &dir).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn write_sample<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    target: &str,
    opts: &McapOptions,
    run: &mut Run,
    s: &Sample<'_>,
    t_ns: u64,
) -> Result<(), RecordError> {
    let ts = timestamp(t_ns);
    let Run {
        ch,
        buf,
        values,
        tf_msg,
        ..
    } = run;

    // /tf
    tf_msg.transforms.truncate(run.frame_count);
    for (tf, iso) in tf_msg.transforms.iter_mut().zip(s.frame_transforms) {
        set_transform(tf, ts, iso);
    }
    if let (Some(template), Some(iso)) = (&run.desired_tf, &s.tip_desired) {
        let mut tf = template.clone();
        set_transform(&mut tf, ts, iso);
        tf_msg.transforms.push(tf);
    }
    encode_pb(tf_msg, buf, TOPIC_TF)?;
    write_msg(w, target, &mut ch.tf, t_ns, buf)?;

    // /joint_states
    cdr::encode_joint_state(
        buf,
        t_ns,
        "",
        &run.joint_names,
        s.q.iter().copied(),
        s.qd.iter().copied(),
        s.tau.iter().copied(),
    );
    write_msg(w, target, &mut ch.joint_states, t_ns, buf)?;

    // /singularity
    let sg = &s.singularity;
    values.clear();
    values.extend(sg.singular_values.iter().copied().map(series));
    values.extend([
        series(sg.sigma_min),
        series(sg.manipulability),
        series(sg.condition_number),
        series(sg.det_j.unwrap_or(f64::NAN)),
        f64::from(sg.region_code),
    ]);
    write_series(
        w,
        target,
        &mut ch.singularity,
        t_ns,
        &run.singularity_names,
        values,
        buf,
    )?;

    values.clear();
    values.extend(sg.singular_values_scaled.iter().copied().map(series));
    values.push(series(sg.sigma_min_scaled));
    write_series(
        w,
        target,
        &mut ch.singularity_scaled,
        t_ns,
        &run.singularity_scaled_names,
        values,
        buf,
    )?;

    // /tracking_error
    let TrackingError {
        position: p,
        orientation: r,
    } = s.tracking;
    values.clear();
    values.extend([p.x, p.y, p.z, p.norm(), r.x, r.y, r.z, r.norm()].map(series));
    write_series(
        w,
        target,
        &mut ch.tracking_error,
        t_ns,
        &TRACKING_SERIES,
        values,
        buf,
    )?;

    // /contacts/force: summed normal force per link, total, count.
    values.clear();
    values.resize(run.link_count, 0.0);
    let mut total = 0.0;
    for c in s.contacts {
        if let Some(v) = values.get_mut(c.link) {
            *v += c.force;
        }
        total += c.force;
    }
    values.extend([series(total), s.contacts.len() as f64]);
    write_series(
        w,
        target,
        &mut ch.contact_force,
        t_ns,
        &run.contact_force_names,
        values,
        buf,
    )?;

    // /contacts/markers: one entity, replaced every sample (empty when there is no contact).
    if let Some(entity) = run.scene_msg.entities.first_mut() {
        entity.timestamp = Some(ts);
        entity.arrows.clear();
        for c in s.contacts {
            let len = (c.force.abs() * opts.contact_arrow_m_per_n)
                .clamp(0.02, opts.contact_arrow_max_m.max(0.02));
            let len = if len.is_finite() { len } else { 0.02 };
            let head = 0.25 * len;
            entity.arrows.push(ArrowPrimitive {
                pose: Some(Pose {
                    position: Some(fg_vec(&c.point_world.coords)),
                    orientation: Some(fg_quat(&arrow_rotation(&c.normal_world))),
                }),
                shaft_length: len - head,
                shaft_diameter: 0.006,
                head_length: head,
                head_diameter: 0.015,
                color: Some(Color {
                    r: 1.0,
                    g: 0.35,
                    b: 0.1,
                    a: 1.0,
                }),
            });
        }
    }
    encode_pb(&run.scene_msg, buf, TOPIC_CONTACT_MARKERS)?;
    write_msg(w, target, &mut ch.contact_markers, t_ns, buf)?;

    // /contacts/points: the buffer is lent to the message and taken back, so it is reused.
    let mut data = std::mem::take(&mut run.cloud_data);
    data.clear();
    for c in s.contacts {
        let p = &c.point_world;
        for v in [p.x, p.y, p.z, c.force, c.depth] {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    run.cloud_msg.timestamp = Some(ts);
    run.cloud_msg.data = foxglove::bytes::Bytes::from(data);
    let encoded = encode_pb(&run.cloud_msg, buf, TOPIC_CONTACT_POINTS);
    if let Ok(m) = std::mem::take(&mut run.cloud_msg.data).try_into_mut() {
        run.cloud_data = Vec::from(m);
    }
    encoded?;
    write_msg(w, target, &mut ch.contact_points, t_ns, buf)?;

    // /health
    let h = s.health;
    values.clear();
    values.extend([
        h.non_finite as f64,
        h.saturations as f64,
        f64::from(h.saturated_joints),
    ]);
    write_series(w, target, &mut ch.health, t_ns, &HEALTH_SERIES, values, buf)?;

    // Region change → /log
    let changed = match &run.last_region {
        Some((code, label)) => *code != sg.region_code || label != sg.region,
        None => true,
    };
    if changed {
        let text = match &run.last_region {
            Some((code, label)) => format!(
                "region {} (code {}) -> {} (code {})",
                label, code, sg.region, sg.region_code
            ),
            None => format!("region {} (code {})", sg.region, sg.region_code),
        };
        run.last_region = Some((sg.region_code, sg.region.to_owned()));
        write_log(w, target, run, t_ns, LogLevel::Info, &text)?;
    }
    Ok(())
}

fn write_series<W: Write + Seek, S: AsRef<str>>(
    w: &mut mcap::Writer<W>,
    target: &str,
    ch: &mut Chan,
    t_ns: u64,
    names: &[S],
    values: &[f64],
    buf: &mut Vec<u8>,
) -> Result<(), RecordError> {
    cdr::encode_joint_state(
        buf,
        t_ns,
        "",
        names,
        values.iter().copied(),
        std::iter::empty(),
        std::iter::empty(),
    );
    write_msg(w, target, ch, t_ns, buf)
}

fn write_log<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    target: &str,
    run: &mut Run,
    t_ns: u64,
    level: LogLevel,
    text: &str,
) -> Result<(), RecordError> {
    use foxglove::schemas::log::Level;
    let level = match level {
        LogLevel::Debug => Level::Debug,
        LogLevel::Info => Level::Info,
        LogLevel::Warning => Level::Warning,
        LogLevel::Error => Level::Error,
    };
    let msg = Log {
        timestamp: Some(timestamp(t_ns)),
        level: level as i32,
        message: text.to_owned(),
        name: METADATA_NAME.to_owned(),
        file: String::new(),
        line: 0,
    };
    encode_pb(&msg, &mut run.buf, TOPIC_LOG)?;
    write_msg(w, target, &mut run.ch.log, t_ns, &run.buf)
}
