//! Typed spatial vectors. Row order everywhere in this workspace: **linear first**, then angular.

use nalgebra::{Vector3, Vector6};

/// A twist (linear velocity of a reference point, angular velocity), world frame unless a name
/// says otherwise. As a 6-vector: `(v; ω)`, linear first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Linear velocity of the reference point (m/s), or linear acceleration (m/s²).
    pub linear: Vector3<f64>,
    /// Angular velocity (rad/s), or angular acceleration (rad/s²).
    pub angular: Vector3<f64>,
}

impl Twist {
    /// From `(v; ω)`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Twist {
            linear: v.fixed_rows::<3>(0).into(),
            angular: v.fixed_rows::<3>(3).into(),
        }
    }
    /// As `(v; ω)`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }
}

/// A wrench (force, torque about the reference point). As a 6-vector: `(f; τ)`, force first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force (N).
    pub force: Vector3<f64>,
    /// Torque about the reference point (N·m).
    pub torque: Vector3<f64>,
}

impl Wrench {
    /// From `(f; τ)`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Wrench {
            force: v.fixed_rows::<3>(0).into(),
            torque: v.fixed_rows::<3>(3).into(),
        }
    }
    /// As `(f; τ)`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
        )
    }
}

/// Internal Plücker motion vector at the world origin, `(ω, v_O)` (Featherstone's order; never
/// leaves this crate).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Motion {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

/// Internal Plücker force vector at the world origin, `(n_O, f)`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Force {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

impl Motion {
    pub fn add(self, o: Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
    pub fn scale(self, s: f64) -> Motion {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }
    /// Motion cross product `self ×m m`.
    pub fn cross_motion(self, m: Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }
    /// Force cross product `self ×f f`.
    pub fn cross_force(self, f: Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }
    /// Power pairing `self · f`.
    pub fn dot(self, f: Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }
}

impl Force {
    pub fn add(self, o: Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

/// Spatial inertia about the world origin in world axes: mass, first moment `h = m c`, and
/// rotational inertia about the origin.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Inertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub rot: nalgebra::Matrix3<f64>,
}

impl Inertia {
    pub fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            rot: self.rot + o.rot,
        }
    }
    /// `I · m`: momentum of the motion.
    pub fn apply(&self, m: Motion) -> Force {
        Force {
            ang: self.rot * m.ang + self.h.cross(&m.lin),
            lin: m.lin * self.mass + m.ang.cross(&self.h),
        }
    }
}
