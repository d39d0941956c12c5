//! Pins that the minimal embedding example (`crates/sim/examples/embed_minimal.rs`, quoted in
//! the README) runs and that its ten lines of glue make the arm track the goal through the
//! shoulder singular set. The example file is compiled in with `#[path]`, so this tests the
//! example itself.

#[path = "../../crates/sim/examples/embed_minimal.rs"]
mod embed_minimal;

#[test]
fn minimal_embedding_tracks_the_line() {
    let urdf = singular_tests::workspace_root().join(embed_minimal::URDF);
    let m = embed_minimal::run(&urdf, 2.0).expect("the example runs");
    println!("{m:?}");
    assert_eq!(m.steps, 2000);
    assert!(
        m.max_error.is_finite() && m.max_error < 5e-3,
        "max tool position error {:.3} mm",
        m.max_error * 1e3
    );
    assert!(
        m.final_error < 1e-3,
        "final error {:.3} mm",
        m.final_error * 1e3
    );
}

#[test]
fn glue_is_at_most_ten_lines() {
    let text = std::fs::read_to_string(
        singular_tests::workspace_root().join("crates/sim/examples/embed_minimal.rs"),
    )
    .unwrap();
    let begin = text.find("// --- glue: begin ---").expect("begin marker");
    let end = text.find("// --- glue: end ---").expect("end marker");
    let glue: Vec<&str> = text[begin..end]
        .lines()
        .skip(1)
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("measure("))
        .collect();
    assert!(glue.len() <= 10, "{} lines of glue: {glue:#?}", glue.len());
}
