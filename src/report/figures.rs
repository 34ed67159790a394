//! The figures: per bridge, those of the seed paper's Figs. 8–12 (and the mode shapes); for
//! the inventory, the figures that compare its bridges.
//!
//! Conventions, for every speed axis: m/s below, km/h on top; the proposed speed (black,
//! solid) and the permissible speed (green, dash-dot) are marked; so is every resonance the
//! sweep observed, with its harmonic n (and the predicted v_n = f1·Lc/n for n ≤ 4). A run
//! that lost wheel contact or failed gives no point: its curve is broken there and a `×`
//! along the bottom edge marks the speed, in the curve's colour (the bilateral contact model
//! is not physical after a loss, issue 23). Limits are dashed, each with its own colour and
//! dash, labelled at their right end; limits that coincide at every speed are drawn once,
//! labelled with every rule id.
//!
//! The time histories and their spectra are re-runs ([`crate::assess::rerun`], bit-identical
//! to the stored runs) at the governing case and at the proposed speed; the spectra are of
//! the history with its mean removed (the mean, about the static deflection while the train
//! is on the span, would otherwise set the spectrum's scale at 0 Hz).

use std::collections::BTreeMap;

use super::chapter::{proposed_run, resonance_run, RunKey};
use super::plot::{self, Chart, Curve, Marker, MarkerKind, Rug, Style};
use super::{fixed, sig, Figure, Inputs};
use crate::assess::{BridgeResult, RunResult};
use crate::codes::{Codes, Quantity};
use crate::compliance::SeedStatistic;
use crate::error::Result;
use crate::fe::modes;
use crate::signal::spectrum::{amplitude_spectrum, Window};

/// Most curves a comparison chart of the inventory draws one per bridge: beyond that the
/// lines cannot be told apart and the chart is left out (the speed chart scales to any size).
pub const MAX_COMPARISON_CURVES: usize = 12;
/// Highest frequency shown in the displacement spectra, Hz (the seed spans' f1 ≤ 10 Hz;
/// the seed paper's Fig. 9 shows 0–40 Hz).
const SPECTRUM_MAX_HZ: f64 = 40.0;
/// Points of a time history kept for drawing ([`plot::decimate`] buckets).
const HISTORY_BUCKETS: usize = 450;

const RUG_LABEL: &str = "× run lost wheel contact or failed: no value";

/// Points of a curve, (speed m/s, value).
type Points = Vec<(f64, f64)>;

/// A metric of a completed run, for the curves.
fn metric_of(run: &RunResult, key: &str) -> Option<f64> {
    let m = run.metrics.as_ref();
    match key {
        "max_midspan_displacement_m" => run.max_midspan_displacement_m,
        "impact_factor" => run.impact_factor,
        "deck_acceleration_filtered_m_per_s2" => m.map(|m| m.deck_acceleration_filtered_m_per_s2),
        "sperling_wz" => m.and_then(|m| m.sperling_wz),
        "iso2631_wk_level_db" => m.and_then(|m| m.iso2631_wk_level_db),
        "gb10070_vlz_db" => m.map(|m| m.gb10070_vlz_db),
        _ => None,
    }
}

/// How the curves reduce the irregularity seeds of one speed and track class: the statistic
/// the verdicts use (so that a curve crosses a limit where the verdict does), or, on a smooth
/// rail, the single run's value.
#[derive(Clone, Copy)]
struct Reduce(Option<SeedStatistic>);

impl Reduce {
    fn of(settings: &crate::assess::Settings) -> Reduce {
        Reduce((!settings.seeds.is_empty()).then_some(settings.seed_statistic))
    }

    /// The caption's words for it (empty on a smooth rail).
    fn caption(self) -> String {
        match self.0 {
            Some(st) => format!(
                " (the characteristic value over the irregularity seeds, {}, the value the verdicts use)",
                st.word()
            ),
            None => String::new(),
        }
    }

    /// The value of one speed and track from its samples; `None` when the statistic is not
    /// defined for that many samples (the verdict then has no value there either).
    fn value(self, samples: &[f64]) -> Option<f64> {
        match self.0 {
            Some(st) => st.characteristic(samples).ok(),
            None => samples.iter().copied().reduce(f64::max),
        }
    }
}

/// A metric versus speed over the runs `pick` selects: per track class the characteristic
/// value over its seeds ([`Reduce`]), then the largest over the track classes. A speed at which
/// any selected run did not complete normally gives no point (a NaN, which breaks the line)
/// and goes to the returned rug.
fn series(
    b: &BridgeResult,
    pick: impl Fn(&RunResult) -> bool,
    key: &str,
    scale: f64,
    reduce: Reduce,
) -> (Points, Points) {
    type Samples<'a> = BTreeMap<&'a str, Vec<f64>>;
    let mut by_speed: BTreeMap<u64, (f64, Samples<'_>, bool)> = BTreeMap::new();
    for run in b.runs.iter().filter(|r| pick(r)) {
        let e = by_speed.entry(run.speed_m_per_s.to_bits()).or_insert((
            run.speed_m_per_s,
            BTreeMap::new(),
            false,
        ));
        if run.status == "ok" {
            if let Some(y) = metric_of(run, key) {
                e.1.entry(run.track.as_str()).or_default().push(y * scale);
            }
        } else {
            e.2 = true;
        }
    }
    let mut pts: Vec<(f64, f64, bool)> = by_speed
        .into_values()
        .map(|(v, tracks, bad)| {
            let y = tracks
                .values()
                .filter_map(|samples| reduce.value(samples))
                .fold(f64::NEG_INFINITY, f64::max);
            (v, y, bad)
        })
        .collect();
    pts.sort_by(|a, c| a.0.total_cmp(&c.0));
    let missing: Vec<f64> = pts.iter().filter(|p| p.2).map(|p| p.0).collect();
    let present: Vec<f64> = pts.iter().filter(|p| !p.2).map(|p| p.0).collect();
    let rug = Rug::from_missing(&missing, &present);
    let points = pts
        .into_iter()
        .filter(|p| p.2 || p.1.is_finite())
        .map(|(x, y, bad)| (x, if bad { f64::NAN } else { y }))
        .collect();
    (points, rug)
}

/// One curve per track class (the characteristic value over seeds) and one row of rug
/// marks: the speeds at which a run on any track class did not complete normally (each curve
/// shows its own gaps).
fn per_track(
    b: &BridgeResult,
    tracks: &[String],
    key: &str,
    scale: f64,
    reduce: Reduce,
) -> (Vec<Curve>, Vec<Rug>) {
    let mut curves = Vec::new();
    for t in tracks {
        let (points, _) = series(b, |r| &r.track == t, key, scale, reduce);
        curves.push(Curve {
            label: format!("track {t}"),
            points,
            style: if b.speeds.len() <= 40 {
                Style::LineDots
            } else {
                Style::Line
            },
        });
    }
    let (_, spans) = series(b, |r| tracks.contains(&r.track), key, scale, reduce);
    let rugs = if spans.is_empty() {
        Vec::new()
    } else {
        vec![Rug { curve: None, spans }]
    };
    (curves, rugs)
}

/// Limit curves of every applied rule checking one of `q`: the limit at each swept speed
/// where the rule applied; "(info)" after the id of a rule that cannot set the verdict. Rules whose limits coincide at every speed are merged into one
/// curve labelled with all their ids.
fn limit_curves(codes: &Codes, b: &BridgeResult, q: &[Quantity]) -> Vec<Curve> {
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    for sv in &b.speeds {
        for v in &sv.verdicts {
            let Some(rule) = codes.rule(&v.rule_id) else {
                continue;
            };
            if !q.contains(&rule.quantity) || rule.quantity.is_spectrum() {
                continue;
            }
            if let Some(l) = v.limit {
                // A rule that cannot set this bridge's verdict (an informative set, or a
                // comfort or environmental rule that does not govern) is labelled so.
                let label = if v.governs {
                    v.rule_id.clone()
                } else {
                    format!("{} (info)", v.rule_id)
                };
                let i = *index.entry(v.rule_id.clone()).or_insert_with(|| {
                    curves.push((label, Vec::new()));
                    curves.len() - 1
                });
                curves[i].1.push((sv.speed_m_per_s, l));
            }
        }
    }
    merge_coinciding(curves)
}

/// One limit curve per distinct set of points: rules whose limits coincide at every speed are
/// drawn once, labelled "A = B" (and with the value when it is constant), so that no limit
/// line hides another.
fn merge_coinciding(curves: Vec<(String, Vec<(f64, f64)>)>) -> Vec<Curve> {
    let mut merged: Vec<(Vec<String>, Points)> = Vec::new();
    for (id, pts) in curves {
        match merged.iter_mut().find(|(_, p)| *p == pts) {
            Some(m) => m.0.push(id),
            None => merged.push((vec![id], pts)),
        }
    }
    merged
        .into_iter()
        .map(|(ids, points)| {
            let value = match points.first() {
                Some(&(_, y)) if points.iter().all(|p| p.1 == y) => format!(" {}", sig(y)),
                _ => String::new(),
            };
            Curve {
                label: format!("{}{value}", ids.join(" = ")),
                points,
                style: Style::Limit,
            }
        })
        .collect()
}

/// Vertical markers of a speed chart: the predicted resonance speeds for n ≤ 4 and for
/// every harmonic the sweep observed, every unmatched observed peak, the proposed and the
/// permissible speed.
fn speed_markers(b: &BridgeResult) -> Vec<Marker> {
    let observed: Vec<u32> = b
        .observed_resonances
        .iter()
        .filter_map(|o| o.matched_n)
        .collect();
    let mut m: Vec<Marker> = b
        .predicted_resonances
        .iter()
        .filter(|p| p.n <= 4 || observed.contains(&p.n))
        .map(|p| Marker {
            x: p.speed_m_per_s,
            label: format!("n={}", p.n),
            kind: MarkerKind::Resonance,
        })
        .collect();
    let mut unmatched: Vec<f64> = b
        .observed_resonances
        .iter()
        .filter(|o| o.matched_n.is_none())
        .map(|o| o.speed_m_per_s)
        .collect();
    unmatched.sort_by(f64::total_cmp);
    unmatched.dedup();
    m.extend(unmatched.into_iter().map(|x| Marker {
        x,
        label: "peak".into(),
        kind: MarkerKind::Resonance,
    }));
    m.push(Marker {
        x: b.proposed_speed_kmh / 3.6,
        label: format!("proposed {} km/h", fixed(b.proposed_speed_kmh, 0)),
        kind: MarkerKind::Proposed,
    });
    if let Some(p) = b.permissible_speed_m_per_s {
        m.push(Marker {
            x: p,
            label: format!("permissible {} km/h", fixed(p * 3.6, 0)),
            kind: MarkerKind::Permissible,
        });
    }
    m
}

fn speed_chart(
    title: String,
    y_label: &str,
    curves: Vec<Curve>,
    rugs: Vec<Rug>,
    markers: Vec<Marker>,
    y_from_zero: bool,
) -> Chart {
    Chart {
        title,
        x_label: "train speed v (m/s)".into(),
        y_label: y_label.into(),
        curves,
        markers,
        rug_label: RUG_LABEL.into(),
        rugs,
        y_from_zero,
        x_kmh: true,
        ..Chart::default()
    }
}

/// The figures of one bridge chapter, re-running the governing case (or, without one, the
/// governing resonance) and the proposed-speed case for the time histories.
#[allow(clippy::too_many_lines)]
pub(crate) fn bridge_figures(
    inp: &Inputs<'_>,
    b: &BridgeResult,
    anchor: &str,
    gov: Option<&RunKey>,
) -> Result<Vec<Figure>> {
    let codes = inp.codes;
    let tracks = &inp.results.settings.tracks;
    let markers = speed_markers(b);
    let mut figs = Vec::new();
    let mut push = |name: &str, caption: String, chart: &Chart| {
        figs.push(Figure {
            caption,
            file: format!("{anchor}-{name}.svg"),
            svg: chart.to_svg(),
        });
    };
    let marks = "Vertical lines: proposed speed (black), permissible speed (green), resonance \
                 speeds v_n = f1·Lc/n (grey dotted, with n).";
    let reduce = Reduce::of(&inp.results.settings);
    let per_seed = reduce.caption();
    // Seed Fig. 8.
    let (curves, rugs) = per_track(b, tracks, "max_midspan_displacement_m", 1e3, reduce);
    push(
        "displacement",
        format!("Maximum midspan displacement versus speed, one curve per track class{per_seed} (seed Fig. 8a). {marks} ×: speeds at which a run lost wheel contact or failed; that track's curve has no value there."),
        &speed_chart(
            format!("{} — maximum midspan displacement", b.id),
            "max midspan displacement (mm)",
            curves,
            rugs,
            markers.clone(),
            true,
        ),
    );
    let (mut acc, rugs) = per_track(
        b,
        tracks,
        "deck_acceleration_filtered_m_per_s2",
        1.0,
        reduce,
    );
    acc.extend(limit_curves(codes, b, &[Quantity::DeckAcceleration]));
    push(
        "acceleration",
        format!("Deck acceleration (EN 1990 A2 filtered peak, the largest over every deck node) versus speed, one curve per track class{per_seed}, with the applied deck-acceleration limits, dashed and labelled (seed Fig. 8b). {marks}"),
        &speed_chart(
            format!("{} — deck acceleration", b.id),
            "deck acceleration (m/s²)",
            acc,
            rugs,
            markers.clone(),
            true,
        ),
    );
    // Seed Fig. 9: time histories and spectra at the governing case and the proposed speed.
    let first = gov.cloned().or_else(|| resonance_run(b));
    let what = if gov.is_some() {
        "the governing case"
    } else {
        "the largest resonance peak (no check fails in the swept range)"
    };
    let mut cases: Vec<(RunKey, String, &str)> = Vec::new();
    if let Some(k) = first.clone() {
        cases.push((k, what.to_string(), "governing"));
    }
    if let Some(k) = proposed_run(b, first.as_ref()) {
        if Some(&k) != first.as_ref() {
            cases.push((k, "the proposed speed".to_string(), "proposed"));
        }
    }
    for (key, what, name) in cases {
        let (run, resp) = crate::assess::rerun(
            inp.inventory,
            inp.overrides,
            &b.id,
            &key.track,
            key.speed_m_per_s,
            key.seed,
        )?;
        let title = format!(
            "{} at {} m/s ({} km/h), track {}{}",
            b.id,
            fixed(key.speed_m_per_s, 2),
            fixed(key.speed_m_per_s * 3.6, 1),
            key.track,
            key.seed.map_or(String::new(), |s| format!(", seed {s}"))
        );
        let (history, spectrum) = match &resp {
            Some(r) => {
                let dt = r.dt_s;
                let h: Vec<(f64, f64)> = r
                    .midspan_displacement_m
                    .iter()
                    .enumerate()
                    .map(|(i, d)| (i as f64 * dt, d * 1e3))
                    .collect();
                let n = r.midspan_displacement_m.len().max(1);
                let mean = r.midspan_displacement_m.iter().sum::<f64>() / n as f64;
                let centred: Vec<f64> = r.midspan_displacement_m.iter().map(|d| d - mean).collect();
                let s = amplitude_spectrum(&centred, dt, Window::Hann)
                    .map(|s| {
                        s.frequency_hz
                            .iter()
                            .zip(&s.amplitude)
                            .filter(|(f, _)| **f > 0.0 && **f <= SPECTRUM_MAX_HZ)
                            .map(|(f, a)| (*f, a * 1e3))
                            .collect::<Vec<_>>()
                    })
                    .unwrap_or_default();
                (plot::decimate(&h, HISTORY_BUCKETS), s)
            }
            None => (Vec::new(), Vec::new()),
        };
        // Where the front axle is over the bearings, and where a wheel lost contact. The
        // run's clock starts with the front axle at the start of the modelled track, or, on an
        // irregular rail, the lead-in before it (`assess` runs every irregular case with it).
        let st = &inp.results.settings;
        let v = key.speed_m_per_s;
        let modelled = if key.track == "none" {
            0.0
        } else {
            st.approach_length_m
        };
        let approach = modelled
            + crate::solver::lead_in_m(
                st.model != "moving-force",
                st.irregularity_class.is_some(),
                -modelled,
                v,
            );
        let mut hmarks = vec![
            Marker {
                x: approach / v,
                label: "entry bearing".into(),
                kind: MarkerKind::Resonance,
            },
            Marker {
                x: (approach + b.span_m) / v,
                label: "exit bearing".into(),
                kind: MarkerKind::Resonance,
            },
        ];
        let mut loss = String::new();
        if let (Some(t), Some(a)) = (run.contact_loss_time_s, run.contact_loss_axle) {
            loss = format!(
                " Red: axle {} lost wheel contact at t = {} s; the bilateral contact model is not physical after it.",
                a + 1,
                fixed(t, 3)
            );
            hmarks.push(Marker {
                x: t,
                label: format!("contact lost, axle {}", a + 1),
                kind: MarkerKind::Event,
            });
        }
        push(
            &format!("history-{name}"),
            format!("Midspan displacement time history at {what} ({title}) (seed Fig. 9a); grey dotted: the front axle over the entry and exit bearings.{loss}"),
            &Chart {
                title: format!("midspan displacement — {title}"),
                x_label: "time t (s)".into(),
                y_label: "midspan displacement (mm)".into(),
                curves: vec![Curve {
                    label: "deck midspan".into(),
                    points: history,
                    style: Style::Line,
                }],
                markers: hmarks,
                grey_label: "front axle over the entry and exit bearings".into(),
                ..Chart::default()
            },
        );
        let lc = inp
            .inventory
            .train(&inp.results.settings.train)
            .map(|t| t.characteristic_length_m(&inp.inventory.vehicles));
        let mut spec_markers = vec![Marker {
            x: b.frequencies_hz[0],
            label: "f1".into(),
            kind: MarkerKind::Event,
        }];
        if let Some(lc) = lc {
            for k in 1..=8u32 {
                let f = f64::from(k) * v / lc;
                if f <= SPECTRUM_MAX_HZ {
                    spec_markers.push(Marker {
                        x: f,
                        label: format!("{k}·v/Lc"),
                        kind: MarkerKind::Resonance,
                    });
                }
            }
        }
        push(
            &format!("spectrum-{name}"),
            "Amplitude spectrum (Hann window) of that time history with its mean removed; red: f1, grey dotted: the dominant frequencies k·v/Lc (seed Fig. 9b).".into(),
            &Chart {
                title: format!("spectrum — {title}"),
                x_label: "frequency (Hz)".into(),
                y_label: "amplitude (mm)".into(),
                curves: vec![Curve {
                    label: "deck midspan, mean removed".into(),
                    points: spectrum,
                    style: Style::Line,
                }],
                markers: spec_markers,
                y_from_zero: true,
                grey_label: "k·v/Lc: dominant frequencies of the coach pattern".into(),
                ..Chart::default()
            },
        );
    }
    // Seed Fig. 10.
    let (mut imp, rugs) = per_track(b, tracks, "impact_factor", 1.0, reduce);
    imp.extend(limit_curves(codes, b, &[Quantity::ImpactFactor]));
    push(
        "impact",
        format!("Impact factor I = (d_dyn − d_sta)/d_sta versus speed, one curve per track class{per_seed}, against the applied code limits, dashed and labelled (\"(info)\": a rule of an informative set, or one that does not govern this bridge); limits that coincide are drawn once with every rule id (seed Fig. 10). {marks}"),
        &speed_chart(
            format!("{} — impact factor", b.id),
            "impact factor I (-)",
            imp,
            rugs,
            markers.clone(),
            true,
        ),
    );
    // Seed Fig. 11: vibration levels and the FTA spectrum.
    let (wk, wk_rug) = series(b, |_| true, "iso2631_wk_level_db", 1.0, reduce);
    let (vlz, _) = series(b, |_| true, "gb10070_vlz_db", 1.0, reduce);
    let mut lev = vec![
        Curve {
            label: "ISO 2631-1 Wk level (max over tracks)".into(),
            points: wk,
            style: Style::Line,
        },
        Curve {
            label: "GB 10070 VLz (max over tracks)".into(),
            points: vlz,
            style: Style::Line,
        },
    ];
    lev.extend(limit_curves(codes, b, &[Quantity::Gb10070Vlz]));
    let refs = zone_limits(codes, b);
    let ref_text = if refs.is_empty() {
        String::new()
    } else {
        format!(
            " Grey dotted, for reference only (zones not declared for this bridge, not checked): {}.",
            refs.iter().map(|c| c.label.as_str()).collect::<Vec<_>>().join(", ")
        )
    };
    lev.extend(refs);
    let rugs = if wk_rug.is_empty() {
        Vec::new()
    } else {
        vec![Rug {
            curve: None,
            spans: wk_rug,
        }]
    };
    push(
        "levels",
        format!("Deck vibration level versus speed: ISO 2631-1 Wk-weighted level and GB 10070 VLz (dB re 1e-6 m/s²), the largest over the track classes{per_seed}, against the applied GB 10070 zone limit (seed Fig. 11a). {marks}{ref_text}"),
        &speed_chart(
            format!("{} — vibration level", b.id),
            "level (dB re 1e-6 m/s²)",
            lev,
            rugs,
            markers.clone(),
            false,
        ),
    );
    if let Some((run, bands)) = b
        .runs
        .iter()
        .filter(|r| r.status == "ok")
        .filter_map(|r| r.metrics.as_ref().map(|m| (r, m)))
        .max_by(|a, c| a.1.fta_max_vdb.total_cmp(&c.1.fta_max_vdb))
        .map(|(r, m)| (r, &m.fta_third_octave_vdb))
    {
        let mut curves = vec![Curve {
            label: format!(
                "deck, {} m/s, track {}",
                fixed(run.speed_m_per_s, 2),
                run.track
            ),
            points: bands.clone(),
            style: Style::LineDots,
        }];
        curves.extend(fta_curves(codes, bands));
        push(
            "fta",
            "FTA 1/3-octave RMS velocity spectrum of the deck at the speed of the highest FTA level (completed runs), against the FTA detailed-analysis criterion curves, dashed and labelled (seed Fig. 11b).".into(),
            &Chart {
                title: format!("{} — FTA 1/3-octave velocity spectrum", b.id),
                x_label: "1/3-octave band centre (Hz)".into(),
                y_label: "velocity level (VdB re 1 µin/s)".into(),
                curves,
                log_x: true,
                ..Chart::default()
            },
        );
    }
    // Seed Fig. 12.
    let (mut wz, rugs) = per_track(b, tracks, "sperling_wz", 1.0, reduce);
    wz.extend(limit_curves(codes, b, &[Quantity::SperlingWz]));
    push(
        "sperling",
        format!("Sperling ride index Wz (worst coach, vertical) versus speed, one curve per track class{per_seed}, against the applied limits; comfort scale: Wz < 1 just noticeable, 2 clearly noticeable, 2.5 more pronounced but not unpleasant, 3 strong, irregular but tolerable, 3.25 very irregular, 3.5 extremely irregular, unpleasant (seed Fig. 12). {marks}"),
        &speed_chart(
            format!("{} — Sperling ride index", b.id),
            "Sperling Wz (-)",
            wz,
            rugs,
            markers,
            true,
        ),
    );
    // Mode shapes.
    if let Some(br) = inp.inventory.bridge(&b.id) {
        let m = modes::bridge_modes(br, 3)?;
        let curves = m
            .shapes
            .iter()
            .zip(&m.frequencies_hz)
            .enumerate()
            .map(|(i, (s, f))| Curve {
                label: format!("mode {} ({} Hz)", i + 1, fixed(*f, 2)),
                points: m.x_m.iter().copied().zip(s.iter().copied()).collect(),
                style: Style::Line,
            })
            .collect();
        push(
            "modes",
            "Bending mode shapes of the bare span (normalised to a maximum of 1).".into(),
            &Chart {
                title: format!("{} — mode shapes", b.id),
                x_label: "position along the span x (m)".into(),
                y_label: "normalised deflection (-)".into(),
                curves,
                ..Chart::default()
            },
        );
    }
    Ok(figs)
}

/// GB 10070 zone limits that were not applied (zone not declared): constant limits drawn for
/// reference over the swept range.
fn zone_limits(codes: &Codes, b: &BridgeResult) -> Vec<Curve> {
    let applied: Vec<&str> = b
        .speeds
        .iter()
        .flat_map(|s| s.verdicts.iter())
        .filter(|v| v.limit.is_some())
        .map(|v| v.rule_id.as_str())
        .collect();
    let (Some(lo), Some(hi)) = (b.speeds.first(), b.speeds.last()) else {
        return Vec::new();
    };
    codes
        .rules()
        .filter(|r| r.quantity == Quantity::Gb10070Vlz && !applied.contains(&r.id.as_str()))
        .filter(|r| r.formula_variables().is_empty())
        .filter_map(|r| {
            let l = r.limit_at(&BTreeMap::new()).ok()?.bounds()[0];
            Some(Curve {
                label: format!("{} {} dB", r.id, sig(l)),
                points: vec![(lo.speed_m_per_s, l), (hi.speed_m_per_s, l)],
                style: Style::Reference,
            })
        })
        .collect()
}

/// FTA detailed-analysis criterion curves at the band centres inside each rule's valid range.
fn fta_curves(codes: &Codes, bands: &[(f64, f64)]) -> Vec<Curve> {
    let mut curves: Vec<Curve> = codes
        .rules()
        .filter(|r| r.quantity == Quantity::FtaThirdOctaveVdb)
        .map(|r| {
            let points = bands
                .iter()
                .filter(|(f, _)| {
                    r.valid
                        .iter()
                        .filter(|v| v.variable == "f_hz")
                        .all(|v| v.contains(*f))
                })
                .filter_map(|&(f, _)| {
                    let inputs = BTreeMap::from([("f_hz".to_string(), f)]);
                    Some((f, r.limit_at(&inputs).ok()?.bounds()[0]))
                })
                .collect();
            Curve {
                label: r.id.clone(),
                points,
                style: Style::Limit,
            }
        })
        .collect();
    // Coinciding curves once, labelled with every id.
    let mut merged: Vec<Curve> = Vec::new();
    for c in curves.drain(..) {
        match merged.iter_mut().find(|m| m.points == c.points) {
            Some(m) => {
                m.label = format!("{} = {}", m.label, c.label);
            }
            None => merged.push(c),
        }
    }
    merged
}

/// The figures comparing the bridges of the inventory: the impact factor of every bridge
/// versus speed (as the seed paper's Fig. 10 panels compare its spans; only up to
/// [`MAX_COMPARISON_CURVES`] bridges), and the proposed and permissible speed of every bridge
/// against its span.
pub(crate) fn comparison(inp: &Inputs<'_>) -> Vec<Figure> {
    let r = inp.results;
    let reduce = Reduce::of(&r.settings);
    let mut figs = Vec::new();
    if r.bridges.len() > 1 && r.bridges.len() <= MAX_COMPARISON_CURVES {
        let mut curves = Vec::new();
        let mut rugs = Vec::new();
        for (i, b) in r.bridges.iter().enumerate() {
            let (points, rug) = series(b, |_| true, "impact_factor", 1.0, reduce);
            curves.push(Curve {
                label: b.id.clone(),
                points,
                style: Style::Line,
            });
            if !rug.is_empty() {
                rugs.push(Rug {
                    curve: Some(i),
                    spans: rug,
                });
            }
        }
        let chart = Chart {
            title: "Impact factor of every bridge (largest over track classes)".into(),
            x_label: "train speed v (m/s)".into(),
            y_label: "impact factor I (-)".into(),
            curves,
            rugs,
            rug_label: RUG_LABEL.into(),
            y_from_zero: true,
            x_kmh: true,
            ..Chart::default()
        };
        figs.push(Figure {
            caption: format!("Impact factor I = (d_dyn − d_sta)/d_sta versus speed, one curve per bridge, the largest over the track classes{} (the seed paper's Fig. 10 compares its spans in panels a–c). ×: a run lost wheel contact or failed at that speed, no value drawn.", reduce.caption()),
            file: "inventory-impact.svg".into(),
            svg: chart.to_svg(),
        });
    }
    let proposed: Vec<(f64, f64)> = r
        .bridges
        .iter()
        .map(|b| (b.span_m, b.proposed_speed_kmh))
        .collect();
    let permissible: Vec<(f64, f64)> = r
        .bridges
        .iter()
        .filter_map(|b| b.permissible_speed_kmh.map(|p| (b.span_m, p)))
        .collect();
    let none: Vec<f64> = r
        .bridges
        .iter()
        .filter(|b| b.permissible_speed_kmh.is_none())
        .map(|b| b.span_m)
        .collect();
    let sort = |mut v: Vec<(f64, f64)>| {
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        v
    };
    let chart = Chart {
        title: "Proposed and permissible speed of every bridge".into(),
        x_label: "span L (m)".into(),
        y_label: "speed (km/h)".into(),
        curves: vec![
            Curve {
                label: "proposed speed".into(),
                points: sort(proposed),
                style: Style::Points,
            },
            Curve {
                label: "permissible speed".into(),
                points: sort(permissible),
                style: Style::Points,
            },
        ],
        rugs: if none.is_empty() {
            Vec::new()
        } else {
            vec![Rug {
                curve: None,
                spans: none.iter().map(|x| (*x, *x)).collect(),
            }]
        },
        rug_label: "× no permissible speed (fails at the lowest swept speed)".into(),
        y_from_zero: true,
        ..Chart::default()
    };
    figs.push(Figure {
        caption: "Proposed and maximum permissible speed of every bridge against its span; a bridge whose permissible speed lies below its proposed speed fails. The permissible speed of a bridge for which every check passes over the whole sweep is the end of the sweep.".into(),
        file: "inventory-speeds.svg".into(),
        svg: chart.to_svg(),
    });
    figs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// EN1991-2-PHI3 and IRAN-IMPACT-OTHER give the same limit at every speed of the seed
    /// spans (issue 26: "coinciding limit lines hide each other"): one line, both ids.
    #[test]
    fn coinciding_limits_are_one_line_with_every_id() {
        let a: Vec<(f64, f64)> = vec![(40.0, 0.1774), (50.0, 0.1774)];
        let b: Vec<(f64, f64)> = vec![(40.0, 0.2404), (44.4, 0.2404)];
        let c = merge_coinciding(vec![
            ("EN1991-2-PHI3".into(), a.clone()),
            ("AASHTO-IMPACT".into(), b),
            ("IRAN-IMPACT-OTHER".into(), a),
        ]);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].label, "EN1991-2-PHI3 = IRAN-IMPACT-OTHER 0.1774");
        assert_eq!(c[1].label, "AASHTO-IMPACT 0.2404");
        // A limit that varies with speed is labelled without a value.
        let v = merge_coinciding(vec![("X".into(), vec![(1.0, 1.0), (2.0, 2.0)])]);
        assert_eq!(v[0].label, "X");
    }
}
