//! The dense generalised symmetric eigensolver the modal analysis used before it went banded
//! ([`crate::fe::eigen`]), kept as an independent reference for it on small meshes.
//!
//! `K·φ = λ·M·φ` by Cholesky reduction: `M = L·Lᵀ`, then the standard symmetric problem
//! `L⁻¹·K·L⁻ᵀ·y = λ·y` by nalgebra's dense symmetric eigensolver (Golub & Van Loan,
//! *Matrix Computations*, 4th ed., §8.7.2), and `φ = L⁻ᵀ·y`. It shares no code with the
//! Lanczos solver: dense storage, no shift, no Krylov space. `O(n³)` time and `O(n²)`
//! memory, so only for a few hundred DOFs.

use nalgebra::{DMatrix, SymmetricEigen};

/// All eigenpairs of the dense symmetric pair (`k`, `m`), eigenvalues ascending, vectors
/// `M`-orthonormal. `None` if `m` is not positive definite.
#[must_use]
pub fn dense_eigenpairs(k: &[Vec<f64>], m: &[Vec<f64>]) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
    let n = k.len();
    let kd = DMatrix::from_fn(n, n, |i, j| k[i][j]);
    let md = DMatrix::from_fn(n, n, |i, j| m[i][j]);
    let l = md.cholesky()?.l();
    let linv = l.try_inverse()?;
    let a = &linv * kd * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let values = order.iter().map(|&j| eig.eigenvalues[j]).collect();
    let vectors = order
        .iter()
        .map(|&j| {
            let phi = linv.transpose() * eig.eigenvectors.column(j);
            phi.iter().copied().collect()
        })
        .collect();
    Some((values, vectors))
}
