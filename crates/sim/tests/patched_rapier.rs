//! Pins: the patched rapier's in-place `MultibodyLu` (vendor/rapier3d-f64) factorises and solves
//! bit-identically to `nalgebra::LU`, which upstream rapier rebuilt twice per substep: on random,
//! rank-deficient and zero-column matrices of 1–40 rows (both the stack path and the fallback),
//! for strided right-hand sides like the rows rapier solves in place, and after a refactorisation
//! that reuses the storage.

mod common;

use common::Lcg;
use nalgebra::{DMatrix, DVector, LU};
use singular_sim::rapier::dynamics::MultibodyLu;

fn random(rng: &mut Lcg, n: usize, m: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, m, |_, _| rng.range(-2.0, 2.0))
}

/// Bit-level equality, NaN included (a singular system may leave garbage, the same garbage).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn check(lu: &mut MultibodyLu, a: &DMatrix<f64>, rhs: &DMatrix<f64>, what: &str) {
    lu.factorize(a.as_view());
    let reference = LU::new(a.clone());
    let mut ours = rhs.clone();
    let mut theirs = rhs.clone();
    let ok_ours = lu.solve_mut(&mut ours);
    let ok_theirs = reference.solve_mut(&mut theirs);
    assert_eq!(ok_ours, ok_theirs, "{what}: solvability differs");
    if ok_theirs {
        assert!(
            same_bits(ours.as_slice(), theirs.as_slice()),
            "{what}: solutions differ\nours {ours}\nnalgebra {theirs}"
        );
    }
    // A strided column: rapier solves `jacobians.rows_mut(j_id + ndofs, ndofs)` in place.
    let n = a.nrows();
    let mut long = DVector::from_fn(3 * n + 2, |i, _| i as f64 * 0.25 - 1.0);
    let mut long_ref = long.clone();
    let ok1 = lu.solve_mut(&mut long.rows_mut(n + 1, n));
    let ok2 = reference.solve_mut(&mut long_ref.rows_mut(n + 1, n));
    assert_eq!(ok1, ok2, "{what}: solvability differs on a view");
    if ok2 {
        assert!(
            same_bits(long.as_slice(), long_ref.as_slice()),
            "{what}: view solutions differ"
        );
    }
}

#[test]
fn multibody_lu_is_bit_identical_to_nalgebra_lu() {
    let mut rng = Lcg(2026);
    // One factorisation object for every case: sizes go up and down, so its storage is reused
    // and reallocated on the way.
    let mut lu = MultibodyLu::new();
    let mut cases = 0;
    for round in 0..6 {
        for n in 1..=40 {
            let a = random(&mut rng, n, n);
            let rhs = random(&mut rng, n, 1 + round % 3);
            check(&mut lu, &a, &rhs, &format!("random n={n}"));

            // An SPD matrix like the mass matrix, with a dominant diagonal (no pivoting).
            let spd = &a * a.transpose() + DMatrix::identity(n, n) * n as f64;
            check(&mut lu, &spd, &rhs, &format!("spd n={n}"));

            if n >= 2 {
                // Rank-deficient: the last row repeats the first.
                let mut def = a.clone();
                let first = def.row(0).into_owned();
                def.row_mut(n - 1).copy_from(&first);
                check(&mut lu, &def, &rhs, &format!("rank-deficient n={n}"));
                // A zero column (nalgebra skips its elimination step).
                let mut zero = a.clone();
                zero.column_mut(n / 2).fill(0.0);
                check(&mut lu, &zero, &rhs, &format!("zero column n={n}"));
            }
            cases += 1;
        }
    }
    assert_eq!(cases, 240);
    assert_eq!(lu.nrows(), 40);
}
