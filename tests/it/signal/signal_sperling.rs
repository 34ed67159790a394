//! Sperling ride index.
//!
//! Source of reference values: seed paper Eq. 11 (B filter), Eq. 12 and Table 2; reference
//! sheet §7 (single-frequency form `Wz = 0.896·(A³F/f)^0.1`, F(f) table, the PSD form
//! `Wz = [2∫B²G df]^0.15`, and the claim that the two forms agree within 1 % at 1–10 Hz).
//! B(f) spot values were computed independently from Eq. 11 (Python, double precision).
//! TEST GOAL: the implemented filter route reproduces the single-frequency form for pure
//! sinusoids, equals the PSD form exactly, and classifies Table 2 boundaries correctly.
//! Tolerances: 1 % for the form comparison (the reference sheet's claim); 2.5 % at 6 and
//! 10 Hz where we found the claim does not hold (F(f) has its kink at 5.9 Hz; the
//! deviation is 2.1 % at 6 Hz and 1.01 % at 10 Hz; in B itself the gap to the F form is
//! 8 % at 5.9 Hz, not "about 3 %"); 1e-12 for B spot values (rounding);
//! 1e-10 for the PSD-form identity (Parseval, rounding only); 1e-12 between the production
//! route (a_w from the weighted spectrum, records two to an FFT) and the RMS of the inverse
//! FFT (rounding only, about 1e-15 observed).

use super::common;

use common::{assert_rel, noise, sine};
use spancheck::signal::spectrum::{psd, Window};
use spancheck::signal::sperling::{
    frequency_correction, sperling_wz, sperling_wz_all, weighted_acceleration, weighting,
    wz_single_frequency, ComfortScale, Direction, SPERLING_CONSTANT,
};
use spancheck::signal::stats::rms;
use spancheck::signal::SignalError;

const DT: f64 = 0.001;
const N: usize = 20_000; // 20 s: every test frequency is on a bin (df = 0.05 Hz)

fn filter_form(peak_m_per_s2: f64, f_hz: f64, direction: Direction) -> f64 {
    sperling_wz(&sine(peak_m_per_s2, f_hz, 0.1, DT, N), DT, direction)
        .unwrap()
        .wz
}

#[test]
fn sinusoid_matches_single_frequency_form_within_1_percent() {
    for &f in &[1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 8.0, 9.0] {
        for &peak in &[0.05, 0.3, 1.0] {
            let filtered = filter_form(peak, f, Direction::Vertical);
            let single = wz_single_frequency(100.0 * peak, f, Direction::Vertical).unwrap();
            assert_rel(
                filtered,
                single,
                0.01,
                &format!("Wz at {f} Hz, {peak} m/s² peak"),
            );
        }
    }
}

#[test]
fn known_deviation_near_the_f_kink_and_at_10_hz() {
    for &(f, dev) in &[(6.0, 0.021), (10.0, 0.0101)] {
        let filtered = filter_form(0.3, f, Direction::Vertical);
        let single = wz_single_frequency(30.0, f, Direction::Vertical).unwrap();
        let rel = (filtered - single).abs() / single;
        assert!(rel < 0.025, "{f} Hz: deviation {rel}");
        assert!(
            (rel - dev).abs() < 0.002,
            "{f} Hz: deviation {rel}, documented {dev}"
        );
    }
}

#[test]
fn b_filter_spot_values() {
    for &(f, b) in &[
        (0.5, 0.336_594_166_792_396_95),
        (1.0, 0.489_125_106_280_693_9),
        (2.0, 0.610_080_493_892_116),
        (4.0, 0.772_803_151_244_974_1),
        (5.0, 0.812_836_093_817_538_6),
        (8.0, 0.639_335_476_393_960_9),
        (10.0, 0.492_971_587_170_146_5),
        (20.0, 0.213_958_941_350_598_3),
        (30.0, 0.137_452_152_260_681_47),
    ] {
        assert_rel(
            weighting(f, Direction::Vertical),
            b,
            1e-12,
            &format!("B_z({f})"),
        );
        assert_rel(
            weighting(f, Direction::Lateral),
            1.25 * b,
            1e-12,
            &format!("B_y({f})"),
        );
    }
    assert_eq!(weighting(0.0, Direction::Vertical), 0.0);
    // Reference sheet §7: B_z ≈ (0.896¹⁰·F/f)^(1/3) within about 3 % for 1–8 Hz. That holds
    // at the points below; near the kink of F at 5.9 Hz the gap grows to 8 % (5.9 Hz: −8.0 %,
    // 6 Hz: −7.0 %), checked separately.
    for &f in &[1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 8.0] {
        let from_f = (0.896f64.powi(10) * frequency_correction(f, Direction::Vertical).unwrap()
            / f)
            .powf(1.0 / 3.0);
        assert_rel(
            weighting(f, Direction::Vertical),
            from_f,
            0.03,
            &format!("B vs F at {f}"),
        );
    }
    let f = 5.9;
    let from_f = (0.896f64.powi(10) * frequency_correction(f, Direction::Vertical).unwrap() / f)
        .powf(1.0 / 3.0);
    assert_rel(
        weighting(f, Direction::Vertical) / from_f,
        1.0 - 0.0799,
        1e-3,
        "gap at 5.9 Hz",
    );
}

#[test]
fn equals_psd_form_exactly() {
    // Wz = [2·∫_{0.5}^{30} B²·G df]^0.15 with G in (cm/s²)²/Hz (reference sheet §7).
    // 4.42 vs (100√2)^0.3 = 4.4170 differ by 0.07 %, so compare a_w, then the constant.
    let a: Vec<f64> = noise(11, 30_000).iter().map(|v| 0.4 * v).collect();
    let s = sperling_wz(&a, DT, Direction::Vertical).unwrap();
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    let centred: Vec<f64> = a.iter().map(|v| v - mean).collect();
    let p = psd(&centred, DT, Window::Rectangular).unwrap();
    let weighted_ms: f64 = p
        .frequency_hz
        .iter()
        .zip(&p.density)
        .filter(|(f, _)| (0.5..=30.0).contains(*f))
        .map(|(f, g)| weighting(*f, Direction::Vertical).powi(2) * g)
        .sum::<f64>()
        * p.df_hz;
    assert_rel(s.weighted_rms_m_per_s2, weighted_ms.sqrt(), 1e-10, "a_w");
    let psd_form = (2.0 * weighted_ms * 1e4).powf(0.15);
    assert_rel(s.wz, psd_form, 1e-3, "Wz, 4.42 vs exact constant");
}

#[test]
fn mean_is_removed_and_zero_signal_gives_zero() {
    let a = sine(0.3, 4.0, 0.0, DT, N);
    let shifted: Vec<f64> = a.iter().map(|v| v + 9.81).collect();
    let w0 = sperling_wz(&a, DT, Direction::Vertical).unwrap().wz;
    let w1 = sperling_wz(&shifted, DT, Direction::Vertical).unwrap().wz;
    assert_rel(w1, w0, 1e-9, "gravity offset ignored");
    let z = sperling_wz(&[0.0; 5000], DT, Direction::Vertical).unwrap();
    assert_eq!(z.wz, 0.0);
    assert_eq!(z.comfort(), ComfortScale::BelowJustNoticeable);
    // constant input: also zero after mean removal
    assert_eq!(
        sperling_wz(&[3.0; 5000], DT, Direction::Lateral)
            .unwrap()
            .wz,
        0.0
    );
}

#[test]
fn comfort_scale_boundaries() {
    use ComfortScale::*;
    let cases = [
        (0.0, BelowJustNoticeable),
        (0.999, BelowJustNoticeable),
        (1.0, JustNoticeable),
        (1.999, JustNoticeable),
        (2.0, ClearlyNoticeable),
        (2.499, ClearlyNoticeable),
        (2.5, MorePronouncedNotUnpleasant),
        (3.0, StrongIrregularTolerable),
        (3.25, VeryIrregular),
        (3.5, ExtremelyIrregular),
        (3.999, ExtremelyIrregular),
        (4.0, ExtremelyUnpleasant),
        (7.0, ExtremelyUnpleasant),
    ];
    for (wz, class) in cases {
        assert_eq!(ComfortScale::from_wz(wz), class, "Wz = {wz}");
    }
    assert_eq!(ClearlyNoticeable.perception(), "clearly noticeable");
    assert_eq!(
        ExtremelyUnpleasant.perception(),
        "extremely unpleasant, prolonged exposure harmful"
    );
    // Reference sheet §7: equivalent a_w for the scale values (4.42·a^0.3 inverted).
    for (wz, a_w) in [
        (1.0, 0.007),
        (2.0, 0.071),
        (2.5, 0.150),
        (3.0, 0.275),
        (4.0, 0.717),
    ] {
        let back = (wz / 4.42f64).powf(1.0 / 0.3);
        assert_rel(back, a_w, 0.04, &format!("a_w for Wz = {wz}"));
    }
}

#[test]
fn errors() {
    assert_eq!(
        sperling_wz(&[], DT, Direction::Vertical),
        Err(SignalError::Empty)
    );
    assert!(matches!(
        sperling_wz(&[0.0; 100], 0.05, Direction::Vertical),
        Err(SignalError::SampleRateTooLow { .. })
    ));
    assert!(matches!(
        wz_single_frequency(10.0, 0.2, Direction::Vertical),
        Err(SignalError::InvalidParameter { .. })
    ));
    assert_eq!(
        sperling_wz(&[0.0, f64::INFINITY], DT, Direction::Vertical),
        Err(SignalError::NonFinite { index: 1 })
    );
}

/// Car-body-like records: noise plus in-band and out-of-band tones and an offset, a
/// different amplitude per record so that a swapped order shows.
fn records(n: usize, count: usize) -> Vec<Vec<f64>> {
    (0..count)
        .map(|i| {
            let scale = 1.0 + i as f64;
            let tone = sine(0.2 * scale, 1.3 + i as f64, 0.4, DT, n);
            let fast = sine(0.5, 41.0, 0.0, DT, n);
            noise(7 + i as u64, n)
                .iter()
                .zip(tone.iter().zip(&fast))
                .map(|(e, (t, f))| 0.05 * scale * e + t + f + 0.3)
                .collect()
        })
        .collect()
}

#[test]
fn spectrum_route_equals_rms_of_the_inverse_fft() {
    // Even and odd lengths (the Nyquist bin exists only for even N).
    for n in [4_000, 4_001, 7_919] {
        for (i, x) in records(n, 3).iter().enumerate() {
            for direction in [Direction::Vertical, Direction::Lateral] {
                let aw = rms(&weighted_acceleration(x, DT, direction).unwrap()).unwrap();
                let got = sperling_wz(x, DT, direction).unwrap();
                assert_rel(
                    got.weighted_rms_m_per_s2,
                    aw,
                    1e-12,
                    &format!("a_w, N {n}, {i}"),
                );
                assert_rel(
                    got.wz,
                    SPERLING_CONSTANT * aw.powf(0.3),
                    1e-12,
                    &format!("Wz, N {n}, {i}"),
                );
            }
        }
    }
}

#[test]
fn records_two_to_an_fft_give_each_record_its_own_index_in_order() {
    for (n, count) in [(5_000, 5), (3_001, 4), (2_000, 1)] {
        let xs = records(n, count);
        let refs: Vec<&[f64]> = xs.iter().map(Vec::as_slice).collect();
        let all = sperling_wz_all(&refs, DT, Direction::Vertical).unwrap();
        assert_eq!(all.len(), count);
        for (i, (x, got)) in xs.iter().zip(&all).enumerate() {
            let alone = sperling_wz(x, DT, Direction::Vertical).unwrap();
            assert_rel(
                got.wz,
                alone.wz,
                1e-12,
                &format!("record {i} of {count}, N {n}"),
            );
        }
        // The records differ, so the check above would see a swap.
        if count > 1 {
            assert!(rel_gap(all[0].wz, all[1].wz) > 1e-3);
        }
    }
    let (a, b) = (vec![0.1; 100], vec![0.1; 99]);
    assert!(matches!(
        sperling_wz_all(&[&a, &b], DT, Direction::Vertical),
        Err(SignalError::LengthMismatch {
            left: 100,
            right: 99,
            ..
        })
    ));
    assert!(matches!(
        sperling_wz_all(&[], DT, Direction::Vertical),
        Err(SignalError::Empty)
    ));
}

fn rel_gap(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}
