//! `urdf_rs::Robot => RobotModel`, as a fixed sequence of named stages:
//!
//! 1. [`index_tree`] `(links, joints) => TreeIndex` — names to indices, duplicates, missing links,
//!    two parents, roots;
//! 2. [`select_tip`] `(TreeIndex, options.tip) => tip` — the named tip or the single leaf;
//! 3. [`chain_to_tip`] `(TreeIndex, tip) => (chain joints root → tip, root)`;
//! 4. [`build_chain`] `(chain joints) => (links, joints, empty bodies)` — one
//!    [`chain_joint`] per joint: origin, kind, axis, limits, dynamics;
//! 5. `weld_off_chain` `(chain, options.lock) => (welded links, locked joints)`;
//! 6. [`merge_inertias`] `(chain and welded links) => (bodies' mass, CoM, inertia; notes)`;
//! 7. [`reach_of`] `(joints) => reach`.
//!
//! Every stage returns the first error, which names the file and the element.

use std::collections::{HashMap, HashSet};

use nalgebra::{Isometry3, Unit, Vector3};
use urdf_rs::JointType;

use crate::error::{Element, ModelError};
use crate::inertial::{
    inertial_all_zero, physical_violation, validate_inertial, Unphysical, TRIANGLE_EXCESS_ACCEPTED,
};
use crate::limits::limits_of;
use crate::model::{Body, Joint, JointId, JointKind, Link, LinkId, RobotModel, WeldedLink};
use crate::off_chain::{weld_off_chain, ChainLink};
use crate::urdf::{bounded3, finite3, pose_to_iso, Ctx, ModelOptions, ORIGIN_MESSAGE};
use crate::xml_scan::{self, XmlScan};

/// The URDF tree by name: what every later stage looks up.
struct TreeIndex<'r> {
    /// Link name → index in `robot.links`.
    link_index: HashMap<&'r str, usize>,
    /// Child link name → index of its parent joint in `robot.joints`.
    parent_joint_of: HashMap<&'r str, usize>,
    /// Links that are some joint's parent.
    has_children: HashSet<&'r str>,
    /// Links with no parent joint, in URDF order.
    roots: Vec<&'r str>,
}

/// The chain from the root to the tip, before the inertias are merged.
struct Chain {
    links: Vec<Link>,
    joints: Vec<Joint>,
    bodies: Vec<Body>,
}

/// `(urdf_rs::Robot, options) => RobotModel`: the stages of the module doc, in order.
pub(crate) fn compile(
    robot: &urdf_rs::Robot,
    source: &str,
    scan: Option<&XmlScan>,
    options: &ModelOptions,
) -> Result<RobotModel, ModelError> {
    let ctx = Ctx { source, scan };
    let tree = index_tree(&ctx, robot)?;
    let tip_name = select_tip(&ctx, robot, &tree, options)?;
    let (chain_joints, root_name) = chain_to_tip(&ctx, robot, &tree, tip_name)?;
    let Chain {
        links,
        joints,
        mut bodies,
    } = build_chain(&ctx, robot, &chain_joints, root_name, tip_name)?;
    let chain: Vec<ChainLink<'_>> = links
        .iter()
        .map(|l| (l.name.as_str(), l.body, l.body_from_link))
        .collect();
    let (welded, locked) = weld_off_chain(&ctx, robot, &chain, &options.lock)?;
    let notes = merge_inertias(&ctx, robot, &tree, &links, &welded, &joints, &mut bodies)?;
    let reach = reach_of(&joints);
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

/// The `<robot>` element, for errors about the whole tree.
fn robot_el(robot: &urdf_rs::Robot) -> Element {
    Element {
        tag: "robot",
        name: robot.name.clone(),
        position: None,
    }
}

/// `(links, joints) => TreeIndex`: names to indices; duplicate names, joints naming missing
/// links, self-loops, links with two parents and trees without a root are errors.
fn index_tree<'r>(ctx: &Ctx<'_>, robot: &'r urdf_rs::Robot) -> Result<TreeIndex<'r>, ModelError> {
    if robot.links.len() > xml_scan::MAX_LINKS || robot.joints.len() > xml_scan::MAX_LINKS {
        return Err(ctx.invalid(
            robot_el(robot),
            format!(
                "{} links and {} joints: more than the limit of {}",
                robot.links.len(),
                robot.joints.len(),
                xml_scan::MAX_LINKS
            ),
        ));
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(ctx.invalid(ctx.link_el(&l.name), "duplicate link name"));
        }
    }
    if robot.links.is_empty() {
        return Err(ctx.invalid(robot_el(robot), "the robot has no links"));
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
        return Err(ctx.invalid(robot_el(robot), "no root link: the joints form a cycle"));
    }
    Ok(TreeIndex {
        link_index,
        parent_joint_of,
        has_children,
        roots,
    })
}

/// `(TreeIndex, options.tip) => tip link name`: the named tip (it must exist), else the one
/// leaf of a single tree (several roots or several leaves are errors naming the candidates).
fn select_tip<'r>(
    ctx: &Ctx<'_>,
    robot: &'r urdf_rs::Robot,
    tree: &TreeIndex<'r>,
    options: &'r ModelOptions,
) -> Result<&'r str, ModelError> {
    if let Some(t) = &options.tip {
        if !tree.link_index.contains_key(t.as_str()) {
            return Err(ModelError::UnknownTip {
                source_name: ctx.source.to_string(),
                tip: t.clone(),
                known: robot.links.iter().map(|l| l.name.clone()).collect(),
            });
        }
        return Ok(t.as_str());
    }
    if tree.roots.len() > 1 {
        return Err(ctx.invalid(
            robot_el(robot),
            format!(
                "the links do not form one tree: several roots ({})",
                tree.roots.join(", ")
            ),
        ));
    }
    let leaves: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !tree.has_children.contains(n))
        .collect();
    match leaves.as_slice() {
        [one] => Ok(one),
        [] => Err(ctx.invalid(robot_el(robot), "no leaf link: the joints form a cycle")),
        many => Err(ModelError::AmbiguousTip {
            source_name: ctx.source.to_string(),
            candidates: many.iter().map(|s| s.to_string()).collect(),
        }),
    }
}

/// `(TreeIndex, tip) => (joint indices root → tip, root link name)`, walking parents from the
/// tip; a cycle above the tip is an error naming the link where it closes.
fn chain_to_tip<'r>(
    ctx: &Ctx<'_>,
    robot: &'r urdf_rs::Robot,
    tree: &TreeIndex<'r>,
    tip: &'r str,
) -> Result<(Vec<usize>, &'r str), ModelError> {
    let mut chain_joints: Vec<usize> = Vec::new();
    let mut visited: HashSet<&str> = HashSet::new();
    let mut cur = tip;
    visited.insert(cur);
    while let Some(&j) = tree.parent_joint_of.get(cur) {
        chain_joints.push(j);
        cur = robot.joints[j].parent.link.as_str();
        if !visited.insert(cur) {
            return Err(ctx.invalid(ctx.link_el(cur), "the joints above this link form a cycle"));
        }
    }
    chain_joints.reverse();
    Ok((chain_joints, cur))
}

/// `(chain joints) => Chain`: the root link, then each joint's child link; fixed joints fold
/// into the body above them, movable ones start a new (still massless) body. A chain with no
/// movable joint is an error naming the tip.
fn build_chain(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    chain_joints: &[usize],
    root_name: &str,
    tip_name: &str,
) -> Result<Chain, ModelError> {
    let mut chain = Chain {
        links: Vec::with_capacity(chain_joints.len() + 1),
        joints: Vec::new(),
        bodies: Vec::new(),
    };
    chain.links.push(Link {
        name: root_name.to_string(),
        body: None,
        body_from_link: Isometry3::identity(),
    });
    for &j in chain_joints {
        chain_joint(ctx, &robot.joints[j], &mut chain)?;
    }
    if chain.joints.is_empty() {
        return Err(ctx.invalid(
            ctx.link_el(tip_name),
            "no actuated joint between the root and the tip",
        ));
    }
    Ok(chain)
}

/// `(URDF joint, chain so far) => chain with the joint's child link` (and, for a movable
/// joint, its `Joint` and an empty body): origin, kind, axis, limits and `<dynamics>` checked.
fn chain_joint(ctx: &Ctx<'_>, uj: &urdf_rs::Joint, chain: &mut Chain) -> Result<(), ModelError> {
    let el = || ctx.joint_el(&uj.name);
    if !bounded3(&uj.origin.xyz.0) || !finite3(&uj.origin.rpy.0) {
        return Err(ctx.invalid(el(), ORIGIN_MESSAGE));
    }
    if uj.mimic.is_some() {
        return Err(ctx.invalid(el(), "mimic joints are not supported on the chain"));
    }
    let prev = chain
        .links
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
    let Some(kind) = kind else {
        chain.links.push(Link {
            name: child_name,
            body: prev.0,
            body_from_link: parent_from_joint,
        });
        return Ok(());
    };
    let axis = uj.axis.xyz.0;
    if !finite3(&axis) {
        return Err(ctx.invalid(el(), "non-finite number in <axis>"));
    }
    let axis = Unit::try_new(Vector3::from(axis), 1e-9)
        .ok_or_else(|| ctx.invalid(el(), "zero-length <axis>"))?;
    let limits = limits_of(ctx, uj, kind)?;
    let (damping, friction) = match &uj.dynamics {
        Some(d) => (d.damping, d.friction),
        None => (0.0, 0.0),
    };
    if !(damping.is_finite() && damping >= 0.0 && friction.is_finite() && friction >= 0.0) {
        return Err(ctx.invalid(
            el(),
            format!("<dynamics> damping {damping} and friction {friction} must be finite and ≥ 0"),
        ));
    }
    let id = JointId(chain.joints.len());
    let link_id = LinkId(chain.links.len());
    chain.joints.push(Joint {
        name: uj.name.clone(),
        kind,
        parent_from_joint,
        axis,
        limits,
        damping,
        friction,
        child_link: link_id,
    });
    chain.bodies.push(Body::empty());
    chain.links.push(Link {
        name: child_name,
        body: Some(id),
        body_from_link: Isometry3::identity(),
    });
    Ok(())
}

/// `(chain and welded links) => bodies' mass, CoM and inertia, and the loader's notes`.
///
/// Each declared `<inertial>` of a link that moves is validated and added to its body in the
/// body frame. A link whose own principal moments miss the triangle inequality is accepted,
/// with a note, when the rigid body it belongs to satisfies it (or misses it by at most
/// `TRIANGLE_EXCESS_ACCEPTED`); a last actuated joint that moves no mass is an error.
fn merge_inertias(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    tree: &TreeIndex<'_>,
    links: &[Link],
    welded: &[WeldedLink],
    joints: &[Joint],
    bodies: &mut [Body],
) -> Result<Vec<String>, ModelError> {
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
        let ul = &robot.links[tree.link_index[name]];
        let declared = match ctx.scan.and_then(|s| s.links_with_inertial.get(name)) {
            Some(&d) => d,
            None => !inertial_all_zero(&ul.inertial),
        };
        if !declared {
            continue;
        }
        let Some((mass, com, inertia)) = validate_inertial(ctx, name, &ul.inertial)? else {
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
    Ok(notes)
}

/// `(joints) => reach` (m): the length of the chain of joint origins at q = 0, at least 1 mm.
fn reach_of(joints: &[Joint]) -> f64 {
    let mut world_from_body = Isometry3::identity();
    let mut origins = Vec::with_capacity(joints.len());
    for j in joints {
        world_from_body *= j.parent_from_joint;
        origins.push(world_from_body.translation.vector);
    }
    origins
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .sum::<f64>()
        .max(1e-3)
}
