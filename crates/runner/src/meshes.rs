//! The robot's meshes for the recording: every `<visual>` (and, on request, `<collision>`)
//! mesh of the URDF, resolved through the scenario's package search path (the one the loader
//! used), read with the engine's mesh reader and placed in its link frame.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use singular_model::resolve_uri;
use singular_model::urdf_rs::{Geometry, Material, Pose};
use singular_record::{LinkMesh, MeshRole};

use crate::run::Prepared;
use crate::scenario::Scenario;
use crate::RunnerError;

/// Which meshes a recording embeds (`--mesh-embedding`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshEmbedding {
    /// No mesh: the viewers draw only the URDF primitives (and meshes they can resolve).
    None,
    /// The visual meshes (default): both viewers draw the arm on any machine.
    #[default]
    Visual,
    /// The visual and the collision meshes.
    All,
}

impl MeshEmbedding {
    /// Parses `none`, `visual` or `all`.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "none" => Some(Self::None),
            "visual" => Some(Self::Visual),
            "all" => Some(Self::All),
            _ => None,
        }
    }
}

/// The colour of a mesh whose URDF gives none: a light steel blue, apart from the warm tint of
/// the obstacles and from the viewers' neutral backgrounds.
const DEFAULT_COLOR: [f32; 4] = [0.55, 0.62, 0.78, 1.0];

/// `(scenario, prepared robot, choice) => meshes in their link frames`, or the error of the
/// first mesh that cannot be found or read, naming the URDF, the link and the file.
pub fn link_meshes(
    s: &Scenario,
    p: &Prepared,
    which: MeshEmbedding,
) -> Result<Vec<LinkMesh>, RunnerError> {
    let mut out = Vec::new();
    if which == MeshEmbedding::None {
        return Ok(out);
    }
    let robot = &p.urdf.robot;
    let search = s.package_path();
    let urdf_name = p
        .urdf
        .path
        .as_ref()
        .map(|f| f.display().to_string())
        .unwrap_or_else(|| "robot.urdf".to_owned());
    for link in &robot.links {
        let visuals = link.visual.iter().map(|v| {
            (
                MeshRole::Visual,
                &v.origin,
                &v.geometry,
                v.material.as_ref(),
            )
        });
        let collisions = link
            .collision
            .iter()
            .filter(|_| which == MeshEmbedding::All)
            .map(|c| (MeshRole::Collision, &c.origin, &c.geometry, None));
        for (role, origin, geometry, material) in visuals.chain(collisions) {
            let Geometry::Mesh { filename, scale } = geometry else {
                continue;
            };
            let element = match role {
                MeshRole::Visual => "<visual>",
                MeshRole::Collision => "<collision>",
            };
            let fail = |m: String| RunnerError::Scenario {
                file: s.source.display().to_string(),
                message: format!(
                    "robot.urdf: {urdf_name}: link \"{}\": {element} mesh \"{}\": {m}",
                    link.name,
                    filename.escape_debug()
                ),
            };
            let file = resolve_uri(filename, p.urdf.path.as_deref(), &search).map_err(fail)?;
            let scale = scale.as_ref().map_or([1.0; 3], |v| v.0);
            let (points, triangles) = singular_sim::mesh_triangles(&file, scale).map_err(fail)?;
            let link_from_mesh = pose(origin);
            let vertices = points
                .iter()
                .map(|v| {
                    let w = link_from_mesh * Point3::new(v[0], v[1], v[2]);
                    [w.x as f32, w.y as f32, w.z as f32]
                })
                .collect();
            out.push(LinkMesh {
                link: link.name.clone(),
                role,
                source: filename.clone(),
                vertices,
                triangles,
                color: color(material, &robot.materials),
            });
        }
    }
    Ok(out)
}

fn pose(p: &Pose) -> Isometry3<f64> {
    let (t, r) = (p.xyz.0, p.rpy.0);
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
    )
}

/// The element's material colour, else that of the robot-level material of the same name.
fn color(material: Option<&Material>, named: &[Material]) -> [f32; 4] {
    let Some(m) = material else {
        return DEFAULT_COLOR;
    };
    let rgba = m.color.as_ref().or_else(|| {
        named
            .iter()
            .find(|n| n.name == m.name)
            .and_then(|n| n.color.as_ref())
    });
    match rgba {
        Some(c) if c.rgba.0.iter().all(|x| x.is_finite()) => {
            c.rgba.0.map(|x| x.clamp(0.0, 1.0) as f32)
        }
        _ => DEFAULT_COLOR,
    }
}

#[cfg(test)]
mod tests {
    //! Pins the mesh lookup of a run: a URDF visual mesh is found through the URDF's directory,
    //! read, and placed by its `<origin>` and `scale`; `none` embeds nothing; a missing mesh
    //! stops the run before its recording is created, naming the link and the file.
    use std::path::{Path, PathBuf};

    use super::*;
    use crate::{prepare, run_one, RunOptions};

    const STL_TRIANGLES: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
    ];

    /// The NTU arm with link1's visual cylinder replaced by `meshes/link1.stl` at
    /// `xyz = 0 0 -0.01`, `scale = 2 2 2`, and a short ideal-engine scenario around it.
    fn arm_with_a_mesh(name: &str) -> (PathBuf, Scenario) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let dir =
            std::env::temp_dir().join(format!("singular-meshes-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("meshes")).unwrap();
        let urdf = std::fs::read_to_string(root.join("robots/ntu_arm/ntu_arm_ideal.urdf")).unwrap();
        let cylinder = "<origin xyz=\"0 0 -0.01\" rpy=\"0 0 0\"/>\n      <geometry><cylinder radius=\"0.035\" length=\"0.05\"/></geometry>";
        assert!(urdf.contains(cylinder), "link1's visual changed");
        let urdf = urdf.replacen(
            cylinder,
            "<origin xyz=\"0 0 -0.01\" rpy=\"0 0 0\"/>\n      <geometry><mesh filename=\"meshes/link1.stl\" scale=\"2 2 2\"/></geometry>",
            1,
        );
        std::fs::write(dir.join("arm.urdf"), urdf).unwrap();
        let mut stl = vec![0u8; 80];
        stl.extend_from_slice(&(STL_TRIANGLES.len() as u32).to_le_bytes());
        for t in STL_TRIANGLES {
            stl.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    stl.extend_from_slice(&c.to_le_bytes());
                }
            }
            stl.extend_from_slice(&[0u8; 2]);
        }
        std::fs::write(dir.join("meshes/link1.stl"), stl).unwrap();
        let scenario = std::fs::read_to_string(root.join("scenarios/type2_boundary.toml"))
            .unwrap()
            .replace("../robots/ntu_arm/ntu_arm_ideal.urdf", "arm.urdf")
            .replace("duration = 1.8", "duration = 0.01");
        let path = dir.join("scenario.toml");
        std::fs::write(&path, &scenario).unwrap();
        let s = Scenario::from_str(&scenario, &path).unwrap();
        (dir, s)
    }

    #[test]
    fn a_visual_mesh_is_found_read_and_placed_in_its_link_frame() {
        let (dir, s) = arm_with_a_mesh("placed");
        let p = prepare(&s).unwrap();
        let meshes = link_meshes(&s, &p, MeshEmbedding::Visual).unwrap();
        assert_eq!(meshes.len(), 1, "only link1's visual is a mesh");
        let m = &meshes[0];
        assert_eq!((m.link.as_str(), m.role), ("link1", MeshRole::Visual));
        assert_eq!(m.source, "meshes/link1.stl");
        assert_eq!(m.triangles.len(), 2);
        for (t, want) in m.triangles.iter().zip(STL_TRIANGLES) {
            for (i, w) in t.iter().zip(want) {
                let v = m.vertices[*i as usize];
                let expected = [2.0 * w[0], 2.0 * w[1], 2.0 * w[2] - 0.01];
                assert!(
                    v.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-6),
                    "{v:?} vs {expected:?}"
                );
            }
        }
        assert_eq!(
            m.color,
            [0.25, 0.25, 0.27, 1.0],
            "the URDF material's colour"
        );
        assert!(link_meshes(&s, &p, MeshEmbedding::None).unwrap().is_empty());
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_missing_mesh_stops_the_run_before_the_recording_naming_link_and_file() {
        let (dir, mut s) = arm_with_a_mesh("missing");
        std::fs::remove_file(dir.join("meshes/link1.stl")).unwrap();
        let out = dir.join("run.mcap");
        let opts = RunOptions {
            out: Some(out.clone()),
            ..Default::default()
        };
        let err = run_one(&s, "osc_type2", &opts)
            .err()
            .expect("a missing mesh")
            .to_string();
        assert!(
            err.contains("link \"link1\"")
                && err.contains("meshes/link1.stl")
                && !err.contains('\n'),
            "{err}"
        );
        assert!(
            !out.exists() && !singular_record::partial_path(&out).exists(),
            "no recording file"
        );
        // without embedding the mesh is not needed
        s.mesh_embedding = MeshEmbedding::None;
        run_one(&s, "osc_type2", &opts).expect("runs without the mesh");
        assert!(out.exists());
        let _ = std::fs::remove_dir_all(dir);
    }
}
