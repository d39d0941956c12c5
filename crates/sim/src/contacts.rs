//! Contact points out of rapier's narrow phase.
//!
//! Read after a step with `contact_recycling = false` (recycled pairs keep a stale `dist`,
//! ecosystem.md §3d) and `contact_clustering = false` (so the solver's impulses live on the
//! plain manifolds' points).

use crate::rapier::geometry::{ColliderHandle, ColliderSet, NarrowPhase};
use nalgebra::Point3;

use crate::convert::{vector_to_na, wide};
use crate::{Contact, ContactBody};

/// Rank used to pick which side of a pair is reported as `body`: arm links first, then loose
/// objects; pairs with neither are skipped.
fn rank(b: Option<ContactBody>) -> u8 {
    match b {
        Some(ContactBody::Link(_)) => 2,
        Some(ContactBody::Object(_)) => 1,
        _ => 0,
    }
}

/// Clears `out` and fills it with every contact point that touches (`dist ≤ 0`) or carried an
/// impulse in the last step, for pairs involving a collider that `classify` knows as an arm link
/// or a loose object. `dt` converts the step's impulse into a force. Allocates only when `out`
/// grows past its capacity.
pub(crate) fn collect_contacts(
    narrow_phase: &NarrowPhase,
    colliders: &ColliderSet,
    dt: f64,
    classify: impl Fn(ColliderHandle) -> Option<ContactBody>,
    out: &mut Vec<Contact>,
) {
    out.clear();
    let inv_dt = if dt > 0.0 { 1.0 / dt } else { 0.0 };
    for pair in narrow_phase.contact_pairs() {
        let b1 = classify(pair.collider1);
        let b2 = classify(pair.collider2);
        let (r1, r2) = (rank(b1), rank(b2));
        if r1 == 0 && r2 == 0 {
            continue;
        }
        // body = collider1 unless collider2 ranks higher; the manifold normal points out of
        // collider1, i.e. it is the direction of the force on collider2.
        let body_is_first = r1 >= r2;
        let (body, other) = if body_is_first { (b1, b2) } else { (b2, b1) };
        let body = body.unwrap_or(ContactBody::External);
        let other = other.unwrap_or(ContactBody::External);
        let (Some(c1), Some(c2)) = (colliders.get(pair.collider1), colliders.get(pair.collider2))
        else {
            continue;
        };
        let (pose1, pose2) = (c1.position(), c2.position());
        for m in pair.manifolds() {
            let n = vector_to_na(m.data.normal);
            let normal_world = if body_is_first { -n } else { n };
            for p in &m.points {
                if p.dist > 0.0 && p.data.impulse <= 0.0 {
                    continue;
                }
                let w1 = *pose1 * p.local_p1;
                let w2 = *pose2 * p.local_p2;
                let mid = (w1 + w2) * 0.5;
                out.push(Contact {
                    body,
                    other,
                    point_world: Point3::from(vector_to_na(mid)),
                    normal_world,
                    depth: -wide(p.dist),
                    force: wide(p.data.impulse) * inv_dt,
                });
            }
        }
    }
}
