//! Pins that the analysis stage does not allocate after construction: a counting global
//! allocator (this test binary only) sees zero allocations in 1000 `analyze` calls on the NTU
//! arm (warm and cold), nor in `svd_into`, `adjugate_from_svd` and `decoupled_velocity`.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use singular_analysis::*;
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn analyze_does_not_allocate() {
    let model = ntu();
    let params = AnalysisParams::for_model(&model);
    let mut kin = KinematicsData::new(&model);
    let mut data = SingularityData::new(&model, TaskSpace::full());
    let mut rng = Rng(1);
    let qs: Vec<DVector<f64>> = (0..1000)
        .map(|i| {
            if i % 10 == 0 {
                DVector::zeros(6)
            } else {
                rng.q(&model)
            }
        })
        .collect();
    let mut adj = DMatrix::zeros(6, 6);
    let mut svd = Svd::new(6, 6);
    let zeta = DVector::from_element(6, 0.3);
    let mut qd = DVector::zeros(6);
    // warm-up (first-touch of every path)
    forward_kinematics(&model, &mut kin, &qs[1]);
    tip_jacobian(&model, &mut kin);
    analyze(&model, &kin, &params, &mut data);

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for (i, q) in qs.iter().enumerate() {
        data.warm_start = i % 2 == 0;
        forward_kinematics(&model, &mut kin, q);
        tip_jacobian(&model, &mut kin);
        analyze(&model, &kin, &params, &mut data);
        svd_into(&data.task_jacobian, &mut svd);
        adjugate_from_svd(&data.report.raw, &mut adj);
        decoupled_velocity(&data.report.raw, data.report.rank, &zeta, &mut qd);
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "allocations in the analysis stage");
    assert!(data.report.sigma_min.is_finite());
}
