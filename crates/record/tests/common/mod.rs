//! Shared fixtures for the record tests: a 2-link arm with a table, a deterministic fake run,
//! an independent CDR JointState decoder, and odd sinks (shared, failing).
#![allow(dead_code)]

use std::io::{self, Cursor, Seek, SeekFrom, Write};
use std::sync::{Arc, Mutex};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use singular_record::{
    ContactSample, FrameEdge, HealthCounters, McapOptions, McapRecorder, Recorder, RecordingHeader,
    Sample, SingularitySample, TrackingError,
};

pub const ARM_URDF: &str = r#"<?xml version="1.0"?>
<robot name="two_link">
  <link name="base_link">
    <visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="link1">
    <visual><origin xyz="0.25 0 0"/><geometry><cylinder radius="0.03" length="0.5"/></geometry></visual>
  </link>
  <link name="link2">
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.04 0.04"/></geometry></visual>
  </link>
  <link name="tool">
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/><child link="tool"/><origin xyz="0.4 0 0"/>
  </joint>
</robot>
"#;

pub const ENV_URDF: &str = r#"<?xml version="1.0"?>
<robot name="env">
  <link name="table">
    <visual><geometry><box size="1.0 1.0 0.05"/></geometry></visual>
    <collision><geometry><box size="1.0 1.0 0.05"/></geometry></collision>
  </link>
</robot>
"#;

pub fn header() -> RecordingHeader {
    RecordingHeader {
        urdf_text: ARM_URDF.to_owned(),
        env_urdf_text: Some(ENV_URDF.to_owned()),
        joint_names: vec!["j1".into(), "j2".into()],
        link_names: vec![
            "base_link".into(),
            "link1".into(),
            "link2".into(),
            "tool".into(),
        ],
        frames: vec![
            FrameEdge::new("world", "base_link"),
            FrameEdge::new("base_link", "link1"),
            FrameEdge::new("link1", "link2"),
            FrameEdge::new("link2", "tool"),
            FrameEdge::new("world", "table"),
        ],
        singular_value_count: 2,
        scenario_text: "name = \"two_link_test\"\nsteps = 200\n".to_owned(),
        controller: "dls".to_owned(),
        controller_params_json: r#"{"lambda_max":0.05}"#.to_owned(),
        program_version: "test-0.0.0".to_owned(),
        ..RecordingHeader::default()
    }
}

/// The owned data behind one [`Sample`].
#[derive(Debug, Clone)]
pub struct Step {
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub tau: Vec<f64>,
    pub tfs: Vec<Isometry3<f64>>,
    pub tip_desired: Option<Isometry3<f64>>,
    pub sv: Vec<f64>,
    pub sv_scaled: Vec<f64>,
    pub cond: f64,
    pub det: Option<f64>,
    pub region_code: i32,
    pub region: &'static str,
    pub tracking: TrackingError,
    pub contacts: Vec<ContactSample>,
    pub health: HealthCounters,
}

impl Step {
    pub fn sample(&self) -> Sample<'_> {
        Sample {
            t: self.t,
            q: &self.q,
            qd: &self.qd,
            tau: &self.tau,
            frame_transforms: &self.tfs,
            tip_desired: self.tip_desired,
            singularity: SingularitySample {
                singular_values: &self.sv,
                singular_values_scaled: &self.sv_scaled,
                sigma_min: self.sv[1],
                sigma_min_scaled: self.sv_scaled[1],
                manipulability: self.sv[0] * self.sv[1],
                condition_number: self.cond,
                det_j: self.det,
                region_code: self.region_code,
                region: self.region,
            },
            tracking: self.tracking,
            contacts: &self.contacts,
            health: self.health,
        }
    }
}

fn rot_z(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

/// `n` steps at `dt` of a planar 2-link arm whose elbow straightens (singular at q2 = 0, which
/// step n/2 hits exactly, giving an infinite condition number there).
pub fn run(n: usize, dt: f64) -> Vec<Step> {
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let s = (k as f64 - (n / 2) as f64) / n as f64; // -0.5 .. 0.5, 0 at n/2
            let q = vec![0.3 * t, 1.2 * s];
            let qd = vec![0.3, 1.2 / (n as f64 * dt)];
            let tau = vec![0.1 * (k as f64).sin(), -0.05 * k as f64];
            let (l1, l2) = (0.5, 0.4);
            let sigma_min = (l1 * l2 * q[1].sin()).abs() / 0.7;
            let sv = vec![0.7, sigma_min];
            let sv_scaled = vec![1.0, sigma_min / 0.7];
            let cond = sv[0] / sv[1];
            let region_code = if sigma_min < 0.02 {
                2
            } else if sigma_min < 0.05 {
                1
            } else {
                0
            };
            let region = ["regular", "near_singular", "singular"][region_code as usize];
            let tfs = vec![
                Isometry3::identity(),
                Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.05), rot_z(q[0])),
                Isometry3::from_parts(Translation3::new(l1, 0.0, 0.0), rot_z(q[1])),
                Isometry3::translation(l2, 0.0, 0.0),
                Isometry3::translation(0.6, 0.0, -0.1),
            ];
            let contacts = if k % 7 == 3 {
                vec![
                    ContactSample {
                        link: 2,
                        point_world: Point3::new(0.6, 0.1 * s, 0.0),
                        normal_world: Vector3::z(),
                        depth: 1e-4,
                        force: 12.5 + k as f64,
                    },
                    ContactSample {
                        link: 3,
                        point_world: Point3::new(0.8, 0.0, 0.0),
                        normal_world: Vector3::new(0.0, 1.0, 1.0),
                        depth: 2e-4,
                        force: 3.0,
                    },
                ]
            } else {
                Vec::new()
            };
            Step {
                t,
                q,
                qd,
                tau,
                tfs,
                tip_desired: Some(Isometry3::from_parts(
                    Translation3::new(0.7, 0.2 * s, 0.05),
                    rot_z(0.1),
                )),
                sv,
                sv_scaled,
                cond,
                det: Some(l1 * l2 * (1.2 * s).sin()),
                region_code,
                region,
                tracking: TrackingError {
                    position: Vector3::new(0.01 * s, -0.002, 0.0),
                    orientation: Vector3::new(0.0, 0.0, 0.03 * s),
                },
                contacts,
                health: HealthCounters {
                    non_finite: 0,
                    saturations: (k / 10) as u64,
                    saturated_joints: u32::from(k % 10 == 0),
                },
            }
        })
        .collect()
}

/// Records `steps` (with two log lines) into an in-memory MCAP and returns the bytes.
pub fn record_to_vec(steps: &[Step], options: McapOptions) -> Vec<u8> {
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), options).expect("new");
    drive(&mut rec, steps).expect("drive");
    rec.finish().expect("finish");
    rec.into_inner().expect("sink after finish").into_inner()
}

/// begin, every sample, a log line at the start and one in the middle.
pub fn drive(rec: &mut impl Recorder, steps: &[Step]) -> Result<(), singular_record::RecordError> {
    rec.begin(&header())?;
    rec.log(0.0, singular_record::LogLevel::Info, "mode: tracking")?;
    for (k, s) in steps.iter().enumerate() {
        rec.record(&s.sample())?;
        if k == steps.len() / 3 {
            rec.log(s.t, singular_record::LogLevel::Warning, "mode: damped")?;
        }
    }
    Ok(())
}

/// A decoded `sensor_msgs/msg/JointState`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    pub sec: i32,
    pub nanosec: u32,
    pub frame_id: String,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// Independent XCDR1 little-endian reader (written from the spec, not shared with the encoder).
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        assert!(data.len() >= 4, "CDR shorter than its header");
        assert_eq!(&data[..4], &[0, 1, 0, 0], "expected CDR_LE encapsulation");
        Self {
            body: &data[4..],
            pos: 0,
        }
    }
    fn align(&mut self, n: usize) {
        self.pos = self.pos.div_ceil(n) * n;
    }
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let b: [u8; N] = self.body[self.pos..self.pos + N].try_into().unwrap();
        self.pos += N;
        b
    }
    pub fn u32(&mut self) -> u32 {
        self.align(4);
        u32::from_le_bytes(self.take())
    }
    pub fn i32(&mut self) -> i32 {
        self.align(4);
        i32::from_le_bytes(self.take())
    }
    pub fn f64(&mut self) -> f64 {
        self.align(8);
        f64::from_le_bytes(self.take())
    }
    pub fn string(&mut self) -> String {
        let len = self.u32() as usize;
        assert!(len >= 1, "CDR string without NUL");
        let s = &self.body[self.pos..self.pos + len];
        self.pos += len;
        assert_eq!(s[len - 1], 0, "CDR string not NUL-terminated");
        String::from_utf8(s[..len - 1].to_vec()).unwrap()
    }
    pub fn done(&self) -> bool {
        self.pos == self.body.len()
    }
}

pub fn decode_string(data: &[u8]) -> String {
    let mut r = CdrReader::new(data);
    let s = r.string();
    assert!(r.done(), "trailing bytes after std_msgs/String");
    s
}

pub fn decode_joint_state(data: &[u8]) -> JointState {
    let mut r = CdrReader::new(data);
    let sec = r.i32();
    let nanosec = r.u32();
    let frame_id = r.string();
    let n = r.u32();
    let name = (0..n).map(|_| r.string()).collect();
    let f64s = |r: &mut CdrReader| {
        let n = r.u32();
        (0..n).map(|_| r.f64()).collect::<Vec<_>>()
    };
    let position = f64s(&mut r);
    let velocity = f64s(&mut r);
    let effort = f64s(&mut r);
    assert!(r.done(), "trailing bytes after JointState");
    JointState {
        sec,
        nanosec,
        frame_id,
        name,
        position,
        velocity,
        effort,
    }
}

/// A seekable in-memory sink whose bytes stay readable after the recorder is gone (or forgotten).
#[derive(Clone, Default)]
pub struct SharedBuf {
    pub bytes: Arc<Mutex<Vec<u8>>>,
    pos: u64,
}

impl Write for SharedBuf {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut v = self
            .bytes
            .lock()
            .map_err(|_| io::Error::other("poisoned"))?;
        let mut c = Cursor::new(&mut *v);
        c.set_position(self.pos);
        let n = c.write(buf)?;
        self.pos = c.position();
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for SharedBuf {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let mut v = self
            .bytes
            .lock()
            .map_err(|_| io::Error::other("poisoned"))?;
        let mut c = Cursor::new(&mut *v);
        c.set_position(self.pos);
        self.pos = c.seek(to)?;
        Ok(self.pos)
    }
}

/// A sink that accepts `limit` bytes in total, then fails every write like a full disk.
pub struct FailingWriter {
    inner: Cursor<Vec<u8>>,
    remaining: usize,
}

impl FailingWriter {
    pub fn new(limit: usize) -> Self {
        Self {
            inner: Cursor::new(Vec::new()),
            remaining: limit,
        }
    }
}

impl Write for FailingWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.remaining == 0 {
            return Err(io::Error::new(
                io::ErrorKind::StorageFull,
                "no space left on device (test)",
            ));
        }
        let n = buf.len().min(self.remaining);
        let n = self.inner.write(&buf[..n])?;
        self.remaining -= n;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for FailingWriter {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        self.inner.seek(to)
    }
}
