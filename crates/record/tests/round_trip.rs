//! Pins the recording format: every channel, schema, message count and decoded value read back
//! through the `mcap` crate's reader (CDR by an independent decoder, protobuf by the foxglove
//! crate), plus metadata, attachments, rate decimation and the recorder's state rules.

mod common;

use std::collections::BTreeMap;
use std::io::Cursor;
use std::num::NonZeroU32;

use common::*;
use foxglove::schemas::{FrameTransforms, Log, PointCloud, SceneUpdate};
use foxglove::{Decode, Encode};
use nalgebra::Isometry3;
use singular_record::schemas::*;
use singular_record::{LogLevel, McapOptions, McapRecorder, RecordError, RecordRate, Recorder};

const N: usize = 200;
const DT: f64 = 0.001;

fn ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

fn messages_by_topic(bytes: &[u8]) -> BTreeMap<String, Vec<mcap::Message<'_>>> {
    let mut by_topic: BTreeMap<String, Vec<mcap::Message>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).expect("stream") {
        let m = m.expect("message");
        by_topic.entry(m.channel.topic.clone()).or_default().push(m);
    }
    by_topic
}

/// Bitwise equality with NaN == NaN (series map infinities to NaN).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn series_nan(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::NAN
    }
}

#[test]
fn every_channel_count_and_value_round_trips() {
    let steps = run(N, DT);
    let bytes = record_to_vec(&steps, McapOptions::default());
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("summary present");

    // Channels, schemas and encodings.
    let mut channels: BTreeMap<String, (String, String, String)> = BTreeMap::new();
    for c in summary.channels.values() {
        let s = c.schema.as_ref().expect("every channel has a schema");
        channels.insert(
            c.topic.clone(),
            (
                s.name.clone(),
                s.encoding.clone(),
                c.message_encoding.clone(),
            ),
        );
        assert_eq!(
            c.metadata
                .get("singular.schema_version")
                .map(String::as_str),
            Some(SCHEMA_VERSION.to_string().as_str()),
            "{}",
            c.topic
        );
    }
    let js = || {
        (
            "sensor_msgs/msg/JointState".into(),
            "ros2msg".into(),
            "cdr".into(),
        )
    };
    let st = || ("std_msgs/msg/String".into(), "ros2msg".into(), "cdr".into());
    let pb = |n: &str| (n.to_owned(), "protobuf".to_owned(), "protobuf".to_owned());
    let expected: BTreeMap<String, (String, String, String)> = [
        ("/robot_description", st()),
        ("/env/robot_description", st()),
        ("/tf", pb("foxglove.FrameTransforms")),
        ("/joint_states", js()),
        ("/singularity", js()),
        ("/singularity/scaled", js()),
        ("/tracking_error", js()),
        ("/contacts/force", js()),
        ("/contacts/markers", pb("foxglove.SceneUpdate")),
        ("/contacts/points", pb("foxglove.PointCloud")),
        ("/health", js()),
        ("/log", pb("foxglove.Log")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect();
    assert_eq!(channels, expected);

    // Schema bodies: explicit ros2msg text, official protobuf descriptors.
    for s in summary.schemas.values() {
        let want: Vec<u8> = match s.name.as_str() {
            "std_msgs/msg/String" => ROS_STRING_TEXT.as_bytes().to_vec(),
            "sensor_msgs/msg/JointState" => ROS_JOINT_STATE_TEXT.as_bytes().to_vec(),
            "foxglove.FrameTransforms" => FrameTransforms::get_schema().unwrap().data.to_vec(),
            "foxglove.SceneUpdate" => SceneUpdate::get_schema().unwrap().data.to_vec(),
            "foxglove.Log" => Log::get_schema().unwrap().data.to_vec(),
            "foxglove.PointCloud" => PointCloud::get_schema().unwrap().data.to_vec(),
            other => panic!("unexpected schema {other}"),
        };
        assert_eq!(&s.data[..], &want[..], "schema {}", s.name);
    }
    assert!(ROS_JOINT_STATE_TEXT.contains(
        "\n================================================================================\nMSG: std_msgs/Header\n"
    ));

    let by_topic = messages_by_topic(&bytes);
    let region_changes = 1 + steps
        .windows(2)
        .filter(|w| w[0].region_code != w[1].region_code)
        .count();
    assert!(region_changes >= 3, "fixture should cross regions");
    let counts: BTreeMap<&str, usize> = by_topic
        .iter()
        .map(|(k, v)| (k.as_str(), v.len()))
        .collect();
    let want_counts: BTreeMap<&str, usize> = [
        ("/robot_description", 1),
        ("/env/robot_description", 1),
        ("/tf", N),
        ("/joint_states", N),
        ("/singularity", N),
        ("/singularity/scaled", N),
        ("/tracking_error", N),
        ("/contacts/force", N),
        ("/contacts/markers", N),
        ("/contacts/points", N),
        ("/health", N),
        ("/log", 2 + region_changes),
    ]
    .into_iter()
    .collect();
    assert_eq!(counts, want_counts);
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(
        stats.message_count as usize,
        want_counts.values().sum::<usize>()
    );
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(stats.message_end_time, ns((N - 1) as f64 * DT));

    // Times and sequences.
    for (topic, msgs) in &by_topic {
        for (i, m) in msgs.iter().enumerate() {
            assert_eq!(m.log_time, m.publish_time, "{topic}");
            assert_eq!(m.sequence as usize, i, "{topic}");
        }
    }

    // /robot_description, /env/robot_description
    let urdf = decode_string(&by_topic["/robot_description"][0].data);
    assert_eq!(urdf, ARM_URDF);
    assert_eq!(by_topic["/robot_description"][0].log_time, 0);
    assert_eq!(
        decode_string(&by_topic["/env/robot_description"][0].data),
        ENV_URDF
    );

    let hdr = header();
    for (k, s) in steps.iter().enumerate() {
        let t_ns = ns(s.t);
        let (sec, nanosec) = ((t_ns / 1_000_000_000) as i32, (t_ns % 1_000_000_000) as u32);

        // /tf
        let m = &by_topic["/tf"][k];
        assert_eq!(m.log_time, t_ns);
        let tf = FrameTransforms::decode(&m.data[..]).expect("FrameTransforms");
        assert_eq!(tf.transforms.len(), hdr.frames.len() + 1);
        let mut edges: Vec<(String, String, Isometry3<f64>)> = hdr
            .frames
            .iter()
            .zip(&s.tfs)
            .map(|(e, iso)| (e.parent.clone(), e.child.clone(), *iso))
            .collect();
        edges.push((
            "world".into(),
            "tool_desired".into(),
            s.tip_desired.unwrap(),
        ));
        for (got, (parent, child, iso)) in tf.transforms.iter().zip(&edges) {
            assert_eq!(&got.parent_frame_id, parent);
            assert_eq!(&got.child_frame_id, child);
            let ts = got.timestamp.unwrap();
            assert_eq!((ts.sec(), ts.nsec()), (sec as u32, nanosec));
            let tr = got.translation.unwrap();
            let v = iso.translation.vector;
            assert_eq!([tr.x, tr.y, tr.z], [v.x, v.y, v.z]);
            let r = got.rotation.unwrap();
            let q = iso.rotation.quaternion();
            assert_eq!([r.x, r.y, r.z, r.w], [q.i, q.j, q.k, q.w]);
        }

        // /joint_states
        let j = decode_joint_state(&by_topic["/joint_states"][k].data);
        assert_eq!((j.sec, j.nanosec), (sec, nanosec));
        assert_eq!(j.name, hdr.joint_names);
        assert_eq!(
            (j.position.clone(), j.velocity.clone(), j.effort.clone()),
            (s.q.clone(), s.qd.clone(), s.tau.clone())
        );

        // /singularity
        let sample = s.sample();
        let sg = sample.singularity;
        let j = decode_joint_state(&by_topic["/singularity"][k].data);
        assert_eq!(j.name, singularity_series_names(2));
        assert_eq!(
            j.name,
            [
                "sigma_1",
                "sigma_2",
                "sigma_min",
                "manipulability",
                "condition_number",
                "det_j",
                "region"
            ]
        );
        let want = [
            s.sv[0],
            s.sv[1],
            sg.sigma_min,
            sg.manipulability,
            series_nan(s.cond),
            s.det.unwrap(),
            f64::from(s.region_code),
        ];
        assert_eq!(j.position.len(), want.len());
        for (g, w) in j.position.iter().zip(want) {
            assert!(same(*g, w), "step {k}: {g} vs {w}");
        }
        assert!(j.velocity.is_empty() && j.effort.is_empty());

        let j = decode_joint_state(&by_topic["/singularity/scaled"][k].data);
        assert_eq!(j.name, ["sigma_1", "sigma_2", "sigma_min"]);
        assert_eq!(j.position, [s.sv_scaled[0], s.sv_scaled[1], s.sv_scaled[1]]);

        // /tracking_error
        let j = decode_joint_state(&by_topic["/tracking_error"][k].data);
        assert_eq!(j.name, TRACKING_SERIES);
        let (p, r) = (s.tracking.position, s.tracking.orientation);
        assert_eq!(
            j.position,
            [p.x, p.y, p.z, p.norm(), r.x, r.y, r.z, r.norm()]
        );

        // /contacts/force
        let j = decode_joint_state(&by_topic["/contacts/force"][k].data);
        assert_eq!(
            j.name,
            ["base_link", "link1", "link2", "tool", "total", "count"]
        );
        let mut per_link = [0.0; 4];
        for c in &s.contacts {
            per_link[c.link] += c.force;
        }
        let total: f64 = s.contacts.iter().map(|c| c.force).sum();
        let mut want = per_link.to_vec();
        want.extend([total, s.contacts.len() as f64]);
        assert_eq!(j.position, want);

        // /contacts/markers
        let su =
            SceneUpdate::decode(&by_topic["/contacts/markers"][k].data[..]).expect("SceneUpdate");
        assert_eq!(su.entities.len(), 1);
        let e = &su.entities[0];
        assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("contacts", "world"));
        assert_eq!(e.arrows.len(), s.contacts.len());
        for (a, c) in e.arrows.iter().zip(&s.contacts) {
            let pose = a.pose.unwrap();
            let pos = pose.position.unwrap();
            assert_eq!(
                [pos.x, pos.y, pos.z],
                [c.point_world.x, c.point_world.y, c.point_world.z]
            );
            // The arrow's +x axis is the contact normal.
            let o = pose.orientation.unwrap();
            let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                o.w, o.x, o.y, o.z,
            ));
            let x = q * nalgebra::Vector3::x();
            assert!((x - c.normal_world.normalize()).norm() < 1e-12);
            assert!(a.shaft_length > 0.0 && a.head_length > 0.0);
        }

        // /contacts/points: x y z force depth, float64, 40-byte stride.
        let pc = PointCloud::decode(&by_topic["/contacts/points"][k].data[..]).expect("PointCloud");
        assert_eq!(pc.frame_id, "world");
        assert_eq!(pc.point_stride, 40);
        let fields: Vec<(&str, u32, i32)> = pc
            .fields
            .iter()
            .map(|f| (f.name.as_str(), f.offset, f.r#type))
            .collect();
        let f64_t = foxglove::schemas::packed_element_field::NumericType::Float64 as i32;
        assert_eq!(
            fields,
            [
                ("x", 0, f64_t),
                ("y", 8, f64_t),
                ("z", 16, f64_t),
                ("force", 24, f64_t),
                ("depth", 32, f64_t)
            ]
        );
        let got: Vec<f64> = pc
            .data
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let want: Vec<f64> = s
            .contacts
            .iter()
            .flat_map(|c| {
                [
                    c.point_world.x,
                    c.point_world.y,
                    c.point_world.z,
                    c.force,
                    c.depth,
                ]
            })
            .collect();
        assert_eq!(got, want);

        // /health
        let j = decode_joint_state(&by_topic["/health"][k].data);
        assert_eq!(j.name, HEALTH_SERIES);
        assert_eq!(
            j.position,
            [
                s.health.non_finite as f64,
                s.health.saturations as f64,
                f64::from(s.health.saturated_joints)
            ]
        );
    }
    // The exactly-singular step carries a NaN condition number (it was +inf).
    assert!(steps.iter().any(|s| s.cond.is_infinite()));

    // /log: explicit lines and region transitions, in time order.
    let logs: Vec<(u64, Log)> = by_topic["/log"]
        .iter()
        .map(|m| (m.log_time, Log::decode(&m.data[..]).expect("Log")))
        .collect();
    assert_eq!(logs[0].1.message, "mode: tracking");
    assert_eq!(logs[0].1.level, foxglove::schemas::log::Level::Info as i32);
    assert!(logs.iter().any(|(_, l)| l.message == "mode: damped"
        && l.level == foxglove::schemas::log::Level::Warning as i32));
    let transitions: Vec<&str> = logs
        .iter()
        .map(|(_, l)| l.message.as_str())
        .filter(|m| m.starts_with("region "))
        .collect();
    assert_eq!(transitions.len(), region_changes);
    assert_eq!(transitions[0], "region regular (code 0)");
    assert!(transitions.contains(&"region near_singular (code 1) -> singular (code 2)"));
    for (t, l) in &logs {
        let ts = l.timestamp.unwrap();
        assert_eq!(ts.total_nanos(), *t);
        assert_eq!(l.name, "singular");
    }

    // Metadata record.
    assert_eq!(summary.metadata_indexes.len(), 1);
    let md = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(md.name, "singular");
    let get = |k: &str| {
        md.metadata
            .get(k)
            .map(String::as_str)
            .unwrap_or_else(|| panic!("metadata {k}"))
    };
    assert_eq!(get("schema_version"), SCHEMA_VERSION.to_string());
    assert_eq!(get("scenario"), hdr.scenario_text);
    assert_eq!(get("controller"), "dls");
    assert_eq!(get("controller_params"), r#"{"lambda_max":0.05}"#);
    assert_eq!(get("program_version"), "test-0.0.0");
    assert_eq!(get("joint_names"), r#"["j1","j2"]"#);
    assert_eq!(get("record_rate"), "every step");
    assert!(get("frames").starts_with(r#"[["world","base_link"],["base_link","link1"]"#));
    assert_eq!(get("recorder"), LIBRARY);

    // Attachments.
    let names: Vec<(String, String)> = summary
        .attachment_indexes
        .iter()
        .map(|i| (i.name.clone(), i.media_type.clone()))
        .collect();
    assert_eq!(
        names,
        [
            ("robot.urdf".to_owned(), "application/xml".to_owned()),
            ("env.urdf".to_owned(), "application/xml".to_owned())
        ]
    );
    let a = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
    assert_eq!((a.log_time, a.create_time), (0, 0));
    assert_eq!(&a.data[..], ARM_URDF.as_bytes());

    // The MCAP header: empty profile, constant library string, zstd chunks.
    let header_rec = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    match header_rec {
        mcap::records::Record::Header(h) => {
            assert_eq!(h.profile, "");
            assert_eq!(h.library, LIBRARY);
        }
        other => panic!("first record is not a header: {other:?}"),
    }
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
}

#[test]
fn chunks_close_on_simulation_time() {
    // 2 s at 1 kHz with a 0.5 s flush interval: at least 4 chunks although 1 MiB is not reached.
    let steps = run(2000, 0.001);
    let opts = McapOptions {
        flush_interval_s: Some(0.5),
        ..McapOptions::default()
    };
    let bytes = record_to_vec(&steps, opts);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(
        summary.chunk_indexes.len() >= 4,
        "{} chunks",
        summary.chunk_indexes.len()
    );
}

#[test]
fn rate_in_hz_keeps_first_sample_of_each_period() {
    let steps = run(N, DT); // 1 kHz for 0.2 s
    let opts = McapOptions {
        rate: RecordRate::Hz(100.0),
        ..McapOptions::default()
    };
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), opts).unwrap();
    drive(&mut rec, &steps).unwrap();
    let sum = rec.finish().unwrap();
    assert_eq!((sum.samples_offered, sum.samples_recorded), (N as u64, 20));
    let bytes = rec.into_inner().unwrap().into_inner();
    let by_topic = messages_by_topic(&bytes);
    let times: Vec<u64> = by_topic["/joint_states"]
        .iter()
        .map(|m| m.log_time)
        .collect();
    let want: Vec<u64> = (0..20).map(|i| i * 10_000_000).collect();
    assert_eq!(times, want);
    let md = mcap::read::metadata(
        &bytes,
        &mcap::Summary::read(&bytes)
            .unwrap()
            .unwrap()
            .metadata_indexes[0],
    )
    .unwrap();
    assert_eq!(md.metadata["record_rate"], "100 Hz of simulation time");
}

#[test]
fn every_nth_sample() {
    let steps = run(N, DT);
    let opts = McapOptions {
        rate: RecordRate::EveryNth(NonZeroU32::new(7).unwrap()),
        ..McapOptions::default()
    };
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), opts).unwrap();
    drive(&mut rec, &steps).unwrap();
    let sum = rec.finish().unwrap();
    assert_eq!(sum.samples_recorded, N.div_ceil(7) as u64);
    let bytes = rec.into_inner().unwrap().into_inner();
    let by_topic = messages_by_topic(&bytes);
    let first_times: Vec<u64> = by_topic["/tf"].iter().take(3).map(|m| m.log_time).collect();
    assert_eq!(first_times, [0, ns(7.0 * DT), ns(14.0 * DT)]);
}

#[test]
fn no_env_and_no_desired_frame() {
    let steps = run(10, DT);
    let mut h = header();
    h.env_urdf_text = None;
    h.desired_frame = None;
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default()).unwrap();
    rec.begin(&h).unwrap();
    for s in &steps {
        rec.record(&s.sample()).unwrap();
    }
    rec.finish().unwrap();
    let bytes = rec.into_inner().unwrap().into_inner();
    let by_topic = messages_by_topic(&bytes);
    assert!(!by_topic.contains_key("/env/robot_description"));
    let tf = FrameTransforms::decode(&by_topic["/tf"][0].data[..]).unwrap();
    assert_eq!(tf.transforms.len(), h.frames.len());
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.attachment_indexes.len(), 1);
}

#[test]
fn bad_samples_are_rejected_without_poisoning() {
    let steps = run(5, DT);
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default()).unwrap();

    // Before begin.
    assert!(matches!(
        rec.record(&steps[0].sample()),
        Err(RecordError::NotStarted { .. })
    ));
    assert!(matches!(
        rec.log(0.0, LogLevel::Info, "x"),
        Err(RecordError::NotStarted { .. })
    ));

    // Invalid header leaves the recorder open.
    let mut bad = header();
    bad.controller_params_json = "{not json".into();
    assert!(matches!(
        rec.begin(&bad),
        Err(RecordError::InvalidHeader { .. })
    ));
    rec.begin(&header()).unwrap();
    assert!(matches!(
        rec.begin(&header()),
        Err(RecordError::AlreadyStarted { .. })
    ));

    let mut s = steps[0].clone();
    s.q.pop();
    match rec.record(&s.sample()) {
        Err(RecordError::SampleShape {
            field,
            expected,
            actual,
        }) => {
            assert_eq!((field, expected, actual), ("q", 2, 1))
        }
        other => panic!("{other:?}"),
    }
    let mut s = steps[1].clone();
    s.tfs.push(Isometry3::identity());
    assert!(matches!(
        rec.record(&s.sample()),
        Err(RecordError::SampleShape {
            field: "frame_transforms",
            ..
        })
    ));
    let mut s = steps[2].clone();
    s.contacts = run(4, DT)[3].contacts.clone();
    s.contacts[0].link = 9;
    assert!(matches!(
        rec.record(&s.sample()),
        Err(RecordError::ContactLink { index: 9, count: 4 })
    ));
    let mut s = steps[3].clone();
    s.t = f64::NAN;
    assert!(matches!(
        rec.record(&s.sample()),
        Err(RecordError::InvalidTime { .. })
    ));
    assert!(matches!(
        rec.log(-1.0, LogLevel::Info, "x"),
        Err(RecordError::InvalidTime { .. })
    ));

    // Still usable.
    for s in &steps {
        rec.record(&s.sample()).unwrap();
    }
    let sum = rec.finish().unwrap();
    assert_eq!((sum.samples_offered, sum.samples_recorded), (5, 5));
    assert!(matches!(
        rec.finish(),
        Err(RecordError::AlreadyFinished { .. })
    ));
    assert!(matches!(
        rec.record(&steps[0].sample()),
        Err(RecordError::AlreadyFinished { .. })
    ));
    assert!(rec.into_inner().is_some());
}

#[test]
fn invalid_options_are_rejected() {
    for opts in [
        McapOptions {
            rate: RecordRate::Hz(0.0),
            ..McapOptions::default()
        },
        McapOptions {
            rate: RecordRate::Hz(f64::NAN),
            ..McapOptions::default()
        },
        McapOptions {
            chunk_size: 0,
            ..McapOptions::default()
        },
        McapOptions {
            flush_interval_s: Some(-1.0),
            ..McapOptions::default()
        },
    ] {
        assert!(matches!(
            McapRecorder::new(Cursor::new(Vec::new()), opts),
            Err(RecordError::InvalidOptions { .. })
        ));
    }
}

#[test]
fn recorder_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<McapRecorder<std::io::BufWriter<std::fs::File>>>();
    assert_send::<McapRecorder<Cursor<Vec<u8>>>>();
}

#[test]
fn unit_recorder_is_a_no_op() {
    let steps = run(5, DT);
    let mut rec = ();
    drive(&mut rec, &steps).unwrap();
    assert_eq!(
        rec.finish().unwrap(),
        singular_record::RecordSummary::default()
    );
    // And through a trait object.
    let mut boxed: Box<dyn Recorder> = Box::new(());
    drive(&mut boxed, &steps).unwrap();
}
