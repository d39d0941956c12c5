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

/// Whether a [`FnController`] closure wrote torques or velocity targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandKind {
    /// The buffer holds joint torques.
    Torques,
    /// The buffer holds joint velocity targets.
    Velocities,
    /// Keep the previous command; the buffer is ignored.
    Hold,
}

/// An [`ArmController`] from a closure `FnMut(t, q, q̇, out) -> CommandKind` that writes its
/// command into a buffer owned by the adapter (sized once, `dof` long).
///
/// ```
/// use sim::{CommandKind, FnController};
/// // a pure damper
/// let mut damper = FnController::new(6, |_t, _q, qd, tau| {
///     for (t, v) in tau.iter_mut().zip(qd.iter()) { *t = -0.5 * v; }
///     CommandKind::Torques
/// });
/// # let _ = &mut damper;
/// ```
pub struct FnController<F> {
    f: F,
    out: DVector<f64>,
}

impl<F> FnController<F>
where
    F: FnMut(f64, &DVector<f64>, &DVector<f64>, &mut DVector<f64>) -> CommandKind,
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
    F: FnMut(f64, &DVector<f64>, &DVector<f64>, &mut DVector<f64>) -> CommandKind,
{
    fn command(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_> {
        match (self.f)(t, q, qd, &mut self.out) {
            CommandKind::Torques => Command::Torques(self.out.as_slice()),
            CommandKind::Velocities => Command::Velocities(self.out.as_slice()),
            CommandKind::Hold => Command::Hold,
        }
    }
}
