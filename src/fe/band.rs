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
pub use block::BlockLdl;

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
        let n = self.n;
        let bw = self.bw;
        let mut l = self.data.clone();
        let mut d = vec![0.0; n];
        // Row-oriented LDLᵀ: for row i, L[i][j] = (A[i][j] - Σ_k L[i][k] D[k] L[j][k]) / D[j].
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
            if s.is_nan() || s <= 0.0 || s.is_infinite() {
                return Err(BandError::NonPositivePivot { index: i, pivot: s });
            }
            d[i] = s;
            l[i * w + bw] = 1.0;
        }
        Ok(LdlBand::new(n, bw, &l, d))
    }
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

    fn spd(n: usize, bw: usize) -> SymBand {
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
    fn two_widths(n: usize, bw: usize) -> SymBand {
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
    fn fused_product_equals_two_products() {
        let (a, b) = (two_widths(50, 7), spd(50, 7));
        let p = FusedPair::new(&a, &b);
        let x: Vec<f64> = (0..50).map(|i| (i as f64 * 0.3).sin()).collect();
        let y: Vec<f64> = (0..50).map(|i| (i as f64 * 0.9).cos()).collect();
        let z = vec![0.0; p.padding()];
        let pad = |v: &[f64]| [z.clone(), v.to_vec(), z.clone()].concat();
        let mut out = vec![0.0; 50];
        p.mul2(&pad(&x), &pad(&y), &mut out);
        let (mut ax, mut by) = (vec![0.0; 50], vec![0.0; 50]);
        a.mul_vec(&x, &mut ax);
        b.mul_vec(&y, &mut by);
        for i in 0..50 {
            let e = ax[i] + by[i];
            assert!(
                (out[i] - e).abs() <= 1e-14 * e.abs().max(1.0),
                "{} vs {e}",
                out[i]
            );
        }
    }

    /// The fused product of `p` (order `n`) on fixed inputs by [`FusedPair::mul2`] (the AVX2
    /// kernels where the CPU has them) and by the portable kernel, asserted bit for bit equal;
    /// returns the padded inputs and the portable product.
    fn fast_equals_portable(p: &FusedPair, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let z = vec![0.0; p.padding()];
        let pad = |v: Vec<f64>| [z.clone(), v, z.clone()].concat();
        let x = pad((0..n).map(|i| (i as f64 * 0.3).sin()).collect());
        let y = pad((0..n).map(|i| (i as f64 * 0.9).cos() * 1e3).collect());
        let (mut fast, mut portable) = (vec![0.0; n], vec![0.0; n]);
        p.mul2(&x, &y, &mut fast);
        p.mul2_with(false, &x, &y, &mut portable);
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fast), bits(&portable), "n = {n}");
        (x, y, portable)
    }

    /// The AVX2 product kernel must give the portable kernel's bits (results would otherwise
    /// depend on the machine), on runs of both widths and of lengths not divisible by four.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn fused_product_avx2_equals_portable_bit_for_bit() {
        if !crate::numeric::has_avx2_fma() {
            return;
        }
        for n in [5, 50, 53] {
            let (a, b) = (two_widths(n, 7), spd(n, 7));
            let p = FusedPair::new(&a, &b);
            fast_equals_portable(&p, n);
        }
    }

    /// Rows that take two pairs in turn (a uniform two-DOF-per-node mesh, as a rail on an
    /// approach) go to the kernel that keeps both pairs in registers, only where the pattern
    /// holds, and give the portable kernel's bits; stretches of every length around the
    /// kernel's quads and its minimum.
    #[test]
    fn alternating_rows_kernel_equals_portable_bit_for_bit() {
        let beam = |n: usize, s: f64| {
            let mut m = SymBand::zeros(n, 3);
            for i in 0..n {
                let (w, k) = (i % 2 == 0, i as f64);
                // Two ends that differ from the rest (the rows of a mesh's boundary).
                let end = if i < 3 || i + 3 >= n {
                    1.0 + 0.01 * k
                } else {
                    1.0
                };
                m.add(i, i, s * if w { 12.0 } else { 4.0 } * end);
                for d in 1..=3.min(i) {
                    let c = if (i - d) % 2 == 0 { 6.0 } else { -2.0 } / d as f64;
                    m.add(i, i - d, s * c * if w { 1.0 } else { 0.7 });
                }
            }
            m
        };
        for n in [2, 9, 13, 14, 15, 16, 17, 18, 31, 64] {
            let (a, b) = (beam(n, 1.0), beam(n, 0.03));
            let p = FusedPair::new(&a, &b);
            let alt: usize = p
                .runs
                .iter()
                .zip(&p.alternating)
                .filter(|(_, &a)| a)
                .map(|(r, _)| r.end - r.start)
                .sum();
            // Rows 3..n − 3 are alike in period 2 (the first three lack part of the lower
            // band, the last three part of the upper one, and their diagonals differ), so
            // the split takes them exactly when there are ALTERNATING_MIN of them.
            assert_eq!(
                alt > 0,
                n >= 6 + ALTERNATING_MIN,
                "n = {n}: {alt} rows alternate"
            );
            for (r, &a) in p.runs.iter().zip(&p.alternating).filter(|(_, &a)| a) {
                assert!(a && r.end - r.start >= ALTERNATING_MIN);
                assert!((r.start + 2..r.end).all(|j| p.row_at[j] == p.row_at[j - 2]));
            }
            let (x, y, portable) = fast_equals_portable(&p, n);
            // And the product itself (the split changed no row).
            let (mut ax, mut by) = (vec![0.0; n], vec![0.0; n]);
            a.mul_vec(&x[p.padding()..p.padding() + n], &mut ax);
            b.mul_vec(&y[p.padding()..p.padding() + n], &mut by);
            for i in 0..n {
                let e = ax[i] + by[i];
                assert!((portable[i] - e).abs() <= 1e-13 * e.abs().max(1.0), "{i}");
            }
        }
    }

    /// A matrix whose rows repeat (a uniform mesh) is stored with one copy per distinct row,
    /// and the product is unchanged.
    #[test]
    fn repeated_rows_are_stored_once() {
        let n = 40;
        let uniform = |d: f64| {
            let mut m = SymBand::zeros(n, 3);
            for i in 0..n {
                m.add(i, i, d);
                for k in 1..=3.min(i) {
                    m.add(i, i - k, -1.0 / k as f64);
                }
            }
            m
        };
        let (a, b) = (uniform(6.0), uniform(0.5));
        let p = FusedPair::new(&a, &b);
        // Three rows at each end differ (their band is cut by the matrix's edge).
        assert_eq!(p.distinct_rows(), 7);
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.2).cos()).collect();
        let z = vec![0.0; p.padding()];
        let pad = |v: &[f64]| [z.clone(), v.to_vec(), z.clone()].concat();
        let mut out = vec![0.0; n];
        p.mul2(&pad(&x), &pad(&y), &mut out);
        let (mut ax, mut by) = (vec![0.0; n], vec![0.0; n]);
        a.mul_vec(&x, &mut ax);
        b.mul_vec(&y, &mut by);
        for i in 0..n {
            let e = ax[i] + by[i];
            assert!(
                (out[i] - e).abs() <= 1e-14 * e.abs().max(1.0),
                "{i}: {} vs {e}",
                out[i]
            );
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

/// Two symmetric band matrices of the same half-bandwidth stored as full rows side by side,
/// for the fused product `A·x + B·y` that forms the Newmark right-hand side `M·ũa + C·ũv` in
/// one pass. Each row holds `2b + 1` entries centred on the diagonal; the inputs are padded
/// with `b` zeros at each end so the inner loop has a fixed length and no branches. As for
/// [`LdlBand`], rows are grouped into runs of half-width `min(3, b)` or `b` by the reach of
/// their non-zeros (3 on rail-only approaches), and the exact zeros outside are skipped.
///
/// **Rows are stored once per distinct content** (compared bit for bit). On a uniform stretch
/// of mesh rows repeat: every rail-deflection row of an approach has the same coefficients.
/// A span's rows do not, as its element lengths come from node coordinates and differ in the
/// last bits; the 0.5 m benchmark mesh has 204 distinct rows of 444, so the product reads
/// 52 KB of coefficients a step instead of 114 KB. Each row points into a pool of the
/// distinct `(A row, B row)` pairs. The coefficients and the order of operations are
/// unchanged, so the product is the same bit for bit.
#[derive(Debug, Clone)]
pub struct FusedPair {
    n: usize,
    bw: usize,
    runs: Vec<Run>,
    /// Distinct row pairs: `m` coefficients of `A[i][i−H] … A[i][i+H]` padded with zeros to a
    /// multiple of 4, then the same `m` of `B`, for a run of half-width `H`. Stored in cache
    /// lines, so that every pair (a multiple of 8 values) starts on one and no 4-wide load of
    /// a coefficient straddles two lines.
    pool: Vec<Line>,
    /// Per row, where its pair starts in `pool`.
    row_at: Vec<usize>,
    /// Per run: whether its rows take two pairs in turn (`row_at` of period 2), as the rail
    /// rows of a uniform approach do (deflection and rotation rows alternate). Such a run of
    /// 8 coefficients a row keeps its two pairs in registers ([`mul2_run_avx2`]).
    alternating: Vec<bool>,
}

/// Eight values on one 64-byte cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Line([f64; 8]);

/// `out_j = A_j·x + B_j·y` over the rows of one run of half-width `h`: `n` coefficients per
/// row, the `2h + 1` of the band followed by zeros up to a multiple of 4, so that both dot
/// products are whole 4-wide multiply–adds into one set of lane sums; row `j`'s `A`
/// coefficients are `pool[at[j]..][..n]`, its `B` coefficients the `n` after them; `x`, `y`
/// hold the run's values with `h` more before and `n − h − 1` more after. Inlined where `n`
/// is a literal, it unrolls completely.
#[inline(always)]
fn mul2_run(n: usize, pool: &[f64], at: &[usize], x: &[f64], y: &[f64], out: &mut [f64]) {
    assert!(n % 4 == 0 && at.len() == out.len() && x.len() == out.len() + n - 1);
    assert!(y.len() == x.len());
    for ((&o0, o), (xw, yw)) in at
        .iter()
        .zip(out.iter_mut())
        .zip(x.windows(n).zip(y.windows(n)))
    {
        let (ca, cb) = pool[o0..o0 + 2 * n].split_at(n);
        let mut s = [-0.0_f64; 4];
        for (c, v) in ca.chunks_exact(4).zip(xw.chunks_exact(4)) {
            for l in 0..4 {
                s[l] = c[l].mul_add(v[l], s[l]);
            }
        }
        for (c, v) in cb.chunks_exact(4).zip(yw.chunks_exact(4)) {
            for l in 0..4 {
                s[l] = c[l].mul_add(v[l], s[l]);
            }
        }
        *o = (s[0] + s[2]) + (s[1] + s[3]);
    }
}

/// [`mul2_run`] in AVX2 registers for the widths of a rail/deck mesh (`n` = 4 … 20): the same
/// fused multiply–adds into the same four lane sums and the same reduction, so the same bits.
/// Written with intrinsics because LLVM vectorises the portable kernel across rows instead
/// (four rows per register, every coefficient loaded one by one), which took twice the
/// instructions. Four rows go side by side, so that their chains of multiply–adds (each
/// `2n/4` deep) overlap. Returns `false`, doing nothing, for another `n`.
///
/// # Safety
/// The CPU must support AVX2 and FMA, and `pool`, `at` must be a [`FusedPair`]'s pool and a
/// run's offsets into it (every `at[j] + 2n ≤ pool.len()`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn mul2_run_avx2(
    n: usize,
    pool: &[f64],
    at: &[usize],
    x: &[f64],
    y: &[f64],
    out: &mut [f64],
) -> bool {
    /// # Safety
    /// Every `at[j] + 2N ≤ pool.len()` ([`FusedPair::new`] builds them so).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn kernel<const N: usize>(
        pool: &[f64],
        at: &[usize],
        x: &[f64],
        y: &[f64],
        out: &mut [f64],
    ) {
        use std::arch::x86_64::{
            _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_set1_pd, _mm256_storeu_pd,
        };
        let rows = out.len();
        assert!(N % 4 == 0 && at.len() == rows && x.len() == rows + N - 1 && y.len() == x.len());
        debug_assert!(at.iter().all(|&o| o + 2 * N <= pool.len()));
        // Row j's lane sums: the A chunks, then the B chunks, one fused multiply–add each.
        let sums = |j: usize| {
            // SAFETY: j < rows (callers), so pool[at[j]..][..2N] (the kernel's contract) and
            // x[j..][..N], y[j..][..N] (x.len() = rows + N − 1) are in bounds.
            unsafe {
                let pa = pool.as_ptr().add(*at.get_unchecked(j));
                let (px, py) = (x.as_ptr().add(j), y.as_ptr().add(j));
                let mut s = _mm256_set1_pd(-0.0);
                for k in (0..N).step_by(4) {
                    s = _mm256_fmadd_pd(_mm256_loadu_pd(pa.add(k)), _mm256_loadu_pd(px.add(k)), s);
                }
                for k in (0..N).step_by(4) {
                    let c = _mm256_loadu_pd(pa.add(N + k));
                    s = _mm256_fmadd_pd(c, _mm256_loadu_pd(py.add(k)), s);
                }
                s
            }
        };
        let quads = rows / 4;
        for g in 0..quads {
            let j = 4 * g;
            let v = reduce4(sums(j), sums(j + 1), sums(j + 2), sums(j + 3));
            // SAFETY: j + 3 < rows = out.len().
            unsafe { _mm256_storeu_pd(out.as_mut_ptr().add(j), v) };
        }
        for (j, o) in out.iter_mut().enumerate().skip(4 * quads) {
            *o = reduce1(sums(j));
        }
    }
    // SAFETY (all arms): this function has AVX2 and FMA, and the caller passes a FusedPair's
    // pool and offsets.
    unsafe {
        match n {
            4 => kernel::<4>(pool, at, x, y, out),
            8 => kernel::<8>(pool, at, x, y, out),
            12 => kernel::<12>(pool, at, x, y, out),
            16 => kernel::<16>(pool, at, x, y, out),
            20 => kernel::<20>(pool, at, x, y, out),
            _ => return false,
        }
    }
    true
}

/// Runs of 8 coefficients a row (half-width 3) split where their rows take two pairs in turn
/// for at least [`ALTERNATING_MIN`] rows, those stretches marked; other runs as they are. The
/// rows and their order are unchanged, so the product is too.
fn split_alternating(runs: &[Run], row_at: &[usize]) -> (Vec<Run>, Vec<bool>) {
    let (mut out, mut alt) = (Vec::new(), Vec::new());
    let mut push = |start: usize, end: usize, width: usize, a: bool| {
        if start < end {
            out.push(Run {
                start,
                end,
                width,
                offset: 0,
            });
            alt.push(a);
        }
    };
    for r in runs {
        if padded_row(r.width) != 8 {
            push(r.start, r.end, r.width, false);
            continue;
        }
        let mut from = r.start;
        let mut i = r.start;
        while i < r.end {
            // The longest stretch from i with row_at of period 2.
            let mut j = (i + 2).min(r.end);
            while j < r.end && row_at[j] == row_at[j - 2] {
                j += 1;
            }
            if j - i >= ALTERNATING_MIN {
                push(from, i, r.width, false);
                push(i, j, r.width, true);
                from = j;
                i = j;
            } else {
                i += 1;
            }
        }
        push(from, r.end, r.width, false);
    }
    (out, alt)
}

/// Shortest stretch of alternating rows worth its own kernel (loading the two pairs costs
/// what four rows' coefficient loads do).
const ALTERNATING_MIN: usize = 8;

/// The reductions of four rows' lane sums, in row order: rows p and r give `(p0 + p2,
/// p1 + p3, r0 + r2, r1 + r3)` (their low and high halves added), rows q and t likewise, and
/// `hadd` of the two is `(P, Q, R, T)` with `P = (p0 + p2) + (p1 + p3)`, the reduction of
/// [`mul2_run`] and of [`dot`]. Shared by the AVX2 product kernels and the coach rows of the
/// coupled solver.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(crate) fn reduce4(
    p: std::arch::x86_64::__m256d,
    q: std::arch::x86_64::__m256d,
    r: std::arch::x86_64::__m256d,
    t: std::arch::x86_64::__m256d,
) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::{_mm256_add_pd, _mm256_hadd_pd, _mm256_permute2f128_pd};
    let pr = _mm256_add_pd(
        _mm256_permute2f128_pd::<0x20>(p, r),
        _mm256_permute2f128_pd::<0x31>(p, r),
    );
    let qt = _mm256_add_pd(
        _mm256_permute2f128_pd::<0x20>(q, t),
        _mm256_permute2f128_pd::<0x31>(q, t),
    );
    _mm256_hadd_pd(pr, qt)
}

/// One row's reduction, `(s0 + s2) + (s1 + s3)`, as in [`mul2_run`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn reduce1(s: std::arch::x86_64::__m256d) -> f64 {
    use std::arch::x86_64::{
        _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm_add_pd, _mm_add_sd, _mm_cvtsd_f64,
        _mm_unpackhi_pd,
    };
    let u = _mm_add_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd::<1>(s));
    _mm_cvtsd_f64(_mm_add_sd(u, _mm_unpackhi_pd(u, u)))
}

/// [`mul2_run_avx2`] for a run of 8 coefficients a row whose rows take two pairs in turn
/// (`at` of period 2): the two pairs' eight 4-wide coefficient vectors are loaded once and kept
/// in registers, so a row loads only its inputs. The same multiply–adds in the same order and
/// the same reductions, so the same bits.
///
/// # Safety
/// The CPU must support AVX2 and FMA; `pool` and `at` a [`FusedPair`]'s pool and a run's
/// offsets into it, every `at[j] = at[j mod 2]`, `x.len() = y.len() = at.len() + 7`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mul2_alternating_avx2(pool: &[f64], at: &[usize], x: &[f64], y: &[f64], out: &mut [f64]) {
    use std::arch::x86_64::{
        __m256d, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_set1_pd, _mm256_storeu_pd,
    };
    let rows = out.len();
    assert!(rows >= 2 && at.len() == rows && x.len() == rows + 7 && y.len() == x.len());
    debug_assert!(at.iter().enumerate().all(|(j, &o)| o == at[j % 2]));
    assert!(at[0] + 16 <= pool.len() && at[1] + 16 <= pool.len());
    // SAFETY: at[0] + 16 and at[1] + 16 are within the pool (checked above).
    let coef = |o: usize| unsafe {
        let pa = pool.as_ptr().add(o);
        [
            _mm256_loadu_pd(pa),
            _mm256_loadu_pd(pa.add(4)),
            _mm256_loadu_pd(pa.add(8)),
            _mm256_loadu_pd(pa.add(12)),
        ]
    };
    let (even, odd) = (coef(at[0]), coef(at[1]));
    // Row j's lane sums: A's two chunks on x, then B's two on y, as in `mul2_run_avx2`.
    // SAFETY: j < rows, so x[j..j + 8] and y[j..j + 8] are in bounds.
    let sums = |j: usize, c: &[__m256d; 4]| unsafe {
        let (px, py) = (x.as_ptr().add(j), y.as_ptr().add(j));
        let mut s = _mm256_set1_pd(-0.0);
        s = _mm256_fmadd_pd(c[0], _mm256_loadu_pd(px), s);
        s = _mm256_fmadd_pd(c[1], _mm256_loadu_pd(px.add(4)), s);
        s = _mm256_fmadd_pd(c[2], _mm256_loadu_pd(py), s);
        _mm256_fmadd_pd(c[3], _mm256_loadu_pd(py.add(4)), s)
    };
    let quads = rows / 4;
    for g in 0..quads {
        let j = 4 * g;
        let (p, q) = (sums(j, &even), sums(j + 1, &odd));
        let v = reduce4(p, q, sums(j + 2, &even), sums(j + 3, &odd));
        // SAFETY: j + 3 < rows = out.len().
        unsafe { _mm256_storeu_pd(out.as_mut_ptr().add(j), v) };
    }
    for (j, o) in out.iter_mut().enumerate().skip(4 * quads) {
        *o = reduce1(sums(j, if j % 2 == 0 { &even } else { &odd }));
    }
}

/// Coefficients per row of a [`FusedPair`] run of half-width `h`: `2h + 1` rounded up to a
/// multiple of 4.
fn padded_row(h: usize) -> usize {
    (2 * h + 1).div_ceil(4) * 4
}

impl FusedPair {
    /// Copies `a` and `b` (orders must agree) into run storage. The larger half-bandwidth
    /// must be odd, as a Hermite beam mesh's always is (3 or 7): a padded row of an even one
    /// would reach past [`FusedPair::padding`].
    #[must_use]
    pub fn new(a: &SymBand, b: &SymBand) -> Self {
        assert_eq!(a.n, b.n, "matrix orders differ");
        let n = a.n;
        let bw = a.bw.max(b.bw);
        assert!(
            bw % 2 == 1,
            "FusedPair needs an odd half-bandwidth, got {bw}"
        );
        let get = |m: &SymBand, i: usize, j: isize| {
            if j < 0 || j as usize >= n {
                0.0
            } else {
                m.get(i, j as usize)
            }
        };
        let reach = |i: usize| {
            (1..=bw)
                .rev()
                .find(|&k| {
                    let (lo, hi) = (i as isize - k as isize, (i + k) as isize);
                    [get(a, i, lo), get(a, i, hi), get(b, i, lo), get(b, i, hi)]
                        .iter()
                        .any(|&v| v != 0.0)
                })
                .unwrap_or(0)
        };
        // Row i of run half-width h: A's padded row, then B's.
        let pair = |i: usize, h: usize| -> Vec<f64> {
            let m = padded_row(h);
            [a, b]
                .iter()
                .flat_map(|mat| {
                    (0..m).map(move |k| {
                        if k <= 2 * h {
                            get(mat, i, (i + k) as isize - h as isize)
                        } else {
                            0.0
                        }
                    })
                })
                .collect()
        };
        // Rows are grouped as in `Runs::build` (only the widths are kept: coefficients go to
        // the pool), and equal pairs, compared bit for bit, are stored once.
        let rows = Runs::build(n, bw, reach, |_| 0, |_, _, _| 0.0);
        let mut pool = Vec::new();
        let mut seen: std::collections::HashMap<Vec<u64>, usize> = Default::default();
        let mut row_at = Vec::with_capacity(n);
        for r in &rows.runs {
            for i in r.start..r.end {
                let c = pair(i, r.width);
                let key: Vec<u64> = c.iter().map(|v| v.to_bits()).collect();
                let at = *seen.entry(key).or_insert_with(|| {
                    pool.extend_from_slice(&c);
                    pool.len() - c.len()
                });
                row_at.push(at);
            }
        }
        // Each pair holds 2·padded_row(h) values, a multiple of 8: whole lines.
        debug_assert!(pool.len() % 8 == 0);
        let pool = pool
            .chunks_exact(8)
            .map(|c| Line(c.try_into().expect("eight values")))
            .collect();
        let (runs, alternating) = split_alternating(&rows.runs, &row_at);
        Self {
            n,
            bw,
            runs,
            pool,
            row_at,
            alternating,
        }
    }

    /// The pool's values in order.
    fn pool(&self) -> &[f64] {
        // SAFETY: `Line` is `repr(C)` over `[f64; 8]`: 64 bytes, no padding, so the lines are
        // `8 · len` contiguous, initialised `f64`s.
        unsafe { std::slice::from_raw_parts(self.pool.as_ptr().cast::<f64>(), self.pool.len() * 8) }
    }

    /// Padding each input vector needs on both sides: the half-bandwidth plus one (a row's
    /// zero-padded coefficients reach one entry further).
    #[must_use]
    pub fn padding(&self) -> usize {
        self.bw + 1
    }

    /// Number of distinct rows stored (see [`FusedPair`]); the matrices have `n` rows.
    #[must_use]
    pub fn distinct_rows(&self) -> usize {
        let mut at = self.row_at.clone();
        at.sort_unstable();
        at.dedup();
        at.len()
    }

    /// `out = A·x + B·y`, with `x_pad`, `y_pad` of length `n + 2b` holding `x`, `y` at
    /// offset `b` and zeros in the padding.
    #[inline(always)]
    pub fn mul2(&self, x_pad: &[f64], y_pad: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        let avx2 = crate::numeric::has_avx2_fma();
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        self.mul2_with(avx2, x_pad, y_pad, out);
    }

    /// [`FusedPair::mul2`] with the AVX2 kernel where `avx2` is set (and the CPU has it) and the
    /// portable one otherwise; the two give the same bits.
    #[inline(always)]
    fn mul2_with(&self, avx2: bool, x_pad: &[f64], y_pad: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        let avx2 = avx2 && crate::numeric::has_avx2_fma();
        #[cfg(not(target_arch = "x86_64"))]
        let _ = avx2;
        let p = self.padding();
        assert!(x_pad.len() == self.n + 2 * p && y_pad.len() == x_pad.len() && out.len() == self.n);
        let pool = self.pool();
        for (r, &alternating) in self.runs.iter().zip(&self.alternating) {
            let m = padded_row(r.width);
            let at = &self.row_at[r.start..r.end];
            let window = p + r.start - r.width..p + r.end + m - r.width - 1;
            let (x, y) = (&x_pad[window.clone()], &y_pad[window]);
            let o = &mut out[r.start..r.end];
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (checked above); `pool` and `at` are
                // this pair's, and an alternating run has 8 coefficients a row and rows of
                // period 2 (`split_alternating`).
                if alternating {
                    unsafe { mul2_alternating_avx2(pool, at, x, y, o) };
                    continue;
                }
                if unsafe { mul2_run_avx2(m, pool, at, x, y, o) } {
                    continue;
                }
            }
            #[cfg(not(target_arch = "x86_64"))]
            let _ = alternating;
            // Literal lengths for the common widths, so that the inlined kernel unrolls.
            match m {
                4 => mul2_run(4, pool, at, x, y, o),
                8 => mul2_run(8, pool, at, x, y, o),
                12 => mul2_run(12, pool, at, x, y, o),
                16 => mul2_run(16, pool, at, x, y, o),
                20 => mul2_run(20, pool, at, x, y, o),
                _ => mul2_run(m, pool, at, x, y, o),
            }
        }
    }
}
