//! Joint-limit rows only where a limit is within reach of the coming step.
//!
//! Rapier (0.36) builds a unilateral row for every limited multibody joint on every substep: an
//! M⁻¹ solve to assemble it, and a solve per PGS sweep. Away from the limit that row does
//! nothing: its impulse bounds are `[0, 0]` unless the joint is already past the limit at that
//! substep, and a velocity motor's target is clamped only when the limit is nearer than one
//! substep of motion. So the row is switched on (rapier's `limit_axes` bit) only for joints
//! within `MARGIN + 2 (|q̇| + v_max) dt` of a limit at the start of the step, `v_max` the joint's
//! velocity limit (a motor target never exceeds it). That is exact unless a joint gains more
//! than `|q̇| + v_max + MARGIN / (2 dt)` (≥ 25 rad/s at 1 ms) within one step; such a joint
//! meets its limit one step late. On the NTU arm this saves 9–11 % of the step
//! (bench/RESULTS.md, "The rapier step: profile and cuts").

use crate::rapier::dynamics::{JointAxesMask, JointAxis, MultibodyJointSet};

use crate::convert::wide;
use crate::{ArmHandles, SimError};

/// Distance (rad or m) always covered by the reach test.
const MARGIN: f64 = 0.05;

#[derive(Debug, Clone, Copy)]
struct Row {
    link: usize,
    axis: JointAxis,
    lower: f64,
    upper: f64,
    v_max: f64,
    on: bool,
}

/// The limited joints of an arm, read once after insertion (model order, `None` = unlimited).
#[derive(Debug, Clone, Default)]
pub(crate) struct LimitRows {
    rows: Vec<Option<Row>>,
}

impl LimitRows {
    /// Records which joints rapier limits (and where) from the freshly inserted arm.
    pub(crate) fn new(arm: &ArmHandles, mbj: &mut MultibodyJointSet) -> Result<Self, SimError> {
        let mb = arm.multibody_mut(mbj)?;
        let rows = arm
            .joint_axes()
            .map(|(link, axis, v_max)| {
                let data = &mb.link(link)?.joint.data;
                let l = data.limits(axis)?;
                Some(Row {
                    link,
                    axis,
                    lower: wide(l.min),
                    upper: wide(l.max),
                    v_max,
                    on: true,
                })
            })
            .collect();
        Ok(LimitRows { rows })
    }

    /// `(q, q̇, dt) => limit_axes`: switches each limit row on or off for the coming step.
    pub(crate) fn update(
        &mut self,
        arm: &ArmHandles,
        mbj: &mut MultibodyJointSet,
        q: &[f64],
        qd: &[f64],
        dt: f64,
    ) -> Result<(), SimError> {
        if self.rows.iter().all(Option::is_none) {
            return Ok(());
        }
        let mb = arm.multibody_mut(mbj)?;
        for ((row, &q), &v) in self.rows.iter_mut().zip(q).zip(qd) {
            let Some(r) = row else { continue };
            let reach = MARGIN + 2.0 * (v.abs() + r.v_max) * dt;
            // non-finite q, q̇ or v_max: keep the row (`!(a < b)` is true for NaN)
            let far = q - r.lower > reach && r.upper - q > reach;
            let on = !far;
            if on == r.on {
                continue;
            }
            let link = mb.link_mut(r.link).ok_or(SimError::MissingHandle {
                what: "multibody link",
            })?;
            let mask = JointAxesMask::from(r.axis);
            if on {
                link.joint.data.limit_axes |= mask;
            } else {
                link.joint.data.limit_axes.remove(mask);
            }
            r.on = on;
        }
        Ok(())
    }
}
