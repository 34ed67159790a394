//! The fused product `A·x + B·y` of two symmetric band matrices (the Newmark right-hand side
//! `M·ũa + C·ũv` of the coupled solver), with kernels for the row patterns of a beam mesh.

use super::{Run, Runs, SymBand};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::band::tests::{spd, two_widths};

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
}
