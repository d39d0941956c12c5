//! Geometric paths (no timing) and the saturated goal law that drives along them with bounded
//! acceleration (theory §5, §6.2), used by the type-II boundary fold-back.
//!
//! `(x, ẋ, x_goal) => F*`: `ẋ_des = (K_p/K_v)(x_goal − x)`, `ν = min(1, V_max/‖ẋ_des‖)`,
//! `F* = −K_v (ẋ − ν ẋ_des)`; the commanded acceleration is bounded by `K_v (‖ẋ‖ + V_max)` and
//! the motion heads straight for the goal (the straight path from the current point).

use nalgebra::Vector3;

/// A straight geometric path `x(λ) = from + λ (to − from)`, λ ∈ [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinePath {
    /// Start (m, world).
    pub from: Vector3<f64>,
    /// End (m, world).
    pub to: Vector3<f64>,
}

impl LinePath {
    /// `λ => x(λ)` (λ clamped to [0, 1]).
    pub fn point(&self, lambda: f64) -> Vector3<f64> {
        self.from + (self.to - self.from) * lambda.clamp(0.0, 1.0)
    }

    /// The path parameter of the point of the path closest to `x`.
    pub fn project(&self, x: &Vector3<f64>) -> f64 {
        let d = self.to - self.from;
        let dd = d.norm_squared();
        if dd > 0.0 {
            ((x - self.from).dot(&d) / dd).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Length (m).
    pub fn length(&self) -> f64 {
        (self.to - self.from).norm()
    }
}

/// The saturated goal law: `F* = −K_v (ẋ − ν (K_p/K_v)(x_goal − x))`, ν = min(1, V_max/‖·‖).
pub fn saturated_goal_law(
    x: &Vector3<f64>,
    xd: &Vector3<f64>,
    goal: &Vector3<f64>,
    k_p: f64,
    k_v: f64,
    v_max: f64,
) -> Vector3<f64> {
    let kv = k_v.max(1e-12);
    let des = (goal - x) * (k_p / kv);
    let n = des.norm();
    let nu = if n > v_max && n > 0.0 { v_max / n } else { 1.0 };
    -(xd - des * nu) * k_v
}
