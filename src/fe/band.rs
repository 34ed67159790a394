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
        Ok(LdlBand { n, bw, l, d })
    }
}

/// The factors of a [`SymBand`]: unit lower-triangular band `L` and diagonal `D`.
#[derive(Debug, Clone)]
pub struct LdlBand {
    n: usize,
    bw: usize,
    l: Vec<f64>,
    d: Vec<f64>,
}

impl LdlBand {
    /// Order of the factorised matrix.
    #[must_use]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves `A·x = b` in place (`b` becomes `x`), `O(n·b)`.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n);
        let (n, bw, w) = (self.n, self.bw, self.bw + 1);
        // Forward: L y = b.
        for i in 0..n {
            let j0 = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - j0)..i * w + bw];
            let mut s = x[i];
            for (k, &a) in row.iter().enumerate() {
                s -= a * x[j0 + k];
            }
            x[i] = s;
        }
        // Diagonal.
        for (xi, di) in x.iter_mut().zip(&self.d) {
            *xi /= di;
        }
        // Backward: Lᵀ x = y, column-oriented over the stored rows.
        for i in (0..n).rev() {
            let xi = x[i];
            let j0 = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - j0)..i * w + bw];
            for (k, &a) in row.iter().enumerate() {
                x[j0 + k] -= a * xi;
            }
        }
    }

    /// Solves `A·x = b` for a right-hand side that is zero before row `first_nonzero`,
    /// skipping the forward sweep over the leading zero rows.
    pub fn solve_sparse_rhs_in_place(&self, x: &mut [f64], first_nonzero: usize) {
        assert_eq!(x.len(), self.n);
        let (n, bw, w) = (self.n, self.bw, self.bw + 1);
        for i in first_nonzero..n {
            let j0 = i.saturating_sub(bw).max(first_nonzero);
            let row = &self.l[i * w + bw - (i - j0)..i * w + bw];
            let mut s = x[i];
            for (k, &a) in row.iter().enumerate() {
                s -= a * x[j0 + k];
            }
            x[i] = s;
        }
        for (xi, di) in x[first_nonzero..].iter_mut().zip(&self.d[first_nonzero..]) {
            *xi /= di;
        }
        for i in (0..n).rev() {
            let xi = x[i];
            let j0 = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - j0)..i * w + bw];
            for (k, &a) in row.iter().enumerate() {
                x[j0 + k] -= a * xi;
            }
        }
    }

    /// Solves `A·x = b` in place like [`LdlBand::solve_in_place`], using `scratch` (any
    /// length; resized to `n + b`) as a zero-padded copy so that every row's inner loop has
    /// the fixed length `b` (rows near the top read stored zeros instead of branching). Same
    /// result to round-off, about twice as fast for small bandwidths.
    pub fn solve_in_place_padded(&self, x: &mut [f64], scratch: &mut Vec<f64>) {
        assert_eq!(x.len(), self.n);
        let (n, bw, w) = (self.n, self.bw, self.bw + 1);
        scratch.clear();
        scratch.resize(n + bw, 0.0);
        scratch[bw..].copy_from_slice(x);
        let xp = scratch.as_mut_slice();
        for i in 0..n {
            let row = &self.l[i * w..i * w + bw];
            let (head, tail) = xp.split_at_mut(bw + i);
            let prev = &head[i..i + bw];
            let mut s = tail[0];
            for k in 0..bw {
                s -= row[k] * prev[k];
            }
            tail[0] = s;
        }
        for (xi, di) in xp[bw..].iter_mut().zip(&self.d) {
            *xi /= di;
        }
        for i in (0..n).rev() {
            let row = &self.l[i * w..i * w + bw];
            let (head, tail) = xp.split_at_mut(bw + i);
            let xi = tail[0];
            let prev = &mut head[i..i + bw];
            for k in 0..bw {
                prev[k] -= row[k] * xi;
            }
        }
        x.copy_from_slice(&xp[bw..]);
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

    #[test]
    fn sparse_rhs_solve_equals_full_solve() {
        let a = spd(40, 4);
        let f = a.factor().unwrap();
        let mut b1 = vec![0.0; 40];
        b1[17] = 1.0;
        b1[19] = -2.0;
        let mut b2 = b1.clone();
        f.solve_in_place(&mut b1);
        f.solve_sparse_rhs_in_place(&mut b2, 17);
        assert_eq!(b1, b2);
    }

    #[test]
    fn padded_solve_equals_plain_solve() {
        let a = spd(41, 6);
        let f = a.factor().unwrap();
        let b: Vec<f64> = (0..41).map(|i| (i as f64 * 0.7).cos()).collect();
        let mut x1 = b.clone();
        let mut x2 = b.clone();
        let mut scratch = Vec::new();
        f.solve_in_place(&mut x1);
        f.solve_in_place_padded(&mut x2, &mut scratch);
        for (p, q) in x1.iter().zip(&x2) {
            assert!((p - q).abs() <= 1e-14 * p.abs().max(1.0), "{p} vs {q}");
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
/// with `b` zeros at each end so the inner loop has a fixed length and no branches.
#[derive(Debug, Clone)]
pub struct FusedPair {
    n: usize,
    bw: usize,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl FusedPair {
    /// Copies `a` and `b` (orders must agree) into full-row storage.
    #[must_use]
    pub fn new(a: &SymBand, b: &SymBand) -> Self {
        assert_eq!(a.n, b.n, "matrix orders differ");
        let n = a.n;
        let bw = a.bw.max(b.bw);
        let w = 2 * bw + 1;
        let mut fa = vec![0.0; n * w];
        let mut fb = vec![0.0; n * w];
        for i in 0..n {
            for k in 0..w {
                let j = i as isize + k as isize - bw as isize;
                if j >= 0 && (j as usize) < n {
                    fa[i * w + k] = a.get(i, j as usize);
                    fb[i * w + k] = b.get(i, j as usize);
                }
            }
        }
        Self {
            n,
            bw,
            a: fa,
            b: fb,
        }
    }

    /// Padding each input vector needs on both sides.
    #[must_use]
    pub fn padding(&self) -> usize {
        self.bw
    }

    /// `out = A·x + B·y`, with `x_pad`, `y_pad` of length `n + 2b` holding `x`, `y` at
    /// offset `b` and zeros in the padding.
    pub fn mul2(&self, x_pad: &[f64], y_pad: &[f64], out: &mut [f64]) {
        let w = 2 * self.bw + 1;
        assert!(
            x_pad.len() == self.n + 2 * self.bw
                && y_pad.len() == x_pad.len()
                && out.len() == self.n
        );
        for (i, o) in out.iter_mut().enumerate() {
            let ra = &self.a[i * w..i * w + w];
            let rb = &self.b[i * w..i * w + w];
            let xs = &x_pad[i..i + w];
            let ys = &y_pad[i..i + w];
            let mut acc = 0.0;
            for k in 0..w {
                acc += ra[k] * xs[k] + rb[k] * ys[k];
            }
            *o = acc;
        }
    }
}
