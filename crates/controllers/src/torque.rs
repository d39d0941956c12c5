//! Torque-level controllers: operational-space control (OSC) and its singularity handling
//! (damped, filtered, type-II), over `M`, `b + g` and the Cholesky factor of `M`.

pub mod gains;
pub mod osc;
pub mod osc_dls;
pub mod osc_svf;
pub mod osc_type2;
mod osc_type2_need;
