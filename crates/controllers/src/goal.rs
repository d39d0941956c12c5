//! What the tip should do: timed references ([`Trajectory`], built from [`Goal`] segments),
//! their serde form ([`GoalSpec`]), and the untimed straight path with the saturated goal law
//! of the type-II boundary fold-back ([`LinePath`], [`saturated_goal_law`]).

pub(crate) mod goal_spec;
pub(crate) mod path;
pub(crate) mod trajectory;

pub use goal_spec::{CircleSpec, GoalSpec, HoldSpec, LineSpec, OrientationSpec, WaypointsSpec};
pub use path::{saturated_goal_law, LinePath};
pub use trajectory::{
    Circle, Goal, Hold, Line, MinJerk, OrientationProfile, Reference, Segment, Trajectory,
    Waypoints,
};
