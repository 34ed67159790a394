//! Spectrum and PSD conventions.
//!
//! Source of reference values: identities — Parseval's theorem for the DFT
//! (Oppenheim & Schafer §8.7) and the exact DFT of an on-bin sinusoid.
//! TEST GOAL: the one-sided PSD integrates to the mean square (rectangular window) and
//! the amplitude spectrum returns a sinusoid's amplitude at its bin, for both windows.
//! Tolerance: 1e-10 relative for Parseval (pure rounding, N ≤ 10⁴); 1e-9 for on-bin
//! amplitudes (rounding); Welch of white noise within 5 % (statistical, 60+ segments).

use super::common;

use common::{assert_rel, noise, sine};
use spancheck::signal::spectrum::{amplitude_spectrum, psd, psd_zero_padded, welch_psd, Window};
use spancheck::signal::SignalError;

#[test]
fn parseval_rectangular_window() {
    for (n, seed) in [(1000usize, 1u64), (1001, 2), (4096, 3), (9973, 4)] {
        let x: Vec<f64> = noise(seed, n).iter().map(|v| 3.0 * v + 0.7).collect();
        let ms = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let p = psd(&x, 0.001, Window::Rectangular).unwrap();
        assert_rel(p.total_power(), ms, 1e-10, &format!("Parseval, N = {n}"));
        // Zero padding interpolates but must not change the total.
        let pp = psd_zero_padded(&x, 0.001, Window::Rectangular, 3 * n + 7).unwrap();
        assert_rel(
            pp.total_power(),
            ms,
            1e-10,
            &format!("Parseval padded, N = {n}"),
        );
    }
}

#[test]
fn frequency_axis_in_hz() {
    let p = psd(&vec![0.0; 1000], 0.002, Window::Rectangular).unwrap();
    assert_eq!(p.frequency_hz.len(), 501);
    assert_rel(p.df_hz, 0.5, 1e-15, "df");
    assert_rel(p.frequency_hz[500], 250.0, 1e-15, "Nyquist");
}

#[test]
fn sinusoid_amplitude_at_its_bin() {
    let dt = 0.001;
    let n = 4000; // df = 0.25 Hz
    for &(a, f) in &[(1.0, 5.0), (0.37, 12.25), (2.5, 100.0)] {
        let x = sine(a, f, 0.3, dt, n);
        for window in [Window::Rectangular, Window::Hann] {
            let s = amplitude_spectrum(&x, dt, window).unwrap();
            let k = (f / 0.25) as usize;
            assert_rel(s.frequency_hz[k], f, 1e-12, "bin frequency");
            assert_rel(
                s.amplitude[k],
                a,
                1e-9,
                &format!("amplitude {f} Hz {window:?}"),
            );
        }
        // PSD of a sinusoid: all power a²/2 in its bin (rectangular).
        let p = psd(&x, dt, Window::Rectangular).unwrap();
        let k = (f / 0.25) as usize;
        assert_rel(
            p.density[k] * p.df_hz,
            a * a / 2.0,
            1e-9,
            "PSD power in bin",
        );
    }
}

#[test]
fn dc_and_nyquist_are_not_doubled() {
    let n = 64;
    let x: Vec<f64> = (0..n)
        .map(|j| 2.0 + if j % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let s = amplitude_spectrum(&x, 1.0, Window::Rectangular).unwrap();
    assert_rel(s.amplitude[0], 2.0, 1e-12, "DC");
    assert_rel(s.amplitude[n / 2], 1.0, 1e-12, "Nyquist");
}

#[test]
fn welch_of_white_noise_is_flat() {
    // Uniform noise on [−1, 1): variance 1/3, one-sided density (1/3)/(fs/2).
    let fs = 100.0;
    let x = noise(7, 65536);
    let p = welch_psd(&x, 1.0 / fs, 2048, Window::Hann).unwrap();
    let expected = (1.0 / 3.0) / (fs / 2.0);
    let mean_density: f64 = p.density[10..1000].iter().sum::<f64>() / 990.0;
    assert_rel(mean_density, expected, 0.05, "white-noise level");
}

#[test]
fn errors_instead_of_panics() {
    assert_eq!(psd(&[], 0.01, Window::Hann), Err(SignalError::Empty));
    assert_eq!(
        psd(&[1.0, f64::NAN], 0.01, Window::Hann),
        Err(SignalError::NonFinite { index: 1 })
    );
    assert_eq!(
        amplitude_spectrum(&[1.0], 0.0, Window::Hann),
        Err(SignalError::InvalidSampleInterval { dt_s: 0.0 })
    );
    assert!(matches!(
        welch_psd(&[1.0; 10], 0.01, 32, Window::Hann),
        Err(SignalError::TooShort {
            needed: 32,
            got: 10
        })
    ));
    // A constant signal is fine: all power at DC.
    let p = psd(&[2.0; 100], 0.01, Window::Rectangular).unwrap();
    assert_rel(p.density[0] * p.df_hz, 4.0, 1e-12, "DC power");
}
