//! The fused product `A·x + B·y` of two symmetric band matrices (the Newmark right-hand side
//! `M·ũa + C·ũv` of the coupled solver), with kernels for the row patterns of a beam mesh.

use super::{Run, Runs, SymBand};

/// Two symmetric band matrices of the same half-bandwidth stored as full rows side by side,
/// for the fused product `A·x + B·y` that forms the Newmark right-hand side `M·ũa + C·ũv` in
/// one pass. Each row holds `2b + 1` entries centred on the diagonal; the inputs are padded
/// with `b` zeros at each end so the inner loop has a fixed length and no branches. As for
/// [`LdlBand`](super::LdlBand), rows are grouped into runs of half-width `min(3, b)` or `b` by the reach of
/// their non-zeros (3 on rail-only approaches), and the exact zeros outside are skipped.
///
/// **Rows are stored once per distinct content** (compared bit for bit). On a uniform stretch
/// of mesh rows repeat: every rail-deflection row of an approach has the same coefficients.
/// Each row points into a pool of the distinct `(A row, B row)` pairs.
///
/// **Rail-over-deck stations go by blocks**: four rows at a time from the
/// 4 × 4 blocks of their station and its two neighbours, reading only the blocks' non-zeros
/// (18 of a row's 32 stored coefficients on the span, where the mass does not couple rail
/// and deck) and each neighbour's values once for the four rows. On the 0.5 m benchmark mesh
/// 200 of the 444 rows go so; the product reads 41 KB of coefficients instead of 52 KB and
/// takes 1,850 TSC ticks instead of 2,950 (session 11).
///
/// The AVX2 kernels give the portable kernels' bits.
#[derive(Debug, Clone)]
pub struct FusedPair {
    n: usize,
    bw: usize,
    /// The runs of rows, in row order, and the kernel of each.
    runs: Vec<(Run, Kernel)>,
    /// Distinct row pairs: `m` coefficients of `A[i][i−H] … A[i][i+H]` padded with zeros to a
    /// multiple of 4, then the same `m` of `B`, for a run of half-width `H`. Stored in cache
    /// lines, so that every pair (a multiple of 8 values) starts on one and no 4-wide load of
    /// a coefficient straddles two lines.
    pool: Vec<Line>,
    /// Per row, where its pair starts in `pool` (`usize::MAX` for a row of a grid run, which
    /// takes its coefficients from `grid`).
    row_at: Vec<usize>,
    /// Coefficient vectors of the grid runs' groups (see [`Kernel::Grid`]).
    grid: Vec<Lanes>,
}

/// How the rows of one [`FusedPair`] run are multiplied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kernel {
    /// Row by row, each row's pair read from the pool ([`mul2_run`]).
    Rows,
    /// Row by row for a run whose rows take two pairs in turn (`row_at` of period 2), as the
    /// rail rows of a uniform approach do (deflection and rotation rows alternate); its 8
    /// coefficients a row are kept in registers ([`mul2_alternating_avx2`]).
    Alternating,
    /// In groups of four rows whose non-zeros lie in the 12 columns from four before the
    /// group to eight after its first row, as the rows of a rail-over-deck station do
    /// (rail w, θ, deck w, θ; a station couples only to its two neighbours). See
    /// [`mul2_grid`]. The groups' coefficient vectors start at `grid[at]`; `a_off`, `b_off`
    /// say whether `A`, `B` have non-zeros in the off-diagonal 2 × 2 blocks of a group's
    /// 4 × 4 blocks (the mass matrix does not couple rail and deck, the damping does).
    Grid { at: usize, a_off: bool, b_off: bool },
}

/// Four values on 32 bytes, for aligned 4-wide loads.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
struct Lanes([f64; 4]);

/// Coefficient vectors a grid group stores: for each of its three column blocks the two
/// diagonal-part vectors of each matrix and two off-diagonal ones where the matrix has them.
const fn grid_vectors(a_off: bool, b_off: bool) -> usize {
    3 * (4 + 2 * a_off as usize + 2 * b_off as usize)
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

/// Runs by rows of 8 coefficients a row (half-width 3) split where their rows take two pairs
/// in turn for at least [`ALTERNATING_MIN`] rows, those stretches marked
/// [`Kernel::Alternating`]; other runs as they are. The rows and their order are unchanged,
/// so the product is too.
fn split_alternating(runs: &[(Run, Kernel)], row_at: &[usize]) -> Vec<(Run, Kernel)> {
    let mut out = Vec::new();
    let mut push = |start: usize, end: usize, width: usize, kind: Kernel| {
        if start < end {
            let run = Run {
                start,
                end,
                width,
                offset: 0,
            };
            out.push((run, kind));
        }
    };
    for &(r, kind) in runs {
        if kind != Kernel::Rows || padded_row(r.width) != 8 {
            push(r.start, r.end, r.width, kind);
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
                push(from, i, r.width, Kernel::Rows);
                push(i, j, r.width, Kernel::Alternating);
                from = j;
                i = j;
            } else {
                i += 1;
            }
        }
        push(from, r.end, r.width, Kernel::Rows);
    }
    out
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

/// `out = A·x + B·y` over a grid run (see [`Kernel::Grid`]) in groups of four rows. A group's
/// rows `r0 … r3` take their non-zeros from three column blocks of four, `c0 … c3` each (the
/// block before the group's own, its own, the one after). Per block and matrix, with the
/// block's values `v`, the lanes of `w = (v0, v0, v2, v2)` and `t = (v1, v1, v3, v3)` (an
/// unpack of `v` with itself) enter by one fused multiply–add each:
/// - the diagonal part `d_w·w + d_t·t`, lane `l` of `d_w` being `M[r_l][c_{l&2}]` and of
///   `d_t` being `M[r_l][c_{(l&2)+1}]`, covers the block's two diagonal 2 × 2 blocks;
/// - the off-diagonal part `o_w·w + o_t·t`, lane `l` of `o_w` being `M[r_{l^2}][c_{l&2}]` (of
///   `o_t`, column `c_{(l&2)+1}`), covers the other two, into sums whose halves are swapped at
///   the end (lane `l` belongs to row `r_{l^2}`).
///
/// `A`'s diagonal parts go into lane sums `sa`, `B`'s into `sb`, both off-diagonal parts
/// (`A`'s first in each block) into `so`, all starting at −0.0, and row `r_l` is
/// `(sa_l + sb_l) + so_{l^2}`. Three chains of six multiply–adds, where the row kernel of a
/// rail-over-deck row (15 coefficients padded to 16, twice) takes eight 4-wide ones a row
/// and loads its coefficients and both windows for each: here a group loads each
/// block's values once, and only the 18 coefficient vectors of its non-zeros (24 where
/// `A` couples rail and deck as well).
///
/// `grid` holds the run's groups one after another, `grid_vectors(AO, BO)` each: per block,
/// `A`'s `d_w`, `d_t`, (`o_w`, `o_t` if `AO`), then `B`'s likewise (if `BO`). `x`, `y` hold
/// the run's values with four more before and after.
#[inline(always)]
fn mul2_grid<const AO: bool, const BO: bool>(
    grid: &[Lanes],
    x: &[f64],
    y: &[f64],
    out: &mut [f64],
) {
    let per = grid_vectors(AO, BO);
    assert!(out.len() % 4 == 0 && x.len() == out.len() + 8 && y.len() == x.len());
    assert!(grid.len() >= out.len() / 4 * per);
    // s += c_w·w + c_t·t, lane by lane, with w, t the unpacked lanes of v.
    fn part(s: &mut [f64; 4], cw: &Lanes, ct: &Lanes, v: &[f64]) {
        for l in 0..4 {
            s[l] = cw.0[l].mul_add(v[l & 2], s[l]);
        }
        for l in 0..4 {
            s[l] = ct.0[l].mul_add(v[(l & 2) + 1], s[l]);
        }
    }
    for (g, (o, c)) in out
        .chunks_exact_mut(4)
        .zip(grid.chunks_exact(per))
        .enumerate()
    {
        let (mut sa, mut sb, mut so) = ([-0.0_f64; 4], [-0.0_f64; 4], [-0.0_f64; 4]);
        let mut c = c.iter();
        let mut next = || c.next().expect("grid_vectors per group");
        for j in 0..3 {
            let (xv, yv) = (&x[4 * (g + j)..][..4], &y[4 * (g + j)..][..4]);
            part(&mut sa, next(), next(), xv);
            if AO {
                part(&mut so, next(), next(), xv);
            }
            part(&mut sb, next(), next(), yv);
            if BO {
                part(&mut so, next(), next(), yv);
            }
        }
        for l in 0..4 {
            o[l] = if AO || BO {
                (sa[l] + sb[l]) + so[l ^ 2]
            } else {
                sa[l] + sb[l]
            };
        }
    }
}

/// [`mul2_grid`] in AVX2 registers: the same multiply–adds lane for lane, the unpacks by
/// `_mm256_unpacklo_pd`/`_mm256_unpackhi_pd` of a block with itself, the halves of the
/// off-diagonal sums swapped by `_mm256_permute2f128_pd` (LLVM emits `vmovddup`, `vshufpd`
/// and `vpermpd` for them); so
/// the same bits.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mul2_grid_avx2<const AO: bool, const BO: bool>(
    grid: &[Lanes],
    x: &[f64],
    y: &[f64],
    out: &mut [f64],
) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_fmadd_pd, _mm256_load_pd, _mm256_loadu_pd, _mm256_permute2f128_pd,
        _mm256_set1_pd, _mm256_storeu_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd,
    };
    let per = grid_vectors(AO, BO);
    let groups = out.len() / 4;
    assert!(out.len() % 4 == 0 && x.len() == out.len() + 8 && y.len() == x.len());
    assert!(grid.len() >= groups * per);
    for g in 0..groups {
        // SAFETY: g < groups, so the group's `per` vectors are in `grid` (asserted above),
        // its blocks x[4(g + j)..][..4], j < 3, in x and y (x.len() = 4·groups + 8), and its
        // rows in out. Lanes are 32-byte aligned, for the aligned loads.
        unsafe {
            let c = grid.as_ptr().add(g * per).cast::<f64>();
            let mut k = 0;
            // Macros rather than closures: a closure is not always inlined into this
            // function, and outside it the intrinsics lose their target features.
            macro_rules! coef {
                () => {{
                    k += 1;
                    _mm256_load_pd(c.add(4 * (k - 1)))
                }};
            }
            macro_rules! part {
                ($s:ident, $v:ident) => {{
                    let (cw, ct) = (coef!(), coef!());
                    $s = _mm256_fmadd_pd(cw, _mm256_unpacklo_pd($v, $v), $s);
                    $s = _mm256_fmadd_pd(ct, _mm256_unpackhi_pd($v, $v), $s);
                }};
            }
            let (mut sa, mut sb, mut so) = (
                _mm256_set1_pd(-0.0),
                _mm256_set1_pd(-0.0),
                _mm256_set1_pd(-0.0),
            );
            for j in 0..3 {
                let xv = _mm256_loadu_pd(x.as_ptr().add(4 * (g + j)));
                let yv = _mm256_loadu_pd(y.as_ptr().add(4 * (g + j)));
                part!(sa, xv);
                if AO {
                    part!(so, xv);
                }
                part!(sb, yv);
                if BO {
                    part!(so, yv);
                }
            }
            let mut v = _mm256_add_pd(sa, sb);
            if AO || BO {
                v = _mm256_add_pd(v, _mm256_permute2f128_pd::<0x01>(so, so));
            }
            _mm256_storeu_pd(out.as_mut_ptr().add(4 * g), v);
        }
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
        // the pool or the grid).
        let rows = Runs::build(n, bw, reach, |_| 0, |_, _, _| 0.0);
        // Grid runs where their groups fit (see `Kernel::Grid`) and take fewer multiply–adds
        // than the row kernel; the rest of each run stays by rows. (A grid run reads four
        // values before and after its rows, within the padding: bw ≥ 3, odd.)
        let fits = |g: usize| {
            (g..g + 4).all(|i| {
                (i.saturating_sub(bw)..(i + bw + 1).min(n)).all(|j| {
                    (j + 4 >= g && j < g + 8) || (a.get(i, j) == 0.0 && b.get(i, j) == 0.0)
                })
            })
        };
        // Block `j` of group `g`: the diagonal-part vectors of `mat`, then the off-diagonal.
        let vectors = |mat: &SymBand, g: usize, j: usize| {
            let cb = (g + 4 * j) as isize - 4;
            let lane = |f: &dyn Fn(usize) -> (usize, isize)| {
                Lanes(std::array::from_fn(|l| {
                    let (i, col) = f(l);
                    get(mat, i, col)
                }))
            };
            [
                lane(&|l| (g + l, cb + (l & 2) as isize)),
                lane(&|l| (g + l, cb + (l & 2) as isize + 1)),
                lane(&|l| (g + (l ^ 2), cb + (l & 2) as isize)),
                lane(&|l| (g + (l ^ 2), cb + (l & 2) as isize + 1)),
            ]
        };
        let mut grid = Vec::new();
        let mut pieces: Vec<(Run, Kernel)> = Vec::new();
        for r in &rows.runs {
            let piece = |start: usize, end: usize, kind: Kernel| {
                let run = Run {
                    start,
                    end,
                    width: r.width,
                    offset: 0,
                };
                (run, kind)
            };
            // The anchor (row mod 4) with the most fitting groups.
            let groups = (0..4)
                .map(|off| {
                    (r.start + off..r.end.saturating_sub(3))
                        .step_by(4)
                        .filter(|&g| fits(g))
                        .collect::<Vec<_>>()
                })
                .fold(
                    Vec::new(),
                    |best, gs| if gs.len() > best.len() { gs } else { best },
                );
            // Whether `mat` has non-zeros in the off-diagonal blocks of group `g`.
            let off = |mat: &SymBand, g: usize| {
                (0..3).any(|j| vectors(mat, g, j)[2..].iter().any(|v| v.0 != [0.0; 4]))
            };
            let flagged: Vec<(usize, bool, bool)> =
                groups.iter().map(|&g| (g, off(a, g), off(b, g))).collect();
            let mut from = r.start;
            // Stretches of consecutive groups with the same off-diagonal blocks.
            for stretch in flagged.chunk_by(|p, q| q.0 - p.0 == 4 && (p.1, p.2) == (q.1, q.2)) {
                let (start, a_off, b_off) = stretch[0];
                let end = stretch[stretch.len() - 1].0 + 4;
                // A stretch of one group is worth its run: the run costs only its dispatch.
                if grid_vectors(a_off, b_off) >= 2 * padded_row(r.width) {
                    continue;
                }
                if from < start {
                    pieces.push(piece(from, start, Kernel::Rows));
                }
                let at = grid.len();
                for &(g, _, _) in stretch {
                    for j in 0..3 {
                        let [dw, dt, ow, ot] = vectors(a, g, j);
                        grid.extend([dw, dt]);
                        if a_off {
                            grid.extend([ow, ot]);
                        }
                        let [dw, dt, ow, ot] = vectors(b, g, j);
                        grid.extend([dw, dt]);
                        if b_off {
                            grid.extend([ow, ot]);
                        }
                    }
                }
                pieces.push(piece(start, end, Kernel::Grid { at, a_off, b_off }));
                from = end;
            }
            if from < r.end {
                pieces.push(piece(from, r.end, Kernel::Rows));
            }
        }
        // The rows' pairs, equal ones (compared bit for bit) stored once.
        let mut pool = Vec::new();
        let mut seen: std::collections::HashMap<Vec<u64>, usize> = Default::default();
        let mut row_at = vec![usize::MAX; n];
        for (r, _) in pieces.iter().filter(|(_, k)| *k == Kernel::Rows) {
            for (i, at) in row_at.iter_mut().enumerate().take(r.end).skip(r.start) {
                let c = pair(i, r.width);
                let key: Vec<u64> = c.iter().map(|v| v.to_bits()).collect();
                *at = *seen.entry(key).or_insert_with(|| {
                    pool.extend_from_slice(&c);
                    pool.len() - c.len()
                });
            }
        }
        // Each pair holds 2·padded_row(h) values, a multiple of 8: whole lines.
        debug_assert!(pool.len() % 8 == 0);
        let pool = pool
            .chunks_exact(8)
            .map(|c| Line(c.try_into().expect("eight values")))
            .collect();
        let runs = split_alternating(&pieces, &row_at);
        Self {
            n,
            bw,
            runs,
            pool,
            row_at,
            grid,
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

    /// Number of distinct rows stored in the pool (see [`FusedPair`]; grid rows are not).
    #[cfg(test)]
    fn distinct_rows(&self) -> usize {
        let mut at: Vec<usize> = self
            .row_at
            .iter()
            .copied()
            .filter(|&a| a != usize::MAX)
            .collect();
        at.sort_unstable();
        at.dedup();
        at.len()
    }

    /// Bytes of coefficients the product reads a pass: the distinct row pairs and the grid
    /// groups' vectors.
    #[must_use]
    pub fn coefficient_bytes(&self) -> usize {
        std::mem::size_of_val(self.pool.as_slice()) + std::mem::size_of_val(self.grid.as_slice())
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
        for &(r, kind) in &self.runs {
            if let Kernel::Grid { at, a_off, b_off } = kind {
                let window = p + r.start - 4..p + r.end + 4;
                let (x, y) = (&x_pad[window.clone()], &y_pad[window]);
                let (g, o) = (&self.grid[at..], &mut out[r.start..r.end]);
                // The kernel instantiated for the run's off-diagonal flags.
                macro_rules! by_flags {
                    ($kernel:ident) => {
                        match (a_off, b_off) {
                            (false, false) => $kernel::<false, false>(g, x, y, o),
                            (false, true) => $kernel::<false, true>(g, x, y, o),
                            (true, false) => $kernel::<true, false>(g, x, y, o),
                            (true, true) => $kernel::<true, true>(g, x, y, o),
                        }
                    };
                }
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the CPU supports AVX2 and FMA (checked above).
                    unsafe { by_flags!(mul2_grid_avx2) };
                    continue;
                }
                by_flags!(mul2_grid);
                continue;
            }
            let alternating = kind == Kernel::Alternating;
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
    use crate::fe::band::block::tests::{mesh, stations};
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
            let alternating = || p.runs.iter().filter(|(_, k)| *k == Kernel::Alternating);
            let alt: usize = alternating().map(|(r, _)| r.end - r.start).sum();
            // Rows 3..n − 3 are alike in period 2 (the first three lack part of the lower
            // band, the last three part of the upper one, and their diagonals differ), so
            // the split takes them exactly when there are ALTERNATING_MIN of them.
            assert_eq!(
                alt > 0,
                n >= 6 + ALTERNATING_MIN,
                "n = {n}: {alt} rows alternate"
            );
            for (r, _) in alternating() {
                assert!(r.end - r.start >= ALTERNATING_MIN);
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

    /// `p`'s product on fixed inputs agrees with the two band products to rounding: within
    /// 1e-14 of the sum of the terms' magnitudes (16 terms of a rail/deck row, each rounded
    /// once into one of up to three sums, then two additions: a few units in the last place of
    /// that sum), and the AVX2 kernels give the portable bits.
    fn product_holds(p: &FusedPair, a: &SymBand, b: &SymBand) {
        let n = a.n();
        let (x, y, portable) = fast_equals_portable(p, n);
        let pad = p.padding();
        let (xs, ys) = (&x[pad..pad + n], &y[pad..pad + n]);
        let (mut ax, mut by) = (vec![0.0; n], vec![0.0; n]);
        a.mul_vec(xs, &mut ax);
        b.mul_vec(ys, &mut by);
        let bw = a.bandwidth().max(b.bandwidth());
        for i in 0..n {
            let mag: f64 = (i.saturating_sub(bw)..(i + bw + 1).min(n))
                .map(|j| (a.get(i, j) * xs[j]).abs() + (b.get(i, j) * ys[j]).abs())
                .sum();
            let e = ax[i] + by[i];
            assert!(
                (portable[i] - e).abs() <= 1e-14 * mag,
                "row {i} of {n}: {} vs {e}",
                portable[i]
            );
        }
    }

    /// Rows in grid runs, by the runs' off-diagonal flags `(a_off, b_off)`.
    fn grid_rows(p: &FusedPair) -> std::collections::BTreeMap<(bool, bool), usize> {
        let mut rows = std::collections::BTreeMap::new();
        for (r, k) in &p.runs {
            if let Kernel::Grid { a_off, b_off, .. } = *k {
                *rows.entry((a_off, b_off)).or_insert(0) += r.end - r.start;
            }
        }
        rows
    }

    /// Station matrices as the block solver's tests build them (rail-only approaches of 2 DOFs
    /// a station, a rail/deck span of 4 with supports of 3, every station coupled to its
    /// neighbours in full): the span's rows go to grid runs, with both off-diagonal parts as
    /// the coupling is full, and the product holds. Approaches alone and short spans (no
    /// group of four whose non-zeros fit) stay by rows.
    #[test]
    fn station_rows_go_to_the_grid_kernel() {
        for (ap, sp) in [(0, 2), (1, 2), (2, 3), (5, 7), (8, 9), (10, 20), (30, 51)] {
            let a = stations(&mesh(ap, sp));
            // The same pattern with other values: 0.4·A plus a varying diagonal.
            let mut d = SymBand::zeros(a.n(), 0);
            for i in 0..a.n() {
                d.add(i, i, 1.0 + (i as f64 * 0.37).cos());
            }
            let b = a.plus_scaled(-0.6, &a).plus_scaled(1.0, &d);
            let p = FusedPair::new(&a, &b);
            let rows = grid_rows(&p);
            assert!(
                rows.keys().all(|&k| k == (true, true)),
                "{ap}, {sp}: {rows:?}"
            );
            let covered: usize = rows.values().sum();
            // Every 4-DOF station.
            assert_eq!(covered, 4 * sp, "{ap}, {sp}: {rows:?}");
            product_holds(&p, &a, &b);
        }
    }

    /// The mass and damping matrices of the benchmark's structures (the 25.28 m span of the
    /// seed inventory on track R2 at 1, 0.5, 0.25 m, and the bare span): on track, every
    /// 4-DOF station of the span goes to a grid run, without the mass's off-diagonal part
    /// (mass does not couple rail and deck) but for the first; the bare deck (2 DOFs a
    /// station, where a grid group would take more multiply–adds than its rows) has no grid
    /// run. The product holds throughout.
    #[test]
    fn mesh_matrices_use_the_grid_kernel_where_it_saves_work() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/bridges/indian-railways.toml");
        let inv = crate::model::inventory::load(std::path::Path::new(path)).unwrap();
        let track = inv.track("R2").unwrap();
        for h in [1.0, 0.5, 0.25] {
            let mut bridge = inv.bridge("IR-25.28").unwrap().clone();
            bridge.element_length_m = h;
            let s =
                crate::fe::Structure::with_track(&bridge, track, inv.analysis.approach_length_m)
                    .unwrap();
            let p = FusedPair::new(&s.mass, &s.damping);
            // Every 4-DOF station (all but the supports'); the first one's block before it
            // is not a station (the left support has 3 DOFs), so its group takes the mass's
            // off-diagonal part as well.
            let stations = s.deck.x_m.len() - 2;
            let rows = grid_rows(&p);
            let expected = [((false, true), 4 * stations - 4), ((true, true), 4)];
            assert_eq!(rows, expected.into_iter().collect(), "h = {h}");
            product_holds(&p, &s.mass, &s.damping);
            let bare = crate::fe::Structure::bridge_only(&bridge).unwrap();
            let p = FusedPair::new(&bare.mass, &bare.damping);
            assert!(grid_rows(&p).is_empty(), "h = {h}, bare deck");
            product_holds(&p, &bare.mass, &bare.damping);
        }
    }
}
