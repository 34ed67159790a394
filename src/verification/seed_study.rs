//! `docs/seed-study.md`: the seed paper's parametric study (3 spans × R1–R6 × 2–110 m/s,
//! FRA class 6) as `assess` computes it, compared point by point with the paper
//! (`spancheck selftest --seed-study RESULTS.json --report docs/seed-study.md`).
//!
//! # What is compared
//!
//! The generator reads a `results.json` of `assess` (an [`AssessResults`]) and the inventory
//! it was run on, and runs nothing. The paper's numbers are typed in below
//! ([`PAPER_SPANS`]), each with its table; every other number is computed here from the
//! results, the inventory (section properties, coach geometry) and the rule tables (code
//! impact factors), so the document is a pure function of those inputs: no dates, no timings,
//! fixed number formatting, byte-reproducible.
//!
//! * Natural frequency (Table 5): our bare-span f1 against the paper's, and the change of
//!   mass per length or of EI that closes the gap (f ∝ √(EI/m)).
//! * Resonance speeds and S1 (Table 5, Eq. 13–14): v_n = f1·Lc/n, the paper's n = 4.
//! * Harmonics: for n = 1…10, the axle-geometry factor of the coach
//!   ([`axle_cancellation_factor`]) against the impact factor the sweep finds within ±3.5 %
//!   of v_n, and whether `assess` observed a peak there.
//! * Impact factor (Table 6, Eq. 15–19): our maximum per span and per track class against the
//!   codes (evaluated from `codes/`) and the paper's column values.
//! * Trends of Fig. 8 (displacement, acceleration), Fig. 11 (VAL against 80 dB, Table 7),
//!   Fig. 12 (Sperling Wz against 2.5, Table 2), and the influence of R1–R6.
//!
//! The figures are SVG ([`crate::report::plot::Chart`]), one per span and quantity, with one
//! curve per track class.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::assess::{AssessResults, BridgeResult};
use crate::codes::Codes;
use crate::error::{Error, Result};
use crate::model::Inventory;
use crate::report::plot::{Chart, Curve, Marker, MarkerKind, Style};
use crate::report::sig;
use crate::signal::resonance::{axle_cancellation_factor, find_peaks};

/// The first step of the documented command: the full seed study.
pub const ASSESS_COMMAND: &str =
    "cargo run --release -- assess bridges/indian-railways.toml --out out/seed --format json";
/// The second step: this generator.
pub const REPORT_COMMAND: &str = "cargo run --release -- selftest --seed-study \
                                  out/seed/results.json --report docs/seed-study.md";

/// The seed paper's values for one span (typed in; table cited per field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperSpan {
    /// Span, m (Table 3).
    pub span_m: f64,
    /// Young's modulus of the equivalent section, Pa (Table 3, item A1).
    pub youngs_modulus_pa: f64,
    /// Second moment of area, m⁴ (Table 3).
    pub second_moment_m4: f64,
    /// Mass per length, kg/m (Table 3).
    pub mass_per_length_kg_per_m: f64,
    /// Fundamental frequency, Hz (Table 5).
    pub f1_hz: f64,
    /// Resonance speed, m/s (Table 5).
    pub resonance_speed_m_per_s: f64,
    /// Dominant frequency n·v/Lc at n = 4, Hz (Table 5).
    pub dominant_n4_hz: f64,
    /// S1 = v/(2·f1·L) at resonance (Table 5, Eq. 13).
    pub s1: f64,
    /// Impact factors of Table 6: RDSO, AASHTO, Iranian code, AREMA.
    pub impact: [f64; 4],
}

/// Seed paper Tables 3, 5 and 6.
pub const PAPER_SPANS: [PaperSpan; 3] = [
    PaperSpan {
        span_m: 19.40,
        youngs_modulus_pa: 31.6e9,
        second_moment_m4: 1.198,
        mass_per_length_kg_per_m: 6498.0,
        f1_hz: 9.38,
        resonance_speed_m_per_s: 56.0,
        dominant_n4_hz: 9.33,
        s1: 0.154,
        impact: [0.46, 0.26, 0.30, 0.32],
    },
    PaperSpan {
        span_m: 25.28,
        youngs_modulus_pa: 31.6e9,
        second_moment_m4: 2.436,
        mass_per_length_kg_per_m: 7492.0,
        f1_hz: 7.335,
        resonance_speed_m_per_s: 44.0,
        dominant_n4_hz: 7.33,
        s1: 0.119,
        impact: [0.41, 0.24, 0.15, 0.27],
    },
    PaperSpan {
        span_m: 31.90,
        youngs_modulus_pa: 31.6e9,
        second_moment_m4: 4.932,
        mass_per_length_kg_per_m: 8843.0,
        f1_hz: 6.034,
        resonance_speed_m_per_s: 36.0,
        dominant_n4_hz: 6.0,
        s1: 0.094,
        impact: [0.36, 0.22, 0.10, 0.24],
    },
];

/// The harmonic the paper finds at resonance (Table 5, "n = 4").
pub const PAPER_HARMONIC: u32 = 4;
/// GB 10070-88 limit the paper compares VAL with: railway trunk surroundings, 80 dB (Table 7).
pub const VAL_LIMIT_DB: f64 = 80.0;
/// Sperling Wz threshold of the paper (Table 2, "more pronounced but not unpleasant").
pub const WZ_LIMIT: f64 = 2.5;
/// Highest harmonic tabulated.
const N_MAX: u32 = 10;
/// Half-width of the window around v_n searched for the response at harmonic n (the ±3 %
/// refinement of `assess` plus rounding).
const WINDOW: f64 = 0.035;
/// A harmonic whose axle-geometry factor is below this is called suppressed.
const SUPPRESSED: f64 = 0.15;
/// 160 km/h in m/s: the RDSO impact formula's validity limit (seed Eq. 16) and the inventory's
/// proposed speed.
const RDSO_SPEED_M_PER_S: f64 = 160.0 / 3.6;
/// The coach of the seed paper (Table 1): carbody mass, kg; coach length Lc, m (§5, the
/// length of the dominant frequencies); bogie-centre distances L1 = L2, m; axle base, m.
pub const PAPER_COACH: (f64, f64, f64, f64) = (46_720.0, 24.0, 7.45, 2.56);

/// The seed paper's span of the same span and section: span, E, I and mass per length equal
/// to a row of Table 3 within 0.1 % (the numbers as printed; a real span that merely has the
/// same length is not one of the paper's).
#[must_use]
pub fn paper_span_of(b: &crate::model::Bridge) -> Option<&'static PaperSpan> {
    let near = |a: f64, p: f64| (a - p).abs() <= 1e-3 * p.abs();
    PAPER_SPANS.iter().find(|p| {
        near(b.span_m, p.span_m)
            && near(b.youngs_modulus_pa, p.youngs_modulus_pa)
            && near(b.second_moment_m4, p.second_moment_m4)
            && near(b.mass_per_length_kg_per_m, p.mass_per_length_kg_per_m)
    })
}

/// True when a coach is the seed paper's LHB coach: carbody mass, length, bogie distances
/// and axle base of Table 1 within 0.1 %.
#[must_use]
pub fn is_paper_coach(c: &crate::model::CoachParams) -> bool {
    let near = |a: f64, p: f64| (a - p).abs() <= 1e-3 * p.abs();
    let (m, l, lb, ab) = PAPER_COACH;
    near(c.carbody_mass_kg, m)
        && near(c.length_m, l)
        && near(c.rear_bogie_distance_m, lb)
        && near(c.front_bogie_distance_m, lb)
        && near(c.axle_base_m, ab)
}

/// Table 6 columns: label, rule id in `codes/`, equation of the paper.
pub const IMPACT_CODES: [(&str, &str, &str); 4] = [
    ("RDSO", "RDSO-CDA", "Eq. 16"),
    ("AASHTO", "AASHTO-IMPACT", "Eq. 17"),
    ("Iranian", "IRAN-IMPACT-GOOD", "Eq. 18"),
    ("AREMA", "AREMA-IMPACT-V", "Eq. 19"),
];

/// The generated document and its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedStudy {
    /// The Markdown.
    pub markdown: String,
    /// Figures: (file name inside the figure directory, SVG document), in document order.
    pub figures: Vec<(String, String)>,
}

/// One point of a response-versus-speed curve (maximum over seeds at that speed).
#[derive(Debug, Clone, Copy, Default)]
struct Point {
    speed: f64,
    disp_mm: f64,
    impact: f64,
    acc: f64,
    acc_filt: f64,
    vlz: f64,
    wk: f64,
    wz: f64,
    contact_lost: bool,
}

fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() {
        a
    } else {
        a.max(b)
    }
}

/// The curves of one bridge: per track class (results order), points in ascending speed.
fn series(b: &BridgeResult) -> Vec<(String, Vec<Point>)> {
    let mut out: Vec<(String, Vec<Point>)> = Vec::new();
    for r in &b.runs {
        if r.status == "diverged" || r.status == "failed" {
            continue;
        }
        // A run that lost wheel contact supplies no number (the bilateral contact makes the
        // rest of it unphysical): only its speed is marked.
        let lost = r.status == "contact_lost";
        let m = if lost { None } else { r.metrics.as_ref() };
        let p = Point {
            speed: r.speed_m_per_s,
            disp_mm: r
                .max_midspan_displacement_m
                .filter(|_| !lost)
                .map_or(f64::NAN, |x| x * 1e3),
            impact: r.impact_factor.filter(|_| !lost).unwrap_or(f64::NAN),
            acc: r
                .max_deck_acceleration_m_per_s2
                .filter(|_| !lost)
                .unwrap_or(f64::NAN),
            acc_filt: m.map_or(f64::NAN, |m| m.deck_acceleration_filtered_m_per_s2),
            vlz: m.map_or(f64::NAN, |m| m.gb10070_vlz_db),
            wk: m.map_or(f64::NAN, |m| m.deck_iso2631_wk_level_db),
            wz: m.and_then(|m| m.sperling_wz).unwrap_or(f64::NAN),
            contact_lost: lost,
        };
        let idx = match out.iter().position(|(t, _)| *t == r.track) {
            Some(i) => i,
            None => {
                out.push((r.track.clone(), Vec::new()));
                out.len() - 1
            }
        };
        let pts = &mut out[idx].1;
        match pts.iter_mut().find(|q| (q.speed - p.speed).abs() < 1e-9) {
            Some(q) => {
                q.disp_mm = nan_max(q.disp_mm, p.disp_mm);
                q.impact = nan_max(q.impact, p.impact);
                q.acc = nan_max(q.acc, p.acc);
                q.acc_filt = nan_max(q.acc_filt, p.acc_filt);
                q.vlz = nan_max(q.vlz, p.vlz);
                q.wk = nan_max(q.wk, p.wk);
                q.wz = nan_max(q.wz, p.wz);
                q.contact_lost |= p.contact_lost;
            }
            None => pts.push(p),
        }
    }
    for (_, pts) in &mut out {
        pts.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    }
    out
}

/// The envelope over track classes at every speed swept for all of them.
fn envelope(s: &[(String, Vec<Point>)]) -> Vec<Point> {
    let Some((_, first)) = s.first() else {
        return Vec::new();
    };
    first
        .iter()
        .filter_map(|p0| {
            let mut e = *p0;
            for (_, pts) in &s[1..] {
                let q = pts.iter().find(|q| (q.speed - p0.speed).abs() < 1e-9)?;
                e.disp_mm = nan_max(e.disp_mm, q.disp_mm);
                e.impact = nan_max(e.impact, q.impact);
                e.acc = nan_max(e.acc, q.acc);
                e.acc_filt = nan_max(e.acc_filt, q.acc_filt);
                e.vlz = nan_max(e.vlz, q.vlz);
                e.wk = nan_max(e.wk, q.wk);
                e.wz = nan_max(e.wz, q.wz);
                e.contact_lost |= q.contact_lost;
            }
            Some(e)
        })
        .collect()
}

/// The largest value of `f` over points (value, point), NaN-free.
fn arg_max<'a>(
    pts: impl Iterator<Item = (&'a str, &'a Point)>,
    f: impl Fn(&Point) -> f64,
) -> Option<(f64, &'a str, &'a Point)> {
    pts.filter(|(_, p)| f(p).is_finite())
        .fold(None, |acc: Option<(f64, &str, &Point)>, (t, p)| match acc {
            Some((v, _, _)) if v >= f(p) => acc,
            _ => Some((f(p), t, p)),
        })
}

fn all_points(s: &[(String, Vec<Point>)]) -> impl Iterator<Item = (&str, &Point)> {
    s.iter()
        .flat_map(|(t, pts)| pts.iter().map(move |p| (t.as_str(), p)))
}

fn paper_row(span_m: f64) -> Option<&'static PaperSpan> {
    PAPER_SPANS
        .iter()
        .find(|p| (p.span_m - span_m).abs() < 0.01)
}

fn pct(x: f64) -> String {
    format!("{:+.1} %", 100.0 * x)
}

fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.filter(|v| v.is_finite()).map_or_else(|| "—".into(), f)
}

/// The nearest point to `v` of a curve.
fn nearest(pts: &[Point], v: f64) -> Option<&Point> {
    pts.iter()
        .min_by(|a, b| (a.speed - v).abs().total_cmp(&(b.speed - v).abs()))
}

/// What a trend looks like: first, peak, last of the envelope and its prominent peaks.
struct Trend {
    first: Point,
    last: Point,
    max: (f64, f64),
    peaks: Vec<(f64, f64)>,
    rising_share: f64,
}

fn trend(env: &[Point], f: impl Fn(&Point) -> f64) -> Option<Trend> {
    let pts: Vec<&Point> = env.iter().filter(|p| f(p).is_finite()).collect();
    let (first, last) = (**pts.first()?, **pts.last()?);
    let speeds: Vec<f64> = pts.iter().map(|p| p.speed).collect();
    let values: Vec<f64> = pts.iter().map(|p| f(p)).collect();
    let max = pts
        .iter()
        .map(|p| (p.speed, f(p)))
        .fold(
            (f64::NAN, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let prominence = 0.02 * (max.1 - lo).abs().max(max.1.abs() * 1e-9);
    let peaks = find_peaks(&speeds, &values, prominence)
        .map(|p| p.iter().map(|k| (k.speed_m_per_s, k.value)).collect())
        .unwrap_or_default();
    let rising = values.windows(2).filter(|w| w[1] > w[0]).count();
    let rising_share = rising as f64 / (values.len().saturating_sub(1)).max(1) as f64;
    Some(Trend {
        first,
        last,
        max,
        peaks,
        rising_share,
    })
}

fn peaks_text(peaks: &[(f64, f64)], fmt: impl Fn(f64) -> String, limit: usize) -> String {
    if peaks.is_empty() {
        return "none".into();
    }
    let mut v: Vec<(f64, f64)> = peaks.to_vec();
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    let shown: Vec<String> = v
        .iter()
        .take(limit)
        .map(|(s, x)| format!("{} at {s:.1} m/s", fmt(*x)))
        .collect();
    let more = if v.len() > limit {
        format!(" (+{} smaller)", v.len() - limit)
    } else {
        String::new()
    };
    format!("{}{more}", shown.join(", "))
}

/// A figure of one quantity versus speed for one bridge, one curve per track class.
fn figure(
    b: &BridgeResult,
    s: &[(String, Vec<Point>)],
    what: (&str, &str),
    f: impl Fn(&Point) -> f64,
    limits: &[(String, f64)],
    markers: &[Marker],
    y_from_zero: bool,
) -> Chart {
    let mut curves: Vec<Curve> = s
        .iter()
        .map(|(t, pts)| Curve {
            label: t.clone(),
            points: pts.iter().map(|p| (p.speed, f(p))).collect(),
            style: Style::Line,
        })
        .collect();
    let (lo, hi) = all_points(s).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), (_, p)| {
        (a.min(p.speed), c.max(p.speed))
    });
    for (label, y) in limits {
        curves.push(Curve {
            label: label.clone(),
            points: vec![(lo, *y), (hi, *y)],
            style: Style::Limit,
        });
    }
    Chart {
        title: format!("{} ({} m): {}", b.id, b.span_m, what.0),
        x_label: "speed v (m/s)".into(),
        y_label: what.1.into(),
        curves,
        markers: markers.to_vec(),
        y_from_zero,
        x_kmh: true,
        ..Chart::default()
    }
}

/// Generates the document from `results` (of `assess` on `inventory`). `figure_dir` is the
/// directory of the figures relative to the document (e.g. `seed-study`), used in the links.
///
/// # Errors
/// [`Error::Usage`] when the results name a bridge or train the inventory lacks, or hold no
/// bridge.
pub fn generate(
    results: &AssessResults,
    inventory: &Inventory,
    codes: &Codes,
    figure_dir: &str,
) -> Result<SeedStudy> {
    if results.bridges.is_empty() {
        return Err(Error::Usage("the results hold no bridge".into()));
    }
    let st = &results.settings;
    let train = inventory.train(&st.train).ok_or_else(|| {
        Error::Usage(format!(
            "the results' train {:?} is not in the inventory",
            st.train
        ))
    })?;
    let coach = &inventory.vehicles[train.coaches[0].vehicle].coach;
    let lc = train.characteristic_length_m(&inventory.vehicles);
    let d_bogie = coach.rear_bogie_distance_m + coach.front_bogie_distance_m;
    let d_axle = coach.axle_base_m;
    let factor = |n: u32| axle_cancellation_factor(n, lc, d_bogie, d_axle).unwrap_or(f64::NAN);
    let mut bridges = Vec::new();
    for b in &results.bridges {
        let ib = inventory.bridge(&b.id).ok_or_else(|| {
            Error::Usage(format!(
                "the results' bridge {:?} is not in the inventory",
                b.id
            ))
        })?;
        bridges.push((b, ib, series(b)));
    }
    let mut figures: Vec<(String, String)> = Vec::new();
    let mut s = String::new();
    let w = &mut s;

    // ---- Header -------------------------------------------------------------------------
    let _ = writeln!(w, "# The seed study, point by point against the paper\n");
    let _ = writeln!(
        w,
        "Generated from the results of the seed study by two commands; do not edit by hand:\n\n\
         ```sh\n{ASSESS_COMMAND}\n{REPORT_COMMAND}\n```\n\n\
         The first runs the study (its run time: `docs/performance.md`), the second writes this file and its figures (`docs/{figure_dir}/*.svg`) from \
         `out/seed/results.json`, the inventory and `codes/`, without running anything. \
         Every number below that is not marked as the paper's was computed by the second \
         command from those inputs; the paper's values are typed in from the table or figure \
         cited beside them (`src/verification/seed_study.rs`). \"Table n\", \"Eq. n\" and \
         \"Fig. n\" are the seed paper's; `docs/model.md` explains the readings behind the model.\n"
    );
    match &results.manifest {
        Some(m) => {
            let _ = writeln!(
                w,
                "**Results used.** spancheck {} at git revision `{}`, run as `{}`; inventory \
                 `{}` (SHA-256 `{}`); run date {} ({}).\n",
                m.spancheck_version,
                m.git_revision,
                m.command.join(" "),
                m.inventory.path,
                m.inventory.sha256,
                m.date,
                m.date_source
            );
        }
        None => {
            let _ = writeln!(w, "**Results used.** no manifest (library call).\n");
        }
    }
    let n_runs: usize = results.bridges.iter().map(|b| b.runs.len()).sum();
    let n_lost: usize = results
        .bridges
        .iter()
        .flat_map(|b| &b.runs)
        .filter(|r| r.status == "contact_lost")
        .count();
    let n_bad: usize = results
        .bridges
        .iter()
        .flat_map(|b| &b.runs)
        .filter(|r| r.status == "diverged" || r.status == "failed")
        .count();
    // Each run's step is the time-step rule's (docs/model.md §8): at most the inventory's dt.
    let (dt_lo, dt_hi) = results
        .bridges
        .iter()
        .flat_map(|b| &b.runs)
        .fold((f64::INFINITY, 0.0_f64), |(a, c), r| {
            (a.min(r.dt_s), c.max(r.dt_s))
        });
    let dt_text = if dt_hi <= 0.0 || (dt_lo == st.dt_s && dt_hi == st.dt_s) {
        format!("dt = {} ms", sig(st.dt_s * 1e3))
    } else if dt_lo == dt_hi {
        format!(
            "dt = {} ms in every run (the time-step rule of docs/model.md §8 on the \
             inventory's {} ms)",
            sig(dt_lo * 1e3),
            sig(st.dt_s * 1e3)
        )
    } else {
        format!(
            "dt {}–{} ms over the runs (the time-step rule of docs/model.md §8 on the \
             inventory's {} ms)",
            sig(dt_lo * 1e3),
            sig(dt_hi * 1e3),
            sig(st.dt_s * 1e3)
        )
    };
    let seeds_text = if st.seeds.len() > 1 {
        format!(
            " and, like every curve and table below, over the {} irregularity seeds (the paper \
             shows one sample; the verdicts of `assess` use the characteristic value over the \
             seeds, {}, see its report)",
            st.seeds.len(),
            st.seed_statistic.word()
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        w,
        "**Study.** {} spans × track classes {} × {}–{} m/s in steps of {} m/s{}; train {} \
         (Lc = {lc} m, bogie centres {d_bogie} m, axle base {d_axle} m), {} model, FRA class {} \
         irregularity, seed(s) {}; {dt_text}. {n_runs} runs, of which {n_lost} lost wheel–rail \
         contact (the bilateral contact makes the rest of such a run unphysical, docs/model.md \
         §5: it supplies no number below, and † marks a speed and track class at which at least \
         one run lost contact, its value then from the runs that kept it) and {n_bad} diverged \
         or failed (left out). Where a quantity is \
         given \"over the sweep\" it is the maximum over all speeds and track classes{seeds_text}.\n",
        results.bridges.len(),
        st.tracks.join(", "),
        st.speed_min_m_per_s,
        st.speed_max_m_per_s,
        st.speed_step_m_per_s,
        if st.resonance_refinement {
            ", refined to 1 % steps over ±3 % around every predicted resonance f1·Lc/n (n ≤ 10)"
        } else {
            ""
        },
        st.train,
        st.model,
        st.irregularity_class
            .map_or_else(|| "no".into(), |c| c.to_string()),
        st.seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    );

    // ---- Summary ------------------------------------------------------------------------
    let summary_at = w.len();

    // ---- 1. Frequencies -----------------------------------------------------------------
    let _ = writeln!(w, "## 1. Natural frequency (Table 5)\n");
    let _ = writeln!(
        w,
        "Our f1 is the bare-span FE frequency of Table 3's properties as printed (E·I and mass \
         per length of the inventory). Since f ∝ √(EI/m), the paper's f1 is reached with the \
         mass per length × (f_ours/f_paper)², or EI × (f_paper/f_ours)².\n"
    );
    let _ = writeln!(
        w,
        "| span | EI (N·m²) | m (kg/m) | f1 ours (Hz) | f1 paper (Hz) | gap | mass to close | \
         EI to close |\n|---|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut gaps = Vec::new();
    let mut dms: Vec<f64> = Vec::new();
    for (b, ib, _) in &bridges {
        let f1 = b.frequencies_hz.first().copied().unwrap_or(f64::NAN);
        let ei = ib.youngs_modulus_pa * ib.second_moment_m4;
        let m = ib.mass_per_length_kg_per_m;
        match paper_row(b.span_m) {
            Some(p) => {
                let r = f1 / p.f1_hz;
                gaps.push(r - 1.0);
                let dm = r * r - 1.0;
                dms.push(dm * m);
                let dei = 1.0 / (r * r) - 1.0;
                let _ = writeln!(
                    w,
                    "| {} ({} m) | {ei:.4e} | {m:.0} | {f1:.3} | {} | {} | {} ({:+.0} kg/m) | \
                     {} |",
                    b.id,
                    b.span_m,
                    p.f1_hz,
                    pct(r - 1.0),
                    pct(dm),
                    dm * m,
                    pct(dei)
                );
            }
            None => {
                let _ = writeln!(
                    w,
                    "| {} ({} m) | {ei:.4e} | {m:.0} | {f1:.3} | — | — | — | — |",
                    b.id, b.span_m
                );
            }
        }
    }
    let gap_text = if gaps.is_empty() {
        "No span of these results is one of the paper's.".to_string()
    } else {
        let (lo, hi) = gaps
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &g| {
                (a.min(g), c.max(g))
            });
        let range = |lo: f64, hi: f64, d: usize| {
            if (hi - lo).abs() < 0.5 * 10f64.powi(-i32::try_from(d).unwrap_or(0)) {
                format!("{lo:.d$}")
            } else {
                format!("{lo:.d$}–{hi:.d$}")
            }
        };
        let (mlo, mhi) = dms
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &x| {
                (a.min(x), c.max(x))
            });
        let same = hi - lo < 0.002;
        format!(
            "Our f1 is {} % {} the paper's for {}{}. The mass per length \
             that would close the gap is {} kg/m more, of the order of ballast, sleepers and \
             rails on the deck, which Table 3's mass may leave out; the paper does not say which \
             basis it used (docs/model.md §3). Everything that scales with f1 (resonance speeds, \
             S1 at a given speed) moves by the same ratio: **our resonance speeds lie {} % {} \
             the paper's for the same harmonic**.",
            range(100.0 * lo.abs(), 100.0 * hi.abs(), 1),
            if lo >= 0.0 { "above" } else { "below" },
            if gaps.len() == 1 {
                "the one span of the paper in these results".to_string()
            } else {
                format!("each of the {} spans of the paper", gaps.len())
            },
            if same {
                ", the same ratio for all: the difference lies in the inputs (the mass or \
                 stiffness basis), not in the model"
            } else {
                ""
            },
            range(mlo, mhi, 0),
            range(100.0 * lo.abs(), 100.0 * hi.abs(), 1),
            if lo >= 0.0 { "above" } else { "below" },
        )
    };
    let _ = writeln!(w, "\n{gap_text}\n");

    // ---- 2. Resonance speeds and S1 ------------------------------------------------------
    let _ = writeln!(
        w,
        "## 2. Resonance speed and S1 at resonance (Table 5, Eq. 13–14)\n"
    );
    let _ = writeln!(
        w,
        "Resonance of harmonic n of the coach repetition: v_n = f1·Lc/n, where the dominant \
         frequency n·v/Lc equals f1. At v_n, S1 = v/(2·f1·L) (Eq. 13) equals Lc/(2nL) (Eq. 14) \
         identically, so the paper's two equal S1 columns confirm only that its resonance speed \
         is f1·Lc/4. The paper's row recomputed from its own f1 is given for comparison. \"Our \
         peak near v_4\" is the largest impact factor the sweep found within ±{:.1} % of our \
         v_4 (any track class), \"our strongest peak\" the largest over the sweep.\n",
        100.0 * WINDOW
    );
    let _ = writeln!(
        w,
        "| span | v_res paper (m/s) | f1_paper·Lc/4 (m/s) | f_do(n=4) paper (Hz) | S1 paper | \
         Lc/(2·4·L) | v_4 ours (m/s) | v_4 ours / paper | S1 at our v_4 | our peak near v_4: I \
         (at m/s) | our strongest peak: I (at m/s, n) |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for (b, _, ser) in &bridges {
        let f1 = b.frequencies_hz.first().copied().unwrap_or(f64::NAN);
        let v4 = f1 * lc / f64::from(PAPER_HARMONIC);
        let s1_14 = lc / (2.0 * f64::from(PAPER_HARMONIC) * b.span_m);
        let s1_ours = v4 / (2.0 * f1 * b.span_m);
        let near = arg_max(
            all_points(ser).filter(|(_, p)| (p.speed - v4).abs() <= WINDOW * v4),
            |p| p.impact,
        );
        let top = arg_max(all_points(ser), |p| p.impact);
        let n_of = |v: f64| {
            (1..=N_MAX)
                .find(|&n| {
                    let vn = f1 * lc / f64::from(n);
                    (v - vn).abs() <= WINDOW * vn
                })
                .map_or_else(|| "off-resonance".to_string(), |n| format!("n = {n}"))
        };
        let near_t = near.map_or_else(
            || "not swept".into(),
            |(i, _, p)| {
                format!(
                    "{i:.3} ({:.2}){}",
                    p.speed,
                    if p.contact_lost { " †" } else { "" }
                )
            },
        );
        let top_t = top.map_or_else(
            || "—".into(),
            |(i, _, p)| {
                format!(
                    "{i:.3} ({:.2}, {}){}",
                    p.speed,
                    n_of(p.speed),
                    if p.contact_lost { " †" } else { "" }
                )
            },
        );
        match paper_row(b.span_m) {
            Some(p) => {
                let _ = writeln!(
                    w,
                    "| {} | {} | {:.2} | {} | {} | {s1_14:.3} | {v4:.2} | {} | {s1_ours:.3} | \
                     {near_t} | {top_t} |",
                    b.id,
                    p.resonance_speed_m_per_s,
                    p.f1_hz * lc / f64::from(PAPER_HARMONIC),
                    p.dominant_n4_hz,
                    p.s1,
                    pct(v4 / p.resonance_speed_m_per_s - 1.0),
                );
            }
            None => {
                let _ = writeln!(
                    w,
                    "| {} | — | — | — | — | {s1_14:.3} | {v4:.2} | — | {s1_ours:.3} | {near_t} | \
                     {top_t} |",
                    b.id
                );
            }
        }
    }
    w.push('\n');

    // ---- 3. Harmonics ---------------------------------------------------------------------
    let _ = writeln!(
        w,
        "## 3. Which harmonic is excited, which the coach geometry suppresses\n"
    );
    let _ = writeln!(
        w,
        "A coach puts four axle loads at ±{:.3} m ± {:.2} m about its centre; the n-th Fourier \
         component of that pattern, repeating every Lc = {lc} m, relative to four in-phase loads \
         is |cos(π·n·d_a/Lc)·cos(π·n·d_b/Lc)| (d_a = axle base, d_b = bogie centres; \
         `signal::resonance::axle_cancellation_factor`). A factor near 0 means harmonic n hardly \
         loads the span, so v_n is no resonance whatever f1 is; below {SUPPRESSED} we call it \
         suppressed. The factor depends only on the coach, not on the span:\n",
        d_bogie / 2.0,
        d_axle / 2.0
    );
    let _ = write!(w, "| n |");
    for n in 1..=N_MAX {
        let _ = write!(w, " {n} |");
    }
    let _ = write!(w, "\n|---|");
    for _ in 1..=N_MAX {
        let _ = write!(w, "---:|");
    }
    let _ = write!(w, "\n| factor |");
    for n in 1..=N_MAX {
        let _ = write!(w, " {:.3} |", factor(n));
    }
    let _ = writeln!(
        w,
        "\n\nPer span: v_n, S1 = Lc/(2nL), the largest impact factor I and displacement the sweep \
         found within ±{:.1} % of v_n (any track class; \"—\" where that window was not swept), \
         and the track classes on which `assess` observed a displacement peak matched to n \
         (`observed_resonances`).\n",
        100.0 * WINDOW
    );
    let mut excited_summary = Vec::new();
    for (b, _, ser) in &bridges {
        let f1 = b.frequencies_hz.first().copied().unwrap_or(f64::NAN);
        let _ = writeln!(w, "**{} ({} m), f1 = {f1:.3} Hz.**\n", b.id, b.span_m);
        let _ = writeln!(
            w,
            "| n | v_n (m/s) | S1 | factor | max I near v_n | max w near v_n (mm) | peak observed \
             on |\n|---:|---:|---:|---:|---:|---:|---|"
        );
        let mut rows = Vec::new();
        for n in 1..=N_MAX {
            let vn = f1 * lc / f64::from(n);
            let s1 = lc / (2.0 * f64::from(n) * b.span_m);
            let win: Vec<(&str, &Point)> = all_points(ser)
                .filter(|(_, p)| (p.speed - vn).abs() <= WINDOW * vn)
                .collect();
            let imax = arg_max(win.iter().copied(), |p| p.impact);
            let wmax = arg_max(win.iter().copied(), |p| p.disp_mm);
            let tracks: Vec<&str> = b
                .observed_resonances
                .iter()
                .filter(|o| o.matched_n == Some(n))
                .map(|o| o.track.as_str())
                .collect();
            let mut uniq: Vec<&str> = Vec::new();
            for t in tracks {
                if !uniq.contains(&t) {
                    uniq.push(t);
                }
            }
            if imax.is_none() && vn > st.speed_max_m_per_s * 1.05 {
                continue;
            }
            let _ = writeln!(
                w,
                "| {n} | {vn:.2} | {s1:.3} | {:.3} | {} | {} | {} |",
                factor(n),
                imax.map_or_else(
                    || "—".into(),
                    |(i, _, p)| format!("{i:.3}{}", if p.contact_lost { " †" } else { "" })
                ),
                wmax.map_or_else(|| "—".into(), |(x, _, _)| format!("{x:.3}")),
                if uniq.is_empty() {
                    "—".into()
                } else {
                    uniq.join(", ")
                }
            );
            if let Some((i, _, _)) = imax {
                rows.push((n, i, !uniq.is_empty()));
            }
        }
        rows.sort_by(|a, b| b.1.total_cmp(&a.1));
        let strongest: Vec<String> = rows
            .iter()
            .filter(|r| r.2)
            .take(3)
            .map(|r| format!("n = {} (I = {:.3})", r.0, r.1))
            .collect();
        let n4 = rows.iter().find(|r| r.0 == PAPER_HARMONIC);
        excited_summary.push((b.id.clone(), strongest.clone(), n4.copied()));
        let _ = writeln!(
            w,
            "\nStrongest observed resonances: {}. n = {PAPER_HARMONIC} (the paper's): {}.\n",
            if strongest.is_empty() {
                "none observed".into()
            } else {
                strongest.join(", ")
            },
            match n4.copied() {
                Some((_, i, seen)) => format!(
                    "factor {:.3}, I = {i:.3}, {}",
                    factor(PAPER_HARMONIC),
                    if seen {
                        "a peak observed"
                    } else {
                        "no peak observed"
                    }
                ),
                None => format!("factor {:.3}, not swept", factor(PAPER_HARMONIC)),
            }
        );
    }
    let paper_consistency = PAPER_SPANS
        .iter()
        .map(|p| (p.f1_hz * lc / f64::from(PAPER_HARMONIC) - p.resonance_speed_m_per_s).abs())
        .fold(0.0_f64, f64::max);
    let suppressed: Vec<String> = (1..=N_MAX)
        .filter(|&n| factor(n) < SUPPRESSED)
        .map(|n| n.to_string())
        .collect();
    let _ = writeln!(
        w,
        "**Disagreement with the paper.** The LHB geometry suppresses n = {} (factor < \
         {SUPPRESSED}); n = {PAPER_HARMONIC}, the harmonic Table 5 names, has factor {:.3}: its \
         bogie-centre term cos(π·4·{d_bogie}/{lc}) is nearly zero. {} The paper's \
         identification of n = {PAPER_HARMONIC} rests on S1 = Lc/(2nL), which holds at f1·Lc/n \
         for every n by construction; its resonance speeds are f1_paper·Lc/4 within \
         {paper_consistency:.2} m/s. We cannot tell from the paper whether its Fig. 8 peaks \
         lie at those speeds or were assigned to them; a peak there would need a coach whose \
         bogie centres are not close to (2k + 1)·Lc/8.\n",
        if suppressed.is_empty() {
            "none".into()
        } else {
            suppressed.join(", ")
        },
        factor(PAPER_HARMONIC),
        if excited_summary.iter().any(|x| x.2.is_some_and(|n4| n4.2)) {
            format!(
                "Yet `assess` observed a peak matched to n = {PAPER_HARMONIC} on {}.",
                excited_summary
                    .iter()
                    .filter(|x| x.2.is_some_and(|n4| n4.2))
                    .map(|x| x.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        } else {
            format!(
                "In our sweep no displacement peak is matched to n = {PAPER_HARMONIC} on any \
                 span; the resonances that stand out are the ones listed above."
            )
        }
    );

    // ---- 4. Impact factor -----------------------------------------------------------------
    let _ = writeln!(w, "## 4. Impact factor (Eq. 15, Table 6, Fig. 10)\n");
    let _ = writeln!(
        w,
        "I = (d_dyn − d_sta)/d_sta with d_sta the exact maximum static midspan deflection of the \
         same train on the same structure (docs/model.md §9). The code values are evaluated from \
         the rule tables of `codes/` at the span (RDSO-CDA, AASHTO-IMPACT, IRAN-IMPACT-GOOD, \
         AREMA-IMPACT-V); the paper's are its Table 6.\n"
    );
    let _ = writeln!(
        w,
        "| span | code | Eq. | ours from codes/ | paper Table 6 | difference |\n\
         |---|---|---|---:|---:|---:|"
    );
    let mut code_values: BTreeMap<(String, usize), f64> = BTreeMap::new();
    let mut code_diffs: Vec<(usize, f64)> = Vec::new();
    for (b, _, _) in &bridges {
        let p = paper_row(b.span_m);
        for (k, (label, rule, eq)) in IMPACT_CODES.iter().enumerate() {
            let ours = codes.rule(rule).and_then(|r| {
                let inputs = BTreeMap::from([("L_m".to_string(), b.span_m)]);
                r.limit_at(&inputs)
                    .ok()
                    .and_then(|l| l.bounds().first().copied())
            });
            if let Some(v) = ours {
                code_values.insert((b.id.clone(), k), v);
            }
            let paper = p.map(|p| p.impact[k]);
            let _ = writeln!(
                w,
                "| {} | {label} | {eq} | {} | {} | {} |",
                b.id,
                opt(ours, |x| format!("{x:.3}")),
                opt(paper, |x| format!("{x:.2}")),
                match (ours, paper) {
                    (Some(o), Some(q)) => {
                        code_diffs.push((k, o - q));
                        format!("{:+.3}", o - q)
                    }
                    _ => "—".into(),
                }
            );
        }
    }
    let worst_other = code_diffs
        .iter()
        .filter(|(k, _)| *k != 2)
        .map(|(_, d)| d.abs())
        .fold(0.0_f64, f64::max);
    let worst_iran = code_diffs
        .iter()
        .filter(|(k, _)| *k == 2)
        .map(|(_, d)| *d)
        .fold(0.0_f64, |a, d| if d.abs() > a.abs() { d } else { a });
    let _ = writeln!(
        w,
        "\nRDSO, AASHTO and AREMA agree with Table 6 within {worst_other:.3} (its values are \
         printed to two digits; AREMA's exact metric branch point is 24.384 m, not the 24 m of \
         Eq. 19); the Iranian column differs by up to {worst_iran:+.3}. **The Iranian column is a \
         known discrepancy**: 0.30 / 0.15 / 0.10 is not reproducible by the printed Eq. 18 or \
         by any span-only formula; `codes/iran-pub139.toml` encodes the UIC 776-1 / EN 1991-2 \
         form Φ2 − 1 and records the paper's values as a discrepancy note (docs/model.md §11).\n"
    );
    let _ = writeln!(
        w,
        "Our impact factors, maximum over the sweep per span and track class (speed in \
         parentheses; † a run at that speed lost contact and supplies no number), the maximum \
         over the speeds at which every run kept contact, and \
         the maximum up to {RDSO_SPEED_M_PER_S:.2} m/s (160 km/h, the RDSO validity limit and \
         the proposed speed):\n"
    );
    let tracks: Vec<String> = st.tracks.clone();
    let _ = write!(w, "| span |");
    for t in &tracks {
        let _ = write!(w, " {t} |");
    }
    let _ = writeln!(
        w,
        " over the sweep | contact kept | v ≤ {RDSO_SPEED_M_PER_S:.2} m/s | codes exceeded (at \
         max) |"
    );
    let _ = write!(w, "|---|");
    for _ in &tracks {
        let _ = write!(w, "---:|");
    }
    let _ = writeln!(w, "---:|---:|---:|---|");
    let mut impact_summary = Vec::new();
    for (b, _, ser) in &bridges {
        let _ = write!(w, "| {} |", b.id);
        for t in &tracks {
            let cell = ser
                .iter()
                .find(|(tt, _)| tt == t)
                .and_then(|(tt, pts)| arg_max(pts.iter().map(|p| (tt.as_str(), p)), |p| p.impact))
                .map_or_else(
                    || "—".into(),
                    |(i, _, p)| {
                        format!(
                            "{i:.3} ({:.1}){}",
                            p.speed,
                            if p.contact_lost { " †" } else { "" }
                        )
                    },
                );
            let _ = write!(w, " {cell} |");
        }
        let all = arg_max(all_points(ser), |p| p.impact);
        let kept = arg_max(all_points(ser).filter(|(_, p)| !p.contact_lost), |p| {
            p.impact
        });
        let low = arg_max(
            all_points(ser).filter(|(_, p)| p.speed <= RDSO_SPEED_M_PER_S + 1e-6),
            |p| p.impact,
        );
        let fmt = |x: Option<(f64, &str, &Point)>| {
            x.map_or_else(
                || "—".into(),
                |(i, t, p)| format!("{i:.3} ({:.1}, {t})", p.speed),
            )
        };
        let exceeded: Vec<&str> = IMPACT_CODES
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                code_values
                    .get(&(b.id.clone(), *k))
                    .is_some_and(|&c| all.is_some_and(|(i, _, _)| i > c))
            })
            .map(|(_, c)| c.0)
            .collect();
        let _ = writeln!(
            w,
            " {} | {} | {} | {} |",
            fmt(all),
            fmt(kept),
            fmt(low),
            if exceeded.is_empty() {
                "none".into()
            } else {
                exceeded.join(", ")
            }
        );
        let low_exceeded: Vec<&str> = IMPACT_CODES
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                code_values
                    .get(&(b.id.clone(), *k))
                    .is_some_and(|&c| low.is_some_and(|(i, _, _)| i > c))
            })
            .map(|(_, c)| c.0)
            .collect();
        impact_summary.push((
            b.id.clone(),
            all.map(|x| x.0),
            low.map(|x| x.0),
            exceeded.len(),
            low_exceeded.len(),
        ));
    }
    let spans_decreasing = {
        let v: Vec<f64> = impact_summary.iter().filter_map(|x| x.1).collect();
        v.len() >= 2 && v.windows(2).all(|p| p[1] < p[0])
    };
    let _ = writeln!(
        w,
        "\nThe paper: the impact factor stays below the codes' values except at resonance, and \
         decreases with span. Ours: {}; the maximum over the sweep {} with span ({}).\n",
        impact_summary
            .iter()
            .map(|(id, _, _, e, le)| format!(
                "{id} exceeds {e} of the 4 code values at its maximum and {le} up to 160 km/h"
            ))
            .collect::<Vec<_>>()
            .join("; "),
        if spans_decreasing {
            "decreases"
        } else {
            "does not decrease monotonically"
        },
        impact_summary
            .iter()
            .map(|(id, m, _, _, _)| format!("{id}: {}", opt(*m, |x| format!("{x:.3}"))))
            .collect::<Vec<_>>()
            .join(", ")
    );

    // ---- 5. Fig. 8 trends -----------------------------------------------------------------
    let _ = writeln!(w, "## 5. Midspan displacement and acceleration (Fig. 8)\n");
    let _ = writeln!(
        w,
        "The paper: both rise with speed and peak at the bridge's resonance speed; the \
         acceleration falls as the span grows; track stiffness and damping hardly matter except \
         at high speed. Below, the envelope over track classes: its value at the lowest and the \
         highest speed, its maximum, its peaks (prominence ≥ 2 % of its range; the largest \
         three) and the share of speed steps over which it rises. Acceleration is the raw peak \
         deck midspan acceleration (as Fig. 8); the EN 1990 filtered value is in §8.\n"
    );
    let _ = writeln!(
        w,
        "| span | quantity | at lowest v | maximum (at m/s) | at highest v | peaks | rising steps |\n\
         |---|---|---:|---:|---:|---|---:|"
    );
    let mut acc_max = Vec::new();
    for (b, _, ser) in &bridges {
        let env = envelope(ser);
        for (name, unit, f, digits) in [
            (
                "max w",
                "mm",
                (|p: &Point| p.disp_mm) as fn(&Point) -> f64,
                3usize,
            ),
            ("max deck acc.", "m/s²", |p: &Point| p.acc, 3),
        ] {
            let Some(t) = trend(&env, f) else { continue };
            if name != "max w" {
                acc_max.push((b.id.clone(), t.max.1));
            }
            let fmtv = |x: f64| format!("{x:.digits$} {unit}");
            let _ = writeln!(
                w,
                "| {} | {name} | {} ({:.0} m/s) | {} ({:.2}) | {} ({:.0} m/s) | {} | {:.0} % |",
                b.id,
                fmtv(f(&t.first)),
                t.first.speed,
                fmtv(t.max.1),
                t.max.0,
                fmtv(f(&t.last)),
                t.last.speed,
                peaks_text(&t.peaks, fmtv, 3),
                100.0 * t.rising_share
            );
        }
    }
    let acc_decreasing = acc_max.len() >= 2 && acc_max.windows(2).all(|p| p[1].1 < p[0].1);
    let _ = writeln!(
        w,
        "\nPeak deck acceleration over the sweep by span: {}; it {} with span, {} the paper. \
         The peaks of the envelope lie at the resonance speeds of §3; which harmonic each \
         belongs to, and how far our speeds lie from the paper's, is in §2–3.\n",
        acc_max
            .iter()
            .map(|(id, a)| format!("{id} {a:.2} m/s²"))
            .collect::<Vec<_>>()
            .join(", "),
        if acc_decreasing {
            "decreases"
        } else {
            "does not decrease monotonically"
        },
        if acc_decreasing { "as in" } else { "unlike" }
    );

    // ---- 6. VAL -----------------------------------------------------------------------------
    let _ = writeln!(w, "## 6. Vibration level VAL (Fig. 11, Table 7)\n");
    let _ = writeln!(
        w,
        "VAL is taken as GB 10070 VLz of the deck midspan acceleration (1/3-octave bands, \
         ISO 2631-1:1985 Z weighting, dB re 1e-6 m/s²; docs/model.md §10), the quantity Table 7's \
         limits apply to; the ISO 2631-1 Wk level is given beside it. The paper: VAL rises \
         steeply up to resonance and gradually after it, is lower for the long span, and exceeds \
         the 80 dB of railway trunk surroundings (Table 7, row 6) for every span. The deck level \
         stands in for a receptor level without any transmission loss (docs/model.md §13.11).\n"
    );
    let _ = writeln!(
        w,
        "| span | VLz at lowest v (dB) | VLz max (dB, at m/s) | VLz at highest v (dB) | first v \
         with VLz > {VAL_LIMIT_DB} dB | speeds above {VAL_LIMIT_DB} dB | Wk level max (dB) | \
         rising steps |\n|---|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut val_max = Vec::new();
    for (b, _, ser) in &bridges {
        let env = envelope(ser);
        let Some(t) = trend(&env, |p| p.vlz) else {
            continue;
        };
        let first_above = env.iter().find(|p| p.vlz > VAL_LIMIT_DB).map(|p| p.speed);
        let above = env.iter().filter(|p| p.vlz > VAL_LIMIT_DB).count();
        let wk = trend(&env, |p| p.wk).map_or(f64::NAN, |t| t.max.1);
        val_max.push((b.id.clone(), t.max.1, above, env.len()));
        let _ = writeln!(
            w,
            "| {} | {:.1} ({:.0} m/s) | {:.1} ({:.2}) | {:.1} ({:.0} m/s) | {} | {above} of {} | \
             {wk:.1} | {:.0} % |",
            b.id,
            t.first.vlz,
            t.first.speed,
            t.max.1,
            t.max.0,
            t.last.vlz,
            t.last.speed,
            opt(first_above, |v| format!("{v:.2} m/s")),
            env.len(),
            100.0 * t.rising_share
        );
    }
    let _ = writeln!(
        w,
        "\nMaximum VLz by span: {}. {}\n",
        val_max
            .iter()
            .map(|(id, v, _, _)| format!("{id} {v:.1} dB"))
            .collect::<Vec<_>>()
            .join(", "),
        if val_max.iter().all(|x| x.1 > VAL_LIMIT_DB) {
            format!("As in the paper, every span exceeds {VAL_LIMIT_DB} dB somewhere in the sweep.")
        } else {
            format!("Unlike the paper, not every span exceeds {VAL_LIMIT_DB} dB.")
        }
    );

    // ---- 7. Sperling -----------------------------------------------------------------------
    let _ = writeln!(w, "## 7. Sperling ride index Wz (Fig. 12)\n");
    let _ = writeln!(
        w,
        "Wz of the worst coach, carbody centre, vertical (Eq. 11–12). The paper: a steep rise up \
         to 40 km/h (11.1 m/s), then a gradual decline; above {WZ_LIMIT} at very low speed for \
         the 25.28 m and 31.9 m spans but well below it for the 19.4 m span; better ride with \
         stiffer, more damped track. Mean over speeds is over the speeds swept for every track \
         class.\n"
    );
    let _ = writeln!(
        w,
        "| span | Wz at lowest v | Wz near 11.1 m/s | Wz max (at m/s, track) | Wz at highest v | \
         speeds above {WZ_LIMIT} | mean Wz, first track | mean Wz, last track |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut wz_summary = Vec::new();
    for (b, _, ser) in &bridges {
        let env = envelope(ser);
        let Some(t) = trend(&env, |p| p.wz) else {
            continue;
        };
        let at40 = nearest(&env, 40.0 / 3.6);
        let top = arg_max(all_points(ser), |p| p.wz);
        let above = env.iter().filter(|p| p.wz > WZ_LIMIT).count();
        let speeds: Vec<f64> = env.iter().map(|p| p.speed).collect();
        let mean = |k: usize| -> Option<(String, f64)> {
            let (t, pts) = ser.get(k)?;
            let v: Vec<f64> = pts
                .iter()
                .filter(|p| speeds.iter().any(|s| (s - p.speed).abs() < 1e-9))
                .map(|p| p.wz)
                .filter(|x| x.is_finite())
                .collect();
            (!v.is_empty()).then(|| (t.clone(), v.iter().sum::<f64>() / v.len() as f64))
        };
        let m_first = mean(0);
        let m_last = mean(ser.len().saturating_sub(1));
        wz_summary.push((
            b.id.clone(),
            above,
            env.len(),
            m_first.clone().zip(m_last.clone()),
        ));
        let _ =
            writeln!(
            w,
            "| {} | {:.2} ({:.0} m/s) | {} | {} | {:.2} ({:.0} m/s) | {above} of {} | {} | {} |",
            b.id,
            t.first.wz,
            t.first.speed,
            at40.map_or_else(|| "—".into(), |p| format!("{:.2} ({:.0} m/s)", p.wz, p.speed)),
            top.map_or_else(
                || "—".into(),
                |(x, tr, p)| format!(
                    "{x:.2} ({:.2}, {tr}){}",
                    p.speed,
                    if p.contact_lost { " †" } else { "" }
                )
            ),
            t.last.wz,
            t.last.speed,
            env.len(),
            m_first.map_or_else(|| "—".into(), |(t, m)| format!("{m:.2} ({t})")),
            m_last.map_or_else(|| "—".into(), |(t, m)| format!("{m:.2} ({t})")),
        );
    }
    let exceed: Vec<String> = wz_summary
        .iter()
        .filter(|x| x.1 > 0)
        .map(|x| format!("{} ({} of {} speeds)", x.0, x.1, x.2))
        .collect();
    let trend_tracks: Vec<String> = wz_summary
        .iter()
        .filter_map(|x| {
            x.3.as_ref()
                .map(|((t0, m0), (t1, m1))| format!("{} {m0:.2} ({t0}) → {m1:.2} ({t1})", x.0))
        })
        .collect();
    let _ = writeln!(
        w,
        "\nOurs: Wz exceeds {WZ_LIMIT} on {}; mean Wz from the first to the last track class: \
         {}.\n",
        if exceed.is_empty() {
            "no span".to_string()
        } else {
            exceed.join(", ")
        },
        if trend_tracks.is_empty() {
            "—".to_string()
        } else {
            trend_tracks.join(", ")
        }
    );
    let _ = writeln!(
        w,
        "Our Wz carries two flags of the inputs: the carbody pitch inertia of Table 1 as \
         printed (about 40× below a uniform carbody's, docs/model.md §4.2) and the FRA PSD \
         sidedness (docs/model.md §7); it is taken per coach over its window on the bridge \
         ± 20 m (docs/model.md §10), while the paper's window is not stated, and how much \
         track is modelled still moves it by up to 2.4 % (docs/model.md §13.8). Absolute Wz \
         values are therefore the least comparable numbers of this document.\n"
    );

    // ---- 8. R1–R6 ----------------------------------------------------------------------------
    let _ = writeln!(w, "## 8. Influence of the track class R1–R6 (Table 4)\n");
    let _ = writeln!(
        w,
        "Maximum over the sweep per span and track class (speed of the maximum in parentheses): \
         midspan displacement, impact factor, EN 1990 filtered deck acceleration, GB 10070 VLz \
         and Sperling Wz, and the runs that lost contact. The last row of each span is the spread \
         (largest − smallest)/smallest over the track classes. The paper: the track class has no \
         considerable effect on the bridge response; ride comfort improves from R1 to R6.\n"
    );
    let _ = writeln!(
        w,
        "| span | track | max w (mm) | I | deck acc. EN 1990 (m/s²) | VLz (dB) | Wz | runs with \
         contact lost |\n|---|---|---:|---:|---:|---:|---:|---:|"
    );
    type Getter = fn(&Point) -> f64;
    let metrics: [(Getter, usize); 5] = [
        (|p| p.disp_mm, 3),
        (|p| p.impact, 3),
        (|p| p.acc_filt, 3),
        (|p| p.vlz, 1),
        (|p| p.wz, 2),
    ];
    let mut spreads: Vec<(String, [f64; 5])> = Vec::new();
    for (b, _, ser) in &bridges {
        let mut maxima: Vec<[f64; 5]> = Vec::new();
        for (t, pts) in ser {
            let _ = write!(w, "| {} | {t} |", b.id);
            let mut row = [f64::NAN; 5];
            for (k, (f, d)) in metrics.iter().enumerate() {
                let m = arg_max(pts.iter().map(|p| (t.as_str(), p)), f);
                if let Some((x, _, _)) = m {
                    row[k] = x;
                }
                let _ = write!(
                    w,
                    " {} |",
                    m.map_or_else(
                        || "—".into(),
                        |(x, _, p)| format!("{x:.d$} ({:.1})", p.speed)
                    )
                );
            }
            let lost: Vec<&Point> = pts.iter().filter(|p| p.contact_lost).collect();
            let _ = writeln!(
                w,
                " {} |",
                if lost.is_empty() {
                    "0".to_string()
                } else {
                    format!(
                        "{} ({:.1}–{:.1} m/s)",
                        lost.len(),
                        lost[0].speed,
                        lost[lost.len() - 1].speed
                    )
                }
            );
            maxima.push(row);
        }
        let _ = write!(w, "| {} | spread |", b.id);
        let mut spread = [f64::NAN; 5];
        for (k, sp) in spread.iter_mut().enumerate() {
            let (lo, hi) = maxima
                .iter()
                .map(|r| r[k])
                .filter(|x| x.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), x| {
                    (a.min(x), c.max(x))
                });
            let cell = if lo.is_finite() && hi.is_finite() && lo != 0.0 {
                *sp = (hi - lo) / lo.abs();
                format!("{:.1} %", 100.0 * *sp)
            } else {
                "—".into()
            };
            let _ = write!(w, " {cell} |");
        }
        let _ = writeln!(w, " |");
        spreads.push((b.id.clone(), spread));
    }
    let worst = |k: usize| {
        spreads
            .iter()
            .map(|(_, s)| s[k])
            .filter(|x| x.is_finite())
            .fold(f64::NAN, nan_max)
    };
    let pc = |x: f64| opt(Some(x), |v| format!("{:.1} %", 100.0 * v));
    let names = [
        "the maximum displacement",
        "the impact factor",
        "the filtered deck acceleration",
        "VLz",
    ];
    let (small, large): (Vec<usize>, Vec<usize>) = [0usize, 1, 2, 3]
        .into_iter()
        .partition(|&k| worst(k) < 0.05);
    let list = |ks: &[usize]| ks.iter().map(|&k| names[k]).collect::<Vec<_>>().join(", ");
    let wz_small = worst(4) < 0.05;
    let _ = writeln!(
        w,
        "\nOver all spans the track class moves the maximum displacement by at most {}, the \
         impact factor by {}, VLz by {}, the EN 1990 filtered deck acceleration by {} and Wz by \
         {}. Taking 5 % as considerable, the paper's \"no considerable effect\" on the bridge \
         response holds for {} and not for {}. Its finding that ride comfort improves from R1 \
         to R6 {}.\n",
        pc(worst(0)),
        pc(worst(1)),
        pc(worst(3)),
        pc(worst(2)),
        pc(worst(4)),
        if small.is_empty() {
            "none".to_string()
        } else {
            list(&small)
        },
        if large.is_empty() {
            "none".to_string()
        } else {
            list(&large)
        },
        if wz_small {
            "is not reproduced: the maximum Wz hardly changes with the track class (§7 gives the \
             means per class)"
        } else {
            "is to be judged from the per-class means of §7: the maximum Wz changes by more than \
             5 % with the track class"
        },
    );

    // ---- 9. Figures -----------------------------------------------------------------------
    let _ = writeln!(w, "## 9. Figures\n");
    let _ = writeln!(
        w,
        "One curve per track class; dotted vertical lines at v_n = f1·Lc/n labelled with n and \
         the axle-geometry factor; dashed lines are limits (code impact factors, 80 dB, Wz = \
         2.5).\n"
    );
    for (b, _, ser) in &bridges {
        let f1 = b.frequencies_hz.first().copied().unwrap_or(f64::NAN);
        let markers: Vec<Marker> = (1..=N_MAX)
            .map(|n| (n, f1 * lc / f64::from(n)))
            .filter(|(_, v)| *v >= st.speed_min_m_per_s && *v <= st.speed_max_m_per_s)
            .filter(|(n, _)| *n <= 6)
            .map(|(n, v)| Marker {
                x: v,
                label: format!("n={n} ({:.2})", factor(n)),
                kind: MarkerKind::Resonance,
            })
            .collect();
        let impact_limits: Vec<(String, f64)> = IMPACT_CODES
            .iter()
            .enumerate()
            .filter_map(|(k, c)| {
                code_values
                    .get(&(b.id.clone(), k))
                    .map(|&v| (format!("{} ({})", c.0, c.1), v))
            })
            .collect();
        let panel = PAPER_SPANS
            .iter()
            .position(|p| (p.span_m - b.span_m).abs() < 0.01);
        let fig = |n: &str, letters: [&str; 3]| {
            panel.map_or_else(
                || format!("(cf. Fig. {n})"),
                |i| format!("(cf. Fig. {n}{})", letters[i]),
            )
        };
        let charts: [(&str, String, Chart); 5] = [
            (
                "fig8-displacement",
                format!("max midspan displacement {}", fig("8", ["a", "c", "e"])),
                figure(
                    b,
                    ser,
                    ("max midspan displacement", "w (mm)"),
                    |p| p.disp_mm,
                    &[],
                    &markers,
                    true,
                ),
            ),
            (
                "fig8-acceleration",
                format!(
                    "max midspan deck acceleration {}",
                    fig("8", ["b", "d", "f"])
                ),
                figure(
                    b,
                    ser,
                    ("max deck acceleration", "a (m/s²)"),
                    |p| p.acc,
                    &[],
                    &markers,
                    true,
                ),
            ),
            (
                "fig10-impact",
                format!("impact factor {}", fig("10", ["a", "b", "c"])),
                figure(
                    b,
                    ser,
                    ("impact factor", "I (-)"),
                    |p| p.impact,
                    &impact_limits,
                    &markers,
                    true,
                ),
            ),
            (
                "fig11-val",
                format!("GB 10070 VLz {}", fig("11", ["a", "b", "c"])),
                figure(
                    b,
                    ser,
                    ("VLz, GB 10070", "VLz (dB re 1e-6 m/s²)"),
                    |p| p.vlz,
                    &[("GB 10070 railway trunk, 80 dB".into(), VAL_LIMIT_DB)],
                    &markers,
                    false,
                ),
            ),
            (
                "fig12-sperling",
                format!("Sperling Wz {}", fig("12", ["a", "b", "c"])),
                figure(
                    b,
                    ser,
                    ("Sperling Wz, worst coach", "Wz (-)"),
                    |p| p.wz,
                    &[("Wz = 2.5 (Table 2)".into(), WZ_LIMIT)],
                    &markers,
                    true,
                ),
            ),
        ];
        let _ = writeln!(w, "**{} ({} m)**\n", b.id, b.span_m);
        for (stem, caption, chart) in charts {
            let name = format!("{stem}-{}.svg", b.id);
            let _ = writeln!(w, "![{} {caption}]({figure_dir}/{name})\n", b.id);
            figures.push((name, chart.to_svg()));
        }
    }

    // ---- Summary (inserted after the header) ------------------------------------------------
    let mut sum = String::new();
    let _ = writeln!(sum, "## Summary\n");
    let _ = writeln!(sum, "- **Frequencies:** {gap_text}");
    for (id, strongest, n4) in &excited_summary {
        let _ = writeln!(
            sum,
            "- **{id} harmonics:** strongest observed resonances {}; the paper's n = \
             {PAPER_HARMONIC}: {}.",
            if strongest.is_empty() {
                "none".into()
            } else {
                strongest.join(", ")
            },
            match n4 {
                Some((_, i, seen)) => format!(
                    "I = {i:.3}, {} (geometry factor {:.3})",
                    if *seen { "peak observed" } else { "no peak" },
                    factor(PAPER_HARMONIC)
                ),
                None => "not swept".into(),
            }
        );
    }
    let _ = writeln!(
        sum,
        "- **Impact factor:** maximum over the sweep {}; codes exceeded at the maximum: {}.",
        impact_summary
            .iter()
            .map(|(id, m, _, _, _)| format!("{id} {}", opt(*m, |x| format!("{x:.3}"))))
            .collect::<Vec<_>>()
            .join(", "),
        impact_summary
            .iter()
            .map(|(id, _, _, e, _)| format!("{id} {e} of 4"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        sum,
        "- **VAL:** maximum VLz {}; speeds above {VAL_LIMIT_DB} dB: {}.",
        val_max
            .iter()
            .map(|(id, v, _, _)| format!("{id} {v:.1} dB"))
            .collect::<Vec<_>>()
            .join(", "),
        val_max
            .iter()
            .map(|(id, _, a, n)| format!("{id} {a} of {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        sum,
        "- **Not comparable point by point:** the paper prints no numbers for Fig. 8, 11 and 12; \
         the trends are compared in words, with our numbers beside them.\n"
    );
    s.insert_str(summary_at, &sum);
    Ok(SeedStudy {
        markdown: s,
        figures,
    })
}

/// The document to commit when the full results are not yet available: what will be in it
/// and the command that produces it.
#[must_use]
pub fn pending_markdown() -> String {
    format!(
        "# The seed study, point by point against the paper\n\n\
         **The numbers of this document are pending.** The full seed study (3 spans × R1–R6 × \
         2–110 m/s, FRA class 6) had not finished when the generator was committed. Produce \
         this file and its figures with:\n\n```sh\n{ASSESS_COMMAND}\n{REPORT_COMMAND}\n```\n\n\
         The second command compares the results with the seed paper: natural frequencies and \
         resonance speeds (Table 5) with the mass or stiffness change that closes the frequency \
         gap, S1 at resonance, the harmonics excited and those suppressed by the coach geometry, \
         the impact factor against Table 6 and the codes, the trends of Fig. 8, 11 and 12 and the \
         influence of R1–R6 (`src/verification/seed_study.rs`).\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_resonance_speeds_are_its_f1_times_lc_over_4() {
        // Table 5 is self-consistent: v_res ≈ f1·24/4 to its printed precision.
        for p in PAPER_SPANS {
            let v = p.f1_hz * 24.0 / 4.0;
            assert!((v - p.resonance_speed_m_per_s).abs() < 0.5, "{v}");
            assert!((p.s1 - 24.0 / (8.0 * p.span_m)).abs() < 1e-3);
        }
    }

    #[test]
    fn lhb_geometry_suppresses_harmonic_4() {
        let f = axle_cancellation_factor(4, 24.0, 14.9, 2.56).unwrap();
        assert!(f < 0.02, "{f}");
        let f2 = axle_cancellation_factor(2, 24.0, 14.9, 2.56).unwrap();
        assert!(f2 > 0.5, "{f2}");
    }
}
