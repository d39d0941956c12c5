//! URDF → [`RobotModel`]: parse once, validate everything, resolve names to ids.
//!
//! Kept in one file (about 580 lines): each element's check sits beside the code that reads
//! it, so an error names the file, the element and the field from one place.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use urdf_rs::JointType;

use crate::error::{Element, ModelError, Position};
use crate::inertial::{
    inertial_all_zero, physical_violation, validate_inertial, Unphysical, TRIANGLE_EXCESS_ACCEPTED,
};
use crate::limits::limits_of;
use crate::model::{Body, Joint, JointId, JointKind, Link, LinkId, RobotModel};
use crate::off_chain::{weld_off_chain, ChainLink};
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
    source: &'a str,
    scan: Option<&'a XmlScan>,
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

fn compile(
    robot: &urdf_rs::Robot,
    source: &str,
    scan: Option<&XmlScan>,
    options: &ModelOptions,
) -> Result<RobotModel, ModelError> {
    let ctx = Ctx { source, scan };
    let robot_el = || Element {
        tag: "robot",
        name: robot.name.clone(),
        position: None,
    };

    if robot.links.len() > xml_scan::MAX_LINKS || robot.joints.len() > xml_scan::MAX_LINKS {
        return Err(ctx.invalid(
            robot_el(),
            format!(
                "{} links and {} joints: more than the limit of {}",
                robot.links.len(),
                robot.joints.len(),
                xml_scan::MAX_LINKS
            ),
        ));
    }
    // names → indices, duplicates rejected
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(ctx.invalid(ctx.link_el(&l.name), "duplicate link name"));
        }
    }
    if robot.links.is_empty() {
        return Err(ctx.invalid(robot_el(), "the robot has no links"));
    }
    let mut joint_names = HashSet::new();
    let mut parent_joint_of: HashMap<&str, usize> = HashMap::new();
    let mut has_children: HashSet<&str> = HashSet::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(ctx.invalid(ctx.joint_el(&joint.name), "duplicate joint name"));
        }
        for (role, l) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !link_index.contains_key(l.as_str()) {
                return Err(ctx.invalid(
                    ctx.joint_el(&joint.name),
                    format!("{role} link \"{l}\" does not exist"),
                ));
            }
        }
        if joint.parent.link == joint.child.link {
            return Err(ctx.invalid(
                ctx.joint_el(&joint.name),
                "parent and child are the same link (a cycle)",
            ));
        }
        if let Some(prev) = parent_joint_of.insert(joint.child.link.as_str(), j) {
            return Err(ctx.invalid(
                ctx.link_el(&joint.child.link),
                format!(
                    "link has two parent joints (\"{}\" and \"{}\"): closed loops are not supported",
                    robot.joints[prev].name, joint.name
                ),
            ));
        }
        has_children.insert(joint.parent.link.as_str());
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_joint_of.contains_key(n))
        .collect();
    if roots.is_empty() {
        return Err(ctx.invalid(robot_el(), "no root link: the joints form a cycle"));
    }

    // tip selection
    let tip_name: &str = match &options.tip {
        Some(t) => {
            if !link_index.contains_key(t.as_str()) {
                return Err(ModelError::UnknownTip {
                    source_name: source.to_string(),
                    tip: t.clone(),
                    known: robot.links.iter().map(|l| l.name.clone()).collect(),
                });
            }
            t.as_str()
        }
        None => {
            if roots.len() > 1 {
                return Err(ctx.invalid(
                    robot_el(),
                    format!(
                        "the links do not form one tree: several roots ({})",
                        roots.join(", ")
                    ),
                ));
            }
            let leaves: Vec<&str> = robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|n| !has_children.contains(n))
                .collect();
            match leaves.as_slice() {
                [one] => one,
                [] => return Err(ctx.invalid(robot_el(), "no leaf link: the joints form a cycle")),
                many => {
                    return Err(ModelError::AmbiguousTip {
                        source_name: source.to_string(),
                        candidates: many.iter().map(|s| s.to_string()).collect(),
                    })
                }
            }
        }
    };

    // walk tip → root
    let mut chain_joints: Vec<usize> = Vec::new();
    let mut visited: HashSet<&str> = HashSet::new();
    let mut cur = tip_name;
    visited.insert(cur);
    while let Some(&j) = parent_joint_of.get(cur) {
        chain_joints.push(j);
        cur = robot.joints[j].parent.link.as_str();
        if !visited.insert(cur) {
            return Err(ctx.invalid(ctx.link_el(cur), "the joints above this link form a cycle"));
        }
    }
    chain_joints.reverse();
    let root_name = cur;

    // links: root then each joint's child
    let mut links: Vec<Link> = Vec::with_capacity(chain_joints.len() + 1);
    let mut joints: Vec<Joint> = Vec::new();
    let mut bodies: Vec<Body> = Vec::new();
    links.push(Link {
        name: root_name.to_string(),
        body: None,
        body_from_link: Isometry3::identity(),
    });

    for &j in &chain_joints {
        let uj = &robot.joints[j];
        let el = || ctx.joint_el(&uj.name);
        if !bounded3(&uj.origin.xyz.0) || !finite3(&uj.origin.rpy.0) {
            return Err(ctx.invalid(el(), ORIGIN_MESSAGE));
        }
        if uj.mimic.is_some() {
            return Err(ctx.invalid(el(), "mimic joints are not supported on the chain"));
        }
        let prev = links
            .last()
            .map(|l| (l.body, l.body_from_link))
            .unwrap_or((None, Isometry3::identity()));
        let parent_from_joint = prev.1 * pose_to_iso(&uj.origin);
        let child_name = uj.child.link.clone();
        let kind = match uj.joint_type {
            JointType::Fixed => None,
            JointType::Revolute => Some(JointKind::Revolute),
            JointType::Continuous => Some(JointKind::Continuous),
            JointType::Prismatic => Some(JointKind::Prismatic),
            JointType::Floating | JointType::Planar | JointType::Spherical => {
                let t = format!("{:?}", uj.joint_type).to_lowercase();
                return Err(ctx.invalid(el(), format!("unsupported joint type \"{t}\" on the chain (only revolute, continuous, prismatic and fixed)")));
            }
        };
        match kind {
            None => links.push(Link {
                name: child_name,
                body: prev.0,
                body_from_link: parent_from_joint,
            }),
            Some(kind) => {
                let axis = uj.axis.xyz.0;
                if !finite3(&axis) {
                    return Err(ctx.invalid(el(), "non-finite number in <axis>"));
                }
                let axis = Unit::try_new(Vector3::from(axis), 1e-9)
                    .ok_or_else(|| ctx.invalid(el(), "zero-length <axis>"))?;
                let limits = limits_of(&ctx, uj, kind)?;
                let (damping, friction) = match &uj.dynamics {
                    Some(d) => (d.damping, d.friction),
                    None => (0.0, 0.0),
                };
                if !(damping.is_finite()
                    && damping >= 0.0
                    && friction.is_finite()
                    && friction >= 0.0)
                {
                    return Err(ctx.invalid(el(), format!("<dynamics> damping {damping} and friction {friction} must be finite and ≥ 0")));
                }
                let id = JointId(joints.len());
                let link_id = LinkId(links.len());
                joints.push(Joint {
                    name: uj.name.clone(),
                    kind,
                    parent_from_joint,
                    axis,
                    limits,
                    damping,
                    friction,
                    child_link: link_id,
                });
                bodies.push(Body::empty());
                links.push(Link {
                    name: child_name,
                    body: Some(id),
                    body_from_link: Isometry3::identity(),
                });
            }
        }
    }
    if joints.is_empty() {
        return Err(ctx.invalid(
            ctx.link_el(tip_name),
            "no actuated joint between the root and the tip",
        ));
    }

    // bodies off the chain, welded at the lock configuration
    let chain: Vec<ChainLink<'_>> = links
        .iter()
        .map(|l| (l.name.as_str(), l.body, l.body_from_link))
        .collect();
    let (welded, locked) = weld_off_chain(&ctx, robot, &chain, &options.lock)?;

    // inertias into bodies: chain links, then welded links
    let pieces = links
        .iter()
        .map(|l| (l.name.as_str(), l.body, l.body_from_link))
        .chain(
            welded
                .iter()
                .map(|w| (w.name.as_str(), w.body, w.body_from_link)),
        );
    // (link, body, why its own moments miss the triangle inequality), judged after composition
    let mut off_triangle: Vec<(&str, usize, String)> = Vec::new();
    for (name, body, body_from_link) in pieces {
        // a link that does not move is in no body: its inertia is not used, so not judged
        let Some(b) = body else {
            continue;
        };
        let ul = &robot.links[link_index[name]];
        let declared = match scan.and_then(|s| s.links_with_inertial.get(name)) {
            Some(&d) => d,
            None => !inertial_all_zero(&ul.inertial),
        };
        if !declared {
            continue;
        }
        let Some((mass, com, inertia)) = validate_inertial(&ctx, name, &ul.inertial)? else {
            continue;
        };
        match physical_violation(&inertia) {
            Some(Unphysical::NotPsd(why)) => return Err(ctx.invalid(ctx.link_el(name), why)),
            Some(Unphysical::Triangle { why, .. }) => off_triangle.push((name, b.0, why)),
            None => {}
        }
        let com_b = body_from_link * nalgebra::Point3::from(com);
        let r = body_from_link.rotation.to_rotation_matrix();
        let inertia_b = r.matrix() * inertia * r.matrix().transpose();
        bodies[b.0].add(mass, com_b.coords, inertia_b);
    }
    let mut notes = Vec::new();
    for (name, b, why) in off_triangle {
        let joint = &joints[b].name;
        let verdict = match physical_violation(&bodies[b].inertia_about_com) {
            None => "it belongs to satisfies it".to_string(),
            Some(Unphysical::Triangle { excess, .. }) if excess <= TRIANGLE_EXCESS_ACCEPTED => {
                format!("it belongs to misses it by only {:.2} %", 100.0 * excess)
            }
            Some(Unphysical::Triangle { why: body_why, .. } | Unphysical::NotPsd(body_why)) => {
                return Err(ctx.invalid(
                    ctx.link_el(name),
                    format!("{why}, and so does the rigid body of joint \"{joint}\" it belongs to: {body_why}"),
                ))
            }
        };
        notes.push(format!(
            "link \"{name}\": {why}; accepted because the rigid body of joint \"{joint}\" {verdict}"
        ));
    }
    if let (Some(last), Some(lj)) = (bodies.last(), joints.last()) {
        if last.mass <= 0.0 && last.inertia_about_com.trace() <= 0.0 {
            return Err(ctx.invalid(
                ctx.joint_el(&lj.name),
                "the last actuated joint moves no mass (mass matrix would be singular)",
            ));
        }
    }

    // reach: chain of joint origins at q = 0
    let mut world_from_body = Isometry3::identity();
    let mut origins = Vec::with_capacity(joints.len());
    for j in &joints {
        world_from_body *= j.parent_from_joint;
        origins.push(world_from_body.translation.vector);
    }
    let reach = origins
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .sum::<f64>()
        .max(1e-3);

    let tip = LinkId(links.len() - 1);
    Ok(RobotModel {
        name: robot.name.clone(),
        source: source.to_string(),
        joints,
        bodies,
        links,
        welded,
        locked,
        tip,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        reach,
        notes,
    })
}
