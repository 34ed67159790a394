//! FRA vertical track-profile PSD (seed paper Eq. 10; reference sheet §9) and profile
//! synthesis by the spectral representation method.
//!
//! # The PSD and the convention implemented
//!
//! `S_v(Ω) = k·A_v·Ω_c² / [Ω²·(Ω² + Ω_c²)]`, with `k = 0.25`, `Ω` in rad/m, `A_v` in
//! cm²·rad/m and `S_v` in cm²/(rad/m), parameters from the FRA class table (reference sheet
//! §9, "as widely reproduced from the FRA / Garg & Dukkipati table"). Internally everything
//! is converted to metres: `A_v[m²·rad/m] = 1e-4·A_v[cm²·rad/m]`, `S_v` in m²/(rad/m).
//!
//! The sources do not agree on whether this `S_v` is one-sided or two-sided (§9 normalisation
//! note). Default here: **one-sided in Ω ≥ 0** ([`PsdSidedness::OneSided`]), i.e. the
//! profile variance is `σ² = ∫₀^∞ S_v(Ω) dΩ`. Reasons: track-geometry PSDs are measured and
//! reported as one-sided engineering spectra over positive spatial frequency, and with this
//! reading class 6 gives σ ≈ 1.4 mm over the 3–25 m wavelength band (σ ≈ 3.0 mm over
//! 1–80 m, 6.3 mm over the whole 1.524–304.8 m band the spectrum is stated for, most of it in
//! the waves longer than 80 m), plausible for the best FRA class. The two-sided reading
//! ([`PsdSidedness::TwoSided`], `σ² = ∫_{−∞}^{∞} S_v dΩ = 2∫₀^∞ S_v dΩ`) is selectable and
//! gives √2 larger profiles. **Open point:** confirm against the FRA source before the
//! choice is frozen.
//!
//! # Synthesis (spectral representation method)
//!
//! `z(x) = Σ_{n=1}^{N} a_n·cos(Ω_n·x − φ_n)` (Shinozuka & Deodatis 1991, Appl. Mech. Rev.
//! 44(4), Eq. 45), with
//! * `Ω_n = Ω_min + (n − ½)·ΔΩ`, `ΔΩ = (Ω_max − Ω_min)/N`, `Ω_min = 2π/λ_max`,
//!   `Ω_max = 2π/λ_min` (midpoint rule over the wavelength band);
//! * `a_n = √(2·S_v(Ω_n)·ΔΩ)` for the one-sided reading, `√(4·S_v(Ω_n)·ΔΩ)` for the
//!   two-sided one (the classic `√(4SΔΩ)` form), so `Σ a_n²/2` equals the variance of the
//!   chosen convention, band-limited;
//! * `φ_n` uniform in `[0, 2π)`, drawn in order `n = 1..N` from `ChaCha8Rng::seed_from_u64(seed)`
//!   as `2π·(u64 >> 11)·2⁻⁵³`.
//!
//! The profile is periodic with period `2π/ΔΩ` (≈ 2026 m for the defaults). Cosines are
//! evaluated with `libm` (restarted every [`RESTART_BLOCK`] samples, rotated by an exact
//! angle-addition recurrence in between), so profiles are bit-identical on every platform.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::profile::Profile;
use super::{invalid, Result};

/// FRA `k` factor of seed Eq. 10 / reference sheet §9.
pub const FRA_K: f64 = 0.25;

/// Samples between exact `libm` restarts of the cosine recurrence in synthesis.
pub const RESTART_BLOCK: usize = 64;

/// Largest number of profile samples [`generate_profile`] produces (10⁷: 500 km at 0.05 m).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Which reading of `S_v` the synthesis honours (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PsdSidedness {
    /// `σ² = ∫₀^∞ S_v dΩ`; amplitudes `√(2·S·ΔΩ)`. Default.
    #[default]
    OneSided,
    /// `σ² = ∫_{−∞}^{∞} S_v dΩ`; amplitudes `√(4·S·ΔΩ)`.
    TwoSided,
}

impl PsdSidedness {
    /// Variance per unit of one-sided `∫S dΩ`: 1 or 2.
    #[must_use]
    pub fn variance_factor(self) -> f64 {
        match self {
            PsdSidedness::OneSided => 1.0,
            PsdSidedness::TwoSided => 2.0,
        }
    }
}

/// FRA vertical-profile parameters of one class, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FraVerticalParameters {
    /// FRA track class 1–6.
    pub class: u8,
    /// Roughness parameter `A_v`, m²·rad/m (table value in cm²·rad/m × 1e-4).
    pub a_v_m2_rad_per_m: f64,
    /// Cut-off wavenumber `Ω_c`, rad/m.
    pub omega_c_rad_per_m: f64,
}

/// `A_v` (cm²·rad/m) for classes 1–6, reference sheet §9 table.
const A_V_CM2: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];
/// `Ω_c` (rad/m), the same for all classes, reference sheet §9 table.
const OMEGA_C: f64 = 0.8245;

impl FraVerticalParameters {
    /// Parameters of FRA class `class` (1 = worst … 6 = best).
    ///
    /// # Errors
    /// `class` outside 1–6.
    pub fn for_class(class: u8) -> Result<Self> {
        if !(1..=6).contains(&class) {
            return Err(invalid(
                "fra_class",
                f64::from(class),
                "an FRA track class 1..=6",
            ));
        }
        Ok(Self {
            class,
            a_v_m2_rad_per_m: A_V_CM2[usize::from(class) - 1] * 1e-4,
            omega_c_rad_per_m: OMEGA_C,
        })
    }

    /// `S_v(Ω)` in m²/(rad/m) at `omega_rad_per_m > 0` (seed Eq. 10 with k = 0.25);
    /// +inf at Ω = 0.
    #[must_use]
    pub fn psd_m2_per_rad_per_m(&self, omega_rad_per_m: f64) -> f64 {
        let w2 = omega_rad_per_m * omega_rad_per_m;
        let c2 = self.omega_c_rad_per_m * self.omega_c_rad_per_m;
        FRA_K * self.a_v_m2_rad_per_m * c2 / (w2 * (w2 + c2))
    }

    /// Closed-form `∫_{Ω1}^{Ω2} S_v dΩ` in m², using
    /// `Ω_c²/[Ω²(Ω²+Ω_c²)] = 1/Ω² − 1/(Ω²+Ω_c²)`:
    /// `k·A_v·[(1/Ω1 − 1/Ω2) − (atan(Ω2/Ω_c) − atan(Ω1/Ω_c))/Ω_c]`.
    #[must_use]
    pub fn band_integral_m2(&self, omega1: f64, omega2: f64) -> f64 {
        let c = self.omega_c_rad_per_m;
        FRA_K
            * self.a_v_m2_rad_per_m
            * ((1.0 / omega1 - 1.0 / omega2) - ((omega2 / c).atan() - (omega1 / c).atan()) / c)
    }
}

/// Configuration of a synthetic FRA vertical profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrregularityConfig {
    /// FRA track class, 1–6 (the seed paper uses class 6).
    pub fra_class: u8,
    /// RNG seed for the phases.
    pub seed: u64,
    /// Shortest wavelength, m; `0 < min < max`. Default 1.524 m (5 ft), the shortest the FRA
    /// spectrum is stated for.
    pub min_wavelength_m: f64,
    /// Longest wavelength, m. Default 304.8 m (1000 ft), the longest it is stated for.
    pub max_wavelength_m: f64,
    /// Number of cosines `N`, 1..=1_000_000. Default 2000.
    pub n_frequencies: usize,
    /// Output sample spacing, m; `0 < dx ≤ min_wavelength/4`. Default 0.05 m.
    pub dx_m: f64,
    /// PSD reading (default one-sided, see module docs).
    pub sidedness: PsdSidedness,
}

impl Default for IrregularityConfig {
    /// Class 6, seed 0, 1.524–304.8 m, 2000 cosines, 0.05 m spacing, one-sided. The band is
    /// the one the FRA spectrum is stated for (5–1000 ft; reference sheet §9): nothing is
    /// added below 1.524 m, where the FRA fit has no basis (short-wave rail roughness and
    /// corrugation need their own spectrum, e.g. ISO 3095 or a measured one). 0.05 m gives 30
    /// samples per shortest wavelength (spline curvature error below 1 %).
    fn default() -> Self {
        Self {
            fra_class: 6,
            seed: 0,
            min_wavelength_m: 1.524,
            max_wavelength_m: 304.8,
            n_frequencies: 2000,
            dx_m: 0.05,
            sidedness: PsdSidedness::OneSided,
        }
    }
}

impl IrregularityConfig {
    /// Checks every field; the error names the field and its valid range.
    ///
    /// # Errors
    /// [`super::SignalError::InvalidParameter`].
    pub fn validate(&self) -> Result<()> {
        FraVerticalParameters::for_class(self.fra_class)?;
        let lmin = self.min_wavelength_m;
        let lmax = self.max_wavelength_m;
        if !(lmin.is_finite() && lmin > 0.0) {
            return Err(invalid(
                "min_wavelength_m",
                lmin,
                "a finite wavelength > 0 m",
            ));
        }
        if !(lmax.is_finite() && lmax > lmin) {
            return Err(invalid(
                "max_wavelength_m",
                lmax,
                format!("a finite wavelength > min_wavelength_m = {lmin} m"),
            ));
        }
        if !(1..=1_000_000).contains(&self.n_frequencies) {
            return Err(invalid(
                "n_frequencies",
                self.n_frequencies as f64,
                "an integer in 1..=1000000",
            ));
        }
        if !(self.dx_m.is_finite() && self.dx_m > 0.0 && self.dx_m <= lmin / 4.0) {
            return Err(invalid(
                "dx_m",
                self.dx_m,
                format!("0 < dx_m ≤ min_wavelength_m/4 = {} m", lmin / 4.0),
            ));
        }
        Ok(())
    }

    /// `(Ω_min, Ω_max)` in rad/m.
    #[must_use]
    pub fn omega_band_rad_per_m(&self) -> (f64, f64) {
        let two_pi = 2.0 * std::f64::consts::PI;
        (
            two_pi / self.max_wavelength_m,
            two_pi / self.min_wavelength_m,
        )
    }

    /// Target variance of the band-limited profile, m²: `factor·∫_{Ω_min}^{Ω_max} S_v dΩ`
    /// (closed form), `factor` from [`PsdSidedness::variance_factor`].
    ///
    /// # Errors
    /// As [`Self::validate`].
    pub fn target_variance_m2(&self) -> Result<f64> {
        self.validate()?;
        let p = FraVerticalParameters::for_class(self.fra_class)?;
        let (w1, w2) = self.omega_band_rad_per_m();
        Ok(self.sidedness.variance_factor() * p.band_integral_m2(w1, w2))
    }
}

/// Synthesises a profile on `[x_start_m, x_end_m]` (module docs give the method).
///
/// Samples are at `x_start_m + j·dx_m`, `j = 0..J`, with `J` the smallest count whose last
/// sample reaches `x_end_m` (so the range is covered; the grid may end up to one `dx_m`
/// beyond `x_end_m`).
///
/// # Errors
/// Invalid config; `x_start_m`, `x_end_m` not finite or `x_end_m ≤ x_start_m`; more than
/// [`MAX_SAMPLES`] samples.
pub fn generate_profile(
    config: &IrregularityConfig,
    x_start_m: f64,
    x_end_m: f64,
) -> Result<Profile> {
    config.validate()?;
    if !x_start_m.is_finite() {
        return Err(invalid("x_start_m", x_start_m, "a finite position"));
    }
    if !(x_end_m.is_finite() && x_end_m > x_start_m) {
        return Err(invalid(
            "x_end_m",
            x_end_m,
            format!("a finite position > x_start_m = {x_start_m}"),
        ));
    }
    let steps = ((x_end_m - x_start_m) / config.dx_m - 1e-9).ceil().max(1.0);
    if steps > MAX_SAMPLES as f64 {
        return Err(invalid(
            "x_end_m",
            x_end_m,
            format!("a range of at most {MAX_SAMPLES} samples of dx_m"),
        ));
    }
    let n_samples = steps as usize + 1;
    let params = FraVerticalParameters::for_class(config.fra_class)?;
    let (w_min, w_max) = config.omega_band_rad_per_m();
    let n = config.n_frequencies;
    let d_omega = (w_max - w_min) / n as f64;
    let amp_factor = 2.0 * config.sidedness.variance_factor();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let two_pi = 2.0 * std::f64::consts::PI;
    let dx = config.dx_m;

    let mut z = vec![0.0; n_samples];
    for k in 0..n {
        let omega = w_min + (k as f64 + 0.5) * d_omega;
        let amplitude = (amp_factor * params.psd_m2_per_rad_per_m(omega) * d_omega).sqrt();
        let phase = two_pi * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64));
        let (rot_s, rot_c) = (libm::sin(omega * dx), libm::cos(omega * dx));
        for (block, chunk) in z.chunks_mut(RESTART_BLOCK).enumerate() {
            let x0 = x_start_m + (block * RESTART_BLOCK) as f64 * dx;
            let theta = omega * x0 - phase;
            let (mut s, mut c) = (libm::sin(theta), libm::cos(theta));
            for zj in chunk.iter_mut() {
                *zj += amplitude * c;
                let c_next = c * rot_c - s * rot_s;
                s = s * rot_c + c * rot_s;
                c = c_next;
            }
        }
    }
    Profile::from_samples(x_start_m, dx, z)
}
