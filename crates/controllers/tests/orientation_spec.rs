//! Pins that a goal's `matrix` orientation reads as that rotation, in bounded time: every proper
//! signed permutation, and near rotations like the one the scenario fuzzer found, on which
//! nalgebra's `Rotation3::from_matrix` looped forever or returned another rotation.

use nalgebra::Matrix3;
use singular_control::goal::OrientationSpec;

fn read(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    *OrientationSpec::Matrix(m)
        .to_rotation()
        .unwrap_or_else(|e| panic!("{m:?}: {e}"))
        .matrix()
}

#[test]
fn every_proper_signed_permutation_reads_as_itself() {
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut proper = 0;
    for p in perms {
        for signs in 0..8u32 {
            let mut m = [[0.0; 3]; 3];
            for (r, &c) in p.iter().enumerate() {
                m[r][c] = if signs >> r & 1 == 1 { -1.0 } else { 1.0 };
            }
            let mat = Matrix3::from_fn(|i, j| m[i][j]);
            if mat.determinant() < 0.0 {
                assert!(OrientationSpec::Matrix(m).to_rotation().is_err(), "{m:?}");
                continue;
            }
            proper += 1;
            assert!((read(m) - mat).norm() < 1e-12, "{m:?} read as {}", read(m));
        }
    }
    assert_eq!(proper, 24);
}

#[test]
fn near_rotations_read_as_the_nearest_rotation() {
    // one entry of a shipped goal's matrix moved by ε: from_matrix hung at ε = 1e-8, 1e-10,
    // −1e-9 and 3e-7, and returned a rotation 2.8 away (Frobenius) at 1e-7, 1e-9 and 1e-12
    let base = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];
    for eps in [1e-7, 1e-8, 1e-9, -1e-9, 1e-10, 1e-12, 3e-7, 5e-324] {
        for i in 0..3 {
            for j in 0..3 {
                let mut m = base;
                m[i][j] += eps;
                let mat = Matrix3::from_fn(|r, c| m[r][c]);
                let r = read(m);
                assert!((r - mat).norm() < 1e-6, "{m:?} read as {r}");
                assert!(
                    (r.transpose() * r - Matrix3::identity()).norm() < 1e-14,
                    "{m:?}"
                );
                assert!((r.determinant() - 1.0).abs() < 1e-14, "{m:?}");
            }
        }
    }
}
