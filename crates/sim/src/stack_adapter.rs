//! The project's controllers in a rapier scene: [`singular_control::stack::ControlStack`] as an
//! [`ArmController`] (feature `controllers`, on by default).
//!
//! This is the one file of `sim` that names `controllers`; the rest of the crate knows no
//! controller, and `controllers` never depends on `sim`.

use nalgebra::DVector;
use singular_control::{
    goal::Trajectory,
    solution::{CommandKind, Solution},
    stack::ControlStack,
};

use crate::plugin::ArmController;
use crate::Command;

/// The engine command of a controller solution: its torques or velocity targets, or
/// [`Command::Hold`] when any entry is not finite (the previous command is kept).
pub fn solution_command(solution: &Solution) -> Command<'_> {
    if solution.command.iter().any(|x| !x.is_finite()) {
        return Command::Hold;
    }
    match solution.kind {
        CommandKind::JointTorque => Command::Torques(solution.command.as_slice()),
        CommandKind::JointVelocity => Command::Velocities(solution.command.as_slice()),
    }
}

/// Each call is one [`ControlStack::tick`] at the measured state.
impl<G: Trajectory> ArmController for ControlStack<G> {
    fn command(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_> {
        solution_command(self.tick(t, q, qd))
    }
}
