//! Natural frequencies and mode shapes of a simply supported span.
//!
//! Solves the generalised symmetric eigenproblem `K·φ = ω²·M·φ` of the bare deck mesh by
//! Cholesky reduction (`M = L·Lᵀ`, `L⁻¹·K·L⁻ᵀ·y = ω²·y`, `φ = L⁻ᵀ·y`) and a dense symmetric
//! eigensolver. This runs once per bridge, outside any time loop; the deck has a few hundred
//! DOFs at most, where the dense solve takes milliseconds.

use nalgebra::{DMatrix, SymmetricEigen};
use serde::Serialize;

use super::band::SymBand;
use super::{beam, uniform_nodes, BeamMesh};
use crate::error::{Error, Result};
use crate::model::Bridge;

/// Modal properties of a span.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Modes {
    /// Natural frequencies, Hz, ascending.
    pub frequencies_hz: Vec<f64>,
    /// Node coordinates of the mode shapes, m.
    pub x_m: Vec<f64>,
    /// Vertical mode shapes at the nodes, scaled to a maximum |w| of 1 with a positive
    /// (downward) largest value.
    pub shapes: Vec<Vec<f64>>,
}

/// The first `count` bending modes of the bare simply supported span.
///
/// # Errors
/// [`Error::Factorisation`] if the mass matrix is not positive definite (it always is for a
/// validated bridge), [`Error::Usage`] if `count` is zero or exceeds the number of DOFs.
pub fn bridge_modes(bridge: &Bridge, count: usize) -> Result<Modes> {
    let x = uniform_nodes(0.0, bridge.span_m, bridge.element_length_m, 2);
    let nn = x.len();
    let mut next = 0;
    let dofs: Vec<[Option<usize>; 2]> = (0..nn)
        .map(|i| {
            let w = if i == 0 || i == nn - 1 {
                None
            } else {
                next += 1;
                Some(next - 1)
            };
            next += 1;
            [w, Some(next - 1)]
        })
        .collect();
    let mesh = BeamMesh { x_m: x, dofs };
    let n = next;
    if count == 0 || count > n {
        return Err(Error::Usage(format!(
            "mode count {count} must be between 1 and the {n} degrees of freedom of the mesh"
        )));
    }
    let mut m = SymBand::zeros(n, 3);
    let mut k = SymBand::zeros(n, 3);
    let ei = bridge.flexural_rigidity_n_m2();
    for e in 0..mesh.n_elements() {
        let le = mesh.element_length(e);
        let d = mesh.element_dofs(e);
        k.add_element(&d, &beam::stiffness(ei, le));
        m.add_element(&d, &beam::consistent(bridge.mass_per_length_kg_per_m, le));
    }
    let md = DMatrix::from_fn(n, n, |i, j| m.get(i, j));
    let kd = DMatrix::from_fn(n, n, |i, j| k.get(i, j));
    let chol = md.cholesky().ok_or(Error::Factorisation {
        what: "deck mass matrix",
        source: super::band::BandError::NonPositivePivot {
            index: 0,
            pivot: 0.0,
        },
    })?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| Error::Usage("singular mass factor".into()))?;
    let a = &linv * kd * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut frequencies_hz = Vec::with_capacity(count);
    let mut shapes = Vec::with_capacity(count);
    for &j in order.iter().take(count) {
        let lam = eig.eigenvalues[j].max(0.0);
        frequencies_hz.push(lam.sqrt() / (2.0 * std::f64::consts::PI));
        let y = eig.eigenvectors.column(j);
        let phi = linv.transpose() * y;
        let mut w: Vec<f64> = mesh
            .dofs
            .iter()
            .map(|d| d[0].map_or(0.0, |i| phi[i]))
            .collect();
        let peak = w
            .iter()
            .copied()
            .fold(0.0_f64, |a, b| if b.abs() > a.abs() { b } else { a });
        if peak != 0.0 {
            w.iter_mut().for_each(|v| *v /= peak);
        }
        shapes.push(w);
    }
    Ok(Modes {
        frequencies_hz,
        x_m: mesh.x_m,
        shapes,
    })
}
