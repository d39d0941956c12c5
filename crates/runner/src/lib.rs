//! Scenarios and the closed loop that runs them, plus reports and singularity maps.
//!
//! One control step, in order (each a named stage of another crate):
//! `env.read_state` (q, q̇) → `singular_control::stack::ControlStack::tick` (kinematics, singularity
//! analysis, controller step: command, status) → `env.apply` → `env.step` → the observers
//! (summary and trace, contacts, `Recorder::record`, which observes only).
#![warn(missing_docs)]

mod compare;
mod disk;
mod expect;
mod map;
mod meshes;
mod observe;
pub mod path_metrics;
mod quickbench;
mod quickbench_engine;
mod quickbench_record;
mod report;
mod run;
mod scenario;
pub mod singular_lines;
pub mod suite;
mod trace;

pub use compare::{compare, CompareOutput};
pub use disk::{available_bytes, bytes_per_sample, check_recording_fits};
pub use expect::{check_expectations, status_last_seen, status_time};
pub use map::{write_map, MapMeasure, MapRequest, MapStats};
pub use meshes::{link_meshes, MeshEmbedding};
pub use observe::{collect_arm_contacts, RecordingSampler, StepView};
pub use quickbench::{quick_bench, quick_bench_rounds, BenchLine, BenchSkip, QuickBench};
pub use report::{write_report, ReportRun};
pub use run::{
    build_stack, check_buildable, exit_errors, obstacles_urdf, prepare, recording_path, run_one,
    Prepared, RunOptions, RunOutput,
};
pub use scenario::{
    Engine, Expectations, MeshCollisionSpec, ObstacleSpec, RecordingSpec, RobotSpec, Scenario,
    ShapeSpec, SimSpec, MAX_COMPARE_STEPS, MAX_DURATION_S, MAX_OBSTACLES, MAX_SCENARIO_BYTES,
    MAX_STEPS, SCENARIO_VERSION,
};
pub use trace::{ModeChange, RunSummary, Trace};

/// Everything that can stop a scenario before or during a run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunnerError {
    /// The scenario file is unreadable or invalid (the message names the field).
    #[error("{file}: {message}")]
    Scenario {
        /// File.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A command-line or request field is invalid.
    #[error("{field}: {message}")]
    Invalid {
        /// Field or argument.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The robot does not load.
    #[error(transparent)]
    Model(#[from] singular_model::ModelError),
    /// The simulator failed.
    #[error("simulator: {0}")]
    Sim(#[from] singular_sim::SimError),
    /// The recording failed.
    #[error("recording: {0}")]
    Record(#[from] singular_record::RecordError),
    /// An output file could not be written.
    #[error("{path}: cannot write: {message}")]
    Output {
        /// Path.
        path: String,
        /// OS or encoder message.
        message: String,
    },
}

/// The names a scripted run uses: `use singular_runner::prelude::*;`.
pub mod prelude {
    pub use crate::{
        compare, prepare, run_one, CompareOutput, RunOptions, RunOutput, RunSummary, RunnerError,
        Scenario,
    };
}
