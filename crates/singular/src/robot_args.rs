//! The robot flags shared by the subcommands: `--lock` for joints off the chain and
//! `--package-path` for `package://` URIs.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use singular_model::{resolve_uri, ModelOptions, PackagePath, RobotModel, UrdfSource};
use singular_runner::Scenario;

/// `--lock` and `--package-path`.
#[derive(Args, Debug, Clone, Default)]
pub struct RobotFlags {
    /// Lock values of joints off the chain (grippers, other arms), `joint=value,...` in rad or
    /// m; every other off-chain joint is locked at 0.
    #[arg(long, allow_hyphen_values = true)]
    pub lock: Option<String>,
    /// Directories searched for `package://name/...` URIs, `:`-separated, after the URDF's
    /// directory and its parents and before `ROS_PACKAGE_PATH`.
    #[arg(long)]
    pub package_path: Option<String>,
}

impl RobotFlags {
    /// The parsed `--lock` list.
    pub fn lock_values(&self) -> Result<Vec<(String, f64)>> {
        let Some(text) = &self.lock else {
            return Ok(Vec::new());
        };
        let mut out = Vec::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let Some((name, value)) = part.split_once('=') else {
                bail!("--lock: \"{part}\" is not of the form joint=value");
            };
            let v: f64 = value
                .trim()
                .parse()
                .with_context(|| format!("--lock: value of \"{}\" is not a number", name.trim()))?;
            if !v.is_finite() {
                bail!("--lock: value of \"{}\" is not finite ({v})", name.trim());
            }
            out.push((name.trim().to_string(), v));
        }
        Ok(out)
    }

    /// The `--package-path` directories, made absolute against the working directory.
    fn dirs(&self) -> Vec<PathBuf> {
        let cwd = std::env::current_dir().unwrap_or_default();
        self.package_path
            .as_deref()
            .map(PackagePath::parse)
            .map(|p| p.dirs.into_iter().map(|d| cwd.join(d)).collect())
            .unwrap_or_default()
    }

    /// Loads the robot file `robot` (a path or a `package://` URI) with `tip` and the flags.
    pub fn load(&self, robot: &Path, tip: Option<String>) -> Result<RobotModel> {
        Ok(self.load_source(robot, tip)?.1)
    }

    /// [`RobotFlags::load`], also returning the parsed URDF.
    pub fn load_source(
        &self,
        robot: &Path,
        tip: Option<String>,
    ) -> Result<(UrdfSource, RobotModel)> {
        let uri = robot.to_string_lossy();
        let path = if uri.starts_with("package://") {
            resolve_uri(&uri, None, &PackagePath::new(self.dirs()))
                .map_err(|m| anyhow::anyhow!("--robot: {m}"))?
        } else {
            robot.to_path_buf()
        };
        let options = ModelOptions {
            tip,
            lock: self.lock_values()?,
        };
        let src = UrdfSource::from_file(path)?;
        let model = src.compile(&options)?;
        Ok((src, model))
    }

    /// Resolves every collision mesh of `src` through the search path and reads it into a
    /// collision shape, so that a missing or unreadable mesh is reported now.
    pub fn check_meshes(&self, src: &mut UrdfSource) -> Result<usize> {
        let n = src.resolve_collision_meshes(&PackagePath::new(self.dirs()))?;
        for link in &src.robot.links {
            for col in &link.collision {
                if let singular_model::urdf_rs::Geometry::Mesh { filename, scale } = &col.geometry {
                    let scale = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
                    singular_sim::mesh_shape(
                        Path::new(filename),
                        scale,
                        singular_sim::MeshCollision::ConvexHull,
                    )
                    .map_err(|m| {
                        anyhow::anyhow!(
                            "{}: link \"{}\": collision mesh: {m}",
                            src.source_name,
                            link.name
                        )
                    })?;
                }
            }
        }
        Ok(n)
    }

    /// Adds the flags to a scenario: `--lock` values override its `robot.lock`, and the
    /// `--package-path` directories come after its `robot.package_path`.
    pub fn apply(&self, scenario: &mut Scenario) -> Result<()> {
        for (k, v) in self.lock_values()? {
            scenario.robot.lock.insert(k, v);
        }
        scenario.robot.package_path.extend(self.dirs());
        Ok(())
    }
}
