//! Natural frequencies and mode shapes of a simply supported span.
//!
//! Assembles the bare deck mesh (banded `K` and consistent `M`) and solves
//! `K·φ = ω²·M·φ` for its lowest modes with the banded shift-invert Lanczos of
//! [`super::eigen`], which never forms a dense matrix: the cost is linear in the mesh size
//! (a 1,400 m beam at 0.5 m elements takes about 30 ms), and the result agrees with the dense
//! Cholesky reduction it replaced to 2e-9 in ω² (`tests/it/fe_eigen.rs`, `docs/model.md` §2).
//! This runs once per bridge, outside any time loop.

use serde::Serialize;

use super::band::SymBand;
use super::{beam, eigen, uniform_nodes, BeamMesh};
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
/// [`Error::Usage`] if `count` is zero or exceeds the number of DOFs, [`Error::Modal`] if the
/// eigensolver fails (it does not for a validated bridge).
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
    let eig = eigen::lowest(&k, &m, count).map_err(Error::Modal)?;
    let mut frequencies_hz = Vec::with_capacity(count);
    let mut shapes = Vec::with_capacity(count);
    for (lam, phi) in eig.values.iter().zip(&eig.vectors) {
        frequencies_hz.push(lam.max(0.0).sqrt() / (2.0 * std::f64::consts::PI));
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
