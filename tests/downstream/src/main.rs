//! A user's own binary: the minimal embedding example of the workspace, compiled as they would
//! compile it, against the published crates. Exits non-zero unless the arm tracks the line.

#[path = "@WORKSPACE@/crates/sim/examples/embed_minimal.rs"]
mod embed_minimal;

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let urdf = Path::new("@WORKSPACE@").join(embed_minimal::URDF);
    match embed_minimal::run(&urdf, 2.0) {
        Ok(m) if m.steps == 2000 && m.max_error < 5e-3 && m.final_error < 1e-3 => {
            println!(
                "downstream: {} ticks against the published rapier, max error {:.3} mm, final {:.3} mm",
                m.steps,
                m.max_error * 1e3,
                m.final_error * 1e3
            );
            ExitCode::SUCCESS
        }
        Ok(m) => {
            eprintln!("downstream: the arm did not track the line: {m:?}");
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("downstream: {e}");
            ExitCode::from(1)
        }
    }
}
