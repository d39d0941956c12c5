//! Velocity-level controllers, `q̇ = J̃# W (ẋ_d + K e)`: one module per method, each with its
//! core function over plain matrices (`solve`), its parameters and its [`Controller`]
//! (through [`resolved_rate::ResolvedRate`]).
//!
//! [`Controller`]: crate::controller::Controller

pub mod dls;
pub mod dls_selective;
pub mod dls_variable;
pub mod pinv;
pub mod resolved_rate;
pub mod sc_adjoint;
pub mod sr_inverse;
pub mod svf;
pub mod virtual_control;
