//! Off-chain bodies: every link that is not on the root → tip chain is welded to the chain body
//! it hangs from, its joints locked at a lock configuration (0 by default, set per joint by
//! name). This is the reduced model of Pinocchio's `buildReducedModel` (Carpentier et al.,
//! "The Pinocchio C++ library", 2019): the locked bodies stay, rigidly attached, and their
//! inertia is merged into the chain body.

use std::collections::{HashMap, HashSet};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use urdf_rs::JointType;

use crate::error::{Element, ModelError};
use crate::model::{JointId, LockedJoint, WeldedLink};
use crate::urdf::{bounded3, finite3, pose_to_iso, Ctx, MAX_MAGNITUDE, ORIGIN_MESSAGE};

/// The chain links as `(name, body, body_from_link)`, root first.
pub(crate) type ChainLink<'a> = (&'a str, Option<JointId>, Isometry3<f64>);

/// `(URDF tree, chain, lock values) => (welded links, locked joints)`.
///
/// Walks every subtree hanging off a chain link, depth first in URDF joint order, composing
/// `parent_from_child = origin · motion(axis, value)` with the lock value of each movable
/// joint. Floating, planar and spherical joints off the chain are locked at their neutral
/// pose. Every name in `lock` must be a movable joint off the chain, and a value of a revolute
/// or prismatic joint must lie within its limits.
pub(crate) fn weld_off_chain(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    chain: &[ChainLink<'_>],
    lock: &[(String, f64)],
) -> Result<(Vec<WeldedLink>, Vec<LockedJoint>), ModelError> {
    let on_chain: HashSet<&str> = chain.iter().map(|c| c.0).collect();
    // parent link → joints below it that leave the chain
    let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
    for (j, uj) in robot.joints.iter().enumerate() {
        if !on_chain.contains(uj.child.link.as_str()) {
            children.entry(uj.parent.link.as_str()).or_default().push(j);
        }
    }
    let mut values: HashMap<&str, f64> = HashMap::new();
    for (name, v) in lock {
        let Some(uj) = robot.joints.iter().find(|j| &j.name == name) else {
            return Err(ctx.invalid(
                Element {
                    tag: "robot",
                    name: robot.name.clone(),
                    position: None,
                },
                format!("lock: no joint named \"{name}\""),
            ));
        };
        let el = ctx.joint_el(name);
        if on_chain.contains(uj.child.link.as_str()) {
            return Err(ctx.invalid(
                el,
                "lock: the joint is on the chain to the tip, only joints off the chain are locked",
            ));
        }
        if !matches!(
            uj.joint_type,
            JointType::Revolute | JointType::Continuous | JointType::Prismatic
        ) {
            return Err(ctx.invalid(
                el,
                "lock: only revolute, continuous and prismatic joints take a lock value",
            ));
        }
        if !v.is_finite() {
            return Err(ctx.invalid(el, format!("lock: value is not finite ({v})")));
        }
        if v.abs() > MAX_MAGNITUDE {
            return Err(ctx.invalid(el, format!("lock: value {v:e} is beyond ±1e6")));
        }
        let l = &uj.limit;
        let limited = uj.joint_type != JointType::Continuous && (l.lower != 0.0 || l.upper != 0.0);
        if limited && !(l.lower - 1e-12 <= *v && *v <= l.upper + 1e-12) {
            return Err(ctx.invalid(
                el,
                format!(
                    "lock: value {v} is outside the limits [{}, {}]",
                    l.lower, l.upper
                ),
            ));
        }
        values.insert(name.as_str(), *v);
    }

    let mut welded = Vec::new();
    let mut locked = Vec::new();
    // (joint index, body, body_from_parent_link)
    let mut stack: Vec<(usize, Option<JointId>, Isometry3<f64>)> = Vec::new();
    for &(name, body, body_from_link) in chain.iter().rev() {
        push_children(&children, name, body, body_from_link, &mut stack);
    }
    let mut seen: HashSet<&str> = HashSet::new();
    while let Some((j, body, body_from_parent)) = stack.pop() {
        let uj = &robot.joints[j];
        let el = || ctx.joint_el(&uj.name);
        if !seen.insert(uj.child.link.as_str()) {
            return Err(ctx.invalid(ctx.link_el(&uj.child.link), "the joints form a cycle"));
        }
        if !bounded3(&uj.origin.xyz.0) || !finite3(&uj.origin.rpy.0) {
            return Err(ctx.invalid(el(), ORIGIN_MESSAGE));
        }
        let value = values.get(uj.name.as_str()).copied().unwrap_or(0.0);
        let motion = match uj.joint_type {
            JointType::Revolute | JointType::Continuous | JointType::Prismatic => {
                let a = uj.axis.xyz.0;
                let axis = Unit::try_new(Vector3::from(a), 1e-9)
                    .filter(|_| finite3(&a))
                    .ok_or_else(|| ctx.invalid(el(), "zero-length or non-finite <axis>"))?;
                locked.push(LockedJoint {
                    name: uj.name.clone(),
                    value,
                });
                if uj.joint_type == JointType::Prismatic {
                    Isometry3::from_parts(
                        Translation3::from(axis.into_inner() * value),
                        UnitQuaternion::identity(),
                    )
                } else {
                    Isometry3::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&axis, value),
                    )
                }
            }
            _ => Isometry3::identity(),
        };
        let parent_from_link = pose_to_iso(&uj.origin) * motion;
        let body_from_link = body_from_parent * parent_from_link;
        welded.push(WeldedLink {
            name: uj.child.link.clone(),
            parent_link: uj.parent.link.clone(),
            joint: uj.name.clone(),
            body,
            parent_from_link,
            body_from_link,
        });
        push_children(&children, &uj.child.link, body, body_from_link, &mut stack);
    }
    Ok((welded, locked))
}

fn push_children(
    children: &HashMap<&str, Vec<usize>>,
    parent_link: &str,
    body: Option<JointId>,
    body_from_link: Isometry3<f64>,
    stack: &mut Vec<(usize, Option<JointId>, Isometry3<f64>)>,
) {
    // reversed, so that the stack pops them in URDF order
    if let Some(js) = children.get(parent_link) {
        for &j in js.iter().rev() {
            stack.push((j, body, body_from_link));
        }
    }
}
