//! Runs the plugin-API example `crates/sim/examples/embed_in_scene.rs` (the NTU arm in a user's
//! own rapier scene under `osc_type2`, pushing a box through the shoulder singularity) and pins
//! what it shows. The example file is compiled into this test with `#[path]`, so CI exercises
//! the example's scene logic itself, not a copy (`cargo test --workspace` also builds the
//! example binary).

#[path = "../../crates/sim/examples/embed_in_scene.rs"]
mod embed_in_scene;

use singular_tests::workspace_root;

#[test]
fn embed_in_scene_pushes_the_box_through_the_singularity() {
    let urdf = workspace_root().join("robots/ntu_arm/ntu_arm.urdf");
    let r = embed_in_scene::run_scene(&urdf, 2.0, false).expect("scene runs");
    println!("{r:#?}");
    assert!(!r.non_finite, "non-finite state or command");
    // the line crosses the shoulder singular set s2 = 0
    assert!(
        r.q2_range.0 < -0.05 && r.q2_range.1 > 0.05,
        "q2 range {:?}",
        r.q2_range
    );
    // type-II handling engaged and released
    let modes: Vec<&str> = r.modes.iter().map(|m| m.2).collect();
    assert!(modes.contains(&"internal_collapsed"), "modes {modes:?}");
    assert_eq!(modes.last(), Some(&"tracking"), "modes {modes:?}");
    // tracking through the singularity while pushing (observed: RMS 0.74 mm, max 0.91 mm)
    assert!(r.rms_error < 3e-3, "RMS error {:.3} mm", r.rms_error * 1e3);
    assert!(r.max_error < 6e-3, "max error {:.3} mm", r.max_error * 1e3);
    // the hand pushed the box about 8 cm along the line (observed 79 mm); the others stay put
    assert!(
        r.hand_box_contact_steps > 500,
        "hand-box contact steps {}",
        r.hand_box_contact_steps
    );
    assert!(
        r.box_pushed_x > 0.06 && r.box_pushed_x < 0.1,
        "box pushed {:.1} mm",
        r.box_pushed_x * 1e3
    );
    assert!(
        r.others_moved < 5e-3,
        "other boxes moved {:.2} mm",
        r.others_moved * 1e3
    );
}
