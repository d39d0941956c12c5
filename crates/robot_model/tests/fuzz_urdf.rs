//! Pins that URDF loading never panics and always answers with a one-line error naming the
//! source, under random mutations of a valid URDF (a stable-toolchain fuzzer built on proptest;
//! raise `PROPTEST_CASES` for a longer campaign, e.g. `PROPTEST_CASES=20000`).

use std::path::Path;

use proptest::prelude::*;
use robot_model::{ModelOptions, RobotModel};

fn seed_text() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ntu_arm/ntu_arm.urdf");
    std::fs::read_to_string(p).expect("ntu_arm.urdf")
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, String),
    ReplaceNumber(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        Just("-0.5".to_string()),
        Just("0".to_string()),
        Just("<".to_string()),
        Just("</link>".to_string()),
        Just("<joint name=\"x\" type=\"revolute\">".to_string()),
        Just("\"".to_string()),
        "[a-z<>/=\" ]{0,12}".prop_map(|s| s),
    ];
    prop_oneof![
        (any::<usize>(), 0usize..200).prop_map(|(a, l)| Mutation::Delete(a, l)),
        (any::<usize>(), 0usize..400).prop_map(|(a, l)| Mutation::Duplicate(a, l)),
        (any::<usize>(), token.clone()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), token).prop_map(|(a, t)| Mutation::ReplaceNumber(a, t)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let len = text.len();
    let at = |a: usize| {
        let mut i = a % (len + 1);
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    match m {
        Mutation::Delete(a, l) => {
            let s = at(*a);
            let e = at((s + l).min(len));
            format!("{}{}", &text[..s], &text[e.max(s)..])
        }
        Mutation::Duplicate(a, l) => {
            let s = at(*a);
            let e = at((s + l).min(len)).max(s);
            format!("{}{}{}", &text[..e], &text[s..e], &text[e..])
        }
        Mutation::Insert(a, t) => {
            let s = at(*a);
            format!("{}{}{}", &text[..s], t, &text[s..])
        }
        Mutation::ReplaceNumber(a, t) => {
            // replace the first number at or after the position
            let s = at(*a);
            match text[s..].find(|c: char| c.is_ascii_digit()) {
                Some(off) => {
                    let start = s + off;
                    let end = text[start..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(len, |e| start + e);
                    format!("{}{}{}", &text[..start], t, &text[end..])
                }
                None => text.to_string(),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, .. ProptestConfig::default() })]
    #[test]
    fn mutated_urdf_never_panics(muts in proptest::collection::vec(mutation(), 1..4)) {
        let mut text = seed_text();
        for m in &muts {
            text = apply(&text, m);
        }
        let result = std::panic::catch_unwind(|| RobotModel::from_urdf_str(&text, "fuzz.urdf", &ModelOptions::default()));
        prop_assert!(result.is_ok(), "loader panicked");
        if let Ok(Err(e)) = result {
            let msg = e.to_string();
            prop_assert!(!msg.contains('\n'), "multi-line error: {msg}");
            prop_assert!(msg.starts_with("fuzz.urdf"), "error does not name the file: {msg}");
        }
    }
}
