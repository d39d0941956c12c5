//! Pins `Recorder::wants`: a caller that builds and records only the samples `wants` keeps
//! writes the same bytes and the same summary counts as one that offers every sample, for every
//! rate; the no-op recorder wants nothing.

mod common;

use std::io::Cursor;
use std::num::NonZeroU32;

use common::*;
use singular_record::{McapOptions, McapRecorder, RecordRate, Recorder};

fn record_asking_first(
    steps: &[Step],
    options: McapOptions,
) -> (Vec<u8>, singular_record::RecordSummary, usize) {
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), options).expect("new");
    rec.begin(&header()).unwrap();
    rec.log(0.0, singular_record::LogLevel::Info, "mode: tracking")
        .unwrap();
    let mut built = 0;
    for (k, s) in steps.iter().enumerate() {
        if rec.wants(s.t) {
            built += 1;
            rec.record(&s.sample()).unwrap();
        }
        if k == steps.len() / 3 {
            rec.log(s.t, singular_record::LogLevel::Warning, "mode: damped")
                .unwrap();
        }
    }
    let summary = rec.finish().unwrap();
    (rec.into_inner().unwrap().into_inner(), summary, built)
}

#[test]
fn asking_first_gives_the_same_file_for_every_rate() {
    let steps = run(240, 0.001);
    for rate in [
        RecordRate::EveryStep,
        RecordRate::Hz(100.0),
        RecordRate::EveryNth(NonZeroU32::new(7).unwrap()),
    ] {
        let opts = McapOptions {
            rate,
            ..McapOptions::default()
        };
        let all = record_to_vec(&steps, opts.clone());
        let (asked, summary, built) = record_asking_first(&steps, opts);
        assert!(asked == all, "{rate:?}: files differ");
        assert_eq!(summary.samples_offered, steps.len() as u64, "{rate:?}");
        assert_eq!(summary.samples_recorded, built as u64, "{rate:?}");
        if rate != RecordRate::EveryStep {
            assert!(
                built < steps.len() / 5,
                "{rate:?}: built {built} of {}",
                steps.len()
            );
        }
    }
}

#[test]
fn the_no_op_recorder_wants_nothing() {
    assert!(!().wants(0.0));
}
