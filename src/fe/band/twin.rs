//! LDLᵀ of a band matrix in **twin order**, whose solves run two independent sweeps side by
//! side.
//!
//! A forward or backward sweep of a band solve is one chain of rows, each waiting on the one
//! before it (one fused multiply–add's latency) and issuing its own `W` multiply–adds. Two
//! independent chains in the two lanes of one register issue one chain's instructions for two
//! rows and overlap their waits (docs/performance.md, session 9: 4,100 → 2,620 ticks a solve
//! on the benchmark's 444-DOF rail/deck mesh; two chains interleaved in scalar code did not
//! pay, session 6). Any `bw`
//! consecutive DOFs of a band matrix of half-bandwidth `bw` separate the DOFs before them from
//! the DOFs after them, so with a **separator** `S` of `bw` (or `bw + 1`) DOFs in the middle,
//! `A` splits into a left chain `0..m` (natural order), a right chain `n−1, n−2, …, n−m`
//! (reversed, so that it too ends next to the separator), and `S`. Ordered as the two chains
//! interleaved row by row, then `S`, the factor `L` couples no row of one chain to the other,
//! and creates no fill outside the chains' own bands and the separator's rows (a separator row
//! reaches back only into the last `bw` rows of each chain). Each sweep therefore runs the two
//! chains in lock step, as the two lanes of one register, and the separator as a small dense
//! block at the meeting point: half the chain length, at the same cost per row.
//!
//! The factor is computed by [`SymBand::factor`]'s elimination on the interleaved matrix
//! (a band of half-bandwidth below `3·bw`), so it is the same LDLᵀ, only in another order;
//! the solutions agree with [`LdlBand`]'s to rounding (the operations differ), and are the
//! same bit for bit on any CPU, since every step is one `f64::mul_add` or product in a fixed
//! order.

use std::cell::Cell;

use super::{dot, via_padded, BandError, Runs, SymBand};

/// `$body` for `$t = 0, 1, …, $w − 1`, written out: with every index a constant the ring stays
/// in registers and the coefficients' bounds checks fold away. (A loop is not always
/// unrolled where the kernels are inlined into a large time loop.)
macro_rules! unrolled {
    ($t:ident, $w:expr, $body:block) => {
        unrolled!(@ $t, $w, $body, 0 1 2 3 4 5 6 7)
    };
    (@ $t:ident, $w:expr, $body:block, $($k:literal)*) => {
        $( if $k < $w { let $t: usize = $k; $body } )*
    };
}

/// The factors of a [`SymBand`] in twin order (see the module documentation), with kernel-ready
/// coefficients: `L`'s chain columns and rows as lane pairs, `1/D`, and the separator's dense
/// block.
#[derive(Debug, Clone)]
pub struct TwinLdl {
    n: usize,
    bw: usize,
    /// Rows in each chain: the left chain is natural rows `0..m`, the right one natural rows
    /// `n−1` down to `n−m`; the separator is rows `m..m + ns`.
    m: usize,
    ns: usize,
    /// `1/D` per chain row, lanes interleaved (`[left, right]`).
    dinv: Vec<f64>,
    /// Forward sweep by columns: per chain column `j` of a run of width `W`, the pairs
    /// `−L[j+1+k][j]` for `k < W` (zero beyond the chain's end).
    fwd: Runs,
    /// Backward sweep by rows: per chain row `j`, the pairs `−L[j][j−1−k]`.
    bwd: Runs,
    /// The separator's dense block, in the layout its sweeps use.
    sep: Separator,
}

/// The separator block's coefficients: zero-padded to fixed sizes where it has at most 8 rows
/// and the chains at least 8 (every rail/deck mesh), so that its sweeps unroll into vector
/// registers; otherwise at their own sizes.
#[derive(Debug, Clone)]
enum Separator {
    Padded(Box<Sep8>),
    General(SepGeneral),
}

/// The separator block at its own sizes ([`TwinLdl::separator`]).
#[derive(Debug, Clone)]
struct SepGeneral {
    /// Chain rows next to the separator that a separator row reaches: `min(bw, m)`.
    tail: usize,
    /// Per separator row `s`: `−L[s][j]·D_j` over the `tail` chain rows on each side of the
    /// separator, in natural order (applied to the forward sweep's stored `y_j/D_j`).
    cin: Vec<f64>,
    /// Per separator row `s`: `−L[s][j]` over the same rows (the backward sweep's update of
    /// the chains' tails).
    cout: Vec<f64>,
    /// The separator's own unit lower factor, `−L[s][s′]` for `s′ < s`, row-major `ns × ns`.
    l: Vec<f64>,
    /// `1/D` of the separator rows.
    dinv: Vec<f64>,
}

/// The separator's coefficients padded to 8 rows and to 8 tail rows on each side (the cells
/// `m − 8 … m − 1` and `m + ns … m + ns + 7`, `k` below), zeros where a row or cell is
/// not coupled. A zero coefficient leaves its target unchanged (`0·y + a = a` for finite
/// `y`), so the padded sweeps compute the unpadded ones' values (in their own fixed order of
/// additions, so not their bits).
#[derive(Debug, Clone)]
struct Sep8 {
    /// `cin[k][s] = −L[s][j_k]·D_{j_k}`.
    cin: [[f64; 8]; 16],
    /// `col[q][s] = −L[s][q]` for `s > q`.
    col: [[f64; 8]; 8],
    /// `row[s][q] = −L[s][q]` for `q < s`.
    row: [[f64; 8]; 8],
    /// `cout[s][k] = −L[s][j_k]`.
    cout: [[f64; 16]; 8],
    /// `1/D` of the separator rows, zero for the padding.
    dinv: [f64; 8],
}

impl SymBand {
    /// LDLᵀ factorisation in twin order ([`TwinLdl`]), for solves that run two sweeps side by
    /// side.
    ///
    /// # Errors
    /// [`BandError::NonPositivePivot`] if the matrix is not positive definite (the index is
    /// that of the twin order).
    pub fn factor_twin(&self) -> Result<TwinLdl, BandError> {
        TwinLdl::new(self)
    }
}

impl TwinLdl {
    #[allow(clippy::needless_range_loop)] // the padded separator's index formulas
    fn new(a: &SymBand) -> Result<Self, BandError> {
        // A diagonal matrix is treated as a band of width 1 (with zeros there).
        let (n, bw) = (a.n, a.bw.max(1));
        // Too small to split: everything is separator.
        let ns = if n <= 2 * bw + 2 {
            n
        } else {
            bw + (n - bw) % 2
        };
        let m = (n - ns) / 2;
        // Twin index of natural row `i`.
        let twin = |i: usize| -> usize {
            if i < m {
                2 * i
            } else if i < m + ns {
                2 * m + (i - m)
            } else {
                2 * (n - 1 - i) + 1
            }
        };
        let mut big_bw = 0;
        for i in 0..n {
            for j in i.saturating_sub(bw)..=i {
                if a.get(i, j) != 0.0 {
                    big_bw = big_bw.max(twin(i).abs_diff(twin(j)));
                }
            }
        }
        let mut t = SymBand::zeros(n, big_bw);
        for i in 0..n {
            for j in i.saturating_sub(bw)..=i {
                let v = a.get(i, j);
                if v != 0.0 {
                    t.add(twin(i), twin(j), v);
                }
            }
        }
        let (l, d) = t.factor_raw()?;
        let w = big_bw + 1;
        // L[i][j] of the twin order, zero outside the band.
        let at = |i: usize, j: usize| -> f64 {
            if j > i || i - j > big_bw {
                0.0
            } else {
                l[i * w + big_bw - (i - j)]
            }
        };
        // Chain row `j` of lane `lane` in the twin order.
        let chain = |j: usize, lane: usize| 2 * j + lane;
        let same_lane = |i: usize, j: usize, lane: usize| at(chain(i, lane), chain(j, lane));
        debug_assert!((0..m).all(|i| {
            (i.saturating_sub(bw + 1)..=i)
                .all(|j| at(chain(i, 1), chain(j, 0)) == 0.0 && at(chain(i, 0), chain(j, 1)) == 0.0)
        }));
        let col_reach = |j: usize| {
            (1..=bw)
                .rev()
                .find(|&k| j + k < m && (0..2).any(|ln| same_lane(j + k, j, ln) != 0.0))
                .unwrap_or(0)
        };
        let row_reach = |j: usize| {
            (1..=bw.min(j))
                .rev()
                .find(|&k| (0..2).any(|ln| same_lane(j, j - k, ln) != 0.0))
                .unwrap_or(0)
        };
        let fwd = Runs::build(
            m,
            bw,
            merge_short(m, bw, col_reach),
            |width| 2 * width,
            |j, _, k| {
                let (kk, lane) = (k / 2, k % 2);
                if j + 1 + kk < m {
                    -same_lane(j + 1 + kk, j, lane)
                } else {
                    0.0
                }
            },
        );
        let bwd = Runs::build(
            m,
            bw,
            merge_short(m, bw, row_reach),
            |width| 2 * width,
            |j, _, k| {
                let (kk, lane) = (k / 2, k % 2);
                if kk < j {
                    -same_lane(j, j - 1 - kk, lane)
                } else {
                    0.0
                }
            },
        );
        let dinv = (0..m)
            .flat_map(|j| [1.0 / d[chain(j, 0)], 1.0 / d[chain(j, 1)]])
            .collect();
        let sep_dinv: Vec<f64> = (0..ns).map(|s| 1.0 / d[2 * m + s]).collect();
        let sep = if ns <= 8 && m >= 8 {
            let mut e = Sep8 {
                cin: [[0.0; 8]; 16],
                col: [[0.0; 8]; 8],
                row: [[0.0; 8]; 8],
                cout: [[0.0; 16]; 8],
                dinv: [0.0; 8],
            };
            for s in 0..ns {
                // Cell k of the tails: left k < 8 is natural m − 8 + k, chain row m − 8 + k
                // of lane 0; right k ≥ 8 is natural n − m + (k − 8), chain row m − 1 − (k − 8)
                // of lane 1.
                for k in 0..16 {
                    let j = if k < 8 {
                        chain(m - 8 + k, 0)
                    } else {
                        chain(m - 1 - (k - 8), 1)
                    };
                    let v = -at(2 * m + s, j);
                    e.cin[k][s] = v * d[j];
                    e.cout[s][k] = v;
                }
                for q in 0..s {
                    let v = -at(2 * m + s, 2 * m + q);
                    e.col[q][s] = v;
                    e.row[s][q] = v;
                }
                e.dinv[s] = sep_dinv[s];
            }
            Separator::Padded(Box::new(e))
        } else {
            let tail = bw.min(m);
            let (mut cin, mut cout) = (Vec::new(), Vec::new());
            for s in 0..ns {
                // Natural order: the left chain's tail rows m − tail … m − 1 (chain rows from
                // m − tail up), then the right chain's n − m … n − m + tail − 1 (chain rows
                // from m − 1 down).
                for lane in 0..2 {
                    for i in 0..tail {
                        let t = if lane == 0 { tail - 1 - i } else { i };
                        let j = chain(m - 1 - t, lane);
                        let v = -at(2 * m + s, j);
                        cin.push(v * d[j]);
                        cout.push(v);
                    }
                }
            }
            let l = (0..ns)
                .flat_map(|s| {
                    (0..ns).map(move |q| {
                        if q < s {
                            -at(2 * m + s, 2 * m + q)
                        } else {
                            0.0
                        }
                    })
                })
                .collect();
            Separator::General(SepGeneral {
                tail,
                cin,
                cout,
                l,
                dinv: sep_dinv,
            })
        };
        Ok(Self {
            n,
            bw,
            m,
            ns,
            dinv,
            fwd,
            bwd,
            sep,
        })
    }

    /// Order of the factorised matrix.
    #[must_use]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Zeros [`TwinLdl::solve_padded`] needs on each side of the vector: the half-bandwidth
    /// plus one, as for [`super::LdlBand::padding`] and [`super::FusedPair::padding`].
    #[must_use]
    pub fn padding(&self) -> usize {
        self.bw + 1
    }

    /// Solves `A·x = b` in place (`b` becomes `x`). Allocates a padded copy; a time loop
    /// should keep its vectors padded and call [`TwinLdl::solve_padded`].
    pub fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n);
        self.solve_sparse_rhs_in_place(x, 0, self.n.saturating_sub(1));
    }

    /// [`TwinLdl::solve_in_place`] for a right-hand side that is zero outside rows
    /// `lo..=hi`, skipping the forward sweeps' leading zero rows (the same result, bit for
    /// bit).
    pub fn solve_sparse_rhs_in_place(&self, x: &mut [f64], lo: usize, hi: usize) {
        assert_eq!(x.len(), self.n);
        via_padded(x, self.padding(), |xp| self.solve_padded_range(xp, lo, hi));
    }

    /// Solves `A·x = b` in place on a padded vector: `xp` has length `n + 2·padding()`, holds
    /// `b` at offset `padding()` and zeros around it, and on return holds `x` there; the
    /// padding stays zero (for finite `x`). No allocation.
    #[inline(always)]
    pub fn solve_padded(&self, xp: &mut [f64]) {
        self.solve_padded_range(xp, 0, self.n.saturating_sub(1));
    }

    /// [`TwinLdl::solve_padded`] for a right-hand side that is zero outside rows `lo..=hi`:
    /// both chains' forward sweeps start at the first chain row where either lane can be
    /// non-zero (the rows before would only compute zeros); the result is the same bit for bit.
    #[inline(always)]
    pub fn solve_padded_range(&self, xp: &mut [f64], lo: usize, hi: usize) {
        let (n, m, p) = (self.n, self.m, self.padding());
        assert_eq!(xp.len(), n + 2 * p, "padded vector length");
        let cells = Cell::from_mut(&mut *xp).as_slice_of_cells();
        // Lane 0 runs up the natural rows, lane 1 down them: chain row `j` is natural `j` and
        // `n − 1 − j`.
        let start = lo.min(n.saturating_sub(1).saturating_sub(hi)).min(m);
        for r in self.fwd.runs.iter().filter(|r| r.end > start) {
            let w = r.width;
            let s = r.start.max(start);
            let coef = &self.fwd.coef(r, 2 * w)[(s - r.start) * 2 * w..];
            let dinv = &self.dinv[2 * s..2 * r.end];
            let a = &cells[p + s..p + r.end + w];
            let b = &cells[p + n - r.end - w..p + n - s];
            match w {
                1 => forward_cols2::<1>(coef, dinv, a, b),
                2 => forward_cols2::<2>(coef, dinv, a, b),
                3 => forward_cols2::<3>(coef, dinv, a, b),
                4 => forward_cols2::<4>(coef, dinv, a, b),
                5 => forward_cols2::<5>(coef, dinv, a, b),
                6 => forward_cols2::<6>(coef, dinv, a, b),
                7 => forward_cols2::<7>(coef, dinv, a, b),
                8 => forward_cols2::<8>(coef, dinv, a, b),
                _ => forward_cols2_dyn(w, coef, dinv, a, b),
            }
        }
        match &self.sep {
            Separator::Padded(e) => self.separator8(e, &mut xp[p..p + n]),
            Separator::General(e) => self.separator(e, &mut xp[p..p + n]),
        }
        let cells = Cell::from_mut(&mut *xp).as_slice_of_cells();
        for r in self.bwd.runs.iter().rev() {
            let w = r.width;
            let coef = self.bwd.coef(r, 2 * w);
            let a = &cells[p + r.start - w..p + r.end];
            let b = &cells[p + n - r.end..p + n - r.start + w];
            match w {
                1 => backward_rows2::<1>(coef, a, b),
                2 => backward_rows2::<2>(coef, a, b),
                3 => backward_rows2::<3>(coef, a, b),
                4 => backward_rows2::<4>(coef, a, b),
                5 => backward_rows2::<5>(coef, a, b),
                6 => backward_rows2::<6>(coef, a, b),
                7 => backward_rows2::<7>(coef, a, b),
                8 => backward_rows2::<8>(coef, a, b),
                _ => backward_rows2_dyn(w, coef, a, b),
            }
        }
    }

    /// The separator's part of both sweeps, between the chains' forward and backward sweeps:
    /// its right-hand side less the chains' tails, its dense forward sweep and diagonal, its
    /// backward sweep, and the update of the chains' tails by its solution. `x` is the
    /// unpadded vector; the tails and the separator are contiguous in it, and the sums are
    /// [`dot`]s in their fixed order.
    #[inline(always)]
    fn separator(&self, e: &SepGeneral, x: &mut [f64]) {
        let (m, ns, tail) = (self.m, self.ns, e.tail);
        let (left, rest) = x.split_at_mut(m);
        let (sep, right) = rest.split_at_mut(ns);
        let (lt, rt) = (&mut left[m - tail..], &mut right[..tail]);
        for s in 0..ns {
            let c = &e.cin[s * 2 * tail..(s + 1) * 2 * tail];
            let chains = dot(&c[..tail], lt) + dot(&c[tail..], rt);
            let own = dot(&e.l[s * ns..s * ns + s], &sep[..s]);
            // Rows before `s` hold y (their division by D waits until all rows are done).
            sep[s] = (sep[s] + chains) + own;
        }
        for (v, &di) in sep.iter_mut().zip(&e.dinv) {
            *v *= di;
        }
        for s in (0..ns).rev() {
            let xs = sep[s];
            for (v, &c) in sep[..s].iter_mut().zip(&e.l[s * ns..]) {
                *v = c.mul_add(xs, *v);
            }
            let c = &e.cout[s * 2 * tail..(s + 1) * 2 * tail];
            for (v, &c) in lt.iter_mut().zip(&c[..tail]) {
                *v = c.mul_add(xs, *v);
            }
            for (v, &c) in rt.iter_mut().zip(&c[tail..]) {
                *v = c.mul_add(xs, *v);
            }
        }
    }

    /// [`TwinLdl::separator`] on the padded coefficients of [`Sep8`]: every loop has a fixed
    /// length, the rows' values live in two vector registers, and the forward sweep goes by
    /// columns (one multiply–add per row from one row to the next instead of a dot product).
    // Index loops over the fixed-size arrays read as the matrix formulas they are.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn separator8(&self, e: &Sep8, x: &mut [f64]) {
        let (m, ns) = (self.m, self.ns);
        let mut t = [0.0_f64; 16];
        t[..8].copy_from_slice(&x[m - 8..m]);
        t[8..].copy_from_slice(&x[m + ns..m + ns + 8]);
        let mut acc = [0.0_f64; 8];
        acc[..ns].copy_from_slice(&x[m..m + ns]);
        // The tails, in two partial sums (even and odd cells).
        let mut odd = [0.0_f64; 8];
        for k in (0..16).step_by(2) {
            for s in 0..8 {
                acc[s] = e.cin[k][s].mul_add(t[k], acc[s]);
                odd[s] = e.cin[k + 1][s].mul_add(t[k + 1], odd[s]);
            }
        }
        for s in 0..8 {
            acc[s] += odd[s];
        }
        for q in 0..8 {
            let y = acc[q];
            for s in 0..8 {
                acc[s] = e.col[q][s].mul_add(y, acc[s]);
            }
        }
        for s in 0..8 {
            acc[s] *= e.dinv[s];
        }
        for s in (0..8).rev() {
            let xs = acc[s];
            for q in 0..8 {
                acc[q] = e.row[s][q].mul_add(xs, acc[q]);
            }
            for k in 0..16 {
                t[k] = e.cout[s][k].mul_add(xs, t[k]);
            }
        }
        x[m..m + ns].copy_from_slice(&acc[..ns]);
        x[m - 8..m].copy_from_slice(&t[..8]);
        x[m + ns..m + ns + 8].copy_from_slice(&t[8..]);
    }
}

/// The reach of each of `m` rows for [`Runs::build`], with every stretch of fewer than `bw`
/// narrow rows between wide ones (or at an end, next to a wide one) widened: a switch of
/// kernel costs a trip of the pending rows through memory, more than the zero coefficients
/// a few rows more at full width.
fn merge_short(m: usize, bw: usize, reach: impl Fn(usize) -> usize) -> impl Fn(usize) -> usize {
    let narrow = bw.min(3);
    let mut wide: Vec<bool> = (0..m).map(|j| reach(j) > narrow).collect();
    let mut j = 0;
    while j < m {
        let end = (j..m).find(|&k| wide[k] != wide[j]).unwrap_or(m);
        let beside_wide = (j > 0 && wide[j - 1]) || (end < m && wide[end]);
        if !wide[j] && end - j < bw && beside_wide {
            wide[j..end].fill(true);
        }
        j = end;
    }
    move |j| if wide[j] { bw } else { narrow }
}

/// `c·y + acc` per lane, each rounded once.
#[inline(always)]
fn fma2(c: &[f64], y: [f64; 2], acc: [f64; 2]) -> [f64; 2] {
    [c[0].mul_add(y[0], acc[0]), c[1].mul_add(y[1], acc[1])]
}

/// The forward sweep of one run of `W ≤ 8` columns on both chains at once: lane 0 on `a`
/// (the run's rows and the `W` after them, ascending), lane 1 on `b` (the same chain rows of
/// the right chain, which run down the natural order: chain row `q` of the run is
/// `b[len − 1 − q]`). The operations of [`super::forward_cols`] per lane: each row `y_j` is
/// written out as `y_j/D_j` and applied to the `W` rows below it in ascending column order,
/// the pending rows in a ring of registers (see `forward_cols`), also for the run's last,
/// partial group of rows.
#[inline(always)]
fn forward_cols2<const W: usize>(coef: &[f64], dinv: &[f64], a: &[Cell<f64>], b: &[Cell<f64>]) {
    let m = dinv.len() / 2;
    let len = m + W;
    assert!((1..=8).contains(&W) && coef.len() == 2 * m * W && a.len() == len && b.len() == len);
    let mut r = [[0.0_f64; 2]; 8];
    for (k, slot) in r.iter_mut().enumerate().take(W) {
        *slot = [a[k].get(), b[len - 1 - k].get()];
    }
    let whole = m / W * W;
    let groups = coef[..2 * whole * W]
        .chunks_exact(2 * W * W)
        .zip(dinv[..2 * whole].chunks_exact(2 * W))
        .zip(a.chunks_exact(W).zip(a[W..].chunks_exact(W)))
        .zip(b.rchunks_exact(W).zip(b[..len - W].rchunks_exact(W)));
    for (((cg, dg), (out0, fresh0)), (out1, fresh1)) in groups {
        unrolled!(t, W, {
            let y = r[t];
            out0[t].set(y[0] * dg[2 * t]);
            out1[W - 1 - t].set(y[1] * dg[2 * t + 1]);
            ring_step2::<W>(
                &mut r,
                t,
                cg,
                t * W,
                y,
                [fresh0[t].get(), fresh1[W - 1 - t].get()],
            );
        });
    }
    // The last, partial group on a copy of the ring: its slot indices depend on the run's
    // length, and indexing `r` itself by them would keep the ring in memory throughout.
    let rest = m - whole;
    let mut q = r;
    let (cg, dg) = (&coef[2 * whole * W..], &dinv[2 * whole..]);
    for t in 0..rest {
        let (j, y) = (whole + t, q[t]);
        a[j].set(y[0] * dg[2 * t]);
        b[len - 1 - j].set(y[1] * dg[2 * t + 1]);
        let c = &cg[2 * t * W..2 * (t + 1) * W];
        for i in 1..W {
            q[(t + i) % W] = fma2(&c[2 * (i - 1)..], y, q[(t + i) % W]);
        }
        q[t] = fma2(
            &c[2 * (W - 1)..],
            y,
            [a[j + W].get(), b[len - 1 - j - W].get()],
        );
    }
    // The pending rows m … m + W − 1 back to memory for the next run: row k ahead is in slot
    // (rest + k) mod W.
    for k in 0..W {
        let v = q[(rest + k) % W];
        a[m + k].set(v[0]);
        b[len - 1 - m - k].set(v[1]);
    }
}

/// One row of a sweep on the ring of lane pairs: [`super::ring_step`] per lane, with the
/// row's `W` coefficient pairs at pair `at` of `c`.
#[inline(always)]
fn ring_step2<const W: usize>(
    r: &mut [[f64; 2]; 8],
    t: usize,
    c: &[f64],
    at: usize,
    y: [f64; 2],
    fresh: [f64; 2],
) {
    unrolled!(i, W, {
        if i > 0 {
            r[(t + i) % W] = fma2(&c[2 * (at + i - 1)..], y, r[(t + i) % W]);
        }
    });
    r[t] = fma2(&c[2 * (at + W - 1)..], y, fresh);
}

/// [`forward_cols2`] for widths above 8, with the pending rows in memory: the same
/// operations in the same order.
fn forward_cols2_dyn(w: usize, coef: &[f64], dinv: &[f64], a: &[Cell<f64>], b: &[Cell<f64>]) {
    let len = b.len();
    for (j, (c, di)) in coef
        .chunks_exact(2 * w)
        .zip(dinv.chunks_exact(2))
        .enumerate()
    {
        let y = [a[j].get(), b[len - 1 - j].get()];
        a[j].set(y[0] * di[0]);
        b[len - 1 - j].set(y[1] * di[1]);
        for k in 0..w {
            let (ca, cb) = (&a[j + 1 + k], &b[len - 2 - j - k]);
            let v = fma2(&c[2 * k..], y, [ca.get(), cb.get()]);
            ca.set(v[0]);
            cb.set(v[1]);
        }
    }
}

/// The backward sweep of one run of `W ≤ 8` rows on both chains at once, last row first:
/// `a` holds the `W` rows before the run, then the run's rows (lane 0, ascending); `b` the same
/// rows of the right chain (chain row `q` of `a`'s numbering is `b[len − 1 − q]`). The
/// operations of [`super::backward_rows`] per lane, the ring in registers also for the run's
/// lowest, partial group.
#[inline(always)]
fn backward_rows2<const W: usize>(coef: &[f64], a: &[Cell<f64>], b: &[Cell<f64>]) {
    let m = coef.len() / (2 * W);
    let len = m + W;
    assert!((1..=8).contains(&W) && coef.len() == 2 * m * W && a.len() == len && b.len() == len);
    // Ring slot k: the row k above the one being finished.
    let mut r = [[0.0_f64; 2]; 8];
    for (k, slot) in r.iter_mut().enumerate().take(W) {
        *slot = [a[len - 1 - k].get(), b[k].get()];
    }
    let rest = m % W;
    let groups = coef[2 * rest * W..]
        .chunks_exact(2 * W * W)
        .zip(a[W + rest..].chunks_exact(W).zip(a[rest..].chunks_exact(W)))
        .zip(
            b[..len - W - rest]
                .rchunks_exact(W)
                .zip(b[..len - rest].rchunks_exact(W)),
        )
        .rev();
    for ((cg, (out0, fresh0)), (out1, fresh1)) in groups {
        unrolled!(t, W, {
            let row = W - 1 - t;
            let x = r[t];
            out0[row].set(x[0]);
            out1[W - 1 - row].set(x[1]);
            let fresh = [fresh0[row].get(), fresh1[W - 1 - row].get()];
            ring_step2::<W>(&mut r, t, cg, row * W, x, fresh);
        });
    }
    // The lowest, partial group on a copy of the ring (see `forward_cols2`).
    let mut q = r;
    for t in 0..rest {
        let (row, x) = (rest - 1 - t, q[t]);
        a[W + row].set(x[0]);
        b[len - 1 - W - row].set(x[1]);
        let c = &coef[2 * row * W..2 * (row + 1) * W];
        for i in 1..W {
            q[(t + i) % W] = fma2(&c[2 * (i - 1)..], x, q[(t + i) % W]);
        }
        q[t] = fma2(&c[2 * (W - 1)..], x, [a[row].get(), b[len - 1 - row].get()]);
    }
    // The pending rows above the run back to memory for the next run.
    for k in 0..W {
        let v = q[(rest + k) % W];
        a[W - 1 - k].set(v[0]);
        b[len - W + k].set(v[1]);
    }
}

/// [`backward_rows2`] for widths above 8, with the pending rows in memory.
fn backward_rows2_dyn(w: usize, coef: &[f64], a: &[Cell<f64>], b: &[Cell<f64>]) {
    let len = b.len();
    for (jj, c) in coef.chunks_exact(2 * w).enumerate().rev() {
        let x = [a[w + jj].get(), b[len - 1 - w - jj].get()];
        for k in 0..w {
            let (ca, cb) = (&a[w + jj - 1 - k], &b[len - w - jj + k]);
            let v = fma2(&c[2 * k..], x, [ca.get(), cb.get()]);
            ca.set(v[0]);
            cb.set(v[1]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonally dominant band with irregular entries and rows that reach back `bw` only on
    /// `wide(i)` (a rail/deck mesh has reach 7 on the span, 3 on the approaches).
    fn band(n: usize, bw: usize, wide: impl Fn(usize) -> bool) -> SymBand {
        let mut a = SymBand::zeros(n, bw);
        for i in 0..n {
            a.add(i, i, 8.0 + (i as f64 * 0.9).sin());
            let reach = if wide(i) { bw } else { bw.min(3) };
            for k in 1..=reach.min(i) {
                a.add(
                    i,
                    i - k,
                    (0.7 + ((i * 7 + k * 3) as f64).cos()) / (1.0 + k as f64),
                );
            }
        }
        a
    }

    fn cases() -> Vec<SymBand> {
        let mut out = Vec::new();
        for n in [1, 2, 3, 5, 8, 9, 16, 17, 23, 40, 41, 64, 97] {
            for bw in [0, 1, 2, 3, 4, 7, 8, 9] {
                out.push(band(n, bw, |_| true));
                // Wide only in the middle third (symmetric) and only in the first half
                // (the two chains' widths differ).
                out.push(band(n, bw, |i| i > n / 3 && i < 2 * n / 3));
                out.push(band(n, bw, |i| i < n / 2));
            }
        }
        out
    }

    fn padded(b: &[f64], p: usize) -> Vec<f64> {
        let mut xp = vec![0.0; b.len() + 2 * p];
        xp[p..p + b.len()].copy_from_slice(b);
        xp
    }

    /// The twin-order solve recovers `x` from `A·x` to within 1e-13 (these matrices have
    /// condition numbers below 10; `LdlBand`'s own test holds 1e-14 on its matrices), agrees
    /// with `LdlBand` to 1e-13, and leaves the padding zero: every size from all-separator
    /// (n ≤ 2·bw + 2) to chains of many runs, odd and even `n − bw`, band widths up to 9 (the
    /// in-memory kernels) and chains of unequal widths.
    #[test]
    fn twin_solve_recovers_the_solution() {
        for a in cases() {
            let n = a.n();
            let f = a.factor_twin().unwrap();
            // `LdlBand`'s kernels take widths from 1 (a diagonal matrix is compared with `x`
            // alone).
            let g = (a.bandwidth() > 0).then(|| a.factor().unwrap());
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos() + 0.1).collect();
            let mut b = vec![0.0; n];
            a.mul_vec(&x, &mut b);
            let p = f.padding();
            let mut xp = padded(&b, p);
            f.solve_padded(&mut xp);
            let mut xl = b.clone();
            match &g {
                Some(g) => g.solve_in_place(&mut xl),
                None => xl.clone_from(&x),
            }
            for i in 0..n {
                let got = xp[p + i];
                assert!(
                    (got - x[i]).abs() <= 1e-13 && (got - xl[i]).abs() <= 1e-13,
                    "n {n} bw {} row {i}: {got} vs {} (LdlBand {})",
                    a.bandwidth(),
                    x[i],
                    xl[i]
                );
            }
            assert!(xp[..p].iter().chain(&xp[p + n..]).all(|&z| z == 0.0));
        }
    }

    /// A right-hand side that is zero outside `lo..=hi` gives the same bits whether the
    /// forward sweeps skip the leading zero rows or not, for ranges at either end, in the
    /// middle, and across the separator.
    #[test]
    fn range_solve_equals_full_solve_bit_for_bit() {
        for a in cases() {
            let n = a.n();
            let f = a.factor_twin().unwrap();
            let p = f.padding();
            for (lo, hi) in [
                (0, 0),
                (n / 3, n / 2),
                (n / 2, n - 1),
                (n - 1, n - 1),
                (1, n / 4),
            ] {
                let (lo, hi) = (lo.min(n - 1), hi.min(n - 1).max(lo.min(n - 1)));
                let b: Vec<f64> = (0..n)
                    .map(|i| {
                        if (lo..=hi).contains(&i) {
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
                assert_eq!(full, part, "n {n} bw {} range {lo}..={hi}", a.bandwidth());
            }
        }
    }

    /// A matrix that is not positive definite is refused, as by `SymBand::factor`.
    #[test]
    fn indefinite_matrix_is_refused() {
        let mut a = band(30, 3, |_| true);
        a.add(20, 20, -40.0);
        assert!(matches!(
            a.factor_twin(),
            Err(BandError::NonPositivePivot { .. })
        ));
    }
}
