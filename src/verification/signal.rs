//! Cases on the signal metrics: Sperling of a sinusoid, the ISO 2631-1 Wk weighting.

use std::f64::consts::PI;

use super::{Case, Row, Subject, Tolerance};
use crate::signal::iso2631::{weighted_acceleration, FilterMethod, Weighting};
use crate::signal::sperling::{sperling_wz, wz_single_frequency, Direction};
use crate::signal::stats::rms;

/// Sample interval of the synthetic signals, s.
const DT_S: f64 = 1e-3;
/// Samples: 20 s, so every test frequency falls on an FFT bin (df = 0.05 Hz).
const N: usize = 20_000;

fn sine(amplitude: f64, f_hz: f64, phase: f64) -> Vec<f64> {
    (0..N)
        .map(|j| amplitude * (2.0 * PI * f_hz * j as f64 * DT_S + phase).sin())
        .collect()
}

/// ISO 2631-1:1997 Table 3, Wk (as reproduced in the reference sheet §4): (band number n,
/// |Wk| at the exact band centre 10^(n/10) Hz), printed to 3–4 digits.
pub const WK_TABLE_3: [(i32, f64); 9] = [
    (0, 0.4825),
    (3, 0.531),
    (6, 0.965),
    (8, 1.054),
    (9, 1.037),
    (10, 0.988),
    (12, 0.774),
    (19, 0.134),
    (20, 0.0887),
];

pub(super) const SPERLING: Case = Case {
    id: "SPERLING",
    title: "Sperling Wz of a pure sinusoid",
    subject: Subject::Engine,
    about: "The production route of seed Eq. 11–12 (`signal::sperling::sperling_wz`, the \
            one-record case of the `sperling_wz_all` the run metrics use: mean removed, FFT, \
            B(f) between 0.5 and 30 Hz, RMS by Parseval, Wz = 4.42·a_w^0.3) on a 20 s \
            sinusoid of 0.3 m/s² peak, against Sperling's single-frequency form \
            Wz = 0.896·(A³·F(f)/f)^0.1 with A in cm/s² (reference sheet §7). Tolerance 1 %, the \
            agreement the reference sheet claims for 1–10 Hz; it does not hold near the kink \
            of F(f) at 5.9 Hz (2.1 % at 6 Hz), which is documented and tested in \
            `tests/it/signal/signal_sperling.rs` (also 3 amplitudes, 8 frequencies).",
    compute: |_| {
        let peak = 0.3;
        let mut rows = Vec::new();
        for f in [1.0, 2.0, 4.0, 8.0] {
            let filtered = sperling_wz(&sine(peak, f, 0.1), DT_S, Direction::Vertical)?.wz;
            let single = wz_single_frequency(100.0 * peak, f, Direction::Vertical)?;
            rows.push(Row::new(
                format!("SPERLING/{f:.0}Hz"),
                format!("Wz, {peak} m/s² peak at {f:.0} Hz"),
                "0.896·(A³F/f)^0.1 (Sperling 1941)",
                (single, filtered),
                "-",
                Tolerance::rel(1e-2),
            ));
        }
        Ok(rows)
    },
};

pub(super) const WK: Case = Case {
    id: "WK",
    title: "ISO 2631-1 Wk weighting (Table 3) and a weighted sinusoid",
    subject: Subject::Engine,
    about: "The analog Wk weighting of ISO 2631-1:1997 Annex A (`signal::iso2631`) at the exact \
            band centres 10^(n/10) Hz against Table 3 (printed to 3–4 digits; at the nominal 16 \
            and 80 Hz the analog curve is 0.7 % and 1.2 % off the table, so the exact centres \
            are used). Tolerance 0.5 %. Plus the frequency-domain filter the metrics use, on \
            an 8 Hz sinusoid: RMS after the 5 s start-up = |Wk(8 Hz)|·A/√2, tolerance 0.2 %. \
            Test: `tests/it/signal/signal_iso2631.rs`.",
    compute: |_| {
        let mut rows = Vec::new();
        for (n, w) in WK_TABLE_3 {
            let f = 10f64.powf(f64::from(n) / 10.0);
            rows.push(Row::new(
                format!("WK/band{n}"),
                format!("|Wk| at band {n} ({f:.3} Hz)"),
                "ISO 2631-1:1997 Table 3",
                (w, Weighting::Wk.magnitude(f)),
                "-",
                Tolerance::rel(5e-3),
            ));
        }
        let (a, f) = (0.7, 8.0);
        let y = weighted_acceleration(
            &sine(a, f, 0.2),
            DT_S,
            Weighting::Wk,
            FilterMethod::FrequencyDomain,
        )?;
        rows.push(Row::new(
            "WK/sine-8Hz".into(),
            format!("Wk-weighted RMS of a {a} m/s² sinusoid at {f:.0} Hz"),
            "|Wk(f)|·A/√2 (closed form)",
            (
                Weighting::Wk.magnitude(f) * a / 2f64.sqrt(),
                rms(&y[5000..])?,
            ),
            "m/s²",
            Tolerance::rel(2e-3),
        ));
        Ok(rows)
    },
};
