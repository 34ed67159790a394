//! Block LDLᵀ of a band matrix with **dense inverse pivots**, in twin order: solves whose
//! sweeps wait on four values per block of up to eight rows instead of on every row.
//!
//! A band solve is a chain: in [`super::LdlBand`] every row waits on the one before it (one
//! multiply–add's latency, five cycles on this machine's cores), so a sweep costs at least
//! five cycles a row whatever the width. A beam mesh has more structure
//! than its band: its DOFs come in **stations** (a rail node, or a rail node and the deck node
//! under it) and an element couples only neighbouring stations. Grouped into blocks of whole
//! stations (at most 8 DOFs), the matrix is block tridiagonal, `A = (D + L)·D⁻¹·(D + Lᵀ)`
//! with `L` the off-diagonal blocks of `A` itself and `D` the block pivots
//! (`D_k = A_kk − A_k,k−1·D_k−1⁻¹·A_k−1,k`). Stored as dense inverses, the pivots turn each
//! block's triangular solves into products that do not wait on each other:
//!
//! - forward: `t_k = D_k⁻¹·b_k − D_k⁻¹·A_k,k−1·t_k−1`,
//! - backward: `x_k = t_k − D_k⁻¹·A_k,k+1·x_k+1`,
//!
//! and since `A_k,k−1` reaches only the station next to the cut (at most 4 DOFs), each block
//! waits on 4 values of its neighbour, about 20 cycles for up to 8 rows. More multiply–adds
//! (about 16 per row for a whole solve against 15 for the band) but no row-by-row chain;
//! with two chains in lock step, one from each end towards a separator block in the middle
//! (the twin order of session 9's `TwinLdl`, which ran the band's rows so and which this
//! replaced), the solve is bound by loads instead of latency (docs/performance.md, session 10).
//!
//! **Layout.** Every block is handled through a window of 8 consecutive slots of the padded
//! vector that contains it (the left chain's blocks start their windows at their first row,
//! the right chain's end them at their last; the separator's starts at its first row where
//! there is room). A window slot outside the block is a **pass-through** row: an identity row
//! of the inverse pivot and zero rows of the coupling products, so that writing the window
//! back stores those slots' values unchanged (`1·v + Σ 0·w = v` for finite values). The
//! coupling products read a 4-slot window next to the block on each side.
//!
//! Every sum is in a fixed order of `f64::mul_add`s, products and additions, so a solve gives
//! the same bits on every CPU and in every build of the time loop; a matrix without the
//! station structure (a cut with at most 4 coupled DOFs on each side at least every 8 rows),
//! or too small for the windows, is refused with [`BandError::NoBlockPartition`].

use super::{via_padded, BandError, SymBand};

/// Largest block (and window): 8 DOFs, two rail/deck stations or four rail stations.
const B: usize = 8;
/// Interface: the DOFs of the station next to a cut that the coupling reaches, at most 4.
const I: usize = 4;

/// A column of an 8-row block matrix as two 4-wide halves.
type Col = [[f64; 4]; 2];

/// Coefficients of one chain block, 32-byte aligned for whole-register loads.
#[derive(Debug, Clone)]
#[repr(C, align(32))]
struct ChainCoef {
    /// `D⁻¹` by columns, with pass-through rows and columns (identity) outside the block.
    dinv: [Col; B],
    /// `−D⁻¹·A_k,prev` on the 4 slots of the previous block's interface window.
    f: [Col; I],
    /// `−D⁻¹·A_k,next` on the 4 slots of the next block's interface window.
    e: [Col; I],
}

/// Coefficients of the separator block: its inverse pivot and its coupling to the last block
/// of each chain.
#[derive(Debug, Clone)]
#[repr(C, align(32))]
struct SepCoef {
    dinv: [Col; B],
    /// `−D_S⁻¹·A_S,left` and `−D_S⁻¹·A_S,right` on the chains' interface windows.
    fl: [Col; I],
    fr: [Col; I],
}

/// Where a chain block sits in the padded vector (padded indices).
#[derive(Debug, Clone, Copy)]
struct Place {
    /// First slot of its 8-slot window.
    win: usize,
    /// First slots of the 4-slot interface windows of the previous and the next block in
    /// the chain's order (the chains run towards the separator).
    prev: usize,
    next: usize,
    /// The couplings reach only 2 slots (from `prev`, `next`): a rail station's.
    f_narrow: bool,
    e_narrow: bool,
    /// The block's own rows, natural indices `lo..hi`.
    lo: usize,
    hi: usize,
}

/// The block LDLᵀ factors of a [`SymBand`] in twin order (module documentation).
#[derive(Debug, Clone)]
pub struct BlockLdl {
    n: usize,
    pad: usize,
    /// Per lock-step position `k`: the left chain's block `k` (from row 0 up) and the right
    /// chain's (from row `n − 1` down), in this order.
    places: Vec<[Place; 2]>,
    coef: Vec<[ChainCoef; 2]>,
    sep_win: usize,
    sep_left: usize,
    sep_right: usize,
    sep: Box<SepCoef>,
}

impl SymBand {
    /// Block LDLᵀ factorisation with dense inverse pivots in twin order ([`BlockLdl`]).
    ///
    /// # Errors
    /// [`BandError::NonPositivePivot`] if the matrix is not positive definite;
    /// [`BandError::NoBlockPartition`] if it has no station structure the block solver can
    /// use (see [`BlockLdl`]).
    pub fn factor_block(&self) -> Result<BlockLdl, BandError> {
        BlockLdl::new(self)
    }
}

/// A dense row-major matrix of the factorisation's small blocks.
#[derive(Debug, Clone)]
struct Dense {
    r: usize,
    c: usize,
    v: Vec<f64>,
}

// Index loops read as the matrix formulas they are.
#[allow(clippy::needless_range_loop)]
impl Dense {
    fn zeros(r: usize, c: usize) -> Self {
        Self {
            r,
            c,
            v: vec![0.0; r * c],
        }
    }

    /// `A[rows, cols]` (natural indices; columns outside `0..n` are zero).
    fn of(a: &SymBand, rows: std::ops::Range<usize>, cols: std::ops::Range<isize>) -> Self {
        let mut m = Self::zeros(rows.len(), cols.len());
        for (ri, i) in rows.clone().enumerate() {
            for (ci, j) in cols.clone().enumerate() {
                if j >= 0 && (j as usize) < a.n {
                    m.v[ri * m.c + ci] = a.get(i, j as usize);
                }
            }
        }
        m
    }

    fn at(&self, i: usize, j: usize) -> f64 {
        self.v[i * self.c + j]
    }

    fn mul(&self, o: &Dense) -> Dense {
        assert_eq!(self.c, o.r);
        let mut m = Dense::zeros(self.r, o.c);
        for i in 0..self.r {
            for k in 0..self.c {
                let a = self.at(i, k);
                if a != 0.0 {
                    for j in 0..o.c {
                        m.v[i * o.c + j] += a * o.at(k, j);
                    }
                }
            }
        }
        m
    }

    fn transpose(&self) -> Dense {
        let mut m = Dense::zeros(self.c, self.r);
        for i in 0..self.r {
            for j in 0..self.c {
                m.v[j * self.r + i] = self.at(i, j);
            }
        }
        m
    }

    fn sub_assign(&mut self, o: &Dense) {
        for (a, b) in self.v.iter_mut().zip(&o.v) {
            *a -= b;
        }
    }

    /// The inverse of a symmetric positive definite matrix, by LDLᵀ; `first` is the natural
    /// index of its first row, for the error.
    fn spd_inverse(&self, first: usize) -> Result<Dense, BandError> {
        let n = self.r;
        let mut l = Dense::zeros(n, n);
        let mut d = vec![0.0; n];
        for j in 0..n {
            let mut djj = self.at(j, j);
            for k in 0..j {
                djj -= l.at(j, k) * l.at(j, k) * d[k];
            }
            if djj.is_nan() || djj <= 0.0 {
                return Err(BandError::NonPositivePivot {
                    index: first + j,
                    pivot: djj,
                });
            }
            d[j] = djj;
            l.v[j * n + j] = 1.0;
            for i in j + 1..n {
                let mut s = self.at(i, j);
                for k in 0..j {
                    s -= l.at(i, k) * l.at(j, k) * d[k];
                }
                l.v[i * n + j] = s / djj;
            }
        }
        let mut inv = Dense::zeros(n, n);
        let mut y = vec![0.0; n];
        for c in 0..n {
            y.fill(0.0);
            y[c] = 1.0;
            for i in 0..n {
                for k in 0..i {
                    y[i] -= l.at(i, k) * y[k];
                }
            }
            for (yi, di) in y.iter_mut().zip(&d) {
                *yi /= di;
            }
            for i in (0..n).rev() {
                for k in i + 1..n {
                    y[i] -= l.at(k, i) * y[k];
                }
            }
            for i in 0..n {
                inv.v[i * n + c] = y[i];
            }
        }
        Ok(inv)
    }
}

/// A block's rows `lo..hi` (natural), its window's first row `w0` (natural, may be negative
/// into the padding) and the matrices to embed: the inverse pivot, padded with pass-through
/// rows, and coupling products `−D⁻¹·A[block, window]` for interface windows.
fn embed_dinv(dinv: &Dense, lo: usize, w0: isize) -> [Col; B] {
    let mut out = [[[0.0; 4]; 2]; B];
    let local = |i: usize| (i as isize - w0) as usize;
    let rows: Vec<usize> = (0..dinv.r).map(|i| local(lo + i)).collect();
    for (s, col) in out.iter_mut().enumerate() {
        // Pass-through row and column unless `s` is one of the block's rows.
        if let Some(cj) = rows.iter().position(|&r| r == s) {
            for (ri, &r) in rows.iter().enumerate() {
                col[r / 4][r % 4] = dinv.at(ri, cj);
            }
        } else {
            col[s / 4][s % 4] = 1.0;
        }
    }
    out
}

fn embed_coupling(m: &Dense, lo: usize, w0: isize) -> [Col; I] {
    embed_columns(m, lo, w0, 0, I)
}

/// Columns `c0..c0 + k` of `−m` in the window's rows (see [`embed_dinv`]).
fn embed_columns(m: &Dense, lo: usize, w0: isize, c0: usize, k: usize) -> [Col; I] {
    let mut out = [[[0.0; 4]; 2]; I];
    for (c, col) in out.iter_mut().enumerate().take(k) {
        for i in 0..m.r {
            let r = (lo as isize + i as isize - w0) as usize;
            col[r / 4][r % 4] = -m.at(i, c0 + c);
        }
    }
    out
}

/// A coupling product on an interface window, narrowed to 2 columns where the neighbouring
/// station has at most 2 coupled DOFs (a rail station): the coefficients, the shift of the
/// window's start and whether it is narrow.
fn embed_interface(m: &Dense, lo: usize, w0: isize) -> ([Col; I], usize, bool) {
    let nz: Vec<usize> = (0..m.c)
        .filter(|&c| (0..m.r).any(|i| m.at(i, c) != 0.0))
        .collect();
    let c0 = nz.first().copied().unwrap_or(0).min(I - 2);
    if nz.iter().all(|&c| c < c0 + 2) {
        (embed_columns(m, lo, w0, c0, 2), c0, true)
    } else {
        (embed_coupling(m, lo, w0), 0, false)
    }
}

/// The inverse pivot of the block `rows`: `(A_rr − Σ_p A_rp·D_p⁻¹·A_pr)⁻¹` over the blocks `p`
/// eliminated into it (`eliminated`: their rows and inverse pivots).
fn inverse_pivot(
    a: &SymBand,
    rows: std::ops::Range<usize>,
    eliminated: &[Option<(std::ops::Range<usize>, Dense)>],
) -> Result<Dense, BandError> {
    let span = |r: &std::ops::Range<usize>| r.start as isize..r.end as isize;
    let mut d = Dense::of(a, rows.clone(), span(&rows));
    for (pr, pinv) in eliminated.iter().flatten() {
        let c = Dense::of(a, rows.clone(), span(pr));
        d.sub_assign(&c.mul(pinv).mul(&c.transpose()));
    }
    d.spd_inverse(rows.start)
}

impl BlockLdl {
    #[allow(clippy::needless_range_loop)] // the matrix scans
    fn new(a: &SymBand) -> Result<Self, BandError> {
        let (n, bw) = (a.n, a.bw);
        let pad = bw + 1;
        let refuse = |row: usize| Err(BandError::NoBlockPartition { row });
        // The interface windows reach 4 slots beyond the vector; the block windows need 8 rows.
        if pad < I || n + pad < B {
            return refuse(0);
        }
        // A cut before row `c` is usable if every entry across it couples the 4 rows before
        // the cut with the 4 after it at most.
        let mut cut = vec![true; n + 1];
        for i in 0..n {
            for j in i.saturating_sub(bw)..i {
                if a.get(i, j) != 0.0 {
                    for (c, ok) in cut.iter_mut().enumerate().take(i + 1).skip(j + 1) {
                        if i >= c + I || j + I < c {
                            *ok = false;
                        }
                    }
                }
            }
        }
        // A block `lo..hi` keeps its neighbours apart if no row before it reaches past it:
        // the furthest row any row before `c` reaches, and the nearest any row from `c` on
        // reaches back to.
        let mut reach = vec![0usize; n + 1];
        let mut back = vec![n; n + 1];
        for i in 0..n {
            for j in i.saturating_sub(bw)..=i {
                if a.get(i, j) != 0.0 {
                    reach[j + 1] = reach[j + 1].max(i);
                    back[i] = back[i].min(j);
                }
            }
        }
        for c in 1..=n {
            reach[c] = reach[c].max(reach[c - 1]);
        }
        for c in (0..n).rev() {
            back[c] = back[c].min(back[c + 1]);
        }
        // `l..cl` (after `l`) and `cr..r` (before `r`) as blocks; `cl..cr` as the separator.
        let left_ok = |l: usize, cl: usize| cut[cl] && (l == 0 || reach[l] < cl);
        let right_ok = |r: usize, cr: usize| cut[cr] && (r == n || back[r] >= cr);
        let sep_ok = |cl: usize, cr: usize| cl == 0 || reach[cl] < cr;
        // Blocks of whole stations, pairs from both ends, until the middle fits a block.
        let (mut l, mut r) = (0, n);
        let (mut left, mut right) = (Vec::new(), Vec::new());
        loop {
            if r - l <= B && sep_ok(l, r) {
                break;
            }
            if r - l <= 3 * B {
                // A last pair that leaves a separator of 1 to 8 rows, as even as it comes.
                let pair = (l + 1..=(l + B).min(r))
                    .rev()
                    .filter(|&cl| left_ok(l, cl))
                    .flat_map(|cl| {
                        (r.saturating_sub(B).max(cl + 1)..r)
                            .filter(move |&cr| cr - cl <= B && right_ok(r, cr) && sep_ok(cl, cr))
                            .map(move |cr| (cl, cr))
                    })
                    .min_by_key(|&(cl, cr)| (cl - l).abs_diff(r - cr));
                if let Some((cl, cr)) = pair {
                    left.push(l..cl);
                    right.push(cr..r);
                    (l, r) = (cl, cr);
                    break;
                }
            }
            let Some(cl) = (l + 1..=(l + B).min(r - 1)).rev().find(|&c| left_ok(l, c)) else {
                return refuse(l);
            };
            let Some(cr) = (r.saturating_sub(B).max(cl + 1)..r).find(|&c| right_ok(r, c)) else {
                return refuse(r - 1);
            };
            left.push(l..cl);
            right.push(cr..r);
            (l, r) = (cl, cr);
        }
        let sep = l..r;
        // Segment of every row, in natural order: left blocks, separator, right blocks.
        let nb = left.len();
        let mut seg = vec![0usize; n];
        for (k, b) in left.iter().enumerate() {
            seg[b.clone()].fill(k);
        }
        seg[sep.clone()].fill(nb);
        for (k, b) in right.iter().enumerate() {
            seg[b.clone()].fill(2 * nb - k);
        }
        // Block tridiagonal: entries only within a segment or between neighbouring ones.
        for i in 0..n {
            for j in i.saturating_sub(bw)..i {
                if a.get(i, j) != 0.0 && seg[i] - seg[j] > 1 {
                    return refuse(i);
                }
            }
        }
        let p = pad as isize;
        let fits = |w0: isize, len: usize| w0 >= -p && w0 + len as isize <= (n + pad) as isize;
        // Eliminate each chain from its end towards the separator.
        let mut coef: Vec<[ChainCoef; 2]> = Vec::with_capacity(nb);
        let mut places: Vec<[Place; 2]> = Vec::with_capacity(nb);
        // Per chain, the block eliminated last: its rows and inverse pivot.
        let mut last: [Option<(std::ops::Range<usize>, Dense)>; 2] = [None, None];
        for k in 0..nb {
            let mut pair: Vec<(ChainCoef, Place)> = Vec::with_capacity(2);
            for (side, blocks) in [&left, &right].into_iter().enumerate() {
                let rows = blocks[k].clone();
                let (lo, hi) = (rows.start, rows.end);
                let dinv = inverse_pivot(a, rows.clone(), &last[side..=side])?;
                // Window and interface windows: the left chain runs up, the right one down.
                let (w0, prev0, next0) = if side == 0 {
                    (lo as isize, lo as isize - I as isize, hi as isize)
                } else {
                    (
                        hi as isize - B as isize,
                        hi as isize,
                        lo as isize - I as isize,
                    )
                };
                if !fits(w0, B) || !fits(prev0, I) || !fits(next0, I) {
                    return refuse(lo);
                }
                let iface = |s: isize| Dense::of(a, rows.clone(), s..s + I as isize);
                let f = dinv.mul(&iface(prev0));
                let e = dinv.mul(&iface(next0));
                let (f, fs, f_narrow) = embed_interface(&f, lo, w0);
                let (e, es, e_narrow) = embed_interface(&e, lo, w0);
                let c = ChainCoef {
                    dinv: embed_dinv(&dinv, lo, w0),
                    f,
                    e,
                };
                let at = |s: isize| (s + p) as usize;
                pair.push((
                    c,
                    Place {
                        win: at(w0),
                        prev: at(prev0) + fs,
                        next: at(next0) + es,
                        f_narrow,
                        e_narrow,
                        lo,
                        hi,
                    },
                ));
                last[side] = Some((rows, dinv));
            }
            let [(c0, p0), (c1, p1)]: [(ChainCoef, Place); 2] = pair.try_into().unwrap();
            coef.push([c0, c1]);
            places.push([p0, p1]);
        }
        // The separator, with both chains' last blocks eliminated into it.
        let (slo, shi) = (sep.start, sep.end);
        let dinv = inverse_pivot(a, sep.clone(), &last)?;
        let w0 = (slo as isize).min((n + pad) as isize - B as isize);
        let (l0, r0) = (slo as isize - I as isize, shi as isize);
        if !fits(w0, B) || !fits(l0, I) || !fits(r0, I) || w0 + (B as isize) < shi as isize {
            return refuse(slo);
        }
        let iface = |s: isize| dinv.mul(&Dense::of(a, sep.clone(), s..s + I as isize));
        let sep_coef = SepCoef {
            dinv: embed_dinv(&dinv, slo, w0),
            fl: embed_coupling(&iface(l0), slo, w0),
            fr: embed_coupling(&iface(r0), slo, w0),
        };
        let at = |s: isize| (s + p) as usize;
        Ok(Self {
            n,
            pad,
            places,
            coef,
            sep_win: at(w0),
            sep_left: at(l0),
            sep_right: at(r0),
            sep: Box::new(sep_coef),
        })
    }

    /// Order of the factorised matrix.
    #[must_use]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Zeros [`BlockLdl::solve_padded`] needs on each side of the vector: the half-bandwidth
    /// plus one, as for [`super::FusedPair::padding`].
    #[must_use]
    pub fn padding(&self) -> usize {
        self.pad
    }

    /// Solves `A·x = b` in place (`b` becomes `x`). Allocates a padded copy; a time loop
    /// should keep its vectors padded and call [`BlockLdl::solve_padded`].
    pub fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n);
        self.solve_sparse_rhs_in_place(x, 0, self.n.saturating_sub(1));
    }

    /// [`BlockLdl::solve_in_place`] for a right-hand side that is zero outside rows
    /// `lo..=hi`, skipping the forward sweeps' leading zero blocks (the same bits).
    pub fn solve_sparse_rhs_in_place(&self, x: &mut [f64], lo: usize, hi: usize) {
        assert_eq!(x.len(), self.n);
        via_padded(x, self.pad, |xp| self.solve_padded_range(xp, lo, hi));
    }

    /// Solves `A·x = b` in place on a padded vector: `xp` has length `n + 2·padding()`, holds
    /// `b` at offset `padding()` and zeros around it, and on return holds `x` there; the
    /// padding stays zero (for finite `x`). No allocation.
    #[inline(always)]
    pub fn solve_padded(&self, xp: &mut [f64]) {
        self.solve::<false>(xp, 0, self.n.saturating_sub(1));
    }

    /// [`BlockLdl::solve_padded`] for a sparse right-hand side, zero outside rows `lo..=hi`
    /// and perhaps in blocks between: the forward sweeps start at the first lock-step position
    /// where either chain's block meets those rows (before it both compute exact zeros, which
    /// the vector already holds), and a block whose window is zero skips its product with the
    /// inverse pivot (exact zeros too). The same bits as the full solve.
    #[inline(always)]
    pub fn solve_padded_range(&self, xp: &mut [f64], lo: usize, hi: usize) {
        self.solve::<true>(xp, lo, hi);
    }

    #[inline(always)]
    fn solve<const SPARSE: bool>(&self, xp: &mut [f64], lo: usize, hi: usize) {
        assert_eq!(xp.len(), self.n + 2 * self.pad, "padded vector length");
        let meets = |pl: &Place| pl.lo <= hi && lo < pl.hi;
        let start = self
            .places
            .iter()
            .position(|[l, r]| meets(l) || meets(r))
            .unwrap_or(self.places.len());
        for ([pl, pr], [cl, cr]) in self.places[start..].iter().zip(&self.coef[start..]) {
            forward::<SPARSE>(cl, pl, xp);
            forward::<SPARSE>(cr, pr, xp);
        }
        separator(&self.sep, xp, self.sep_win, self.sep_left, self.sep_right);
        for ([pl, pr], [cl, cr]) in self.places.iter().zip(&self.coef).rev() {
            backward(cl, pl, xp);
            backward(cr, pr, xp);
        }
    }
}

#[inline(always)]
fn fma4(c: &[f64; 4], v: f64, acc: [f64; 4]) -> [f64; 4] {
    [
        c[0].mul_add(v, acc[0]),
        c[1].mul_add(v, acc[1]),
        c[2].mul_add(v, acc[2]),
        c[3].mul_add(v, acc[3]),
    ]
}

#[inline(always)]
fn mul4(c: &[f64; 4], v: f64) -> [f64; 4] {
    [c[0] * v, c[1] * v, c[2] * v, c[3] * v]
}

#[inline(always)]
fn add4(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

/// `Σ_c m[c]·v[c]` over an interface window, half `h`: `(m0·v0 + m1·v1) + (m2·v2 + m3·v3)`,
/// two multiply–adds deep.
#[inline(always)]
fn iface(m: &[Col; I], v: &[f64; I], h: usize) -> [f64; 4] {
    add4(
        fma4(&m[1][h], v[1], mul4(&m[0][h], v[0])),
        fma4(&m[3][h], v[3], mul4(&m[2][h], v[2])),
    )
}

/// `D⁻¹·b` on a window, half `h`, in two partial sums (even and odd columns).
#[inline(always)]
fn pivot(dinv: &[Col; B], b: &[f64; B], h: usize) -> [f64; 4] {
    let (mut even, mut odd) = ([0.0; 4], [0.0; 4]);
    for c in (0..B).step_by(2) {
        even = fma4(&dinv[c][h], b[c], even);
        odd = fma4(&dinv[c + 1][h], b[c + 1], odd);
    }
    add4(even, odd)
}

#[inline(always)]
fn load<const N: usize>(xp: &[f64], at: usize) -> [f64; N] {
    xp[at..at + N].try_into().unwrap()
}

#[inline(always)]
fn store(xp: &mut [f64], at: usize, lo: [f64; 4], hi: [f64; 4]) {
    xp[at..at + 4].copy_from_slice(&lo);
    xp[at + 4..at + 8].copy_from_slice(&hi);
}

/// `Σ_c m[c]·v[c]` over a narrow (2-slot) interface window, half `h`.
#[inline(always)]
fn iface2(m: &[Col; I], v: &[f64; 2], h: usize) -> [f64; 4] {
    fma4(&m[1][h], v[1], mul4(&m[0][h], v[0]))
}

/// One block of the forward sweep: `t = D⁻¹·b + F·t_prev` on the window at `win`, with the
/// previous block's interface at `prev` (added last: it is what the chain waits on).
/// With `SPARSE`, a window of zeros skips the product with `D⁻¹`, whose value is then exactly
/// `+0` (every multiply–add starts from `+0`), so the result has the same bits.
#[inline(always)]
fn forward<const SPARSE: bool>(c: &ChainCoef, pl: &Place, xp: &mut [f64]) {
    let b = load::<B>(xp, pl.win);
    let (g0, g1) = if pl.f_narrow {
        let v = load::<2>(xp, pl.prev);
        (iface2(&c.f, &v, 0), iface2(&c.f, &v, 1))
    } else {
        let v = load::<I>(xp, pl.prev);
        (iface(&c.f, &v, 0), iface(&c.f, &v, 1))
    };
    let (p0, p1) = if SPARSE && b.iter().fold(true, |z, &v| z & (v == 0.0)) {
        ([0.0; 4], [0.0; 4])
    } else {
        (pivot(&c.dinv, &b, 0), pivot(&c.dinv, &b, 1))
    };
    store(xp, pl.win, add4(p0, g0), add4(p1, g1));
}

/// One block of the backward sweep: `x = t + E·x_next`.
#[inline(always)]
fn backward(c: &ChainCoef, pl: &Place, xp: &mut [f64]) {
    let t = load::<B>(xp, pl.win);
    let (g0, g1) = if pl.e_narrow {
        let v = load::<2>(xp, pl.next);
        (iface2(&c.e, &v, 0), iface2(&c.e, &v, 1))
    } else {
        let v = load::<I>(xp, pl.next);
        (iface(&c.e, &v, 0), iface(&c.e, &v, 1))
    };
    let lo = add4([t[0], t[1], t[2], t[3]], g0);
    let hi = add4([t[4], t[5], t[6], t[7]], g1);
    store(xp, pl.win, lo, hi);
}

/// The separator block: `x_S = D_S⁻¹·b_S + F_l·t_left + F_r·t_right`.
#[inline(always)]
fn separator(s: &SepCoef, xp: &mut [f64], win: usize, left: usize, right: usize) {
    let b = load::<B>(xp, win);
    let (vl, vr) = (load::<I>(xp, left), load::<I>(xp, right));
    // Written out, not as a closure: a closure is not always inlined into the time loop's
    // AVX2 copy, and outside it `mul_add` is a library call.
    let lo = add4(
        pivot(&s.dinv, &b, 0),
        add4(iface(&s.fl, &vl, 0), iface(&s.fr, &vr, 0)),
    );
    let hi = add4(
        pivot(&s.dinv, &b, 1),
        add4(iface(&s.fl, &vl, 1), iface(&s.fr, &vr, 1)),
    );
    store(xp, win, lo, hi);
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A diagonally dominant matrix of `stations` stations of `sizes(s)` DOFs each, every
    /// station coupled to itself and its neighbours (the structure of a rail/deck mesh), with
    /// irregular entries.
    pub(in crate::fe::band) fn stations(sizes: &[usize]) -> SymBand {
        let n: usize = sizes.iter().sum();
        let starts: Vec<usize> = sizes
            .iter()
            .scan(0, |s, &k| {
                *s += k;
                Some(*s - k)
            })
            .collect();
        let bw = sizes
            .windows(2)
            .map(|w| w[0] + w[1] - 1)
            .chain(sizes.iter().map(|&k| k - 1))
            .max()
            .unwrap_or(0);
        let mut a = SymBand::zeros(n, bw);
        for (s, &k) in sizes.iter().enumerate() {
            let lo = starts[s];
            let hi = if s + 1 < sizes.len() {
                lo + k + sizes[s + 1]
            } else {
                lo + k
            };
            for i in lo..lo + k {
                a.add(i, i, 9.0 + (i as f64 * 0.9).sin());
                for j in i + 1..hi {
                    a.add(
                        j,
                        i,
                        (0.7 + ((i * 7 + j * 3) as f64).cos()) / (1.0 + (j - i) as f64),
                    );
                }
            }
        }
        a
    }

    /// Rail-only approaches, a rail/deck span with supports of 3 DOFs, as in `Structure`.
    pub(in crate::fe::band) fn mesh(approach: usize, span: usize) -> Vec<usize> {
        let mut s = vec![2; approach];
        s.push(3);
        s.extend(std::iter::repeat_n(4, span));
        s.push(3);
        s.extend(std::iter::repeat_n(2, approach));
        if approach > 0 {
            // The rail is pinned at its ends.
            let k = s.len();
            (s[0], s[k - 1]) = (1, 1);
        }
        s
    }

    fn cases() -> Vec<SymBand> {
        let mut out = Vec::new();
        for (ap, sp) in [
            (0, 1),
            (1, 2),
            (2, 3),
            (5, 7),
            (8, 9),
            (10, 20),
            (30, 51),
            (61, 50),
        ] {
            out.push(stations(&mesh(ap, sp)));
        }
        // Beams alone (deck only, supports of 1 DOF) and irregular station sizes.
        for k in [4, 5, 9, 20, 40, 41, 51] {
            let mut s = vec![2; k];
            s[0] = 1;
            s[k - 1] = 1;
            out.push(stations(&s));
        }
        for k in [7, 13, 40] {
            out.push(stations(
                &(0..k).map(|i| 1 + (i * 5 + 3) % 4).collect::<Vec<_>>(),
            ));
        }
        out
    }

    fn padded(b: &[f64], p: usize) -> Vec<f64> {
        let mut xp = vec![0.0; b.len() + 2 * p];
        xp[p..p + b.len()].copy_from_slice(b);
        xp
    }

    /// The block solve recovers `x` from `A·x` to within 1e-13 (condition numbers below 10
    /// here; `LdlBand`'s own test holds 1e-14 on its matrices), agrees with `LdlBand` to 1e-13 and leaves the
    /// padding zero: station meshes from all-separator to many blocks, rail-only and
    /// rail/deck stations, supports, irregular station sizes.
    #[test]
    fn block_solve_recovers_the_solution() {
        let mut solved = 0;
        for a in cases() {
            let n = a.n();
            let Ok(f) = a.factor_block() else {
                assert!(n + a.bandwidth() + 1 < B, "n {n}: refused");
                continue;
            };
            solved += 1;
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos() + 0.1).collect();
            let mut b = vec![0.0; n];
            a.mul_vec(&x, &mut b);
            let p = f.padding();
            let mut xp = padded(&b, p);
            f.solve_padded(&mut xp);
            let mut xl = b.clone();
            a.factor().unwrap().solve_in_place(&mut xl);
            for i in 0..n {
                let got = xp[p + i];
                assert!(
                    (got - x[i]).abs() <= 1e-13 && (got - xl[i]).abs() <= 1e-13,
                    "n {n} row {i}: {got} vs {} (LdlBand {})",
                    x[i],
                    xl[i]
                );
            }
            assert!(xp[..p].iter().chain(&xp[p + n..]).all(|&z| z == 0.0));
        }
        assert!(solved >= 14, "{solved} solved");
    }

    /// A right-hand side that is zero outside `lo..=hi` gives the same bits whether the
    /// forward sweeps skip the leading zero blocks or not.
    #[test]
    fn range_solve_equals_full_solve_bit_for_bit() {
        for a in cases() {
            let n = a.n();
            let Ok(f) = a.factor_block() else { continue };
            let p = f.padding();
            for (lo, hi) in [
                (0, 0),
                (n / 3, n / 2),
                (n / 2, n - 1),
                (n - 1, n - 1),
                (1, n / 4),
            ] {
                let (lo, hi) = (lo.min(n - 1), hi.min(n - 1).max(lo.min(n - 1)));
                // The whole range, and its ends only (zero blocks between nonzero ones).
                for gap in [false, true] {
                    let b: Vec<f64> = (0..n)
                        .map(|i| {
                            let ends = i < lo + 3 || i + 3 > hi;
                            if (lo..=hi).contains(&i) && (!gap || ends) {
                                1.0 + i as f64
                            } else {
                                0.0
                            }
                        })
                        .collect();
                    let mut full = padded(&b, p);
                    f.solve_padded(&mut full);
                    let mut part = padded(&b, p);
                    f.solve_padded_range(&mut part, lo, hi);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&full),
                        bits(&part),
                        "n {n} range {lo}..={hi} gap {gap}"
                    );
                }
            }
        }
    }

    /// A band without station structure (every row coupled to the 7 before it) is refused, as
    /// is a matrix that is not positive definite.
    #[test]
    fn unsuitable_matrices_are_refused() {
        let mut a = SymBand::zeros(40, 7);
        for i in 0..40 {
            a.add(i, i, 10.0);
            for k in 1..=7.min(i) {
                a.add(i, i - k, 0.5 / k as f64);
            }
        }
        assert!(matches!(
            a.factor_block(),
            Err(BandError::NoBlockPartition { .. })
        ));
        let mut a = stations(&mesh(10, 20));
        a.add(60, 60, -80.0);
        assert!(matches!(
            a.factor_block(),
            Err(BandError::NonPositivePivot { .. })
        ));
    }
}
