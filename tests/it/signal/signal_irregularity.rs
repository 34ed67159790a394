//! FRA vertical-profile PSD and synthesis.
//!
//! Source of reference values: seed paper Eq. 10 and reference sheet §9 (k = 0.25, class
//! table A_v, Ω_c = 0.8245 rad/m); closed-form band integral of S_v; the synthesis identity
//! Σ a_n²/2 = variance (Shinozuka & Deodatis 1991).
//! TEST GOAL: a generated profile has the target PSD over the band and the target RMS; the
//! same seed reproduces it bit for bit, another seed does not; config errors name the field.
//! Tolerances: PSD — octave-band powers of a Welch estimate (Hann, 819 m segments, 4 seeds ×
//! 9 segments) within 3 %: the cosine amplitudes are deterministic, so the scatter comes
//! only from phase cross-terms and leakage (measured: ≤ 1.8 % per band); RMS — 0.5 % over one
//! period 2π/ΔΩ (2026 m) of the default profile: cross terms cancel exactly over a period,
//! the self terms cos(2Ω_n x) leave ≲ 1/(2·Ω_min·L) ≈ 0.3 % on the longest wavelength, and
//! the midpoint rule differs from the closed-form integral by ≈0.05 %.

use super::common;

use common::assert_rel;
use spancheck::signal::irregularity::{
    generate_profile, FraVerticalParameters, IrregularityConfig, PsdSidedness,
};
use spancheck::signal::spectrum::{welch_psd, Window};
use spancheck::signal::SignalError;
use std::f64::consts::PI;

#[test]
fn psd_formula_and_units() {
    // Class 5, A_v = 0.2095 cm²·rad/m = 2.095e-5 m²·rad/m (reference sheet §9).
    let p = FraVerticalParameters::for_class(5).unwrap();
    assert_rel(p.a_v_m2_rad_per_m, 2.095e-5, 1e-12, "A_v in m²");
    let w: f64 = 0.5;
    let c2 = 0.8245f64 * 0.8245;
    let cm2 = 0.25 * 0.2095 * c2 / (w * w * (w * w + c2)); // cm²/(rad/m), Eq. 10
    assert_rel(
        p.psd_m2_per_rad_per_m(w),
        cm2 * 1e-4,
        1e-12,
        "S_v(0.5) in m²/(rad/m)",
    );
    // Closed-form integral vs fine midpoint sum.
    let (a, b) = (0.1, 6.0);
    let n = 200_000;
    let h = (b - a) / n as f64;
    let sum: f64 = (0..n)
        .map(|i| p.psd_m2_per_rad_per_m(a + (i as f64 + 0.5) * h) * h)
        .sum();
    assert_rel(p.band_integral_m2(a, b), sum, 1e-8, "band integral");
    assert!(FraVerticalParameters::for_class(0).is_err());
    assert!(FraVerticalParameters::for_class(7).is_err());
}

#[test]
fn generated_psd_matches_target_over_the_band() {
    let dx = 0.1;
    let seg = 8192;
    let mut estimate: Option<Vec<f64>> = None;
    let mut freq = Vec::new();
    let mut df = 0.0;
    let seeds = [1u64, 2, 3, 4];
    for &seed in &seeds {
        let cfg = IrregularityConfig {
            fra_class: 5,
            seed,
            dx_m: dx,
            ..IrregularityConfig::default()
        };
        let prof = generate_profile(&cfg, 0.0, 4096.0).unwrap();
        let p = welch_psd(prof.z_m(), dx, seg, Window::Hann).unwrap();
        freq = p.frequency_hz.clone();
        df = p.df_hz;
        match estimate.as_mut() {
            None => estimate = Some(p.density),
            Some(e) => e.iter_mut().zip(&p.density).for_each(|(s, v)| *s += v),
        }
    }
    let est: Vec<f64> = estimate
        .unwrap()
        .iter()
        .map(|v| v / seeds.len() as f64)
        .collect();
    let target = FraVerticalParameters::for_class(5).unwrap();
    // G(f) in m²/(cycle/m) → power per band; bins with Ω = 2πf inside [lo, hi).
    for (lo, hi) in [
        (0.1, 0.2),
        (0.2, 0.4),
        (0.4, 0.8),
        (0.8, 1.6),
        (1.6, 3.2),
        (3.2, 4.0),
    ] {
        let measured: f64 = freq
            .iter()
            .zip(&est)
            .filter(|(f, _)| (lo..hi).contains(&(2.0 * PI * **f)))
            .map(|(_, g)| g * df)
            .sum();
        // Bin-exact target: integrate over the same bins' Ω range.
        let k_lo = (lo / (2.0 * PI * df)).ceil();
        let k_hi = (hi / (2.0 * PI * df)).ceil();
        let expected =
            target.band_integral_m2(2.0 * PI * df * (k_lo - 0.5), 2.0 * PI * df * (k_hi - 0.5));
        assert_rel(measured, expected, 0.03, &format!("band {lo}–{hi} rad/m"));
    }
}

#[test]
fn rms_matches_band_integral() {
    for sidedness in [PsdSidedness::OneSided, PsdSidedness::TwoSided] {
        let cfg = IrregularityConfig {
            sidedness,
            ..IrregularityConfig::default()
        };
        let (w1, w2) = cfg.omega_band_rad_per_m();
        let period = 2.0 * PI / ((w2 - w1) / cfg.n_frequencies as f64);
        let prof = generate_profile(&cfg, 0.0, period - cfg.dx_m).unwrap();
        let target = cfg.target_variance_m2().unwrap().sqrt();
        assert_rel(prof.rms_m(), target, 0.005, &format!("RMS {sidedness:?}"));
    }
    // Class 6 over the default band 1.524–304.8 m, one-sided: by hand, with the antiderivative
    // of Ω_c²/(Ω²(Ω² + Ω_c²)) = 1/Ω² − 1/(Ω² + Ω_c²), i.e. −1/Ω − atan(Ω/Ω_c)/Ω_c, and the
    // class 6 constants A_v = 0.0339 cm²·rad/m, Ω_c = 0.8245 rad/m, k = 0.25 (reference sheet
    // §9): σ² = 0.25·3.39e-6·46.66 m², σ = 6.29 mm (module docs). Tolerance 1e-9 relative:
    // the same closed form evaluated by the library.
    let (w1, w2) = (2.0 * PI / 304.8, 2.0 * PI / 1.524);
    let wc = 0.8245_f64;
    let anti = |w: f64| -1.0 / w - (w / wc).atan() / wc;
    let by_hand = (0.25 * 0.0339e-4 * (anti(w2) - anti(w1))).sqrt();
    let s = IrregularityConfig::default()
        .target_variance_m2()
        .unwrap()
        .sqrt();
    assert_rel(s, by_hand, 1e-9, "class 6 σ over 1.524–304.8 m");
    assert!((s - 6.29e-3).abs() < 0.01e-3, "class 6 σ = {s}");
}

#[test]
fn seeds_are_reproducible_and_distinct() {
    let cfg = IrregularityConfig {
        seed: 42,
        n_frequencies: 300,
        ..IrregularityConfig::default()
    };
    let a = generate_profile(&cfg, -10.0, 90.0).unwrap();
    let b = generate_profile(&cfg, -10.0, 90.0).unwrap();
    assert_eq!(a.z_m(), b.z_m(), "same seed, same bits");
    let c = generate_profile(&IrregularityConfig { seed: 43, ..cfg }, -10.0, 90.0).unwrap();
    let diff = a.z_m().iter().zip(c.z_m()).filter(|(x, y)| x != y).count();
    assert!(diff > a.z_m().len() / 2);
    // Grid covers the requested range.
    assert_eq!(a.x_start_m(), -10.0);
    assert!(a.x_end_m() >= 90.0 - 1e-9 && a.x_end_m() < 90.0 + cfg.dx_m);
}

#[test]
fn golden_values_are_platform_independent() {
    // Produced with libm + ChaCha8 + IEEE mul/add only; any change in these bits means the
    // synthesis is no longer portable (or was changed on purpose: update and say why).
    // The band the bits were taken with (the default until 2026-12), pinned so that a change
    // of default band does not read as a portability failure.
    let cfg = IrregularityConfig {
        seed: 7,
        n_frequencies: 64,
        min_wavelength_m: 1.0,
        max_wavelength_m: 80.0,
        ..IrregularityConfig::default()
    };
    let p = generate_profile(&cfg, 0.0, 10.0).unwrap();
    let bits: Vec<u64> = [0usize, 1, 100, 200]
        .iter()
        .map(|&i| p.z_m()[i].to_bits())
        .collect();
    assert_eq!(
        bits,
        GOLDEN,
        "{:?}",
        bits.iter().map(|b| format!("{b:#x}")).collect::<Vec<_>>()
    );
}

const GOLDEN: [u64; 4] = [
    0x3f57_904a_b006_4bbc,
    0x3f58_c899_f6ed_58d8,
    0x3f66_f4fc_7c83_3535,
    0x3f72_0b7a_13c9_7056,
];

#[test]
fn config_validation_names_the_field() {
    let base = IrregularityConfig::default();
    let cases = [
        (
            IrregularityConfig {
                fra_class: 9,
                ..base
            },
            "fra_class",
        ),
        (
            IrregularityConfig {
                min_wavelength_m: 0.0,
                ..base
            },
            "min_wavelength_m",
        ),
        (
            IrregularityConfig {
                max_wavelength_m: 0.5,
                ..base
            },
            "max_wavelength_m",
        ),
        (
            IrregularityConfig {
                n_frequencies: 0,
                ..base
            },
            "n_frequencies",
        ),
        (IrregularityConfig { dx_m: 0.5, ..base }, "dx_m"),
    ];
    for (cfg, field) in cases {
        match cfg.validate() {
            Err(SignalError::InvalidParameter { name, expected, .. }) => {
                assert_eq!(name, field);
                assert!(!expected.is_empty());
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    assert!(matches!(
        generate_profile(&base, 5.0, 5.0),
        Err(SignalError::InvalidParameter { ref name, .. }) if name == "x_end_m"
    ));
}
