//! Collision pairs the arm never needs, filtered once at insertion.
//!
//! The arm's multibody has self-contacts off (see [`ArmHandles::insert`]), so a contact between
//! two of its links is never solved. Rapier still creates a broad-phase pair for every two arm
//! colliders whose AABBs overlap (adjacent links always do, at their joint) and the narrow phase
//! visits those pairs on every step only to drop them. Putting the arm's colliders in a
//! collision group of their own, which their filter excludes, makes the broad phase refuse
//! those pairs before they are created. The pairs with obstacles and loose objects keep
//! rapier's default groups (member of all, filter all) and are unchanged.

use crate::rapier::geometry::{ColliderSet, Group, InteractionGroups, InteractionTestMode};

use crate::ArmHandles;

/// The collision group of arm links. Colliders of the user's scene that set their own groups
/// must keep this bit in their filter to touch the arm.
pub const ARM_GROUP: Group = Group::GROUP_32;

/// `arm.colliders() => collision groups`: member of [`ARM_GROUP`] only, interacting with every
/// group but [`ARM_GROUP`]. Two arms filtered this way do not collide with each other either.
pub fn filter_arm_self_pairs(arm: &ArmHandles, colliders: &mut ColliderSet) {
    let groups =
        InteractionGroups::new(ARM_GROUP, Group::ALL ^ ARM_GROUP, InteractionTestMode::And);
    for (h, _) in arm.colliders() {
        if let Some(co) = colliders.get_mut(*h) {
            co.set_collision_groups(groups);
        }
    }
}
