//! The controller side of the plugin API: whatever [`crate::ArmHandles::step`] calls.

use nalgebra::DVector;

use crate::Command;

/// A controller that [`crate::ArmHandles::step`] calls once per tick with the measured state.
///
/// The returned [`Command`] may borrow the controller's own buffers, so nothing allocates per
/// tick. This crate knows no controller: any `controllers` type is wrapped in a small impl of
/// this trait by the caller.
pub trait ArmController {
    /// `(t, q, q̇) => command` (model joint order; SI units).
    fn command(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_>;
}

impl<C: ArmController + ?Sized> ArmController for &mut C {
    fn command(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_> {
        (**self).command(t, q, qd)
    }
}

/// An [`ArmController`] from a closure `FnMut(t, q, q̇, out) -> Command` that writes its
/// command into a buffer owned by the adapter (sized once, `dof` long) and returns that buffer
/// as [`Command::Torques`] or [`Command::Velocities`] (or [`Command::Hold`]).
///
/// ```
/// use singular_sim::{Command, FnController};
/// // a pure damper
/// let mut damper = FnController::new(6, |_t, _q, qd, tau| {
///     for (t, v) in tau.iter_mut().zip(qd.iter()) { *t = -0.5 * v; }
///     Command::Torques(tau.as_slice())
/// });
/// # let _ = &mut damper;
/// ```
pub struct FnController<F> {
    f: F,
    out: DVector<f64>,
}

impl<F> FnController<F>
where
    F: for<'a> FnMut(f64, &DVector<f64>, &DVector<f64>, &'a mut DVector<f64>) -> Command<'a>,
{
    /// Wraps `f` with a zeroed `dof`-long command buffer.
    pub fn new(dof: usize, f: F) -> Self {
        FnController {
            f,
            out: DVector::zeros(dof),
        }
    }
}

impl<F> ArmController for FnController<F>
where
    F: for<'a> FnMut(f64, &DVector<f64>, &DVector<f64>, &'a mut DVector<f64>) -> Command<'a>,
{
    fn command(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_> {
        (self.f)(t, q, qd, &mut self.out)
    }
}
