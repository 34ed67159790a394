//! Characteristic values over irregularity samples.
//!
//! A response that depends on a random rail profile is a random variable; one sample of it is
//! a lottery (over 10 seeds the seed study's deck acceleration at its governing resonance spans
//! 72 %). Each quantity at each speed is therefore reduced over the seeds to a stated
//! *characteristic value* ([`SeedStatistic`]) and the verdict uses that value; the band
//! ([`Band`]: min, max, mean, standard deviation) is reported beside it.
//!
//! ## The default: the EN 1990 Annex D upper 95 % fractile
//! EN 1990:2002 defines characteristic values as fractiles (§1.5.4.1, 4.1.2) and gives, for a
//! property estimated from n tests with the coefficient of variation *unknown*, the
//! characteristic value `m_x + k_n·s_x` (Annex D.7.2, Table D1, "Vx unknown" row; for an
//! adverse upper value the sign is +). Its `k_n` (3.37, 2.63, 2.33, 2.18, 2.00, 1.92, 1.76, 1.73
//! for n = 3, 4, 5, 6, 8, 10, 20, 30 and 1.64 as n → ∞) follow the one-sided 95 % *prediction*
//! factor of a normal sample, `t_{0.95, n−1}·√(1 + 1/n)`, to 0.012: a small sample pays for its
//! uncertainty with a larger factor. spancheck uses the printed values ([`en1990_kn`]). The
//! normal model is an assumption (the peak of a response to a Gaussian profile is
//! closer to a Gumbel variable; the t-based factor is conservative for it at the 95 % level —
//! see `docs/assessment.md`).
//!
//! Why 10 seeds by default: at n = 10 the factor is 1.92, 17 % of a standard deviation above its
//! large-sample value 1.645; with the bands of the seed study (a coefficient of variation of
//! 5–25 %) the characteristic value then sits within about 1–4 % of the one an unlimited sample
//! would give, while 20 seeds would buy at most another 2 % for twice the cost.

use serde::{Deserialize, Serialize};

/// How the runs of the irregularity seeds of one speed and track are reduced to one value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SeedStatistic {
    /// The largest sample.
    Max,
    /// The sample mean.
    Mean,
    /// `mean + k·sd` with a fixed k (sample standard deviation, n − 1).
    MeanPlusKSd {
        /// The factor k.
        k: f64,
    },
    /// The p-th percentile of the samples (linear interpolation between order statistics,
    /// Hyndman–Fan type 7), 0 < p < 100.
    Percentile {
        /// The percentile, %.
        p: f64,
    },
    /// EN 1990 Annex D.7.2, Table D1 (Vx unknown): `mean + k_n·sd`; needs at least 3
    /// samples. The default.
    #[default]
    En1990AnnexD,
}

impl SeedStatistic {
    /// Parses the inventory's word: `max`, `mean`, `mean+1.645sd`, `p95`, `en1990-annex-d`.
    ///
    /// # Errors
    /// A message naming the accepted forms.
    pub fn parse(s: &str) -> Result<SeedStatistic, String> {
        let bad = || {
            format!(
                "expected \"en1990-annex-d\", \"max\", \"mean\", \"mean+Ksd\" (e.g. \
                 \"mean+1.645sd\", 0 < K ≤ 10) or \"pNN\" (a percentile, e.g. \"p95\"), got {s:?}"
            )
        };
        match s {
            "max" => Ok(SeedStatistic::Max),
            "mean" => Ok(SeedStatistic::Mean),
            "en1990-annex-d" => Ok(SeedStatistic::En1990AnnexD),
            _ => {
                if let Some(k) = s.strip_prefix("mean+").and_then(|r| r.strip_suffix("sd")) {
                    let k: f64 = k.parse().map_err(|_| bad())?;
                    if k > 0.0 && k <= 10.0 {
                        return Ok(SeedStatistic::MeanPlusKSd { k });
                    }
                } else if let Some(p) = s.strip_prefix('p') {
                    let p: f64 = p.parse().map_err(|_| bad())?;
                    if p > 0.0 && p < 100.0 {
                        return Ok(SeedStatistic::Percentile { p });
                    }
                }
                Err(bad())
            }
        }
    }

    /// The inventory's word for it (the inverse of [`SeedStatistic::parse`]).
    #[must_use]
    pub fn word(&self) -> String {
        match self {
            SeedStatistic::Max => "max".into(),
            SeedStatistic::Mean => "mean".into(),
            SeedStatistic::MeanPlusKSd { k } => format!("mean+{k}sd"),
            SeedStatistic::Percentile { p } => format!("p{p}"),
            SeedStatistic::En1990AnnexD => "en1990-annex-d".into(),
        }
    }

    /// The smallest number of samples the statistic is defined for.
    #[must_use]
    pub fn min_samples(&self) -> usize {
        match self {
            SeedStatistic::Max | SeedStatistic::Mean | SeedStatistic::Percentile { .. } => 1,
            SeedStatistic::MeanPlusKSd { .. } => 2,
            SeedStatistic::En1990AnnexD => 3,
        }
    }

    /// The characteristic value of `samples` (finite numbers). With a single sample every
    /// statistic that needs a spread is that sample only where [`Self::min_samples`] allows it.
    ///
    /// # Errors
    /// Fewer samples than [`Self::min_samples`], or a non-finite sample.
    pub fn characteristic(&self, samples: &[f64]) -> Result<f64, String> {
        if samples.len() < self.min_samples() {
            return Err(format!(
                "the seed statistic {} needs at least {} samples, got {}",
                self.word(),
                self.min_samples(),
                samples.len()
            ));
        }
        if samples.iter().any(|x| !x.is_finite()) {
            return Err("a sample is not a finite number".into());
        }
        let b = Band::of(samples);
        Ok(match *self {
            SeedStatistic::Max => b.max,
            SeedStatistic::Mean => b.mean,
            SeedStatistic::MeanPlusKSd { k } => b.mean + k * b.sd,
            SeedStatistic::Percentile { p } => percentile(samples, p),
            SeedStatistic::En1990AnnexD => b.mean + en1990_kn(samples.len()) * b.sd,
        })
    }
}

/// The spread of a set of samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Number of samples.
    pub n: usize,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1; 0 for one sample).
    pub sd: f64,
}

impl Band {
    /// The band of `samples` (at least one).
    #[must_use]
    pub fn of(samples: &[f64]) -> Band {
        let n = samples.len();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let ss: f64 = samples.iter().map(|x| (x - mean) * (x - mean)).sum();
        Band {
            n,
            min: samples.iter().copied().fold(f64::INFINITY, f64::min),
            max: samples.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            mean,
            sd: if n > 1 {
                (ss / (n - 1) as f64).sqrt()
            } else {
                0.0
            },
        }
    }
}

/// One quantity at one speed: its characteristic value over the seeds, enveloped over the
/// track classes, and where it comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CharacteristicValue {
    /// The quantity.
    pub quantity: crate::codes::Quantity,
    /// The characteristic value (the largest over the track classes of the statistic over
    /// the seeds of each).
    pub value: f64,
    /// The track class that sets it.
    pub track: String,
    /// The seed of the largest sample of that track class (`None`: smooth rail).
    pub seed: Option<u64>,
    /// The samples of that track class.
    pub band: Band,
}

/// The p-th percentile (0 < p < 100) by linear interpolation between order statistics
/// (Hyndman & Fan 1996, type 7; the default of R and NumPy).
#[must_use]
pub fn percentile(samples: &[f64], p: f64) -> f64 {
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    let h = (s.len() - 1) as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

/// EN 1990:2002 Table D1, the `n` of the "Vx unknown" row of `k_n` ...
const KN_N: [f64; 9] = [3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 20.0, 30.0, f64::INFINITY];
/// ... and its values (the 5 % characteristic value; here the upper 95 % fractile). Three
/// independent public codings of the table agree on them (V2).
const KN_VX_UNKNOWN: [f64; 9] = [3.37, 2.63, 2.33, 2.18, 2.00, 1.92, 1.76, 1.73, 1.64];

/// EN 1990 Table D1's `k_n` for the characteristic value with the coefficient of variation
/// unknown, n ≥ 3: the printed values at the printed n, linear in 1/n between them (1/∞ = 0).
/// The printed values follow `t_{0.95,n−1}·√(1 + 1/n)` to within 0.012 (a test checks it);
/// spancheck uses the standard's numbers.
#[must_use]
pub fn en1990_kn(n: usize) -> f64 {
    let x = 1.0 / n.max(3) as f64;
    let inv = |m: f64| if m.is_finite() { 1.0 / m } else { 0.0 };
    for i in 0..KN_N.len() - 1 {
        let (x0, x1) = (inv(KN_N[i]), inv(KN_N[i + 1]));
        if x <= x0 && x >= x1 {
            let t = (x0 - x) / (x0 - x1);
            return KN_VX_UNKNOWN[i] + t * (KN_VX_UNKNOWN[i + 1] - KN_VX_UNKNOWN[i]);
        }
    }
    KN_VX_UNKNOWN[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cumulative distribution of Student's t with `nu` ≥ 1 degrees of freedom, by the finite
    /// series of Abramowitz & Stegun 26.7.3 (odd ν) and 26.7.4 (even ν) in θ = atan(t/√ν): exact
    /// for integer ν. Written for the cross-check of Table D1 against its formula.
    fn student_t_cdf(t: f64, nu: u32) -> f64 {
        let theta = (t / f64::from(nu).sqrt()).atan();
        let (s, c) = theta.sin_cos();
        let a = if nu % 2 == 1 {
            let mut sum = 0.0;
            if nu > 1 {
                let mut term = c;
                sum = term;
                let mut k = 1;
                while 2 * k + 1 < nu {
                    term *= c * c * f64::from(2 * k) / f64::from(2 * k + 1);
                    sum += term;
                    k += 1;
                }
            }
            2.0 / std::f64::consts::PI * (theta + s * sum)
        } else {
            let mut term = 1.0;
            let mut sum = 1.0;
            let mut k = 1;
            while 2 * k < nu {
                term *= c * c * f64::from(2 * k - 1) / f64::from(2 * k);
                sum += term;
                k += 1;
            }
            s * sum
        };
        0.5 * (1.0 + a.abs() * t.signum())
    }

    /// The p-quantile of Student's t by bisection on the distribution.
    fn student_t_quantile(p: f64, nu: u32) -> f64 {
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        while student_t_cdf(hi, nu) < p {
            hi *= 2.0;
        }
        while hi - lo > 1e-12 * hi.max(1.0) {
            let mid = 0.5 * (lo + hi);
            if student_t_cdf(mid, nu) < p {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The table's nodes are returned as printed, and between them the factor moves
    /// monotonically; the printed values follow the prediction-interval formula
    /// `t_{0.95,n−1}·√(1 + 1/n)` to within 0.012 (n = 20: 1.772 against 1.76).
    #[test]
    fn kn_is_en1990_table_d1_and_follows_its_formula() {
        for (n, k) in [
            (3, 3.37),
            (4, 2.63),
            (5, 2.33),
            (6, 2.18),
            (8, 2.00),
            (10, 1.92),
            (20, 1.76),
            (30, 1.73),
        ] {
            assert_eq!(en1990_kn(n), k, "n = {n}");
            let formula = student_t_quantile(0.95, (n - 1) as u32) * (1.0 + 1.0 / n as f64).sqrt();
            assert!(
                (formula - k).abs() < 0.012,
                "n = {n}: formula {formula} vs {k}"
            );
        }
        assert!((en1990_kn(7) - 0.5 * (2.18 + 2.00)).abs() < 0.05);
        assert!(en1990_kn(7) < 2.18 && en1990_kn(7) > 2.00);
        assert!((en1990_kn(1_000_000) - 1.64).abs() < 1e-3);
        let mut last = f64::INFINITY;
        for n in 3..200 {
            assert!(en1990_kn(n) <= last);
            last = en1990_kn(n);
        }
    }

    /// Student's t quantiles against printed tables (e.g. Abramowitz & Stegun Table 26.10):
    /// t_{0.95} = 6.314 (ν 1), 2.920 (2), 2.132 (4), 1.833 (9), 1.729 (19); t_{0.975,1} = 12.706.
    #[test]
    fn t_quantiles_match_printed_tables() {
        for (p, nu, t) in [
            (0.95, 1, 6.3138),
            (0.95, 2, 2.9200),
            (0.95, 4, 2.1318),
            (0.95, 9, 1.8331),
            (0.95, 19, 1.7291),
            (0.975, 1, 12.7062),
            (0.975, 10, 2.2281),
        ] {
            assert!((student_t_quantile(p, nu) - t).abs() < 1e-4, "{p} {nu}");
        }
        assert!((student_t_cdf(0.0, 7) - 0.5).abs() < 1e-15);
        assert!((student_t_cdf(-2.0, 3) + student_t_cdf(2.0, 3) - 1.0).abs() < 1e-15);
    }

    /// The statistics on a hand-made set of seed results.
    #[test]
    fn statistics_on_a_hand_made_set() {
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        let b = Band::of(&x);
        assert_eq!((b.n, b.min, b.max, b.mean), (8, 2.0, 9.0, 5.0));
        // Σ(x − 5)² = 32, s = √(32/7).
        assert!((b.sd - (32.0_f64 / 7.0).sqrt()).abs() < 1e-15);
        assert_eq!(SeedStatistic::Max.characteristic(&x).unwrap(), 9.0);
        assert_eq!(SeedStatistic::Mean.characteristic(&x).unwrap(), 5.0);
        let k = SeedStatistic::MeanPlusKSd { k: 1.645 }
            .characteristic(&x)
            .unwrap();
        assert!((k - (5.0 + 1.645 * (32.0_f64 / 7.0).sqrt())).abs() < 1e-12);
        // Type 7: h = 7 × 0.9 = 6.3 → 7 + 0.3 × (9 − 7) = 7.6.
        let p = SeedStatistic::Percentile { p: 90.0 }
            .characteristic(&x)
            .unwrap();
        assert!((p - 7.6).abs() < 1e-12);
        // EN 1990 with n = 8: k = 2.00 (Table D1) → 5 + 2.00 × 2.13809 = 9.27618.
        let d = SeedStatistic::En1990AnnexD.characteristic(&x).unwrap();
        assert!((d - 9.276_18).abs() < 1e-5, "{d}");
        assert!(SeedStatistic::En1990AnnexD.characteristic(&x[..2]).is_err());
    }

    #[test]
    fn words_round_trip() {
        for w in ["max", "mean", "mean+1.645sd", "p95", "en1990-annex-d"] {
            assert_eq!(SeedStatistic::parse(w).unwrap().word(), w);
        }
        for w in ["", "median", "mean+sd", "p100", "mean+-1sd", "p0"] {
            assert!(SeedStatistic::parse(w).is_err(), "{w}");
        }
    }
}
