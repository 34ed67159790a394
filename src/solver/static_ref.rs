//! The exact maximum static midspan deflection of a train crossing the structure.
//!
//! By Maxwell–Betti reciprocity, the deck-midspan deflection caused by a unit load at `x` on
//! the running beam equals the running beam's deflection at `x` caused by a unit load at deck
//! midspan. One static solve therefore gives the influence line `η(x)` exactly (Hermite
//! elements are exact for Euler–Bernoulli beams under point loads), and the static midspan
//! deflection of the train with its front at `s` is `Σ Pₖ·η(s − offsetₖ)`. That function is
//! C¹ and piecewise cubic in `s`; its maximum is found by a dense scan (steps of 1/16 element)
//! refined by golden-section search to 1e-9 m, so no slow dynamic run is involved.

use crate::error::Result;
use crate::fe::{beam::Shape, factor_error, Structure};
use crate::model::Axle;

/// Influence line of the deck-midspan deflection for loads on the running beam.
#[derive(Debug, Clone)]
pub struct InfluenceLine {
    eta: Vec<f64>,
}

impl InfluenceLine {
    /// Solves `K·η = N(L/2)` once.
    ///
    /// # Errors
    /// If the stiffness matrix is not positive definite.
    pub fn midspan(structure: &Structure) -> Result<Self> {
        let f = structure
            .stiffness
            .factor()
            .map_err(factor_error("stiffness matrix"))?;
        let mut eta = vec![0.0; structure.n_dof];
        let deck = &structure.deck;
        let (e, xi) = deck
            .locate(0.5 * structure.span_m)
            .expect("midspan lies on the deck");
        let s = Shape::at(xi, deck.element_length(e));
        for (k, d) in deck.element_dofs(e).iter().enumerate() {
            if let Some(i) = d {
                eta[*i] += s.n[k];
            }
        }
        f.solve_in_place(&mut eta);
        Ok(Self { eta })
    }

    /// Midspan deflection per newton of load at `x` on the running beam, m/N (zero off it).
    #[must_use]
    pub fn at(&self, structure: &Structure, x: f64) -> f64 {
        structure.running_beam().value_at(x, &self.eta)
    }
}

/// The maximum static midspan deflection over all positions of the train, m, and the front
/// position at which it occurs.
///
/// # Errors
/// If the stiffness matrix is not positive definite.
pub fn max_static_midspan(structure: &Structure, axles: &[Axle]) -> Result<(f64, f64)> {
    let il = InfluenceLine::midspan(structure)?;
    let beam = structure.running_beam();
    let (x0, x1) = beam.extent();
    let last = axles.iter().map(|a| a.offset_m).fold(0.0, f64::max);
    let first = axles
        .iter()
        .map(|a| a.offset_m)
        .fold(f64::INFINITY, f64::min);
    let (s0, s1) = (x0 + first, x1 + last);
    let total = |s: f64| -> f64 {
        axles
            .iter()
            .map(|a| a.load_n * il.at(structure, s - a.offset_m))
            .sum()
    };
    let h = (0..beam.n_elements())
        .map(|e| beam.element_length(e))
        .fold(f64::INFINITY, f64::min)
        / 16.0;
    let n = ((s1 - s0) / h).ceil() as usize;
    let mut best = (f64::NEG_INFINITY, s0, 0usize);
    for i in 0..=n {
        let s = s0 + (s1 - s0) * i as f64 / n as f64;
        let v = total(s);
        if v > best.0 {
            best = (v, s, i);
        }
    }
    let at = |i: usize| s0 + (s1 - s0) * i as f64 / n as f64;
    let (s, v) = crate::numeric::golden_max(
        &total,
        at(best.2.saturating_sub(1)),
        at((best.2 + 1).min(n)),
        1e-9,
    );
    Ok(if v >= best.0 {
        (v, s)
    } else {
        (best.0, best.1)
    })
}
