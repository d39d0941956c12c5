//! `<limit>` validation per joint kind.

use crate::error::ModelError;
use crate::model::{JointKind, JointLimits};
use crate::urdf::Ctx;

/// Validated limits: finite numbers, `lower ≤ upper`, velocity and effort > 0; continuous
/// joints are unlimited in position and default to unlimited velocity and effort.
pub(crate) fn limits_of(
    ctx: &Ctx<'_>,
    uj: &urdf_rs::Joint,
    kind: JointKind,
) -> Result<JointLimits, ModelError> {
    let l = &uj.limit;
    let el = || ctx.joint_el(&uj.name);
    for (name, v) in [
        ("lower", l.lower),
        ("upper", l.upper),
        ("velocity", l.velocity),
        ("effort", l.effort),
    ] {
        if !v.is_finite() {
            return Err(ctx.invalid(el(), format!("<limit> {name} is not finite ({v})")));
        }
    }
    let absent = l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0 && l.effort == 0.0;
    if kind == JointKind::Continuous {
        let unlimited = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
        return Ok(JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: if absent {
                f64::INFINITY
            } else {
                unlimited(l.velocity)
            },
            effort: if absent {
                f64::INFINITY
            } else {
                unlimited(l.effort)
            },
        });
    }
    if absent {
        return Err(ctx.invalid(el(), "revolute and prismatic joints need a <limit> element"));
    }
    if l.lower > l.upper {
        return Err(ctx.invalid(
            el(),
            format!("<limit> lower {} is above upper {}", l.lower, l.upper),
        ));
    }
    if l.velocity <= 0.0 {
        return Err(ctx.invalid(
            el(),
            format!("<limit> velocity must be > 0 (got {})", l.velocity),
        ));
    }
    if l.effort <= 0.0 {
        return Err(ctx.invalid(
            el(),
            format!("<limit> effort must be > 0 (got {})", l.effort),
        ));
    }
    Ok(JointLimits {
        lower: l.lower,
        upper: l.upper,
        velocity: l.velocity,
        effort: l.effort,
    })
}
