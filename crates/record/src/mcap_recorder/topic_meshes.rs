//! `/robot_meshes/visual` and `/robot_meshes/collision`: the robot's meshes embedded once, at
//! t = 0, as `foxglove.SceneUpdate` entities (one per link and role, frame-locked to the link's
//! tf frame) whose models carry binary STL data.

use foxglove::schemas::{
    Color, KeyValuePair, ModelPrimitive, Pose, Quaternion, SceneEntity, SceneUpdate,
    Vector3 as FgVector3,
};

use super::pb::timestamp;
use crate::schemas::MESH_MEDIA_TYPE;
use crate::{LinkMesh, MeshRole, RecordError, RecordingHeader};

/// The entities of one role, one per link in the order the links first appear in `meshes`.
pub(super) fn scene_update(
    header: &RecordingHeader,
    role: MeshRole,
    topic: &'static str,
) -> Result<SceneUpdate, RecordError> {
    let prefix = match role {
        MeshRole::Visual => "visual",
        MeshRole::Collision => "collision",
    };
    let mut entities: Vec<SceneEntity> = Vec::new();
    for m in header.meshes.iter().filter(|m| m.role == role) {
        let id = format!("{prefix}/{}", m.link);
        let k = match entities.iter().position(|e| e.id == id) {
            Some(k) => k,
            None => {
                entities.push(SceneEntity {
                    timestamp: Some(timestamp(0)),
                    frame_id: m.link.clone(),
                    id,
                    frame_locked: true,
                    metadata: vec![
                        KeyValuePair {
                            key: "link".to_owned(),
                            value: m.link.clone(),
                        },
                        KeyValuePair {
                            key: "role".to_owned(),
                            value: prefix.to_owned(),
                        },
                    ],
                    ..Default::default()
                });
                entities.len() - 1
            }
        };
        let model = model(m, topic)?;
        if let Some(e) = entities.get_mut(k) {
            // `source<k>`: where model k came from
            e.metadata.push(KeyValuePair {
                key: format!("source{}", e.models.len()),
                value: m.source.clone(),
            });
            e.models.push(model);
        }
    }
    Ok(SceneUpdate {
        deletions: Vec::new(),
        entities,
    })
}

/// One mesh as a model at the link origin, its colour overriding the (absent) STL material.
fn model(m: &LinkMesh, topic: &'static str) -> Result<ModelPrimitive, RecordError> {
    let [r, g, b, a] = m.color.map(f64::from);
    Ok(ModelPrimitive {
        pose: Some(Pose {
            position: Some(FgVector3::default()),
            orientation: Some(Quaternion {
                w: 1.0,
                ..Default::default()
            }),
        }),
        scale: Some(FgVector3 {
            x: 1.0,
            y: 1.0,
            z: 1.0,
        }),
        color: Some(Color { r, g, b, a }),
        override_color: true,
        url: String::new(),
        media_type: MESH_MEDIA_TYPE.to_owned(),
        data: binary_stl(m, topic)?.into(),
    })
}

/// The mesh as binary STL, with each triangle's unit normal (zero for a degenerate one).
fn binary_stl(m: &LinkMesh, topic: &'static str) -> Result<Vec<u8>, RecordError> {
    let bad = |message: String| RecordError::Encode { topic, message };
    let mut triangles = Vec::with_capacity(m.triangles.len());
    for t in &m.triangles {
        let mut v = [[0f32; 3]; 3];
        for (k, &i) in t.iter().enumerate() {
            v[k] = *m.vertices.get(i as usize).ok_or_else(|| {
                bad(format!(
                    "mesh {} of link {}: a triangle indexes vertex {i} of {}",
                    m.source,
                    m.link,
                    m.vertices.len()
                ))
            })?;
        }
        let e1 = [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]];
        let e2 = [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = if len > 0.0 {
            n.map(|c| c / len)
        } else {
            [0.0; 3]
        };
        triangles.push(stl_io::Triangle {
            normal: stl_io::Normal::new(n),
            vertices: v.map(stl_io::Vertex::new),
        });
    }
    let mut out = Vec::with_capacity(84 + 50 * triangles.len());
    stl_io::write_stl(&mut out, triangles.iter())
        .map_err(|e| bad(format!("mesh {} of link {}: {e}", m.source, m.link)))?;
    Ok(out)
}
