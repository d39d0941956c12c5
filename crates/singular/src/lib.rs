//! The subcommands of `singular` as a library: the command line (`src/main.rs`) and the Python
//! package call the same loaders, reports and error messages.

pub mod analyze;
pub mod bench_cmd;
#[cfg(feature = "live")]
pub mod live;
pub mod map_cmd;
pub mod robot_args;
pub mod scenario_cmds;
pub mod suite_cmd;
pub mod validate;
pub mod view_cmd;

/// The chain of contexts and causes joined on one line, each said once: a cause whose text its
/// wrapper already quotes (`writing /tf to X: I/O error: No space left…` over `I/O error: No
/// space left…`) is skipped.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let text = cause.to_string().replace('\n', " ");
        if msg.contains(&text) {
            continue;
        }
        if !msg.is_empty() {
            msg.push_str(": ");
        }
        msg.push_str(&text);
    }
    msg
}
