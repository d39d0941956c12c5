//! Pins the references: every trajectory kind's twist and acceleration equal the finite
//! differences of its pose and twist; minimum-jerk boundary conditions; waypoints with dwell
//! and back-and-forth; goals deserialised from TOML, with positions given in the NTU arm's
//! D-H frame 0 (`base`) mapped to the world; the log-map orientation error.

mod common;

use common::*;
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use singular_control::{
    error::ControllerError,
    goal::{Circle, Goal, GoalSpec, Line, MinJerk, OrientationProfile, Trajectory, Waypoints},
    orientation::{orientation_error, orientation_error_cross},
};

fn check_fd(traj: &dyn Trajectory, t0: f64, t1: f64) {
    let h = 1e-6;
    let mut t = t0;
    while t <= t1 {
        let a = traj.sample(t - h);
        let b = traj.sample(t + h);
        let r = traj.sample(t);
        let v_fd = (b.position - a.position) / (2.0 * h);
        assert!(
            (v_fd - r.velocity).norm() < 1e-5,
            "velocity at t={t}: fd {v_fd:?} vs {:?}",
            r.velocity
        );
        let acc_fd = (b.velocity - a.velocity) / (2.0 * h);
        assert!(
            (acc_fd - r.acceleration).norm() < 1e-4,
            "acceleration at t={t}"
        );
        // ω: R(t+h) ≈ exp(ω 2h) R(t−h)
        let w_fd = orientation_error(&a.rotation, &b.rotation) / (2.0 * h);
        assert!(
            (w_fd - r.angular_velocity).norm() < 1e-5,
            "angular velocity at t={t}: {w_fd:?} vs {:?}",
            r.angular_velocity
        );
        let al_fd = (b.angular_velocity - a.angular_velocity) / (2.0 * h);
        assert!(
            (al_fd - r.angular_acceleration).norm() < 1e-4,
            "angular acceleration at t={t}"
        );
        t += 0.01337;
    }
}

#[test]
fn min_jerk_profile_boundary_conditions() {
    let mj = MinJerk {
        start: 0.5,
        duration: 2.0,
    };
    assert_eq!(mj.eval(0.0), (0.0, 0.0, 0.0));
    assert_eq!(mj.eval(3.0), (1.0, 0.0, 0.0));
    let (s, sd, sdd) = mj.eval(1.5);
    assert!((s - 0.5).abs() < 1e-15 && (sd - 1.875 / 2.0).abs() < 1e-12 && sdd.abs() < 1e-12);
}

#[test]
fn line_with_fixed_and_slerped_orientation_matches_finite_differences() {
    let r0 = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
    let r1 = Rotation3::from_euler_angles(-0.5, 0.4, 1.2);
    for orientation in [
        OrientationProfile::Fixed(r0),
        OrientationProfile::slerp(r0, r1),
    ] {
        let line = Line {
            from: Vector3::new(0.1, 0.2, 0.3),
            to: Vector3::new(-0.2, 0.5, 0.1),
            timing: MinJerk {
                start: 0.2,
                duration: 1.3,
            },
            orientation,
        };
        check_fd(&line, 0.0, 1.8);
        let end = line.sample(5.0);
        assert!((end.position - line.to).norm() < 1e-15);
        if let OrientationProfile::Slerp { .. } = orientation {
            assert!((end.rotation * r1.transpose()).angle() < 1e-12);
        }
    }
}

#[test]
fn waypoints_dwell_and_back_and_forth() {
    let pts = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.1, 0.2, 0.0),
    ];
    let w = Waypoints::new(&pts, &[0.5, 1.0], 0.25, true, 0.1, Rotation3::identity());
    assert_eq!(w.segments().len(), 4);
    // legs: 0.1–0.6, dwell to 0.85, 0.85–1.85, dwell to 2.1, back 2.1–3.1, 3.35–3.85
    assert!(
        (w.end_time() - (0.1 + 0.5 + 0.25 + 1.0 + 0.25 + 1.0 + 0.25 + 0.5 + 0.25)).abs() < 1e-12
    );
    assert!(
        (w.sample(0.7).position - pts[1]).norm() < 1e-15,
        "dwell holds the waypoint"
    );
    assert!((w.sample(2.0).position - pts[2]).norm() < 1e-15);
    assert!(
        (w.sample(10.0).position - pts[0]).norm() < 1e-15,
        "back to the start"
    );
    assert!(w.sample(0.7).velocity.norm() < 1e-15);
    check_fd(&w, 0.0, 4.0);
}

#[test]
fn circle_matches_finite_differences_and_radius() {
    let c = Circle::new(
        Vector3::new(0.3, -0.1, 0.2),
        0.15,
        nalgebra::Unit::new_normalize(Vector3::new(0.2, 0.3, 1.0)),
        Vector3::x(),
        0.4,
        1.5,
        MinJerk {
            start: 0.0,
            duration: 2.0,
        },
        Rotation3::identity(),
    );
    for k in 0..50 {
        let r = c.sample(k as f64 * 0.05);
        assert!(((r.position - c.center).norm() - 0.15).abs() < 1e-12);
    }
    check_fd(&c, 0.0, 2.2);
}

#[test]
fn orientation_error_is_the_log_map() {
    let r = Rotation3::from_euler_angles(0.3, -0.2, 0.9);
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    for angle in [1e-6, 0.1, 1.0, 2.5, 3.1] {
        let rd = Rotation3::new(axis * angle) * r;
        let e = orientation_error(&r, &rd);
        assert!((e - axis * angle).norm() < 1e-9, "angle {angle}: {e:?}");
        // first order agreement with ½ Σ n × n_d
        if angle < 0.2 {
            let c = orientation_error_cross(&r, &rd);
            assert!((c - e).norm() < angle * angle);
        }
    }
}

#[test]
fn goal_specs_from_toml_with_frame_zero() {
    let model = ntu_ideal();
    let start = Isometry3::from_parts(Translation3::new(0.5, 0.0, 0.0), UnitQuaternion::identity());
    // scenario B as data: out to the unreachable point and back, positions in frame 0
    let spec: GoalSpec = toml::from_str(
        r#"
        kind = "waypoints"
        frame = "base"
        points = [[0.70, 0.0, 0.0]]
        durations = [0.8]
        back_and_forth = true
        orientation = { matrix = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]] }
        "#,
    )
    .unwrap();
    let goal = spec.build(&model, &start).unwrap();
    let out = goal.sample(0.8);
    assert!((out.position - p0(&model, [0.70, 0.0, 0.0])).norm() < 1e-12);
    assert!((goal.sample(1.6).position - start.translation.vector).norm() < 1e-12);
    let r_star = r0(&model, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]);
    assert!((out.rotation * r_star.transpose()).angle() < 1e-12);

    // frame 0 maps to the world as rpy(−π/2, 0, 0): y0 = world −z, z0 = world +y
    let w = world_from_base(&model);
    assert!(
        (w * nalgebra::Point3::new(0.0, 1.0, 0.0) - nalgebra::Point3::new(0.0, 0.0, -1.0)).norm()
            < 1e-12
    );
    assert!(
        (w * nalgebra::Point3::new(0.0, 0.0, 1.0) - nalgebra::Point3::new(0.0, 1.0, 0.0)).norm()
            < 1e-12
    );

    let line: GoalSpec = toml::from_str(
        "kind = \"line\"\nto = [0.1, 0.2, 0.3]\nduration = 1.0\norientation = { rpy = [0.0, 0.0, 0.5] }\nto_orientation = { quaternion = [1.0, 0.0, 0.0, 0.0] }",
    )
    .unwrap();
    let g = line.build(&model, &start).unwrap();
    assert!(
        (g.sample(0.0).position - start.translation.vector).norm() < 1e-15,
        "from = start by default"
    );
    assert!(g.sample(2.0).rotation.angle() < 1e-12);

    let circle: GoalSpec = toml::from_str(
        "kind = \"circle\"\ncenter = [0.4, 0.0, 0.1]\nradius = 0.05\nduration = 2.0",
    )
    .unwrap();
    assert!(matches!(
        circle.build(&model, &start).unwrap(),
        Goal::Circle(_)
    ));
    let hold: GoalSpec = toml::from_str("kind = \"hold\"").unwrap();
    assert!(
        (hold.build(&model, &start).unwrap().sample(3.0).position - start.translation.vector)
            .norm()
            < 1e-15
    );

    // errors: unknown field, unknown frame, moving frame, bad values
    assert!(
        toml::from_str::<GoalSpec>("kind = \"line\"\nto = [0,0,0]\nduration = 1.0\nspeed = 3")
            .is_err()
    );
    assert!(toml::from_str::<GoalSpec>("kind = \"spiral\"").is_err());
    let bad_frame: GoalSpec = toml::from_str("kind = \"hold\"\nframe = \"nope\"").unwrap();
    assert!(matches!(
        bad_frame.build(&model, &start),
        Err(ControllerError::UnknownLink { .. })
    ));
    let moving: GoalSpec = toml::from_str("kind = \"hold\"\nframe = \"link3\"").unwrap();
    assert!(matches!(
        moving.build(&model, &start),
        Err(ControllerError::MovingFrame { .. })
    ));
    let neg: GoalSpec = toml::from_str("kind = \"line\"\nto = [0,0,0]\nduration = -1.0").unwrap();
    assert!(matches!(
        neg.build(&model, &start),
        Err(ControllerError::InvalidParameter {
            field: "duration",
            ..
        })
    ));
    let few: GoalSpec =
        toml::from_str("kind = \"waypoints\"\npoints = []\ndurations = [1.0]").unwrap();
    assert!(few.build(&model, &start).is_err());
}
