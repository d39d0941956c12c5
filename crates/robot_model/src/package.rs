//! Resolving the URIs of meshes and robot files: `package://name/rest`, `file://path`, and
//! plain paths.
//!
//! The search path for `package://name/rest`, in order:
//! 1. the referring file's directory and each of its parents `A`: `A/rest` when `A` is named
//!    `name`, else `A/name/rest`;
//! 2. each directory `D` of the explicit list ([`PackagePath::dirs`], the CLI's
//!    `--package-path`, a scenario's `robot.package_path`): `D/name/rest`, or `D/rest` when `D`
//!    is itself named `name`;
//! 3. the same for each entry of the `ROS_PACKAGE_PATH` environment variable (`:`-separated).
//!
//! The first existing file wins. `file://` URIs and plain paths are taken as they are when
//! absolute and relative to the referring file's directory otherwise.

use std::path::{Path, PathBuf};

use urdf_rs::Geometry;

use crate::{ModelError, UrdfSource};

/// The explicit part of the package search path (see the module doc for the whole order).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PackagePath {
    /// Directories searched after the referring file's directory and its parents.
    pub dirs: Vec<PathBuf>,
    /// Also search `ROS_PACKAGE_PATH` (default `true` through [`PackagePath::new`]).
    pub ros_package_path: bool,
}

impl PackagePath {
    /// An explicit list, followed by `ROS_PACKAGE_PATH`.
    pub fn new(dirs: Vec<PathBuf>) -> Self {
        PackagePath {
            dirs,
            ros_package_path: true,
        }
    }

    /// Parses a `:`-separated list (the CLI's `--package-path`), followed by `ROS_PACKAGE_PATH`.
    pub fn parse(list: &str) -> Self {
        Self::new(split_list(list))
    }

    /// Every directory of the explicit list and of `ROS_PACKAGE_PATH`, in search order.
    fn all_dirs(&self) -> Vec<PathBuf> {
        let mut out = self.dirs.clone();
        if self.ros_package_path {
            if let Ok(ros) = std::env::var("ROS_PACKAGE_PATH") {
                out.extend(split_list(&ros));
            }
        }
        out
    }
}

fn split_list(list: &str) -> Vec<PathBuf> {
    list.split(':')
        .filter(|s| !s.trim().is_empty())
        .map(|s| PathBuf::from(s.trim()))
        .collect()
}

/// `(uri, referring file, search path) => existing file`, or a one-line message saying what
/// was looked for and where.
pub fn resolve_uri(
    uri: &str,
    referring_file: Option<&Path>,
    path: &PackagePath,
) -> Result<PathBuf, String> {
    // a newline in an attribute value is legal XML but never a file name, and would break the
    // one-line message
    if uri.chars().any(char::is_control) {
        return Err(format!(
            "\"{}\" contains a control character",
            uri.escape_debug()
        ));
    }
    let base = referring_file
        .and_then(|f| f.parent())
        .map(|d| {
            if d.as_os_str().is_empty() {
                Path::new(".")
            } else {
                d
            }
        })
        .map(Path::to_path_buf);
    let relative = |p: &Path| match (&base, p.is_absolute()) {
        (Some(b), false) => b.join(p),
        _ => p.to_path_buf(),
    };
    if let Some(rest) = uri.strip_prefix("package://") {
        // `package:///name/path` (an extra slash, as some xacro output has) means
        // `package://name/path`, as Pinocchio's and urdfdom's path joining read it
        let rest = rest.trim_start_matches('/');
        let (name, rest) = rest.split_once('/').unwrap_or((rest, ""));
        if name.is_empty() || rest.is_empty() {
            return Err(format!("\"{uri}\" is not of the form package://name/path"));
        }
        let mut candidates = Vec::new();
        if let Some(b) = &base {
            let abs = b.canonicalize().unwrap_or_else(|_| b.clone());
            for a in abs.ancestors() {
                candidates.extend(in_dir(a, name, rest));
            }
        }
        let dirs = path.all_dirs();
        for d in &dirs {
            candidates.extend(in_dir(d, name, rest));
        }
        if let Some(found) = candidates.into_iter().find(|c| c.is_file()) {
            return Ok(found);
        }
        let listed: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(format!(
            "package \"{name}\" with \"{rest}\" not found in the referring file's directory, its parents, the package path [{}] or ROS_PACKAGE_PATH",
            listed.join(":")
        ));
    }
    let plain = uri.strip_prefix("file://").unwrap_or(uri);
    let p = relative(Path::new(plain));
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!("file {} does not exist", p.display()))
    }
}

/// `D/rest` when `D` is named `name`, then `D/name/rest`.
fn in_dir(dir: &Path, name: &str, rest: &str) -> Vec<PathBuf> {
    let mut out = Vec::with_capacity(2);
    if dir.file_name().and_then(|n| n.to_str()) == Some(name) {
        out.push(dir.join(rest));
    }
    out.push(dir.join(name).join(rest));
    out
}

impl UrdfSource {
    /// Resolves every `<collision>` mesh filename of the parsed robot to an existing file
    /// through the search path (the URDF's own directory first), in place. The URDF text is
    /// left as it is, so recordings keep the original URIs for viewers. Returns the number of
    /// meshes resolved; a missing mesh is an error naming the file, the link and the URI.
    pub fn resolve_collision_meshes(&mut self, path: &PackagePath) -> Result<usize, ModelError> {
        let referring = self.path.clone();
        let mut resolved = Vec::new();
        for (li, link) in self.robot.links.iter().enumerate() {
            for (ci, col) in link.collision.iter().enumerate() {
                if let Geometry::Mesh { filename, .. } = &col.geometry {
                    let found = resolve_uri(filename, referring.as_deref(), path).map_err(|m| {
                        let ctx = self.ctx();
                        ctx.invalid(
                            ctx.link_el(&link.name),
                            format!("<collision> mesh \"{}\": {m}", filename.escape_debug()),
                        )
                    })?;
                    resolved.push((li, ci, found));
                }
            }
        }
        let n = resolved.len();
        for (li, ci, found) in resolved {
            if let Geometry::Mesh { filename, .. } =
                &mut self.robot.links[li].collision[ci].geometry
            {
                *filename = found.display().to_string();
            }
        }
        Ok(n)
    }
}
