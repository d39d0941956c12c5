//! URDF → [`RobotModel`]: parse once, validate everything, resolve names to ids.
//!
//! Each element's check sits beside the code that reads it, so an error names the file, the
//! element and the field from one place; the compile stages are in `compile.rs`.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::compile::compile;
use crate::error::{Element, ModelError, Position};
use crate::model::RobotModel;
use crate::xml_scan::{self, XmlScan};

/// Largest URDF accepted, in bytes (32 MiB). Hand-written and xacro-generated arm URDFs are
/// tens of kB; meshes live in their own files. A larger file is refused before it is read.
pub const MAX_URDF_BYTES: u64 = 32 << 20;

/// Largest magnitude accepted for a length (m, an `<origin>` coordinate), a mass (kg) or an
/// inertia entry (kg·m²): far beyond any arm, and small enough that the sums and products over
/// [`MAX_LINKS`](crate::MAX_LINKS) links (reach, merged inertias, kinematics) stay finite.
pub const MAX_MAGNITUDE: f64 = 1e6;

/// Options for [`RobotModel::from_urdf_str`] and friends.
#[derive(Debug, Clone, Default)]
pub struct ModelOptions {
    /// The tip link; `None` selects the end of the single chain (an error if the tree branches).
    pub tip: Option<String>,
    /// Lock values (rad or m) of movable joints off the chain, by joint name; every other
    /// off-chain joint is locked at 0. Bodies off the chain are welded to the chain body they
    /// hang from in this configuration and their inertia is merged into it.
    pub lock: Vec<(String, f64)>,
}

/// A parsed URDF together with its text, ready to be compiled (and reused by the simulator
/// and the recorder, so the file is parsed once).
#[derive(Debug, Clone)]
pub struct UrdfSource {
    /// File name used in messages.
    pub source_name: String,
    /// The raw text.
    pub text: String,
    /// urdf-rs's parse.
    pub robot: urdf_rs::Robot,
    /// The file it was read from (`None` for text), the base of relative mesh URIs.
    pub path: Option<PathBuf>,
    scan: XmlScan,
}

impl UrdfSource {
    /// Reads and parses a URDF file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let source_name = path.display().to_string();
        let io = |e: std::io::Error| ModelError::Io {
            source_name: source_name.clone(),
            message: e.to_string(),
        };
        let file = std::fs::File::open(path).map_err(io)?;
        if let Ok(meta) = file.metadata() {
            check_size(meta.len(), &source_name)?;
        }
        // bounded read: a device or a growing file cannot make us read more than the limit
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut std::io::Read::take(file, MAX_URDF_BYTES + 1),
            &mut text,
        )
        .map_err(io)?;
        let mut src = Self::from_str(&text, &source_name)?;
        src.path = Some(path.to_path_buf());
        Ok(src)
    }

    /// Parses URDF text; `source_name` is used in error messages.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, source_name: &str) -> Result<Self, ModelError> {
        check_size(text.len() as u64, source_name)?;
        let scan = xml_scan::scan(text).map_err(|(message, pos)| ModelError::Malformed {
            source_name: source_name.to_string(),
            position: Some(pos),
            message: one_line(&message),
        })?;
        let parse_text = blank_empty_textures(text);
        let robot = urdf_rs::read_from_string(&parse_text).map_err(|e| ModelError::Malformed {
            source_name: source_name.to_string(),
            position: None,
            message: one_line(&e.to_string()),
        })?;
        Ok(UrdfSource {
            source_name: source_name.to_string(),
            text: text.to_string(),
            robot,
            path: None,
            scan,
        })
    }

    pub(crate) fn ctx(&self) -> Ctx<'_> {
        Ctx {
            source: &self.source_name,
            scan: Some(&self.scan),
        }
    }

    /// Compiles the model.
    pub fn compile(&self, options: &ModelOptions) -> Result<RobotModel, ModelError> {
        compile(&self.robot, &self.source_name, Some(&self.scan), options)
    }
}

impl RobotModel {
    /// Reads, parses and compiles a URDF file.
    pub fn from_file(path: impl AsRef<Path>, options: &ModelOptions) -> Result<Self, ModelError> {
        UrdfSource::from_file(path)?.compile(options)
    }

    /// Parses and compiles URDF text.
    pub fn from_urdf_str(
        text: &str,
        source_name: &str,
        options: &ModelOptions,
    ) -> Result<Self, ModelError> {
        UrdfSource::from_str(text, source_name)?.compile(options)
    }

    /// Compiles an already parsed `urdf_rs::Robot`. Without the text, a link whose inertial is
    /// all zeros is taken to have no `<inertial>` element.
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        source_name: &str,
        options: &ModelOptions,
    ) -> Result<Self, ModelError> {
        compile(robot, source_name, None, options)
    }
}

/// `text` with every `<texture>` element that has no `filename` blanked out (spaces, newlines
/// kept, so positions in error messages stay right). CAD exporters write `<texture />` inside
/// materials; urdfdom (and so Pinocchio) ignores it, urdf-rs rejects it, and nothing here uses
/// textures.
fn blank_empty_textures(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("<texture") {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut bytes = text.as_bytes().to_vec();
    let mut from = 0;
    while let Some(off) = text[from..].find("<texture") {
        let start = from + off;
        let after = start + "<texture".len();
        from = after;
        if !matches!(
            text.as_bytes().get(after),
            Some(b' ' | b'\t' | b'\r' | b'\n' | b'/' | b'>')
        ) {
            continue;
        }
        let Some(close) = text[after..].find('>') else {
            break;
        };
        let tag_end = after + close + 1;
        if text[start..tag_end].contains("filename") {
            continue;
        }
        let end = if text[..tag_end].ends_with("/>") {
            tag_end
        } else {
            match text[tag_end..].find("</texture>") {
                Some(e) if !text[tag_end..tag_end + e].contains('<') => {
                    tag_end + e + "</texture>".len()
                }
                _ => continue,
            }
        };
        for b in &mut bytes[start..end] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
        from = end;
    }
    // every byte of a blanked range (a whole multi-byte character included) became a space, so
    // this is still UTF-8
    std::borrow::Cow::Owned(String::from_utf8(bytes).unwrap_or_else(|_| text.to_string()))
}

fn check_size(bytes: u64, source_name: &str) -> Result<(), ModelError> {
    if bytes > MAX_URDF_BYTES {
        return Err(ModelError::Limit {
            source_name: source_name.to_string(),
            message: format!(
                "the file is {bytes} bytes, above the limit of {MAX_URDF_BYTES} bytes (32 MiB)"
            ),
        });
    }
    Ok(())
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

pub(crate) struct Ctx<'a> {
    pub(crate) source: &'a str,
    pub(crate) scan: Option<&'a XmlScan>,
}

impl Ctx<'_> {
    pub(crate) fn link_el(&self, name: &str) -> Element {
        Element {
            tag: "link",
            name: name.to_string(),
            position: self.pos(true, name),
        }
    }
    pub(crate) fn joint_el(&self, name: &str) -> Element {
        Element {
            tag: "joint",
            name: name.to_string(),
            position: self.pos(false, name),
        }
    }
    fn pos(&self, link: bool, name: &str) -> Option<Position> {
        let s = self.scan?;
        if link {
            s.links.get(name).copied()
        } else {
            s.joints.get(name).copied()
        }
    }
    pub(crate) fn invalid(&self, element: Element, message: impl Into<String>) -> ModelError {
        ModelError::Invalid {
            source_name: self.source.to_string(),
            element,
            message: message.into(),
        }
    }
}

pub(crate) fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The message for an `<origin>` with a non-finite or out-of-range number.
pub(crate) const ORIGIN_MESSAGE: &str =
    "non-finite number in <origin>, or a coordinate beyond ±1e6 m";

/// Finite and within ±[`MAX_MAGNITUDE`].
pub(crate) fn bounded3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.abs() <= MAX_MAGNITUDE)
}

pub(crate) fn pose_to_iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}
