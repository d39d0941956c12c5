//! The randomized singularity benchmark: families of generated scenarios ([`generate`]),
//! expanded into work units with content-hash ids ([`work_units`]), run in parallel and resumable
//! ([`run_units`]), and summarised per family into tables and plots ([`write_suite_report`]).
//!
//! A suite is fixed by its seed: the same seed, case count, families and controller set give
//! the same cases, the same unit ids and byte-identical report JSON, whether the units ran in
//! one process, in shards (`--shard I/N`) or on a cluster.

mod cases;
mod families;
mod geometry;
mod plot;
mod published;
mod report;
mod rng;
mod through;
mod units;

pub use cases::{generate, robot_available, Case, SuiteConfig, ROBOTS_PLACEHOLDER};
pub use families::{Family, SuiteRobot};
pub use geometry::{ArmGeometry, ReachBall};
pub use report::{
    family_markdown, groups, suite_markdown, suite_report, write_suite_report, CaseRow,
    ControllerRow, FamilyReport, SuiteReport, SweepReport, TwinReport, FAILED_ERROR, TIE_MM,
    WIN_MARGIN,
};
pub use rng::{content_id, SplitMix64};
pub use through::{
    through_markdown, through_reports, ThroughReport, ThroughRow, ON_PATH, THROUGH_KINDS,
    THROUGH_TAIL,
};
pub use units::{
    controller_set, controller_set_for, default_sweeps, parse_sweep, read_manifest, read_results,
    run_units, work_units, write_manifest, ControllerEntry, Manifest, ManifestCase, RunCounts,
    Shard, Sweep, UnitResult, WorkUnit,
};
