//! One-sided (Hestenes) Jacobi SVD on preallocated buffers: `(A) => (σ, U, V)`.
//!
//! The columns of the narrower side of `A` (A itself when n ≤ m, Aᵀ otherwise) are rotated in
//! pairs until they are mutually orthogonal to working precision; the product of the rotations is
//! the orthogonal factor on that side and the column norms are the singular values. One-sided
//! Jacobi has high relative accuracy: tiny singular values and their vectors come out accurate,
//! which matters at a singularity (σ ≈ 0), unlike an eigen-decomposition of JᵀJ.
//!
//! One file of about 1,000 lines (70 of them tests) on purpose: the generic kernel, the fixed
//! six-column kernel (and its AVX build) and the warm and paired entry points share one
//! preparation, one sign convention and one basis completion; split, those would become a
//! crate-wide internal API that every variant could call out of order.

use nalgebra::{DMatrix, DVector, DVectorView};

/// Singular values and vectors of one m×n matrix, descending.
///
/// Sign convention (deterministic, so directions do not flip between neighbouring
/// configurations): for every pair with σ_i above the null level
/// ([`Svd::null_level`], `2·max(m,n)·ε·σ_1`) the largest-|·| component of u_i is positive and
/// v_i follows (A v_i = σ_i u_i). For null pairs (σ_i at or below the null level) and for the
/// extra columns of U (m > n) or V (n > m), each vector is fixed by its own largest-|·|
/// component. Ties go to the first index.
#[derive(Debug, Clone)]
pub struct Svd {
    /// σ_1 ≥ … ≥ σ_k ≥ 0, k = min(m, n).
    pub sigma: DVector<f64>,
    /// m×m left singular vectors (columns), deterministic signs.
    pub u: DMatrix<f64>,
    /// n×n right singular vectors (columns), deterministic signs; columns k.. span the null space.
    pub v: DMatrix<f64>,
}

/// Maximum number of Jacobi sweeps (6×6 converges in 5–8).
#[cfg(test)]
pub static SWEEPS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
#[cfg(test)]
pub static ROTS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
const MAX_SWEEPS: usize = 40;

impl Svd {
    /// Buffers for an m×n matrix: σ = 0, U = I (m×m), V = I (n×n).
    pub fn new(m: usize, n: usize) -> Self {
        Svd {
            sigma: DVector::zeros(m.min(n)),
            u: DMatrix::identity(m, m),
            v: DMatrix::identity(n, n),
        }
    }

    /// Number of rows m of the decomposed matrix.
    pub fn nrows(&self) -> usize {
        self.u.nrows()
    }

    /// Number of columns n of the decomposed matrix.
    pub fn ncols(&self) -> usize {
        self.v.nrows()
    }

    /// Smallest singular value σ_k (0 for an empty matrix).
    pub fn sigma_min(&self) -> f64 {
        self.sigma.iter().next_back().copied().unwrap_or(0.0)
    }

    /// Largest singular value σ_1 (0 for an empty matrix).
    pub fn sigma_max(&self) -> f64 {
        self.sigma.iter().next().copied().unwrap_or(0.0)
    }

    /// Numerical rank: the number of σ_i > `tol` · max(1, σ_1).
    pub fn rank(&self, tol: f64) -> usize {
        let cut = tol * self.sigma_max().max(1.0);
        self.sigma.iter().filter(|s| **s > cut).count()
    }

    /// Level at or below which a singular value is treated as an exact zero by the sign
    /// convention and the basis completion: `2·max(m, n)·ε·σ_1`.
    pub fn null_level(&self) -> f64 {
        null_level(self.sigma_max(), self.nrows().max(self.ncols()))
    }

    /// Task directions u_i for i in `from..m` (columns of U). With `from` = rank these span the
    /// directions the task cannot move in (the left null space at a singularity).
    pub fn task_directions(&self, from: usize) -> impl Iterator<Item = DVectorView<'_, f64>> + '_ {
        (from..self.u.ncols()).map(move |i| self.u.column(i))
    }

    /// Joint directions v_i for i in `from..n` (columns of V). With `from` = rank these span the
    /// null space (self-motion) of the matrix.
    pub fn joint_directions(&self, from: usize) -> impl Iterator<Item = DVectorView<'_, f64>> + '_ {
        (from..self.v.ncols()).map(move |i| self.v.column(i))
    }

    /// Singular triples `(σ_i, u_i, v_i)` for i in `from..k`. With `from` = rank these are the
    /// vanishing singular values with their singular task and null joint directions.
    pub fn singular_triples(
        &self,
        from: usize,
    ) -> impl Iterator<Item = (f64, DVectorView<'_, f64>, DVectorView<'_, f64>)> + '_ {
        (from..self.sigma.len()).map(move |i| {
            (
                self.sigma.get(i).copied().unwrap_or(0.0),
                self.u.column(i),
                self.v.column(i),
            )
        })
    }

    /// Flips singular pairs so that they point the same way as in `reference` (an SVD of a
    /// nearby matrix of the same shape): a pair with σ_i above the null level is flipped when
    /// u_i·u_i^ref < 0; below it, u_i and v_i are aligned independently. Use it to follow
    /// directions continuously through a sign change of det J. Shapes that differ are left alone.
    pub fn align_signs(&mut self, reference: &Svd) {
        if self.u.shape() != reference.u.shape() || self.v.shape() != reference.v.shape() {
            return;
        }
        let null = self.null_level();
        let k = self.sigma.len();
        for i in 0..self.u.ncols().max(self.v.ncols()) {
            let du = col_dot(&self.u, &reference.u, i);
            let dv = col_dot(&self.v, &reference.v, i);
            let coupled = i < k && self.sigma.get(i).is_some_and(|s| *s > null);
            if coupled {
                if du < 0.0 {
                    negate_column(&mut self.u, i);
                    negate_column(&mut self.v, i);
                }
            } else {
                if du < 0.0 {
                    negate_column(&mut self.u, i);
                }
                if dv < 0.0 {
                    negate_column(&mut self.v, i);
                }
            }
        }
    }
}

fn col_dot(a: &DMatrix<f64>, b: &DMatrix<f64>, i: usize) -> f64 {
    if i >= a.ncols() || i >= b.ncols() {
        return 0.0;
    }
    a.column(i).dot(&b.column(i))
}

fn negate_column(a: &mut DMatrix<f64>, i: usize) {
    if i < a.ncols() {
        a.column_mut(i).neg_mut();
    }
}

fn null_level(sigma_max: f64, dim: usize) -> f64 {
    2.0 * dim as f64 * f64::EPSILON * sigma_max
}

/// `(A) => (σ, U, V)`: one-sided Jacobi SVD of `a` (m×n) into `out`, descending, with the sign
/// convention of [`Svd`].
///
/// No allocation when `out` was made by [`Svd::new`]`(m, n)` (otherwise its buffers are resized
/// once); never panics. Non-finite entries of `a` are read as 0. Accuracy: σ_i to about
/// `max(m,n)·ε·σ_1` absolutely, and to high relative accuracy for well-scaled columns; U and V
/// orthonormal to ~1e-15. Vanishing singular values get exact zeros' vectors: the missing columns
/// of U (left null space) and V (null space) are completed deterministically by Gram–Schmidt
/// against the unit vectors.
pub fn svd_into(a: &DMatrix<f64>, out: &mut Svd) {
    let Some(prep) = prepare(a, None, out) else {
        return;
    };
    run_single(out, &prep);
    finish(out, &prep);
}

/// `(A, B) => (SVD A, SVD B)`: [`svd_into`] of two matrices at once. For two 6×6 matrices the
/// Jacobi sweeps of both run in lockstep, so their dependency chains overlap (about 1.8× the
/// time of one instead of 2× on an idle core); results are bit-identical to two [`svd_into`]
/// calls.
pub fn svd_pair_into(a: &DMatrix<f64>, b: &DMatrix<f64>, out_a: &mut Svd, out_b: &mut Svd) {
    pair_impl(a, b, out_a, out_b, Start::Cold);
}

/// `(A, B, previous SVDs) => (SVD A, SVD B)`: [`svd_pair_into`] with each decomposition started
/// from the V already in its `out` (the previous control step's, for a nearby configuration):
/// about half the rotations of a cold start along a 1 kHz trajectory. Same contract as
/// [`svd_into`]; the result depends on the previous V only through rounding and, for repeated
/// singular values, through the basis chosen inside their subspace. Wide matrices (n > m), and
/// an `out` whose V is not a plausible orthogonal matrix, start cold.
pub fn svd_pair_update_into(a: &DMatrix<f64>, b: &DMatrix<f64>, out_a: &mut Svd, out_b: &mut Svd) {
    pair_impl(a, b, out_a, out_b, Start::Previous);
}

/// `(A, previous SVD) => SVD A`: [`svd_into`] started from the V already in `out`
/// (see [`svd_pair_update_into`]).
pub fn svd_update_into(a: &DMatrix<f64>, out: &mut Svd) {
    let Some(prep) = prepare_mode(a, Start::Previous, out) else {
        return;
    };
    run_single(out, &prep);
    finish(out, &prep);
}

fn run_single(out: &mut Svd, prep: &Prep) {
    let (work, acc, norms) = sides(out, prep.tall);
    if (prep.rows, prep.cols) == (6, 6) {
        let mut fa = Fixed6::load(work, acc);
        jacobi6(&mut fa, None);
        fa.store(work, acc);
    } else {
        jacobi(work, prep.rows, acc, prep.cols, norms);
    }
}

fn pair_impl(a: &DMatrix<f64>, b: &DMatrix<f64>, out_a: &mut Svd, out_b: &mut Svd, start: Start) {
    let pa = prepare_mode(a, start, out_a);
    let pb = prepare_mode(b, start, out_b);
    match (pa, pb) {
        (Some(pa), Some(pb)) if (pa.rows, pa.cols, pb.rows, pb.cols) == (6, 6, 6, 6) => {
            let (wa, aa, _) = sides(out_a, pa.tall);
            let (wb, ab, _) = sides(out_b, pb.tall);
            let mut fa = Fixed6::load(wa, aa);
            let mut fb = Fixed6::load(wb, ab);
            jacobi6(&mut fa, Some(&mut fb));
            fa.store(wa, aa);
            fb.store(wb, ab);
            finish(out_a, &pa);
            finish(out_b, &pb);
        }
        (pa, pb) => {
            if let Some(pa) = pa {
                run_single(out_a, &pa);
                finish(out_a, &pa);
            }
            if let Some(pb) = pb {
                run_single(out_b, &pb);
                finish(out_b, &pb);
            }
        }
    }
}

/// `(A, V₀) => (σ, U, V)`: [`svd_into`] started from the orthogonal n×n `v0` (e.g. the V of a
/// nearby matrix): the sweeps run on `A V₀` with V accumulated from `V₀`, which typically needs
/// a third fewer rotations. Only for n ≤ m (otherwise, or when `v0` has the wrong shape, this is
/// [`svd_into`]). The result satisfies the same contract; it differs from the cold start only in
/// rounding and, for repeated singular values, in the basis chosen inside their subspace.
pub fn svd_warm_into(a: &DMatrix<f64>, v0: &DMatrix<f64>, out: &mut Svd) {
    let (m, n) = a.shape();
    if n > m || v0.shape() != (n, n) {
        svd_into(a, out);
        return;
    }
    let Some(prep) = prepare(a, Some(v0), out) else {
        return;
    };
    run_single(out, &prep);
    finish(out, &prep);
}

/// Shape and scaling of one decomposition in flight.
struct Prep {
    tall: bool,
    rows: usize,
    cols: usize,
    scale: f64,
}

/// The rotated (work) side, the accumulated side and the σ buffer (norm scratch).
fn sides(out: &mut Svd, tall: bool) -> (&mut [f64], &mut [f64], &mut [f64]) {
    let sigma = out.sigma.as_mut_slice();
    if tall {
        (out.u.as_mut_slice(), out.v.as_mut_slice(), sigma)
    } else {
        (out.v.as_mut_slice(), out.u.as_mut_slice(), sigma)
    }
}

/// Sizes `out`, copies A (or Aᵀ, or A V₀) into the first columns of the wider factor, sets the
/// accumulated factor to I (or V₀), pre-scales by a power of two. `None` for an empty matrix
/// (then `out` is already final).
fn prepare(a: &DMatrix<f64>, v0: Option<&DMatrix<f64>>, out: &mut Svd) -> Option<Prep> {
    prepare_mode(a, v0.map_or(Start::Cold, Start::From), out)
}

/// How the sweeps start.
#[derive(Clone, Copy)]
enum Start<'a> {
    /// From V = I.
    Cold,
    /// From a given orthogonal V₀ (tall matrices only).
    From(&'a DMatrix<f64>),
    /// From the V already in `out` (tall matrices only; V = I is the cold start).
    Previous,
}

fn prepare_mode(a: &DMatrix<f64>, start: Start<'_>, out: &mut Svd) -> Option<Prep> {
    let (m, n) = a.shape();
    let k = m.min(n);
    let mut start = start;
    if out.u.shape() != (m, m) {
        out.u.resize_mut(m, m, 0.0);
    }
    if out.v.shape() != (n, n) {
        out.v.resize_mut(n, n, 0.0);
        start = Start::Cold;
    }
    if out.sigma.len() != k {
        out.sigma.resize_vertically_mut(k, 0.0);
    }
    if k == 0 {
        out.u.fill_with_identity();
        out.v.fill_with_identity();
        return None;
    }
    // the narrower side is rotated in place, inside the first k columns of its own square factor
    let tall = n <= m;
    let (rows, cols) = if tall { (m, n) } else { (n, m) };
    if let Start::Previous = start {
        // only a sane previous V (unit columns, finite) is worth starting from
        let sane = tall
            && out
                .v
                .column_iter()
                .all(|c| (c.norm_squared() - 1.0).abs() < 1e-10);
        if !sane {
            start = Start::Cold;
        }
    }
    let (work, acc, _) = sides(out, tall);
    match start {
        Start::Previous if rows == 6 && cols == 6 => {
            // fixed-size work = A V (V already in acc)
            let mut ac = [[0.0f64; 6]; 6];
            for (col, src) in ac.iter_mut().zip(a.as_slice().chunks_exact(6)) {
                for (d, x) in col.iter_mut().zip(src) {
                    *d = if x.is_finite() { *x } else { 0.0 };
                }
            }
            for (wcol, vcol) in work.chunks_exact_mut(6).zip(acc.chunks_exact(6)) {
                let mut w = [0.0f64; 6];
                for (acol, f) in ac.iter().zip(vcol) {
                    for (wr, x) in w.iter_mut().zip(acol) {
                        *wr += x * f;
                    }
                }
                wcol.copy_from_slice(&w);
            }
        }
        Start::Previous => {
            // work = A V (V already in acc)
            for (j, wcol) in work.chunks_exact_mut(rows).take(cols).enumerate() {
                wcol.iter_mut().for_each(|w| *w = 0.0);
                let vcol = acc.get(j * cols..(j + 1) * cols).unwrap_or(&[]);
                for (acol, f) in a.as_slice().chunks_exact(rows).zip(vcol) {
                    for (w, x) in wcol.iter_mut().zip(acol) {
                        *w += if x.is_finite() { *x } else { 0.0 } * f;
                    }
                }
            }
        }
        Start::From(v0) if tall => {
            // work = A V₀ (column j = Σ_i a_i v0_ij), acc = V₀
            for (j, wcol) in work.chunks_exact_mut(rows).take(cols).enumerate() {
                wcol.iter_mut().for_each(|w| *w = 0.0);
                for (i, acol) in a.as_slice().chunks_exact(rows).enumerate() {
                    let f = v0.get((i, j)).copied().unwrap_or(0.0);
                    for (w, x) in wcol.iter_mut().zip(acol) {
                        *w += if x.is_finite() { *x } else { 0.0 } * f;
                    }
                }
            }
            for (d, x) in acc.iter_mut().zip(v0.as_slice()) {
                *d = *x;
            }
        }
        _ => {
            if tall {
                for (w, x) in work.iter_mut().zip(a.as_slice()) {
                    *w = if x.is_finite() { *x } else { 0.0 };
                }
            } else {
                // work column i (length n) = row i of a
                for (i, wcol) in work.chunks_exact_mut(rows).take(cols).enumerate() {
                    for (j, w) in wcol.iter_mut().enumerate() {
                        let x = a.get((i, j)).copied().unwrap_or(0.0);
                        *w = if x.is_finite() { x } else { 0.0 };
                    }
                }
            }
            // accumulated factor = I
            for (j, col) in acc.chunks_exact_mut(cols).enumerate() {
                for (i, x) in col.iter_mut().enumerate() {
                    *x = if i == j { 1.0 } else { 0.0 };
                }
            }
        }
    }
    // power-of-two pre-scaling (exact) keeps squared norms far from overflow and underflow
    let amax = work
        .iter()
        .take(rows * cols)
        .fold(0.0f64, |mx, x| mx.max(x.abs()));
    let scale = if amax > 2f64.powi(100) || (amax > 0.0 && amax < 2f64.powi(-100)) {
        2f64.powi(-(amax.log2().round() as i32))
    } else {
        1.0
    };
    if scale != 1.0 {
        work.iter_mut().take(rows * cols).for_each(|x| *x *= scale);
    }
    Some(Prep {
        tall,
        rows,
        cols,
        scale,
    })
}

/// σ from the rotated columns, sort descending, normalise into U (or V), complete the bases,
/// apply the sign convention.
fn finish(out: &mut Svd, prep: &Prep) {
    let Prep {
        tall,
        rows,
        cols,
        scale,
    } = *prep;
    {
        let (work, acc, norms) = sides(out, tall);
        for (s, wcol) in norms.iter_mut().zip(work.chunks_exact(rows)) {
            *s = dot(wcol, wcol).sqrt();
        }
        // selection sort (k ≤ 6 typically)
        for i in 0..cols {
            let mut best = i;
            let mut best_val = norms.get(i).copied().unwrap_or(0.0);
            for (j, s) in norms.iter().enumerate().skip(i + 1) {
                if *s > best_val {
                    best = j;
                    best_val = *s;
                }
            }
            if best != i {
                norms.swap(i, best);
                swap_columns(work, rows, i, best);
                swap_columns(acc, cols, i, best);
            }
        }
        // normalise the non-null columns, complete the rest of the rows×rows factor
        let null = null_level(norms.first().copied().unwrap_or(0.0), rows);
        let mut valid = 0;
        for (s, wcol) in norms.iter().zip(work.chunks_exact_mut(rows)) {
            if *s > null && *s > 0.0 {
                let inv = 1.0 / *s;
                wcol.iter_mut().for_each(|x| *x *= inv);
                valid += 1;
            } else {
                break;
            }
        }
        if scale != 1.0 {
            norms.iter_mut().for_each(|s| *s /= scale);
        }
        // re-orthogonalise small (but non-null) columns once: cheap insurance for near-singular A
        let small = 1e-8 * norms.first().copied().unwrap_or(0.0);
        for j in 0..valid {
            if norms.get(j).is_some_and(|s| *s < small) {
                reorthogonalize(work, rows, j);
            }
        }
        complete_basis(work, rows, valid);
    }
    apply_sign_convention(out);
}

/// Cyclic one-sided Jacobi on `cols` columns of length `rows` in `work`, accumulating the
/// rotations in the `cols`×`cols` matrix `acc` (identity on entry). `norms` is scratch (len cols).
fn jacobi(work: &mut [f64], rows: usize, acc: &mut [f64], cols: usize, norms: &mut [f64]) {
    let tol = (rows as f64).sqrt() * f64::EPSILON;
    for _sweep in 0..MAX_SWEEPS {
        #[cfg(test)]
        SWEEPS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        for (nrm, wcol) in norms.iter_mut().zip(work.chunks_exact(rows)) {
            *nrm = dot(wcol, wcol);
        }
        let mut rotated = false;
        for p in 0..cols {
            for q in (p + 1)..cols {
                let (Some(&alpha), Some(&beta)) = (norms.get(p), norms.get(q)) else {
                    return;
                };
                let Some((wp, wq)) = two_columns(work, rows, p, q) else {
                    return;
                };
                let gamma = dot(wp, wq);
                if gamma * gamma <= tol * tol * (alpha * beta) {
                    continue;
                }
                rotated = true;
                #[cfg(test)]
                ROTS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let (c, s, tg) = rotation(alpha, beta, gamma);
                rotate(wp, wq, c, s);
                let mut a_new = alpha - tg;
                let mut b_new = beta + tg;
                // a norm that shrank a lot lost digits to cancellation: recompute it
                if a_new < 0.25 * alpha {
                    a_new = dot(wp, wp);
                }
                if b_new < 0.25 * beta {
                    b_new = dot(wq, wq);
                }
                if let Some((ap, aq)) = two_columns(acc, cols, p, q) {
                    rotate(ap, aq, c, s);
                }
                if let Some(x) = norms.get_mut(p) {
                    *x = a_new;
                }
                if let Some(x) = norms.get_mut(q) {
                    *x = b_new;
                }
            }
        }
        if !rotated {
            break;
        }
    }
}

/// Jacobi rotation `(c, s, t·γ)` that orthogonalises two columns with squared norms α, β and
/// inner product γ ≠ 0 (the smaller angle, |t| ≤ 1, t = s/c). With τ = β − α,
/// r = sqrt(τ² + 4γ²), D = |τ| + r: t = sgn(τ)·2γ/D and 1 + t² = 2r/D, so
/// `c = D/sqrt(2rD)`, `s = sgn(τ)·2γ/sqrt(2rD)`, `t·γ = sgn(τ)·2γ²/D` (one division less on
/// the dependency chain than the textbook form).
#[inline(always)]
fn rotation(alpha: f64, beta: f64, gamma: f64) -> (f64, f64, f64) {
    let tau = beta - alpha;
    // no overflow: svd_into pre-scales the matrix to max |a_ij| ≤ 2^100
    let g2 = if tau >= 0.0 {
        2.0 * gamma
    } else {
        -2.0 * gamma
    };
    if g2.abs() <= 1e-8 * tau.abs() {
        // small angle (late sweeps, warm starts): t = 2γ/(2|τ|) with t² < ε/2, so c = 1 exactly
        // and c² + s² = 1 in floating point: one division on the chain instead of two roots
        let t = g2 / (2.0 * tau.abs());
        return (1.0, t, t * gamma);
    }
    let r = (tau * tau + g2 * g2).sqrt();
    let d = tau.abs() + r;
    let h = 1.0 / (2.0 * r * d).sqrt();
    (d * h, g2 * h, g2 * gamma / d)
}

/// Squared column norms, rotation state of one 6×6 problem in the fixed-size kernel.
struct Fixed6 {
    work: [[f64; 6]; 6],
    acc: [[f64; 6]; 6],
    norms: [f64; 6],
}

impl Fixed6 {
    fn load(work: &[f64], acc: &[f64]) -> Self {
        let mut f = Fixed6 {
            work: [[0.0; 6]; 6],
            acc: [[0.0; 6]; 6],
            norms: [0.0; 6],
        };
        for (col, src) in f.work.iter_mut().zip(work.chunks_exact(6)) {
            col.copy_from_slice(src);
        }
        for (col, src) in f.acc.iter_mut().zip(acc.chunks_exact(6)) {
            col.copy_from_slice(src);
        }
        f
    }

    fn store(&self, work: &mut [f64], acc: &mut [f64]) {
        for (col, dst) in self.work.iter().zip(work.chunks_exact_mut(6)) {
            dst.copy_from_slice(col);
        }
        for (col, dst) in self.acc.iter().zip(acc.chunks_exact_mut(6)) {
            dst.copy_from_slice(col);
        }
    }
}

/// The 6×6 kernel of [`jacobi`] for one or two independent problems run in lockstep.
///
/// On x86-64 CPUs with AVX the same code runs compiled for AVX (three-operand VEX encoding and
/// 4-wide registers: fewer instructions). No FMA is enabled, so both paths perform the same IEEE
/// operations in the same order and give bit-identical results.
fn jacobi6(a: &mut Fixed6, b: Option<&mut Fixed6>) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: `jacobi6_avx` requires only the AVX target feature, which the running CPU
            // has (checked on the line above).
            unsafe { jacobi6_avx(a, b) };
            return;
        }
    }
    jacobi6_body(a, b);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn jacobi6_avx(a: &mut Fixed6, b: Option<&mut Fixed6>) {
    jacobi6_body(a, b);
}

/// One rotation of the 6×6 kernel on named columns (sets `$rot` when it rotated).
macro_rules! pair6 {
    ($wp:ident, $wq:ident, $ap:ident, $aq:ident, $np:ident, $nq:ident, $tol2:ident, $rot:ident) => {{
        let (alpha, beta) = (*$np, *$nq);
        let gamma = dot6($wp, $wq);
        if gamma * gamma > $tol2 * (alpha * beta) {
            $rot = true;
            #[cfg(test)]
            ROTS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let (c, s, tg) = rotation(alpha, beta, gamma);
            rotate6($wp, $wq, c, s);
            rotate6($ap, $aq, c, s);
            let a_new = alpha - tg;
            let b_new = beta + tg;
            // a norm that shrank a lot lost digits to cancellation: recompute it
            *$np = if a_new < 0.25 * alpha {
                dot6($wp, $wp)
            } else {
                a_new
            };
            *$nq = if b_new < 0.25 * beta {
                dot6($wq, $wq)
            } else {
                b_new
            };
        }
    }};
}

/// Fresh squared norms of six named columns.
macro_rules! refresh6 {
    ($($w:ident),+; $($n:ident),+) => {{
        $( *$n = dot6($w, $w); )+
    }};
}

#[inline(always)]
fn jacobi6_body(a: &mut Fixed6, b: Option<&mut Fixed6>) {
    let tol = 6f64.sqrt() * f64::EPSILON;
    let tol2 = tol * tol;
    let Fixed6 { work, acc, norms } = a;
    let [w0, w1, w2, w3, w4, w5] = work;
    let [a0, a1, a2, a3, a4, a5] = acc;
    let [n0, n1, n2, n3, n4, n5] = norms;
    let Some(b) = b else {
        for _ in 0..MAX_SWEEPS {
            #[cfg(test)]
            SWEEPS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            refresh6!(w0, w1, w2, w3, w4, w5; n0, n1, n2, n3, n4, n5);
            let mut rot = false;
            // round-robin (circle method): five rounds of three disjoint pairs
            pair6!(w0, w5, a0, a5, n0, n5, tol2, rot);
            pair6!(w1, w4, a1, a4, n1, n4, tol2, rot);
            pair6!(w2, w3, a2, a3, n2, n3, tol2, rot);
            pair6!(w0, w4, a0, a4, n0, n4, tol2, rot);
            pair6!(w3, w5, a3, a5, n3, n5, tol2, rot);
            pair6!(w1, w2, a1, a2, n1, n2, tol2, rot);
            pair6!(w0, w3, a0, a3, n0, n3, tol2, rot);
            pair6!(w2, w4, a2, a4, n2, n4, tol2, rot);
            pair6!(w1, w5, a1, a5, n1, n5, tol2, rot);
            pair6!(w0, w2, a0, a2, n0, n2, tol2, rot);
            pair6!(w1, w3, a1, a3, n1, n3, tol2, rot);
            pair6!(w4, w5, a4, a5, n4, n5, tol2, rot);
            pair6!(w0, w1, a0, a1, n0, n1, tol2, rot);
            pair6!(w2, w5, a2, a5, n2, n5, tol2, rot);
            pair6!(w3, w4, a3, a4, n3, n4, tol2, rot);
            if !rot {
                break;
            }
        }
        return;
    };
    let Fixed6 { work, acc, norms } = b;
    let [x0, x1, x2, x3, x4, x5] = work;
    let [b0, b1, b2, b3, b4, b5] = acc;
    let [m0, m1, m2, m3, m4, m5] = norms;
    let (mut live_a, mut live_b) = (true, true);
    for _ in 0..MAX_SWEEPS {
        #[cfg(test)]
        SWEEPS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if live_a {
            refresh6!(w0, w1, w2, w3, w4, w5; n0, n1, n2, n3, n4, n5);
        }
        if live_b {
            refresh6!(x0, x1, x2, x3, x4, x5; m0, m1, m2, m3, m4, m5);
        }
        let (mut rot_a, mut rot_b) = (false, false);
        if live_a {
            pair6!(w0, w5, a0, a5, n0, n5, tol2, rot_a);
        }
        if live_b {
            pair6!(x0, x5, b0, b5, m0, m5, tol2, rot_b);
        }
        if live_a {
            pair6!(w1, w4, a1, a4, n1, n4, tol2, rot_a);
        }
        if live_b {
            pair6!(x1, x4, b1, b4, m1, m4, tol2, rot_b);
        }
        if live_a {
            pair6!(w2, w3, a2, a3, n2, n3, tol2, rot_a);
        }
        if live_b {
            pair6!(x2, x3, b2, b3, m2, m3, tol2, rot_b);
        }
        if live_a {
            pair6!(w0, w4, a0, a4, n0, n4, tol2, rot_a);
        }
        if live_b {
            pair6!(x0, x4, b0, b4, m0, m4, tol2, rot_b);
        }
        if live_a {
            pair6!(w3, w5, a3, a5, n3, n5, tol2, rot_a);
        }
        if live_b {
            pair6!(x3, x5, b3, b5, m3, m5, tol2, rot_b);
        }
        if live_a {
            pair6!(w1, w2, a1, a2, n1, n2, tol2, rot_a);
        }
        if live_b {
            pair6!(x1, x2, b1, b2, m1, m2, tol2, rot_b);
        }
        if live_a {
            pair6!(w0, w3, a0, a3, n0, n3, tol2, rot_a);
        }
        if live_b {
            pair6!(x0, x3, b0, b3, m0, m3, tol2, rot_b);
        }
        if live_a {
            pair6!(w2, w4, a2, a4, n2, n4, tol2, rot_a);
        }
        if live_b {
            pair6!(x2, x4, b2, b4, m2, m4, tol2, rot_b);
        }
        if live_a {
            pair6!(w1, w5, a1, a5, n1, n5, tol2, rot_a);
        }
        if live_b {
            pair6!(x1, x5, b1, b5, m1, m5, tol2, rot_b);
        }
        if live_a {
            pair6!(w0, w2, a0, a2, n0, n2, tol2, rot_a);
        }
        if live_b {
            pair6!(x0, x2, b0, b2, m0, m2, tol2, rot_b);
        }
        if live_a {
            pair6!(w1, w3, a1, a3, n1, n3, tol2, rot_a);
        }
        if live_b {
            pair6!(x1, x3, b1, b3, m1, m3, tol2, rot_b);
        }
        if live_a {
            pair6!(w4, w5, a4, a5, n4, n5, tol2, rot_a);
        }
        if live_b {
            pair6!(x4, x5, b4, b5, m4, m5, tol2, rot_b);
        }
        if live_a {
            pair6!(w0, w1, a0, a1, n0, n1, tol2, rot_a);
        }
        if live_b {
            pair6!(x0, x1, b0, b1, m0, m1, tol2, rot_b);
        }
        if live_a {
            pair6!(w2, w5, a2, a5, n2, n5, tol2, rot_a);
        }
        if live_b {
            pair6!(x2, x5, b2, b5, m2, m5, tol2, rot_b);
        }
        if live_a {
            pair6!(w3, w4, a3, a4, n3, n4, tol2, rot_a);
        }
        if live_b {
            pair6!(x3, x4, b3, b4, m3, m4, tol2, rot_b);
        }
        live_a = rot_a;
        live_b = rot_b;
        if !live_a && !live_b {
            break;
        }
    }
}

#[inline(always)]
fn dot6(x: &[f64; 6], y: &[f64; 6]) -> f64 {
    // two lanes (even, odd) so that the vectoriser maps them onto one 2-wide register
    let l0 = x[0] * y[0] + x[2] * y[2] + x[4] * y[4];
    let l1 = x[1] * y[1] + x[3] * y[3] + x[5] * y[5];
    l0 + l1
}

#[inline(always)]
fn rotate6(x: &mut [f64; 6], y: &mut [f64; 6], c: f64, s: f64) {
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let (xa, yb) = (*a, *b);
        *a = c * xa - s * yb;
        *b = s * xa + c * yb;
    }
}

/// Columns p < q (length `len`) of a column-major buffer, both mutable.
#[inline]
fn two_columns(
    buf: &mut [f64],
    len: usize,
    p: usize,
    q: usize,
) -> Option<(&mut [f64], &mut [f64])> {
    let (a, b) = buf.split_at_mut_checked(q * len)?;
    let x = a.get_mut(p * len..(p + 1) * len)?;
    let y = b.get_mut(..len)?;
    Some((x, y))
}

#[inline]
fn swap_columns(buf: &mut [f64], len: usize, i: usize, j: usize) {
    let (p, q) = if i < j { (i, j) } else { (j, i) };
    if p == q {
        return;
    }
    if let Some((x, y)) = two_columns(buf, len, p, q) {
        x.swap_with_slice(y);
    }
}

/// x·y, with a fully unrolled path for length 6.
#[inline(always)]
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    if let (Ok(x), Ok(y)) = (<&[f64; 6]>::try_from(x), <&[f64; 6]>::try_from(y)) {
        return (x[0] * y[0] + x[1] * y[1])
            + (x[2] * y[2] + x[3] * y[3])
            + (x[4] * y[4] + x[5] * y[5]);
    }
    let mut s0 = 0.0;
    let mut s1 = 0.0;
    let mut xs = x.chunks_exact(2);
    let mut ys = y.chunks_exact(2);
    for (a, b) in (&mut xs).zip(&mut ys) {
        if let (Some(a0), Some(a1), Some(b0), Some(b1)) = (a.first(), a.get(1), b.first(), b.get(1))
        {
            s0 += a0 * b0;
            s1 += a1 * b1;
        }
    }
    for (a, b) in xs.remainder().iter().zip(ys.remainder()) {
        s0 += a * b;
    }
    s0 + s1
}

/// (x, y) ← (c x − s y, s x + c y), with a fully unrolled path for length 6.
#[inline(always)]
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    if let (Ok(x), Ok(y)) = (
        <&mut [f64; 6]>::try_from(&mut *x),
        <&mut [f64; 6]>::try_from(&mut *y),
    ) {
        for i in 0..6 {
            let (a, b) = (x[i], y[i]);
            x[i] = c * a - s * b;
            y[i] = s * a + c * b;
        }
        return;
    }
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let (xa, yb) = (*a, *b);
        *a = c * xa - s * yb;
        *b = s * xa + c * yb;
    }
}

/// One Gram–Schmidt pass of column j against columns 0..j, then renormalisation.
fn reorthogonalize(buf: &mut [f64], len: usize, j: usize) {
    for i in 0..j {
        let Some((ci, cj)) = two_columns(buf, len, i, j) else {
            return;
        };
        let d = dot(ci, cj);
        cj.iter_mut().zip(ci.iter()).for_each(|(x, y)| *x -= d * y);
    }
    if let Some(cj) = buf.get_mut(j * len..(j + 1) * len) {
        let nrm = dot(cj, cj).sqrt();
        if nrm > 0.0 {
            cj.iter_mut().for_each(|x| *x /= nrm);
        }
    }
}

/// Completes columns `from..len` of the len×len column-major `buf` (columns 0..from orthonormal)
/// to an orthonormal basis: each new column is the unit vector e_t least covered by the columns
/// so far, orthogonalised twice and normalised. Deterministic.
fn complete_basis(buf: &mut [f64], len: usize, from: usize) {
    for j in from..len {
        let Some((done, rest)) = buf.split_at_mut_checked(j * len) else {
            return;
        };
        let Some(col) = rest.get_mut(..len) else {
            return;
        };
        // pick the unit vector with the smallest squared projection onto the columns so far
        let mut best_t = 0;
        let mut best_cover = f64::INFINITY;
        for t in 0..len {
            let cover: f64 = done
                .chunks_exact(len)
                .map(|c| c.get(t).map_or(0.0, |x| x * x))
                .sum();
            if cover < best_cover - 1e-12 {
                best_cover = cover;
                best_t = t;
            }
        }
        col.iter_mut().for_each(|x| *x = 0.0);
        if let Some(x) = col.get_mut(best_t) {
            *x = 1.0;
        }
        for _ in 0..2 {
            for c in done.chunks_exact(len) {
                let d = dot(c, col);
                col.iter_mut().zip(c).for_each(|(x, y)| *x -= d * y);
            }
        }
        let nrm = dot(col, col).sqrt();
        if nrm > 0.0 {
            col.iter_mut().for_each(|x| *x /= nrm);
        }
    }
}

/// Index and sign of the first largest-|·| entry.
#[inline]
fn dominant_sign(x: &[f64]) -> f64 {
    let mut best = 0.0f64;
    let mut sign = 1.0;
    for v in x {
        if v.abs() > best {
            best = v.abs();
            sign = if *v < 0.0 { -1.0 } else { 1.0 };
        }
    }
    sign
}

fn apply_sign_convention(out: &mut Svd) {
    let m = out.u.nrows();
    let n = out.v.nrows();
    let k = out.sigma.len();
    let null = null_level(out.sigma.iter().next().copied().unwrap_or(0.0), m.max(n));
    let u = out.u.as_mut_slice();
    let v = out.v.as_mut_slice();
    let mut ucols = u.chunks_exact_mut(m.max(1));
    let mut vcols = v.chunks_exact_mut(n.max(1));
    for i in 0..m.max(n) {
        let ucol = if i < m { ucols.next() } else { None };
        let vcol = if i < n { vcols.next() } else { None };
        let coupled = i < k && out.sigma.get(i).is_some_and(|s| *s > null);
        match (ucol, vcol) {
            (Some(uc), Some(vc)) if coupled => {
                if dominant_sign(uc) < 0.0 {
                    uc.iter_mut().for_each(|x| *x = -*x);
                    vc.iter_mut().for_each(|x| *x = -*x);
                }
            }
            (uc, vc) => {
                if let Some(uc) = uc {
                    if dominant_sign(uc) < 0.0 {
                        uc.iter_mut().for_each(|x| *x = -*x);
                    }
                }
                if let Some(vc) = vc {
                    if dominant_sign(vc) < 0.0 {
                        vc.iter_mut().for_each(|x| *x = -*x);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(a: &DMatrix<f64>) {
        let (m, n) = a.shape();
        let mut s = Svd::new(m, n);
        svd_into(a, &mut s);
        let k = m.min(n);
        let mut sig = DMatrix::zeros(m, n);
        for i in 0..k {
            sig[(i, i)] = s.sigma[i];
        }
        let rec = &s.u * sig * s.v.transpose();
        let scale = a.norm().max(1.0);
        assert!((rec - a).norm() < 1e-13 * scale, "reconstruction {m}×{n}");
        assert!((s.u.transpose() * &s.u - DMatrix::identity(m, m)).norm() < 1e-13);
        assert!((s.v.transpose() * &s.v - DMatrix::identity(n, n)).norm() < 1e-13);
        for i in 1..k {
            assert!(s.sigma[i - 1] >= s.sigma[i]);
        }
    }

    #[test]
    fn sweeps_per_decomposition() {
        use std::sync::atomic::Ordering::Relaxed;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut s = Svd::new(6, 6);
        let before = SWEEPS.load(Relaxed);
        for _ in 0..100 {
            let a = DMatrix::from_fn(6, 6, |_, _| rnd());
            svd_into(&a, &mut s);
        }
        // counters are shared between parallel tests: only an upper bound is meaningful
        let sweeps = (SWEEPS.load(Relaxed) - before) as f64 / 100.0;
        assert!(sweeps >= 3.0, "{sweeps}");
        let _ = ROTS.load(Relaxed);
    }

    #[test]
    fn shapes() {
        check(&DMatrix::from_fn(6, 6, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + 0.1 * i as f64
        }));
        check(&DMatrix::from_fn(3, 7, |i, j| {
            ((i * 5 + j * 2) % 7) as f64 - 3.0
        }));
        check(&DMatrix::from_fn(6, 2, |i, j| (i + 2 * j) as f64));
        check(&DMatrix::zeros(4, 4));
        check(&DMatrix::from_fn(1, 1, |_, _| -2.0));
        check(&DMatrix::from_fn(8, 8, |i, j| ((i * 3 + j * 5) % 4) as f64));
    }

    #[test]
    fn empty_and_non_finite() {
        let mut s = Svd::new(0, 3);
        svd_into(&DMatrix::zeros(0, 3), &mut s);
        assert_eq!(s.v.shape(), (3, 3));
        let mut a = DMatrix::identity(3, 3);
        a[(0, 0)] = f64::NAN;
        let mut s = Svd::new(3, 3);
        svd_into(&a, &mut s);
        assert!(s.sigma.iter().all(|x| x.is_finite()));
        assert_eq!(s.rank(1e-9), 2);
    }
}
