//! Pins zero heap allocations per recorded sample on the recording thread after warm-up (every
//! topic, with and without contacts, compressed and stored), counted per thread by a global
//! allocator; the writer thread's allocations are measured and printed, not asserted.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Cursor;
use std::sync::atomic::{AtomicU64, Ordering};

use common::*;
use singular_record::{McapOptions, McapRecorder, Recorder};

struct Counting;
static ALL: AtomicU64 = AtomicU64::new(0);
thread_local! {
    static MINE: Cell<u64> = const { Cell::new(0) };
}
fn count() {
    ALL.fetch_add(1, Ordering::Relaxed);
    let _ = MINE.try_with(|c| c.set(c.get() + 1));
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn mine() -> u64 {
    MINE.with(Cell::get)
}

/// Records `steps`; returns (this thread's, every thread's) allocations during the samples
/// after the first `warm_up`.
fn allocations(steps: &[Step], warm_up: usize, options: McapOptions) -> (u64, u64) {
    let mut rec = McapRecorder::new(Cursor::new(Vec::with_capacity(16 << 20)), options).unwrap();
    rec.begin(&header()).unwrap();
    let (mut mine_0, mut all_0) = (0, 0);
    for (k, s) in steps.iter().enumerate() {
        if k == warm_up {
            (mine_0, all_0) = (mine(), ALL.load(Ordering::Relaxed));
        }
        rec.record(&s.sample()).unwrap();
    }
    let counts = (mine() - mine_0, ALL.load(Ordering::Relaxed) - all_0);
    rec.finish().unwrap();
    counts
}

#[test]
fn recording_thread_allocates_nothing_per_sample_after_warm_up() {
    // 6 s at 1 kHz: several chunks and flushes; contacts in every 7th step. One region
    // throughout: a region change writes a log line, whose text is formatted (allocates).
    let mut steps = run(6000, 0.001);
    for s in &mut steps {
        (s.region_code, s.region) = (0, "regular");
    }
    let warm_up = 1500;
    for (label, options) in [
        ("zstd", McapOptions::default()),
        (
            "stored, small chunks",
            McapOptions {
                compress: false,
                chunk_size: 16 * 1024,
                flush_interval_s: Some(0.1),
                ..McapOptions::default()
            },
        ),
    ] {
        let (on_caller, everywhere) = allocations(&steps, warm_up, options);
        let samples = (steps.len() - warm_up) as f64;
        println!(
            "{label}: {on_caller} allocations on the recording thread, {} on the writer thread \
             ({:.3} per sample) over {samples} samples",
            everywhere - on_caller,
            (everywhere - on_caller) as f64 / samples
        );
        assert_eq!(on_caller, 0, "{label}: the recording thread allocated");
    }
}

#[test]
fn the_counter_sees_allocations_on_this_thread() {
    let before = mine();
    let v: Vec<u64> = std::hint::black_box(vec![1, 2, 3]);
    assert!(mine() > before, "the counting allocator counts nothing");
    drop(v);
}
