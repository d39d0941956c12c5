//! What the viewers need besides the MCAP file: the Rerun blueprint, the Rerun extras script and
//! the Foxglove layout, shipped inside the crate so a built binary carries them.
//!
//! - [`RERUN_BLUEPRINT`]: `rerun/singular.rbl`, written by `rerun/make_blueprint.py` with the
//!   Rerun Python SDK (application id [`RERUN_APPLICATION_ID`]).
//! - [`RERUN_EXTRAS_PY`]: `rerun/singular_extras.py`, which reads a recording with the official
//!   `mcap` readers and writes a second `.rrd` with what Rerun's MCAP importer does not draw:
//!   contact arrows, the desired-frame triad, the tip and desired paths, σ_min with the singular
//!   region marked, tracking-error norms, q/q̇/τ against their limits, contact force.
//! - [`FOXGLOVE_LAYOUT`]: `foxglove/singular_layout.json`, a layout to import into Foxglove.

/// The application id the blueprint is made for; `rerun mcap convert --application-id` must
/// match it for the blueprint to apply.
pub const RERUN_APPLICATION_ID: &str = "singular";

/// The Rerun blueprint (`.rbl`).
pub const RERUN_BLUEPRINT: &[u8] = include_bytes!("../rerun/singular.rbl");

/// The Rerun extras script (Python; needs `rerun-sdk`, `mcap`, `mcap-ros2-support`,
/// `mcap-protobuf-support`).
pub const RERUN_EXTRAS_PY: &str = include_str!("../rerun/singular_extras.py");

/// The Foxglove layout (JSON).
pub const FOXGLOVE_LAYOUT: &str = include_str!("../foxglove/singular_layout.json");

/// Version of the Rerun SDK the blueprint was written with (`rerun-sdk` on PyPI).
pub const RERUN_SDK_VERSION: &str = "0.46.1";
