//! The lowest eigenpairs of `K·φ = λ·M·φ` for banded symmetric positive definite `K` and `M`,
//! without forming a dense matrix: the modal analysis of any structure assembled in
//! [`SymBand`]s (a simply supported span today; several spans, elastic bearings or a long
//! viaduct later, none of which this module assumes away).
//!
//! ## Method
//! Shift-invert Lanczos with full reorthogonalisation (Ericsson & Ruhe, *Math. Comp.* 35,
//! 1980; Parlett, *The Symmetric Eigenvalue Problem*, 1998, ch. 13) with shift 0: the
//! operator `Op = K⁻¹·M` is self-adjoint in the `M`-inner product `⟨x, y⟩ = xᵀ·M·y`, and its
//! eigenvalues are `θ = 1/λ`. The lowest modes of the structure are the largest `θ`, well
//! apart from the rest, while the high modes of a fine mesh, which make `K` ill-conditioned,
//! all map into a cluster at 0: a Krylov space of a few dozen vectors resolves the lowest
//! modes of a mesh of any size. `K` is factorised once by the banded LDLᵀ of
//! [`SymBand::factor`] (a structure that stands on its supports has a positive definite `K`;
//! a mechanism is reported as a non-positive pivot). Each step applies `Op` once (one `M`
//! product, one banded solve), orthogonalises the new vector against the whole basis twice
//! (classical Gram–Schmidt repeated, "twice is enough"), and extends the tridiagonal `T`,
//! whose small eigenproblem (dense, nalgebra) gives the Ritz pairs.
//!
//! ## Convergence
//! For a Ritz pair `(θ, x = Q·s)` of `T_j`, `‖Op·x − θ·x‖_M = |β_{j+1}·s_j|` (the Lanczos
//! relation). A pair is converged when this residual is at most [`TOLERANCE`]`·θ₁` (`θ₁`, the
//! largest, is the norm of `Op`: a bound relative to it is reachable in floating point for
//! every mode); the error of `θ` is then below the residual and below its square over the gap
//! to the next eigenvalue. The backward error of every returned pair,
//! `‖K·φ − λ·M·φ‖ / (‖|K|·|φ|‖ + |λ|·‖|M|·|φ|‖)` (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2nd ed., §7.1, componentwise in the matrices), is reported in
//! [`EigenInfo::max_backward_error`]; it is near the unit roundoff for converged pairs.
//!
//! ## Accuracy
//! The eigenvalues are those of the assembled matrices to about the tolerance. How far those
//! are from the beam's depends on the mesh: besides the discretisation error, the rounding of
//! the element matrices breaks their rigid-body null space by ~ε·EI/h³ each, which bounds the
//! relative accuracy of the lowest mode of a span of `L/h` elements by about ε·(L/h)⁴/π⁴ —
//! negligible at the seed spans' 40–64 elements (5e-12), 3e-6 observed for a single 1,400 m
//! span at 0.5 m (2,800 elements on one span). A multi-span structure is conditioned by its
//! longest span, not its length.
//!
//! ## No missed modes
//! A single-vector Krylov space holds one vector of each eigenspace, so a repeated
//! eigenvalue (two identical decoupled spans) shows up once per pass. After every pass the
//! Sturm-sequence count decides: the number of negative pivots of the LDLᵀ of `K − μ·M`
//! ([`SymBand::inertia`]) is the number of eigenvalues below `μ`, with `μ` placed in the first
//! clear gap (relative [`GAP`]) after the wanted `count`. If it exceeds the number found
//! below `μ`, another pass starts from a fresh vector orthogonal to every pair found
//! (deflation) and finds the missing ones; the result is returned only when the count and the
//! pairs agree.
//!
//! ## Cost
//! One factorisation of `K` (`O(n·b²)`, `b` the half-bandwidth) and one of `K − μ·M` per pass;
//! per step `O(n·b)` for `Op` and `O(n·j)` for the reorthogonalisation; the dense `j × j`
//! eigenproblem every [`CHECK_EVERY`] steps. Memory: the basis and its `M`-products,
//! `16·n·j` bytes with `j ≤` [`MAX_KRYLOV`], beside the three banded matrices. Measured (this
//! machine, `--profile iter`): the first 3 modes of a 1,400 m simply supported beam at 0.5 m
//! elements (5,598 DOFs) take 25–35 ms, against the closed form to 3e-6 (the rounding floor
//! of a 2,800-element span, see Accuracy)
//! (`tests/it/fe_eigen.rs`); the dense solver this replaces would have needed two
//! 5,600 × 5,600 matrices (0.5 GB) and minutes.
//!
//! Deterministic: the start vectors come from a fixed sequence ([`start_vector`]), and every
//! operation runs in a fixed order on one thread.

use nalgebra::{DMatrix, SymmetricEigen};
use thiserror::Error;

use super::band::{BandError, LdlBand, SymBand};

/// Convergence tolerance of a Ritz pair: residual `≤ TOLERANCE·θ₁` (see the module docs).
pub const TOLERANCE: f64 = 1e-12;

/// Largest Krylov dimension of one pass. The lowest modes of a beam converge in a few dozen
/// steps; the cap bounds the basis memory (`16·n·MAX_KRYLOV` bytes) for any model.
pub const MAX_KRYLOV: usize = 400;

/// Relative separation below which two eigenvalues are taken as one group when placing the
/// Sturm shift (it must not fall inside a cluster).
pub const GAP: f64 = 1e-8;

/// The tridiagonal eigenproblem is solved every `CHECK_EVERY` steps (and at the end).
pub const CHECK_EVERY: usize = 5;

/// Most Lanczos passes (each finds at least one new pair, so this bounds the multiplicity
/// a wanted eigenvalue can have).
const MAX_PASSES: usize = 64;

/// Why the modal analysis failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EigenError {
    /// `count` is zero or exceeds the degrees of freedom.
    #[error("mode count {count} must be between 1 and the {dofs} degrees of freedom of the model")]
    Count {
        /// Modes asked for.
        count: usize,
        /// Degrees of freedom of the model.
        dofs: usize,
    },
    /// `K` is not positive definite (a mechanism: a span without enough supports).
    #[error("stiffness matrix of the modal analysis: {0}")]
    Stiffness(BandError),
    /// `M` is not positive definite (a massless degree of freedom).
    #[error("mass matrix of the modal analysis is not positive definite")]
    Mass,
    /// The passes did not produce `count` pairs that the Sturm count confirms.
    #[error(
        "modal analysis did not converge: {found} of {wanted} modes after {passes} passes \
         ({steps} Lanczos steps); the Sturm count finds {below} eigenvalues below {shift:e}"
    )]
    NoConvergence {
        /// Pairs found.
        found: usize,
        /// Pairs wanted.
        wanted: usize,
        /// Passes run.
        passes: usize,
        /// Lanczos steps in all.
        steps: usize,
        /// The last Sturm count (0 if none was made).
        below: usize,
        /// Its shift.
        shift: f64,
    },
}

/// How the eigenpairs were found (faer's "info on success").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenInfo {
    /// Lanczos passes (1 unless a repeated eigenvalue needed deflated restarts).
    pub passes: usize,
    /// Lanczos steps over all passes.
    pub lanczos_steps: usize,
    /// The Sturm shift `μ` of the final check.
    pub sturm_shift: f64,
    /// Eigenvalues below `μ` by the Sturm count, equal to the pairs found below it.
    pub below_shift: usize,
    /// Largest backward error `‖K·φ − λ·M·φ‖₂ / (‖|K|·|φ|‖₂ + |λ|·‖|M|·|φ|‖₂)` of the
    /// returned pairs.
    pub max_backward_error: f64,
}

/// The lowest eigenpairs, ascending.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpairs {
    /// Eigenvalues `λ = ω²`, ascending.
    pub values: Vec<f64>,
    /// Eigenvectors, `M`-orthonormal (`φᵢᵀ·M·φⱼ = δᵢⱼ`).
    pub vectors: Vec<Vec<f64>>,
    /// How they were found.
    pub info: EigenInfo,
}

/// A found pair and its `M`-product (for deflation).
struct Pair {
    lambda: f64,
    x: Vec<f64>,
    mx: Vec<f64>,
}

/// The `count` lowest eigenpairs of `K·φ = λ·M·φ` (see the module docs).
///
/// # Errors
/// [`EigenError::Count`], [`EigenError::Stiffness`] (`K` not positive definite),
/// [`EigenError::Mass`], [`EigenError::NoConvergence`].
///
/// # Panics
/// If `K` and `M` differ in order (a programming error).
pub fn lowest(k: &SymBand, m: &SymBand, count: usize) -> Result<Eigenpairs, EigenError> {
    let n = k.n();
    assert_eq!(m.n(), n, "K and M differ in order");
    if count == 0 || count > n {
        return Err(EigenError::Count { count, dofs: n });
    }
    let kf = k.factor().map_err(EigenError::Stiffness)?;
    let mut locked: Vec<Pair> = Vec::new();
    let mut steps = 0;
    let mut last_check = (0, 0.0);
    for pass in 0..MAX_PASSES {
        let room = n - locked.len();
        if room > 0 {
            // One more than asked for, to see the gap after the last wanted eigenvalue.
            let want = (count + 1).saturating_sub(locked.len()).clamp(1, room);
            let (found, taken) = lanczos_pass(&kf, m, &locked, want, pass as u64, room)?;
            steps += taken;
            locked.extend(found);
            locked.sort_by(|a, b| a.lambda.total_cmp(&b.lambda));
        }
        if locked.len() >= count {
            let (boundary, shift, below) = sturm_check(k, m, &locked, count)?;
            last_check = (below, shift);
            if below == boundary {
                locked.truncate(count);
                let max_backward_error = locked
                    .iter()
                    .map(|p| backward_error(k, m, p))
                    .fold(0.0, f64::max);
                return Ok(Eigenpairs {
                    values: locked.iter().map(|p| p.lambda).collect(),
                    info: EigenInfo {
                        passes: pass + 1,
                        lanczos_steps: steps,
                        sturm_shift: shift,
                        below_shift: below,
                        max_backward_error,
                    },
                    vectors: locked.into_iter().map(|p| p.x).collect(),
                });
            }
            if below < boundary {
                // More pairs below μ than eigenvalues: a pair is not what it claims.
                break;
            }
        }
        if room == 0 {
            break;
        }
    }
    Err(EigenError::NoConvergence {
        found: locked.len().min(count),
        wanted: count,
        passes: MAX_PASSES,
        steps,
        below: last_check.0,
        shift: last_check.1,
    })
}

/// Deterministic start vector of pass `seed`: SplitMix64 (Steele, Lea & Flood, OOPSLA 2014)
/// mapped to [−½, ½). Any vector with a component along every wanted mode serves; a fixed
/// sequence keeps the analysis bit-reproducible.
#[must_use]
pub fn start_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x5DEE_CE66_D1CE_4E5B;
    (0..n)
        .map(|_| {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(s: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += s * xi;
    }
}

/// `w ← w − Σ ⟨v, w⟩_M·v` over the locked pairs and the basis, twice.
fn orthogonalise(w: &mut [f64], locked: &[Pair], q: &[Vec<f64>], mq: &[Vec<f64>]) {
    for _ in 0..2 {
        let cl: Vec<f64> = locked.iter().map(|p| dot(&p.mx, w)).collect();
        let cq: Vec<f64> = mq.iter().map(|v| dot(v, w)).collect();
        for (p, c) in locked.iter().zip(cl) {
            axpy(-c, &p.x, w);
        }
        for (v, c) in q.iter().zip(cq) {
            axpy(-c, v, w);
        }
    }
}

/// One Lanczos pass in the complement of `locked`, from start vector `seed`, until the `want`
/// largest Ritz values have converged (or the space is exhausted, or `room` or
/// [`MAX_KRYLOV`] steps). Returns every converged pair and the steps taken.
fn lanczos_pass(
    kf: &LdlBand,
    m: &SymBand,
    locked: &[Pair],
    want: usize,
    seed: u64,
    room: usize,
) -> Result<(Vec<Pair>, usize), EigenError> {
    let n = m.n();
    let max_dim = room.min(MAX_KRYLOV);
    let apply = |x: &[f64], mx: &mut [f64], out: &mut Vec<f64>| {
        m.mul_vec(x, mx);
        out.clear();
        out.extend_from_slice(mx);
        kf.solve_in_place(out);
    };
    let mut scratch = vec![0.0; n];
    // The start vector through Op once, so that it lies in Op's range.
    let mut r = Vec::with_capacity(n);
    apply(&start_vector(n, seed), &mut scratch, &mut r);
    let mut q: Vec<Vec<f64>> = Vec::new();
    let mut mq: Vec<Vec<f64>> = Vec::new();
    orthogonalise(&mut r, locked, &q, &mq);
    let mut mr = vec![0.0; n];
    m.mul_vec(&r, &mut mr);
    let rr = dot(&r, &mr);
    if rr.is_nan() || rr < 0.0 {
        return Err(EigenError::Mass);
    }
    if rr == 0.0 {
        return Ok((Vec::new(), 0));
    }
    let norm = rr.sqrt();
    r.iter_mut().for_each(|v| *v /= norm);
    mr.iter_mut().for_each(|v| *v /= norm);
    q.push(r);
    mq.push(mr);
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut w = Vec::with_capacity(n);
    let mut mw = vec![0.0; n];
    loop {
        let j = q.len() - 1;
        apply(&q[j], &mut scratch, &mut w);
        alpha.push(dot(&mq[j], &w));
        orthogonalise(&mut w, locked, &q, &mq);
        m.mul_vec(&w, &mut mw);
        let ww = dot(&w, &mw);
        if ww.is_nan() || ww < 0.0 {
            return Err(EigenError::Mass);
        }
        let b = ww.sqrt();
        let dim = j + 1;
        let scale = alpha.iter().fold(0.0_f64, |a, &x| a.max(x.abs()));
        let exhausted = b <= 1e-14 * scale;
        let last = exhausted || dim >= max_dim;
        if last || (dim >= want && dim % CHECK_EVERY == 0) {
            let (theta, s) = tridiagonal_eigen(&alpha, &beta);
            let top = theta.iter().fold(0.0_f64, |a, &t| a.max(t));
            let converged = |i: usize| (b * s[(dim - 1, i)]).abs() <= TOLERANCE * top;
            // Ritz values, largest first.
            let mut order: Vec<usize> = (0..dim).collect();
            order.sort_by(|&x, &y| theta[y].total_cmp(&theta[x]));
            let done = order.iter().take(want).all(|&i| converged(i));
            if done || last {
                let pairs = order
                    .iter()
                    .filter(|&&i| converged(i) && theta[i] > 0.0)
                    .map(|&i| {
                        let mut x = vec![0.0; n];
                        let mut mx = vec![0.0; n];
                        for (t, (v, mv)) in q.iter().zip(&mq).enumerate() {
                            axpy(s[(t, i)], v, &mut x);
                            axpy(s[(t, i)], mv, &mut mx);
                        }
                        let nrm = dot(&x, &mx).sqrt();
                        x.iter_mut().for_each(|v| *v /= nrm);
                        mx.iter_mut().for_each(|v| *v /= nrm);
                        Pair {
                            lambda: 1.0 / theta[i],
                            x,
                            mx,
                        }
                    })
                    .collect();
                return Ok((pairs, dim));
            }
        }
        beta.push(b);
        let next: Vec<f64> = w.iter().map(|v| v / b).collect();
        let mnext: Vec<f64> = mw.iter().map(|v| v / b).collect();
        q.push(next);
        mq.push(mnext);
    }
}

/// Eigenvalues and eigenvectors (columns) of the symmetric tridiagonal matrix with diagonal
/// `alpha` and off-diagonal `beta`.
fn tridiagonal_eigen(alpha: &[f64], beta: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
    let dim = alpha.len();
    let t = DMatrix::from_fn(dim, dim, |i, j| {
        if i == j {
            alpha[i]
        } else if i == j + 1 {
            beta[j]
        } else if j == i + 1 {
            beta[i]
        } else {
            0.0
        }
    });
    let e = SymmetricEigen::new(t);
    (e.eigenvalues.iter().copied().collect(), e.eigenvectors)
}

/// The Sturm check of the found pairs (ascending): the boundary `b ≥ count` (pairs below the
/// shift), the shift `μ` in the first clear gap after the `count`-th pair (or just above the
/// last one), and the number of eigenvalues below `μ`.
fn sturm_check(
    k: &SymBand,
    m: &SymBand,
    pairs: &[Pair],
    count: usize,
) -> Result<(usize, f64, usize), EigenError> {
    let lam: Vec<f64> = pairs.iter().map(|p| p.lambda).collect();
    let mut b = count;
    while b < lam.len() && lam[b] - lam[b - 1] <= GAP * lam[b].abs() {
        b += 1;
    }
    let mut shift = if b < lam.len() {
        0.5 * (lam[b - 1] + lam[b])
    } else {
        lam[b - 1] + GAP * lam[b - 1].abs()
    };
    // The elimination without pivoting breaks down on a zero pivot; a shift moved by a part
    // in 10¹⁰ (inside the gap) avoids it.
    for _ in 0..8 {
        match k.plus_scaled(-shift, m).inertia() {
            Ok(inertia) => return Ok((b, shift, inertia.negative)),
            Err(_) => shift *= 1.0 + 1e-10,
        }
    }
    Err(EigenError::Stiffness(BandError::NonPositivePivot {
        index: 0,
        pivot: 0.0,
    }))
}

/// `‖K·φ − λ·M·φ‖₂ / (‖|K|·|φ|‖₂ + |λ|·‖|M|·|φ|‖₂)`.
fn backward_error(k: &SymBand, m: &SymBand, p: &Pair) -> f64 {
    let n = p.x.len();
    let (mut kx, mut ka, mut ma) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    k.mul_vec(&p.x, &mut kx);
    let ax: Vec<f64> = p.x.iter().map(|v| v.abs()).collect();
    k.abs().mul_vec(&ax, &mut ka);
    m.abs().mul_vec(&ax, &mut ma);
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let r: Vec<f64> = kx
        .iter()
        .zip(&p.mx)
        .map(|(a, b)| a - p.lambda * b)
        .collect();
    norm(&r) / (norm(&ka) + p.lambda.abs() * norm(&ma))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonal pair with known eigenvalues, one of them triple: the Sturm check must
    /// bring all three copies in, with deflated passes.
    #[test]
    fn repeated_eigenvalue_is_found_with_its_multiplicity() {
        let diag = [4.0, 1.0, 9.0, 1.0, 16.0, 1.0, 25.0, 2.0, 36.0, 49.0];
        let n = diag.len();
        let mut k = SymBand::zeros(n, 1);
        let mut m = SymBand::zeros(n, 1);
        for (i, &d) in diag.iter().enumerate() {
            k.add(i, i, d);
            m.add(i, i, 1.0);
        }
        let e = lowest(&k, &m, 4).unwrap();
        for (got, want) in e.values.iter().zip([1.0, 1.0, 1.0, 2.0]) {
            assert!((got - want).abs() < 1e-12, "{:?}", e.values);
        }
        assert!(e.info.passes >= 2, "{:?}", e.info);
        assert_eq!(e.info.below_shift, 4);
    }

    #[test]
    fn count_beyond_the_dofs_is_an_error() {
        let mut k = SymBand::zeros(2, 0);
        k.add(0, 0, 1.0);
        k.add(1, 1, 1.0);
        assert_eq!(
            lowest(&k, &k, 3),
            Err(EigenError::Count { count: 3, dofs: 2 })
        );
    }
}
