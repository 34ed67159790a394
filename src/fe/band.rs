//! Symmetric banded matrices and their LDLᵀ factorisation.
//!
//! The structural matrices of a beam mesh numbered along the beam are banded: every element
//! couples only the degrees of freedom of two neighbouring stations. Storing the lower band
//! (`n × (b + 1)` numbers for half-bandwidth `b`) keeps assembly, matrix–vector products and
//! solves at `O(n·b)` and the factorisation at `O(n·b²)`, which is what makes a time step cheap.
//!
//! The factorisation is `A = L·D·Lᵀ` with unit lower-triangular `L` of the same band; no pivoting
//! is needed (nor done) because every matrix factorised here is symmetric positive definite
//! (stiffness plus positive multiples of mass and damping). A non-positive pivot is reported
//! with its index instead of producing garbage.

use thiserror::Error;

mod block;
mod fused;
pub use block::BlockLdl;
pub(crate) use fused::reduce4;
pub use fused::FusedPair;

/// Failure of a banded factorisation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BandError {
    /// A pivot was not positive: the matrix is not positive definite (a mechanism, a missing
    /// boundary condition, or a non-physical parameter).
    #[error("matrix is not positive definite: pivot {pivot:e} at row {index}")]
    NonPositivePivot {
        /// Row where elimination broke down.
        index: usize,
        /// The offending pivot value.
        pivot: f64,
    },
    /// The matrix has no grouping into blocks of at most 8 rows, each coupled to its
    /// neighbours through at most 4 rows on either side, that [`BlockLdl`] needs (the
    /// stations of a beam mesh have it); `row` is where the grouping failed.
    #[error("matrix has no block structure for the block solver (at row {row})")]
    NoBlockPartition {
        /// Row where no usable block boundary was found.
        row: usize,
    },
}

/// Symmetric matrix stored as its lower band: entry `(i, j)` with `i − b ≤ j ≤ i`.
#[derive(Debug, Clone, PartialEq)]
pub struct SymBand {
    n: usize,
    bw: usize,
    /// Row-major lower band: `data[i*(bw+1) + (bw - (i-j))]` holds `A[i][j]`.
    data: Vec<f64>,
}

impl SymBand {
    /// A zero `n × n` matrix with half-bandwidth `bw`.
    #[must_use]
    pub fn zeros(n: usize, bw: usize) -> Self {
        Self {
            n,
            bw,
            data: vec![0.0; n * (bw + 1)],
        }
    }

    /// Order of the matrix.
    #[must_use]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Half-bandwidth (number of sub-diagonals stored).
    #[must_use]
    pub fn bandwidth(&self) -> usize {
        self.bw
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.bw && i < self.n);
        i * (self.bw + 1) + (self.bw - (i - j))
    }

    /// Entry `(i, j)`; zero outside the band.
    #[must_use]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.bw {
            0.0
        } else {
            self.data[self.idx(i, j)]
        }
    }

    /// Adds `value` to entry `(i, j)` (and, by symmetry, `(j, i)`).
    ///
    /// # Panics
    /// If `(i, j)` lies outside the band: that is a numbering bug, never a user error.
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        assert!(
            i - j <= self.bw,
            "entry ({i},{j}) outside half-bandwidth {}",
            self.bw
        );
        let k = self.idx(i, j);
        self.data[k] += value;
    }

    /// Adds a dense symmetric element matrix `ke` at the global indices `dofs`
    /// (`None` marks a constrained degree of freedom, whose row and column are dropped).
    pub fn add_element<const N: usize>(&mut self, dofs: &[Option<usize>; N], ke: &[[f64; N]; N]) {
        for a in 0..N {
            let Some(i) = dofs[a] else { continue };
            for b in 0..N {
                let Some(j) = dofs[b] else { continue };
                if j <= i {
                    self.add(i, j, ke[a][b]);
                }
            }
        }
    }

    /// `self + s·other` for matrices of the same shape (bandwidths may differ; the result has
    /// the larger one).
    #[must_use]
    pub fn plus_scaled(&self, s: f64, other: &SymBand) -> SymBand {
        assert_eq!(self.n, other.n, "matrix orders differ");
        let bw = self.bw.max(other.bw);
        let mut out = SymBand::zeros(self.n, bw);
        for i in 0..self.n {
            for j in i.saturating_sub(bw)..=i {
                let v = self.get(i, j) + s * other.get(i, j);
                if v != 0.0 {
                    let k = out.idx(i, j);
                    out.data[k] = v;
                }
            }
        }
        out
    }

    /// The matrix of the entries' absolute values, `|A|` (for error bounds).
    #[must_use]
    pub fn abs(&self) -> SymBand {
        SymBand {
            n: self.n,
            bw: self.bw,
            data: self.data.iter().map(|v| v.abs()).collect(),
        }
    }

    /// `y = A·x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        assert!(x.len() == self.n && y.len() == self.n);
        y.fill(0.0);
        self.mul_vec_add(1.0, x, y);
    }

    /// `y += s·A·x`.
    pub fn mul_vec_add(&self, s: f64, x: &[f64], y: &mut [f64]) {
        let bw = self.bw;
        for i in 0..self.n {
            let j0 = i.saturating_sub(bw);
            let row = &self.data[i * (bw + 1) + (bw - (i - j0))..=i * (bw + 1) + bw];
            // Lower part of row i (j < i) and the diagonal.
            let mut acc = 0.0;
            for (k, &a) in row.iter().enumerate() {
                acc += a * x[j0 + k];
            }
            y[i] += s * acc;
            // Upper part: A[j][i] = A[i][j] for j < i contributes to y[j].
            let xi = s * x[i];
            for (k, &a) in row[..row.len() - 1].iter().enumerate() {
                y[j0 + k] += a * xi;
            }
        }
    }

    /// Dense copy (row-major), for tests and small eigenproblems.
    #[must_use]
    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        (0..self.n)
            .map(|i| (0..self.n).map(|j| self.get(i, j)).collect())
            .collect()
    }

    /// LDLᵀ factorisation in `O(n·b²)`.
    ///
    /// # Errors
    /// [`BandError::NonPositivePivot`] if the matrix is not positive definite.
    pub fn factor(&self) -> Result<LdlBand, BandError> {
        let (l, d) = self.eliminate(true)?;
        Ok(LdlBand::new(self.n, self.bw, &l, d))
    }

    /// The inertia of the matrix (how many eigenvalues are negative, zero, positive), from the
    /// signs of the pivots of its LDLᵀ factorisation without pivoting (Sylvester's law of
    /// inertia), `O(n·b²)`. For `K − μ·M` with `M` positive definite the negative count is the
    /// number of eigenvalues of `K·φ = λ·M·φ` below `μ` (the Sturm-sequence count of the
    /// modal analysis, [`super::eigen`]).
    ///
    /// # Errors
    /// [`BandError::NonPositivePivot`] with the pivot when one is zero or not finite: the
    /// elimination without pivoting breaks down there (`μ` on or too near an eigenvalue of a
    /// leading block; a caller moves `μ` slightly and asks again).
    pub fn inertia(&self) -> Result<Inertia, BandError> {
        let (_, d) = self.eliminate(false)?;
        let negative = d.iter().filter(|&&p| p < 0.0).count();
        Ok(Inertia {
            negative,
            positive: d.len() - negative,
        })
    }

    /// Row-oriented LDLᵀ without pivoting: for row i,
    /// `L[i][j] = (A[i][j] − Σ_k L[i][k]·D[k]·L[j][k]) / D[j]`. Returns the band of `L` (unit
    /// diagonal) and `D`. A zero or non-finite pivot stops it; with `positive` so does a
    /// negative one.
    fn eliminate(&self, positive: bool) -> Result<(Vec<f64>, Vec<f64>), BandError> {
        let n = self.n;
        let bw = self.bw;
        let mut l = self.data.clone();
        let mut d = vec![0.0; n];
        let w = bw + 1;
        let mut tmp = vec![0.0; w]; // L[i][k]·D[k] for the current row
        for i in 0..n {
            let j0 = i.saturating_sub(bw);
            for j in j0..i {
                let mut s = l[i * w + bw - (i - j)];
                let k0 = j0.max(j.saturating_sub(bw));
                for k in k0..j {
                    s -= tmp[k - j0] * l[j * w + bw - (j - k)];
                }
                tmp[j - j0] = s; // L[i][j]·D[j]
                l[i * w + bw - (i - j)] = s / d[j];
            }
            let mut s = l[i * w + bw];
            for k in j0..i {
                s -= tmp[k - j0] * l[i * w + bw - (i - k)];
            }
            if !s.is_finite() || s == 0.0 || (positive && s < 0.0) {
                return Err(BandError::NonPositivePivot { index: i, pivot: s });
            }
            d[i] = s;
            l[i * w + bw] = 1.0;
        }
        Ok((l, d))
    }
}

/// Signs of a symmetric matrix's eigenvalues ([`SymBand::inertia`]); a factorisation that
/// finds a zero pivot reports an error instead, so there is no zero count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Inertia {
    /// Negative eigenvalues (negative pivots).
    pub negative: usize,
    /// Positive eigenvalues.
    pub positive: usize,
}

/// The factors of a [`SymBand`]: unit lower-triangular band `L` and diagonal `D`.
///
/// Besides the band, the factors keep what the time loop's solves need to run at the speed of
/// the floating-point units rather than of index arithmetic: `L`'s columns, negated, for the
/// forward sweep (which goes by columns, `forward_cols`), its rows, negated, for the
/// backward sweep (by rows, `backward_rows`), `1/D`, and the **profile** of `L` as runs of
/// rows (or columns) that share one fixed kernel width.
/// A beam numbered along the track has two kinds of rows: where rail and deck share a station
/// (four DOFs per node) a row reaches back up to 7 DOFs, on the approaches (rail only, two
/// DOFs per node) only 3, while the band stores 7 for both. LDLᵀ creates no fill-in outside a
/// row's profile, so the entries skipped are exact zeros and skipping them changes no bit of
/// the result.
#[derive(Debug, Clone)]
pub struct LdlBand {
    n: usize,
    bw: usize,
    d: Vec<f64>,
    /// `1/D`, for the diagonal step folded into the forward sweep.
    dinv: Vec<f64>,
    /// Forward sweep, by columns: per column `i` of a run of width `W`,
    /// `−L[i+1][i] … −L[i+W][i]`.
    fwd: Runs,
    /// Backward sweep, by rows: per row `i` of a run of width `W`, `−L[i][i−1] … −L[i][i−W]`.
    bwd: Runs,
}

/// Rows `start..end` handled by one kernel of fixed width; their coefficients, `width` per
/// row, start at `offset` of the owner's storage ([`FusedPair`] keeps only the widths and
/// stores its rows in a pool).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    start: usize,
    end: usize,
    width: usize,
    offset: usize,
}

/// Runs of rows and their kernel-ready coefficients, in row order.
#[derive(Debug, Clone, Default)]
struct Runs {
    runs: Vec<Run>,
    coef: Vec<f64>,
}

impl Runs {
    /// Groups rows of profile reach `reach(i)` into runs of kernel width `min(3, bw)` or `bw`
    /// (the two reaches of a rail/deck mesh, see [`LdlBand`]; a finer grouping would only give
    /// runs of a few rows) and stores `per_row(width)` coefficients of each row from `coef(i, k)`
    /// for `k < per_row(width)`.
    fn build(
        n: usize,
        bw: usize,
        reach: impl Fn(usize) -> usize,
        per_row: impl Fn(usize) -> usize,
        coef: impl Fn(usize, usize, usize) -> f64,
    ) -> Self {
        let narrow = bw.min(3);
        let mut out = Runs::default();
        for i in 0..n {
            let width = if reach(i) <= narrow { narrow } else { bw };
            match out.runs.last_mut() {
                Some(r) if r.width == width => r.end = i + 1,
                _ => out.runs.push(Run {
                    start: i,
                    end: i + 1,
                    width,
                    offset: out.coef.len(),
                }),
            }
            out.coef
                .extend((0..per_row(width)).map(|k| coef(i, width, k)));
        }
        out
    }

    fn coef(&self, r: &Run, per_row: usize) -> &[f64] {
        &self.coef[r.offset..r.offset + (r.end - r.start) * per_row]
    }
}

/// `Σ a[k]·x[k]` in four interleaved partial sums, lane `k mod 4` (one AVX register, or two
/// SSE2/NEON registers), reduced as `(s0 + s2) + (s1 + s3)`. The order is fixed, so the result
/// is reproducible and the same with any instruction set. Inlined into kernels whose lengths
/// are compile-time constants, it unrolls completely. Each term enters its lane by one fused
/// multiply–add (rounded once, on any CPU); the lanes start at −0.0, the exact identity of
/// addition.
#[inline(always)]
pub(crate) fn dot(a: &[f64], x: &[f64]) -> f64 {
    let x = &x[..a.len()];
    let mut s = [-0.0_f64; 4];
    for (p, q) in a.chunks_exact(4).zip(x.chunks_exact(4)) {
        for l in 0..4 {
            s[l] = p[l].mul_add(q[l], s[l]);
        }
    }
    let tail = a.len() / 4 * 4;
    for (l, (p, q)) in a[tail..].iter().zip(&x[tail..]).enumerate() {
        s[l] = p.mul_add(*q, s[l]);
    }
    (s[0] + s[2]) + (s[1] + s[3])
}

/// Forward sweep and diagonal over the columns of one run of width `W` ≤ 8: for each row
/// `j`, `y_j` is final once the columns before it have been applied, is written out as
/// `y_j/D_j`, and is then applied to the `W` rows below it, `b_{j+k} −= L[j+k][j]·y_j`.
/// `xs` holds the run's rows and the `W` after them; `coef` holds `−L[j+1+k][j]` per column.
///
/// The pending values of the next `W` rows live in registers (`near`, `p`), so the only
/// chain from row to row is one fused multiply–add, the one that finishes the next row; the
/// other `W − 1` updates overlap it. Each row receives its updates in ascending column order,
/// each rounded once (`mul_add`), so the result does not depend on the instruction set or on
/// how the rows are grouped into runs. The pending rows after the run are written back for
/// the next run to pick up.
#[inline(always)]
fn forward_cols<const W: usize>(coef: &[f64], dinv: &[f64], xs: &mut [f64]) {
    let m = dinv.len();
    assert!((1..=8).contains(&W) && coef.len() == m * W && xs.len() == m + W);
    let mut near = xs[0];
    let mut p = Window::<W>::load(|k| xs[1 + k]);
    // Row j is written and row j + W read in the same pass: cells let both be iterated
    // without index checks.
    let cells = std::cell::Cell::from_mut(&mut xs[..]).as_slice_of_cells();
    // Whole groups of W rows with the pending rows in a ring `r` that rotates instead of
    // shifting: at row `t` of a group, `r[t]` is the row being finished, `r[(t + i) % W]` the
    // row `i` below it; each update lands in place, and the finished row's slot takes the
    // fresh row, so no value moves between registers (a shift costs `W` moves a row). After
    // a whole group the ring is back in order. The operations are those of `Window::apply`.
    let whole = m / W * W;
    if whole > 0 {
        let mut r = p.to_ring(near);
        for ((cg, dg), (out, fresh)) in coef[..whole * W]
            .chunks_exact(W * W)
            .zip(dinv[..whole].chunks_exact(W))
            .zip(cells.chunks_exact(W).zip(cells[W..].chunks_exact(W)))
        {
            for t in 0..W {
                let y = r[t];
                out[t].set(y * dg[t]);
                ring_step::<W>(&mut r, t, &cg[t * W..t * W + W], y, fresh[t].get());
            }
        }
        (near, p) = Window::from_ring(&r);
    }
    for ((c, &d), (out, fresh)) in coef[whole * W..]
        .chunks_exact(W)
        .zip(&dinv[whole..])
        .zip(cells[whole..].iter().zip(&cells[whole + W..]))
    {
        let y = near;
        out.set(y * d);
        near = p.apply(c, y, fresh.get());
    }
    xs[m] = near;
    p.store(|k, v| xs[m + 1 + k] = v);
}

/// The `W − 1` pending rows after the nearest one, as separate scalars rather than an array
/// (an array indexed in a loop would live on the stack, and the chain would go through
/// memory). Methods are written out per slot; slots at or beyond `W − 1` are compiled away.
#[derive(Clone, Copy)]
struct Window<const W: usize>([f64; 7]);

impl<const W: usize> Window<W> {
    #[inline(always)]
    fn load(mut at: impl FnMut(usize) -> f64) -> Self {
        let mut p = [0.0; 7];
        macro_rules! slot {
            ($($k:literal)*) => {$( if $k + 1 < W { p[$k] = at($k); } )*};
        }
        slot!(0 1 2 3 4 5 6);
        Self(p)
    }

    #[inline(always)]
    fn store(self, mut put: impl FnMut(usize, f64)) {
        macro_rules! slot {
            ($($k:literal)*) => {$( if $k + 1 < W { put($k, self.0[$k]); } )*};
        }
        slot!(0 1 2 3 4 5 6);
    }

    /// Applies the final value `y` of the current row with coefficients `c` (`W` of them) to
    /// the pending rows and to `fresh`, the row `W` ahead that no column has touched yet;
    /// shifts the window by one and returns the next row's value, now final.
    #[inline(always)]
    fn apply(&mut self, c: &[f64], y: f64, fresh: f64) -> f64 {
        let [p0, p1, p2, p3, p4, p5, p6] = self.0;
        let pend = |k: usize, pk: f64| if k + 1 < W { pk } else { fresh };
        let upd = |k: usize, pk: f64| {
            if k < W {
                c[k].mul_add(y, pend(k, pk))
            } else {
                0.0
            }
        };
        let next = upd(0, p0);
        self.0 = [
            upd(1, p1),
            upd(2, p2),
            upd(3, p3),
            upd(4, p4),
            upd(5, p5),
            upd(6, p6),
            upd(7, 0.0),
        ];
        next
    }
}

impl<const W: usize> Window<W> {
    /// The nearest pending row `near` and this window as the ring of [`ring_step`], in order
    /// (slot 0 the nearest).
    #[inline(always)]
    fn to_ring(self, near: f64) -> [f64; 8] {
        let mut r = [0.0_f64; 8];
        r[0] = near;
        self.store(|k, v| r[1 + k] = v);
        r
    }

    /// The nearest pending row and the window of a ring that is in order again.
    #[inline(always)]
    fn from_ring(r: &[f64; 8]) -> (f64, Self) {
        (r[0], Self::load(|k| r[1 + k]))
    }
}

/// One row of a sweep on the ring of pending rows (see `forward_cols`): slot `t` holds the
/// row just finished with value `y`, slot `(t + i) mod W` the row `i` further on. Applies `y`
/// with the row's coefficients `c` in place and puts the fresh row `W` further on into the
/// finished row's slot: the operations of [`Window::apply`], without moving any value.
#[inline(always)]
fn ring_step<const W: usize>(r: &mut [f64; 8], t: usize, c: &[f64], y: f64, fresh: f64) {
    for i in 1..W {
        r[(t + i) % W] = c[i - 1].mul_add(y, r[(t + i) % W]);
    }
    r[t] = c[W - 1].mul_add(y, fresh);
}

/// [`forward_cols`] for any width, with the pending rows in memory: the same operations in
/// the same order, so the same bits (used for band widths above 8).
fn forward_cols_dyn(w: usize, coef: &[f64], dinv: &[f64], xs: &mut [f64]) {
    let m = dinv.len();
    assert!(coef.len() == m * w && xs.len() == m + w);
    for (j, c) in coef.chunks_exact(w).enumerate() {
        let y = xs[j];
        xs[j] = y * dinv[j];
        for (k, &ck) in c.iter().enumerate() {
            xs[j + 1 + k] = ck.mul_add(y, xs[j + 1 + k]);
        }
    }
}

/// [`backward_rows`] for any width, with the pending rows in memory.
fn backward_rows_dyn(w: usize, coef: &[f64], xs: &mut [f64]) {
    let m = coef.len() / w;
    assert!(coef.len() == m * w && xs.len() == m + w);
    for (jj, c) in coef.chunks_exact(w).enumerate().rev() {
        let x = xs[w + jj];
        for (k, &ck) in c.iter().enumerate() {
            xs[w + jj - 1 - k] = ck.mul_add(x, xs[w + jj - 1 - k]);
        }
    }
}

/// Backward sweep over the rows of one run of width `W` ≤ 8, last row first: `x_j` is final
/// once the rows after it have been applied, and is then applied to the `W` rows above it,
/// `z_{j−k} −= L[j][j−k]·x_j`. `xs` holds the `W` rows before the run, then the run's rows
/// (`z = D⁻¹·y` on entry, `x` on return); `coef` holds `−L[j][j−1−k]` per row. The same
/// register window and fixed update order as [`forward_cols`].
#[inline(always)]
fn backward_rows<const W: usize>(coef: &[f64], xs: &mut [f64]) {
    let m = coef.len() / W;
    assert!((1..=8).contains(&W) && coef.len() == m * W && xs.len() == m + W && m > 0);
    let mut near = xs[W + m - 1];
    let mut p = Window::<W>::load(|k| xs[W + m - 2 - k]);
    let cells = std::cell::Cell::from_mut(&mut xs[..]).as_slice_of_cells();
    // Whole groups of W rows from the last one down, with the ring of `forward_cols`; the
    // rows below the lowest whole group go one by one.
    let rest = m % W;
    if m >= W {
        let mut r = p.to_ring(near);
        let groups = coef[rest * W..].chunks_exact(W * W).zip(
            cells[W + rest..]
                .chunks_exact(W)
                .zip(cells[rest..].chunks_exact(W)),
        );
        for (cg, (out, fresh)) in groups.rev() {
            for t in 0..W {
                let row = W - 1 - t;
                let x = r[t];
                out[row].set(x);
                ring_step::<W>(&mut r, t, &cg[row * W..row * W + W], x, fresh[row].get());
            }
        }
        (near, p) = Window::from_ring(&r);
    }
    for (c, (out, fresh)) in coef[..rest * W]
        .chunks_exact(W)
        .zip(cells[W..W + rest].iter().zip(&cells[..rest]))
        .rev()
    {
        let x = near;
        out.set(x);
        near = p.apply(c, x, fresh.get());
    }
    xs[W - 1] = near;
    p.store(|k, v| xs[W - 2 - k] = v);
}

/// Runs `solve` on a copy of `x` with `p` zeros on each side (the padded vectors of the
/// solves) and copies the result back.
fn via_padded(x: &mut [f64], p: usize, solve: impl FnOnce(&mut [f64])) {
    let n = x.len();
    let mut xp = vec![0.0; n + 2 * p];
    xp[p..p + n].copy_from_slice(x);
    solve(&mut xp);
    x.copy_from_slice(&xp[p..p + n]);
}

impl LdlBand {
    fn new(n: usize, bw: usize, l: &[f64], d: Vec<f64>) -> Self {
        let w = bw + 1;
        // L[i][j] for j ≤ i; zero outside the band and for j < 0.
        let at = |i: usize, j: isize| -> f64 {
            if j < 0 || i >= n || (j as usize) > i || i - j as usize > bw {
                0.0
            } else {
                l[i * w + bw - (i - j as usize)]
            }
        };
        // A row reaches back to its first stored non-zero, a column down to its last one.
        let row_reach = |i: usize| {
            (1..=bw)
                .rev()
                .find(|&k| at(i, i as isize - k as isize) != 0.0)
                .unwrap_or(0)
        };
        let col_reach = |i: usize| {
            (1..=bw)
                .rev()
                .find(|&k| at(i + k, i as isize) != 0.0)
                .unwrap_or(0)
        };
        let fwd = Runs::build(
            n,
            bw,
            col_reach,
            |width| width,
            |i, _, k| -at(i + 1 + k, i as isize),
        );
        let bwd = Runs::build(
            n,
            bw,
            row_reach,
            |width| width,
            |i, _, k| -at(i, i as isize - 1 - k as isize),
        );
        let dinv = d.iter().map(|&p| 1.0 / p).collect();
        Self {
            n,
            bw,
            d,
            dinv,
            fwd,
            bwd,
        }
    }

    /// Order of the factorised matrix.
    #[must_use]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Zeros [`LdlBand::solve_padded`] needs on each side of the vector: the half-bandwidth
    /// plus one, the same as [`FusedPair::padding`], so that one padded vector serves both.
    #[must_use]
    pub fn padding(&self) -> usize {
        self.bw + 1
    }

    /// Solves `A·x = b` in place (`b` becomes `x`), `O(n·b)`. Allocates a padded copy; a time
    /// loop should keep its vectors padded and call [`LdlBand::solve_padded`].
    pub fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n);
        via_padded(x, self.padding(), |xp| self.solve_padded(xp));
    }

    /// Solves `A·x = b` in place on a padded vector: `xp` has length `n + 2·padding()`, holds
    /// `b` at offset `padding()` and zeros around it, and on return holds `x` there; the
    /// padding stays zero (for finite `x`). `O(n·b)` with no allocation: every row reads a
    /// fixed-length window of stored values, with no branches inside a run of rows.
    #[inline(always)]
    pub fn solve_padded(&self, xp: &mut [f64]) {
        let (n, bw) = (self.n, self.padding());
        assert_eq!(xp.len(), n + 2 * bw, "padded vector length");
        for r in &self.fwd.runs {
            let w = r.width;
            let coef = self.fwd.coef(r, w);
            let dinv = &self.dinv[r.start..r.end];
            let xs = &mut xp[bw + r.start..bw + r.end + w];
            match w {
                1 => forward_cols::<1>(coef, dinv, xs),
                2 => forward_cols::<2>(coef, dinv, xs),
                3 => forward_cols::<3>(coef, dinv, xs),
                4 => forward_cols::<4>(coef, dinv, xs),
                5 => forward_cols::<5>(coef, dinv, xs),
                6 => forward_cols::<6>(coef, dinv, xs),
                7 => forward_cols::<7>(coef, dinv, xs),
                8 => forward_cols::<8>(coef, dinv, xs),
                _ => forward_cols_dyn(w, coef, dinv, xs),
            }
        }
        for r in self.bwd.runs.iter().rev() {
            let (coef, w) = (self.bwd.coef(r, r.width), r.width);
            let xs = &mut xp[bw + r.start - w..bw + r.end];
            match w {
                1 => backward_rows::<1>(coef, xs),
                2 => backward_rows::<2>(coef, xs),
                3 => backward_rows::<3>(coef, xs),
                4 => backward_rows::<4>(coef, xs),
                5 => backward_rows::<5>(coef, xs),
                6 => backward_rows::<6>(coef, xs),
                7 => backward_rows::<7>(coef, xs),
                8 => backward_rows::<8>(coef, xs),
                _ => backward_rows_dyn(w, coef, xs),
            }
        }
    }

    /// Smallest and largest pivot of `D`, a cheap conditioning indicator.
    #[must_use]
    pub fn pivot_range(&self) -> (f64, f64) {
        self.d
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn spd(n: usize, bw: usize) -> SymBand {
        let mut a = SymBand::zeros(n, bw);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64);
            for k in 1..=bw.min(i) {
                a.add(i, i - k, 1.0 / (1.0 + (i + k) as f64));
            }
        }
        a
    }

    #[test]
    fn solve_matches_product() {
        let a = spd(37, 5);
        let x: Vec<f64> = (0..37).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b = vec![0.0; 37];
        a.mul_vec(&x, &mut b);
        let f = a.factor().unwrap();
        f.solve_in_place(&mut b);
        for (u, v) in b.iter().zip(&x) {
            assert!((u - v).abs() < 1e-13, "{u} vs {v}");
        }
    }

    /// A band whose rows reach back `bw` only in the middle third, as on a rail/deck mesh:
    /// exercises both kernel widths and the switches between them.
    pub(super) fn two_widths(n: usize, bw: usize) -> SymBand {
        let mut a = SymBand::zeros(n, bw);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64);
            let reach = if i > n / 3 && i < 2 * n / 3 { bw } else { 3 };
            for k in 1..=reach.min(i) {
                a.add(i, i - k, 1.0 / (1.0 + (i + k) as f64));
            }
        }
        a
    }

    #[test]
    fn padded_solve_recovers_the_solution() {
        for (a, n) in [(spd(41, 6), 41), (two_widths(60, 7), 60), (spd(30, 11), 30)] {
            let f = a.factor().unwrap();
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
            let mut b = vec![0.0; n];
            a.mul_vec(&x, &mut b);
            let p = f.padding();
            let mut xp = vec![0.0; n + 2 * p];
            xp[p..p + n].copy_from_slice(&b);
            f.solve_padded(&mut xp);
            for (q, r) in x.iter().zip(&xp[p..p + n]) {
                assert!((q - r).abs() <= 1e-14, "{q} vs {r}");
            }
            assert!(xp[..p].iter().chain(&xp[p + n..]).all(|&z| z == 0.0));
        }
    }

    /// The register-window kernels and the in-memory ones used for bands wider than 8 claim
    /// the same operations in the same order: the same bits, for both sweeps, every width the
    /// kernels take, and run lengths below, at and around multiples of the width (the ring
    /// of whole groups and the rows after them).
    #[test]
    fn window_kernels_equal_memory_kernels_bit_for_bit() {
        fn case<const W: usize>() {
            for m in [
                1,
                2,
                W.saturating_sub(1).max(1),
                W,
                W + 1,
                2 * W + 1,
                23,
                3 * W,
            ] {
                let coef: Vec<f64> = (0..m * W).map(|i| (i as f64 * 0.37).sin() * 0.3).collect();
                let dinv: Vec<f64> = (0..m).map(|i| 1.0 / (2.0 + i as f64)).collect();
                let xs: Vec<f64> = (0..m + W).map(|i| (i as f64 * 1.3).cos()).collect();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let (mut a, mut b) = (xs.clone(), xs.clone());
                forward_cols::<W>(&coef, &dinv, &mut a);
                forward_cols_dyn(W, &coef, &dinv, &mut b);
                assert_eq!(bits(&a), bits(&b), "forward, W = {W}, m = {m}");
                let (mut a, mut b) = (xs.clone(), xs);
                backward_rows::<W>(&coef, &mut a);
                backward_rows_dyn(W, &coef, &mut b);
                assert_eq!(bits(&a), bits(&b), "backward, W = {W}, m = {m}");
            }
        }
        case::<1>();
        case::<2>();
        case::<3>();
        case::<4>();
        case::<5>();
        case::<6>();
        case::<7>();
        case::<8>();
    }

    #[test]
    fn profile_runs_follow_the_rows() {
        let f = two_widths(60, 7).factor().unwrap();
        // Rows 21..40 reach back 7 DOFs (the backward sweep goes by rows), so columns
        // 14..36 reach down more than 3 (the forward sweep goes by columns; column 35 still
        // reaches row 39).
        for (runs, start, end) in [(&f.bwd, 21, 40), (&f.fwd, 14, 36)] {
            let widths: Vec<usize> = runs.runs.iter().map(|r| r.width).collect();
            assert_eq!(widths, [3, 7, 3]);
            assert_eq!((runs.runs[1].start, runs.runs[1].end), (start, end));
        }
    }

    #[test]
    fn indefinite_matrix_is_reported() {
        let mut a = SymBand::zeros(3, 1);
        a.add(0, 0, 1.0);
        a.add(1, 0, 2.0);
        a.add(1, 1, 1.0);
        a.add(2, 2, 1.0);
        assert!(matches!(
            a.factor(),
            Err(BandError::NonPositivePivot { index: 1, .. })
        ));
    }
}
