//! Pins that scenario parsing and validation never panic and always answer with one line naming
//! the file, under random mutations of a shipped scenario (a stable-toolchain fuzzer on
//! proptest; `PROPTEST_CASES=20000` for a longer campaign).

use std::path::Path;

use proptest::prelude::*;
use runner::Scenario;
use singular_tests::workspace_root;

fn mutate(text: &str, at: usize, len: usize, token: &str, mode: u8) -> String {
    let n = text.len();
    let mut a = at % (n + 1);
    while !text.is_char_boundary(a) {
        a -= 1;
    }
    let mut b = (a + len).min(n);
    while !text.is_char_boundary(b) {
        b -= 1;
    }
    match mode % 3 {
        0 => format!("{}{}", &text[..a], &text[b..]),
        1 => format!("{}{}{}", &text[..a], token, &text[a..]),
        _ => format!("{}{}{}", &text[..a], token, &text[b..]),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, .. ProptestConfig::default() })]
    #[test]
    fn mutated_scenarios_never_panic(
        file in prop_oneof![Just("seed000_boundary.toml"), Just("contact_wipe_table.toml"), Just("seed001_planar3r_type1.toml")],
        edits in proptest::collection::vec((any::<usize>(), 0usize..40, prop_oneof![
            Just("nan".to_string()), Just("inf".to_string()), Just("-1".to_string()), Just("0".to_string()),
            Just("1e300".to_string()), Just("[".to_string()), Just("\"".to_string()), Just("kind = \"magic\"\n".to_string()),
            Just("\n[sim]\n".to_string()), "[a-z_=\\[\\]\" .0-9]{0,10}".prop_map(|s| s)
        ], any::<u8>()), 1..4)
    ) {
        let path = workspace_root().join("scenarios").join(file);
        let mut text = std::fs::read_to_string(&path).unwrap();
        for (at, len, token, mode) in &edits {
            text = mutate(&text, *at, *len, token, *mode);
        }
        let result = std::panic::catch_unwind(|| {
            Scenario::from_str(&text, Path::new(&path)).and_then(|s| runner::check_buildable(&s).map(|_| s))
        });
        prop_assert!(result.is_ok(), "panicked");
        if let Ok(Err(e)) = result {
            let msg = e.to_string();
            prop_assert!(!msg.contains('\n'), "multi-line: {msg}");
            prop_assert!(msg.contains(".toml") || msg.contains(".urdf"), "does not name the file: {msg}");
        }
    }
}
