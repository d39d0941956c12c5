//! Pins the embedded meshes: a header with meshes adds `/robot_meshes/visual` (and
//! `/robot_meshes/collision`) after every other channel, leaving the others' ids as they are,
//! with one `foxglove.SceneUpdate` at t = 0 holding one frame-locked entity per link whose
//! models are binary STL with exactly the header's triangles; a header without meshes adds no
//! topic.

mod common;

use std::io::Cursor;

use foxglove::schemas::SceneUpdate;
use foxglove::Decode;
use singular_record::schemas::*;
use singular_record::{LinkMesh, McapOptions, McapRecorder, MeshRole, Recorder, RecordingHeader};

fn tetrahedron(link: &str, role: MeshRole, shift: f32) -> LinkMesh {
    LinkMesh {
        link: link.to_owned(),
        role,
        source: format!("package://arm/meshes/{link}.stl"),
        vertices: vec![
            [shift, 0.0, 0.0],
            [shift + 0.1, 0.0, 0.0],
            [shift, 0.1, 0.0],
            [shift, 0.0, 0.1],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        color: [0.2, 0.4, 0.6, 1.0],
    }
}

fn record(header: &RecordingHeader) -> Vec<u8> {
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default()).unwrap();
    rec.begin(header).unwrap();
    rec.finish().unwrap();
    rec.into_inner().unwrap().into_inner()
}

fn channel_ids(bytes: &[u8]) -> Vec<(u16, String)> {
    let summary = mcap::Summary::read(bytes).unwrap().expect("summary");
    let mut ids: Vec<(u16, String)> = summary
        .channels
        .values()
        .map(|c| (c.id, c.topic.clone()))
        .collect();
    ids.sort();
    ids
}

#[test]
fn meshes_go_on_new_channels_after_the_others_as_stl_models_per_link() {
    let plain = common::header();
    let with = RecordingHeader {
        meshes: vec![
            tetrahedron("link1", MeshRole::Visual, 0.0),
            tetrahedron("link1", MeshRole::Visual, 0.5),
            tetrahedron("link2", MeshRole::Visual, 0.0),
            tetrahedron("link2", MeshRole::Collision, 0.0),
        ],
        ..common::header()
    };
    let before = channel_ids(&record(&plain));
    let bytes = record(&with);
    let after = channel_ids(&bytes);
    assert!(before.iter().all(|(_, t)| !t.starts_with("/robot_meshes")));
    assert_eq!(
        &after[..before.len()],
        &before[..],
        "existing channels keep their ids"
    );
    let added: Vec<&str> = after[before.len()..]
        .iter()
        .map(|(_, t)| t.as_str())
        .collect();
    assert_eq!(
        added,
        [TOPIC_ROBOT_MESHES_VISUAL, TOPIC_ROBOT_MESHES_COLLISION]
    );

    let mut seen = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let role = match m.channel.topic.as_str() {
            TOPIC_ROBOT_MESHES_VISUAL => MeshRole::Visual,
            TOPIC_ROBOT_MESHES_COLLISION => MeshRole::Collision,
            _ => continue,
        };
        seen += 1;
        assert_eq!(m.log_time, 0);
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.name, "foxglove.SceneUpdate");
        let update = SceneUpdate::decode(&m.data[..]).expect("SceneUpdate");
        let expected: Vec<&LinkMesh> = with.meshes.iter().filter(|x| x.role == role).collect();
        let mut k = 0;
        for e in &update.entities {
            assert!(e.frame_locked, "{}: frame-locked to its link", e.id);
            assert!(e.id.ends_with(&format!("/{}", e.frame_id)));
            for model in &e.models {
                let want = expected[k];
                k += 1;
                assert_eq!(e.frame_id, want.link);
                assert_eq!(model.media_type, MESH_MEDIA_TYPE);
                assert!(model.url.is_empty() && model.override_color);
                let mesh = stl_io::read_stl(&mut Cursor::new(model.data.to_vec())).expect("STL");
                assert_eq!(mesh.faces.len(), want.triangles.len());
                for (face, tri) in mesh.faces.iter().zip(&want.triangles) {
                    for (vi, ti) in face.vertices.iter().zip(tri) {
                        assert_eq!(mesh.vertices[*vi].0, want.vertices[*ti as usize]);
                    }
                    let n = face.normal.0;
                    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                    assert!((len - 1.0).abs() < 1e-5, "unit normal {n:?}");
                }
            }
        }
        assert_eq!(k, expected.len(), "every mesh of {role:?} is a model");
    }
    assert_eq!(seen, 2, "one SceneUpdate per mesh topic");
}

#[test]
fn a_bad_triangle_is_an_error_naming_the_mesh_and_the_link() {
    let mut bad = tetrahedron("link1", MeshRole::Visual, 0.0);
    bad.triangles.push([0, 1, 9]);
    let header = RecordingHeader {
        meshes: vec![bad],
        ..common::header()
    };
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default()).unwrap();
    let err = rec.begin(&header).expect_err("bad index").to_string();
    assert!(err.contains("link1") && err.contains("link1.stl"), "{err}");
}
