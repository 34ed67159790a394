//! Infinite Euler–Bernoulli beam on a Winkler (elastic) foundation under a static point load.
//!
//! Source: M. Hetényi, *Beams on Elastic Foundation*, Univ. of Michigan Press 1946, §2
//! (eqs. 8–11); also Timoshenko, *Strength of Materials* Part II, 3rd ed., §1. With
//! EI w'''' + k w = P δ(x) and β = (k/(4EI))^{1/4}:
//!
//! ```text
//! w(x) = (Pβ / (2k)) · e^{−β|x|} (cos β|x| + sin β|x|)          deflection, downward positive
//! θ(x) = w'(x) = −(Pβ² / k) · sgn(x) · e^{−β|x|} sin β|x|
//! M(x) = −EI w'' = (P / (4β)) · e^{−β|x|} (cos β|x| − sin β|x|)  bending moment, sagging positive
//! V(x) = −EI w''' = −(P/2) · sgn(x) · e^{−β|x|} cos β|x|         shear force
//! ```
//!
//! k is the foundation modulus per unit length of beam \[N/m per m = N/m²\].

use super::{check_positive, Result};

/// Infinite beam on a Winkler foundation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinklerBeam {
    /// Flexural rigidity EI \[N·m²\], > 0.
    pub flexural_rigidity_n_m2: f64,
    /// Foundation modulus k per metre of beam \[N/m²\], > 0.
    pub foundation_modulus_n_per_m2: f64,
}

impl WinklerBeam {
    /// Builds and validates.
    ///
    /// # Errors
    /// [`super::AnalyticalError::InvalidParameter`] unless both values are finite and > 0.
    pub fn new(flexural_rigidity_n_m2: f64, foundation_modulus_n_per_m2: f64) -> Result<Self> {
        check_positive("flexural_rigidity_n_m2", flexural_rigidity_n_m2)?;
        check_positive("foundation_modulus_n_per_m2", foundation_modulus_n_per_m2)?;
        Ok(Self {
            flexural_rigidity_n_m2,
            foundation_modulus_n_per_m2,
        })
    }

    /// β = (k / (4EI))^{1/4} \[1/m\].
    #[must_use]
    pub fn characteristic_wavenumber_per_m(&self) -> f64 {
        (self.foundation_modulus_n_per_m2 / (4.0 * self.flexural_rigidity_n_m2)).powf(0.25)
    }

    /// Deflection w(x) \[m\] at distance `x_m` from a point load `load_n` \[N\].
    #[must_use]
    pub fn deflection_m(&self, load_n: f64, x_m: f64) -> f64 {
        let b = self.characteristic_wavenumber_per_m();
        let z = b * x_m.abs();
        load_n * b / (2.0 * self.foundation_modulus_n_per_m2) * (-z).exp() * (z.cos() + z.sin())
    }

    /// Slope w'(x) \[rad\].
    #[must_use]
    pub fn rotation_rad(&self, load_n: f64, x_m: f64) -> f64 {
        let b = self.characteristic_wavenumber_per_m();
        let z = b * x_m.abs();
        -load_n * b * b / self.foundation_modulus_n_per_m2 * x_m.signum() * (-z).exp() * z.sin()
    }

    /// Bending moment M(x) = −EI w'' \[N·m\], sagging positive (M(0) = P/(4β)).
    #[must_use]
    pub fn bending_moment_n_m(&self, load_n: f64, x_m: f64) -> f64 {
        let b = self.characteristic_wavenumber_per_m();
        let z = b * x_m.abs();
        load_n / (4.0 * b) * (-z).exp() * (z.cos() - z.sin())
    }

    /// Shear force V(x) = −EI w''' \[N\] (jumps by P at the load; V(0±) = ∓P/2).
    #[must_use]
    pub fn shear_force_n(&self, load_n: f64, x_m: f64) -> f64 {
        let b = self.characteristic_wavenumber_per_m();
        let z = b * x_m.abs();
        -0.5 * load_n * x_m.signum() * (-z).exp() * z.cos()
    }

    /// Foundation reaction per unit length k·w(x) \[N/m\].
    #[must_use]
    pub fn foundation_reaction_n_per_m(&self, load_n: f64, x_m: f64) -> f64 {
        self.foundation_modulus_n_per_m2 * self.deflection_m(load_n, x_m)
    }
}
