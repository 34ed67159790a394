//! How much the inputs the seed paper leaves open move the headline results
//! (`docs/sensitivity.md`, `spancheck selftest --sensitivity`).
//!
//! # What is run
//!
//! The coupled model (ten LHB coaches, 10-DOF each) on one span and track class of the seed
//! inventory, with the inventory's irregularity class, at two speeds:
//!
//! * the **governing resonance speed**: every predicted resonance v_n = f1·Lc/n
//!   (n ≤ [`crate::assess::MAX_HARMONIC`]) inside the inventory's sweep range is refined over
//!   v_n·(1 + k/100), k = −3 … 3 (the rule `assess` uses), with the baseline settings; the speed
//!   with the largest midspan displacement governs;
//! * when a wheel loses contact at that speed (the linear, bilateral contact makes the rest of
//!   such a run unphysical), also the **strongest resonance without contact loss**;
//! * the bridge's **proposed speed** (its own, else the `[sweep]` default).
//!
//! At both speeds the baseline (the inventory as shipped, irregularity seed 1) is rerun with
//! one setting changed at a time ([`Knob`]), and with irregularity seeds 1–10. Every run is a
//! full [`crate::simulate::run`]; the runs execute in parallel (rayon) and are collected in
//! order, so the numbers do not depend on the number of threads.
//!
//! The headline results ([`Headline`]) are those the verdicts turn on: maximum midspan
//! displacement, impact factor (seed Eq. 15), EN 1990 filtered deck acceleration and Sperling
//! Wz of the worst coach.

use std::fmt::Write as _;
use std::time::Duration;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::fe::modes::bridge_modes;
use crate::model::{Inventory, TrackFoundationBasis};
use crate::signal::irregularity::IrregularityConfig;
use crate::simulate::{self, pick_bridge, pick_track, pick_train, Request};
use crate::solver::vehicle::VehicleModel;

/// The command that regenerates `docs/sensitivity.md`.
pub const COMMAND: &str =
    "cargo run --release -- selftest --sensitivity --report docs/sensitivity.md";

/// Bridge, track class and seeds of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    /// Bridge id (default `IR-25.28`, the middle seed span).
    pub bridge_id: String,
    /// Track class id (default `R2`).
    pub track_id: String,
    /// Irregularity seeds of the seed band; the first is the baseline's (default 1–10).
    pub seeds: Vec<u64>,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            bridge_id: "IR-25.28".into(),
            track_id: "R2".into(),
            seeds: (1..=10).collect(),
        }
    }
}

/// One setting changed from the baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Knob {
    /// `[analysis] approach_length_m`, m.
    Approach(f64),
    /// The track's per-support values read per metre of one rail (k = k_support N/m²), or,
    /// with `per_track`, per metre of track shared by both rails (k = k_support/2 per rail).
    FoundationPerMetre {
        /// Shared by both rails.
        per_track: bool,
    },
    /// Rail mass per length, kg/m per rail.
    RailMass(f64),
    /// Rail second moment of area scaled by this factor.
    RailSecondMomentScale(f64),
    /// Deck (and rail) element length, m.
    ElementLength(f64),
    /// Time step, s.
    Dt(f64),
}

/// Density of rail steel, kg/m³ (the inventory's rail mass is 7.725e-3 m² at this density).
const RAIL_STEEL_KG_PER_M3: f64 = 7850.0;
/// The rail area of seed Table 3 part B, m² (impossible for a rail; docs/model.md §6).
const TABLE3_RAIL_AREA_M2: f64 = 1.218;

/// The variants of the study: (parameter, knob), one setting changed at a time.
#[must_use]
pub fn variants() -> Vec<(&'static str, Knob)> {
    vec![
        ("approach length", Knob::Approach(20.0)),
        ("approach length", Knob::Approach(60.0)),
        (
            "foundation basis",
            Knob::FoundationPerMetre { per_track: false },
        ),
        (
            "foundation basis",
            Knob::FoundationPerMetre { per_track: true },
        ),
        (
            "rail section",
            Knob::RailMass(RAIL_STEEL_KG_PER_M3 * TABLE3_RAIL_AREA_M2),
        ),
        ("rail section", Knob::RailSecondMomentScale(0.75)),
        ("element size", Knob::ElementLength(0.25)),
        ("element size", Knob::ElementLength(0.125)),
        ("element size", Knob::ElementLength(1.0)),
        ("time step", Knob::Dt(5e-4)),
        ("time step", Knob::Dt(2.5e-4)),
        ("time step", Knob::Dt(2e-3)),
    ]
}

/// What a variant sets, in words, with the values it produces on the study's track.
fn describe(knob: Knob, varied: &Inventory, cfg: &StudyConfig) -> String {
    let track = varied.track(&cfg.track_id);
    match knob {
        Knob::Approach(a) => format!("{a} m per side"),
        Knob::Dt(dt) => format!("{} ms", dt * 1e3),
        Knob::ElementLength(h) => format!("{h} m"),
        Knob::FoundationPerMetre { per_track } => {
            let k = track.map_or(f64::NAN, |t| t.beam_foundation().0 / f64::from(t.rails));
            format!(
                "Table 4 read per metre of {} (k = {k:.3e} N/m² per rail)",
                if per_track {
                    "track, shared by the rails"
                } else {
                    "one rail"
                }
            )
        }
        Knob::RailMass(m) => format!(
            "Table 3 rail area as printed: {TABLE3_RAIL_AREA_M2} m² × {RAIL_STEEL_KG_PER_M3} \
             kg/m³ = {m:.0} kg/m per rail"
        ),
        Knob::RailSecondMomentScale(f) => format!(
            "rail I × {f} = {:.3e} m⁴ (a lighter-rail bracket, not a catalogue section)",
            track.map_or(f64::NAN, |t| t.rail_second_moment_m4)
        ),
    }
}

/// The results the verdicts turn on, from one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Headline {
    /// Maximum midspan displacement, m (positive downward).
    pub max_midspan_displacement_m: f64,
    /// Impact factor (d_dyn − d_sta)/d_sta.
    pub impact_factor: f64,
    /// EN 1990 A2 filtered peak deck acceleration, m/s².
    pub deck_acceleration_m_per_s2: f64,
    /// Sperling Wz of the worst coach.
    pub sperling_wz: f64,
    /// A wheel lost contact during the run (results after it are not physical).
    pub contact_lost: bool,
}

impl Headline {
    fn values(&self) -> [f64; 4] {
        [
            self.max_midspan_displacement_m * 1e3,
            self.impact_factor,
            self.deck_acceleration_m_per_s2,
            self.sperling_wz,
        ]
    }
}

/// One variant at both speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// The parameter the paper leaves open.
    pub parameter: &'static str,
    /// The value tried.
    pub label: String,
    /// At each of [`Study::speeds`], in order.
    pub at: Vec<Headline>,
}

/// A speed the study evaluates.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySpeed {
    /// What it is ("governing resonance", …).
    pub name: String,
    /// Column tag in the summary table.
    pub tag: &'static str,
    /// Speed, m/s.
    pub speed_m_per_s: f64,
}

/// One point of the governing-resonance search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResonanceCandidate {
    /// Harmonic n.
    pub n: u32,
    /// Predicted f1·Lc/n, m/s.
    pub predicted_m_per_s: f64,
    /// Speed of the largest displacement within ±3 %, m/s.
    pub peak_m_per_s: f64,
    /// That displacement, m.
    pub max_midspan_displacement_m: f64,
    /// A wheel lost contact in that run.
    pub contact_lost: bool,
}

/// The whole study.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Settings.
    pub config: StudyConfig,
    /// Train id.
    pub train_id: String,
    /// FRA class of the irregularity.
    pub fra_class: u8,
    /// Bare-span f1, Hz.
    pub f1_hz: f64,
    /// Coach length Lc, m.
    pub lc_m: f64,
    /// The resonance search.
    pub candidates: Vec<ResonanceCandidate>,
    /// The speeds evaluated: the governing resonance, the strongest resonance without contact
    /// loss if that differs, the proposed speed.
    pub speeds: Vec<StudySpeed>,
    /// The baseline (seed = first of `config.seeds`).
    pub baseline: Variant,
    /// One setting changed at a time.
    pub variants: Vec<Variant>,
    /// The baseline at every seed of `config.seeds`.
    pub seeds: Vec<Variant>,
    /// The baseline settings, in words (from the inventory).
    pub baseline_settings: String,
    /// Foundation stiffness of the inventory's track classes relative to the study's:
    /// (smallest, largest).
    pub track_range: (f64, f64),
    /// Coupled runs made.
    pub runs: usize,
}

fn apply(inv: &mut Inventory, cfg: &StudyConfig, knob: Knob) -> Result<()> {
    let missing =
        |what: &str, id: &str| Error::Usage(format!("the inventory has no {what} {id:?}"));
    match knob {
        Knob::Approach(a) => inv.analysis.approach_length_m = a,
        Knob::Dt(dt) => inv.analysis.dt_s = dt,
        Knob::ElementLength(h) => {
            inv.bridges
                .iter_mut()
                .find(|b| b.id == cfg.bridge_id)
                .ok_or_else(|| missing("[[bridge]]", &cfg.bridge_id))?
                .element_length_m = h;
        }
        Knob::FoundationPerMetre { .. } | Knob::RailMass(_) | Knob::RailSecondMomentScale(_) => {
            let t = inv
                .tracks
                .iter_mut()
                .find(|t| t.id == cfg.track_id)
                .ok_or_else(|| missing("[[track]]", &cfg.track_id))?;
            match knob {
                Knob::RailMass(m) => t.rail_mass_per_length_kg_per_m = m,
                Knob::RailSecondMomentScale(f) => t.rail_second_moment_m4 *= f,
                Knob::FoundationPerMetre { per_track } => {
                    let TrackFoundationBasis::PerSupport {
                        stiffness_n_per_m,
                        damping_n_s_per_m,
                        ..
                    } = t.basis
                    else {
                        return Err(Error::Usage(format!(
                            "track {:?}: the foundation-basis variants need per-support values",
                            t.id
                        )));
                    };
                    let share = if per_track {
                        1.0 / f64::from(t.rails)
                    } else {
                        1.0
                    };
                    t.basis = TrackFoundationBasis::PerMetre {
                        stiffness_n_per_m2: stiffness_n_per_m * share,
                        damping_n_s_per_m2: damping_n_s_per_m * share,
                    };
                }
                _ => unreachable!("outer match arm"),
            }
        }
    }
    Ok(())
}

/// One job: an inventory variant at one speed and seed.
struct Job<'a> {
    inventory: &'a Inventory,
    speed_m_per_s: f64,
    seed: u64,
}

fn run_jobs(
    jobs: &[Job<'_>],
    cfg: &StudyConfig,
    train_id: &str,
    fra_class: u8,
    done: &std::sync::atomic::AtomicUsize,
    total: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Headline>> {
    jobs.par_iter()
        .map(|j| {
            let req = Request {
                inventory: j.inventory,
                bridge_id: &cfg.bridge_id,
                train_id: Some(train_id),
                speed_m_per_s: j.speed_m_per_s,
                dt_s: None,
                model: VehicleModel::Coach,
                track: Some(&cfg.track_id),
                irregularity: Some(IrregularityConfig {
                    fra_class,
                    seed: j.seed,
                    ..IrregularityConfig::default()
                }),
            };
            let (s, _) = simulate::run(&req)?;
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, total);
            Ok(Headline {
                max_midspan_displacement_m: s.max_midspan_displacement_m,
                impact_factor: s.impact_factor,
                deck_acceleration_m_per_s2: s.deck_acceleration_filtered_m_per_s2,
                sperling_wz: s.sperling_wz.unwrap_or(f64::NAN),
                contact_lost: s.contact_lost,
            })
        })
        .collect()
}

/// Runs the study. `progress` is called (from any thread) after every run with the runs done
/// and the total known so far.
///
/// # Errors
/// Unknown ids, a track without per-support values, a run that fails or diverges.
pub fn run(
    inv: &Inventory,
    cfg: &StudyConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Study> {
    let bridge = pick_bridge(inv, &cfg.bridge_id)?;
    pick_track(inv, Some(&cfg.track_id))?;
    let train = pick_train(inv, inv.sweep.train.as_deref())?;
    let fra_class = inv.sweep.irregularity_class.unwrap_or(6);
    let &base_seed = cfg
        .seeds
        .first()
        .ok_or_else(|| Error::Usage("the sensitivity study needs at least one seed".into()))?;
    let f1 = bridge_modes(bridge, 1)?.frequencies_hz[0];
    let lc = train.characteristic_length_m(&inv.vehicles);
    let proposed = bridge
        .proposed_speed_kmh
        .or(inv.sweep.proposed_speed_kmh)
        .ok_or_else(|| Error::Usage(format!("bridge {}: no proposed speed", bridge.id)))?
        / 3.6;
    let (lo, hi) = (inv.sweep.speed_min_m_per_s, inv.sweep.speed_max_m_per_s);
    let done = std::sync::atomic::AtomicUsize::new(0);

    // 1. The governing resonance.
    let mut window = Vec::new();
    for n in 1..=crate::assess::MAX_HARMONIC {
        let v_n = f1 * lc / f64::from(n);
        if !(lo..=hi).contains(&v_n) {
            continue;
        }
        for k in -3..=3 {
            let v = (v_n * (1.0 + f64::from(k) / 100.0) * 1000.0).round() / 1000.0;
            if (lo..=hi).contains(&v) {
                window.push((n, v_n, v));
            }
        }
    }
    let n_variants = variants().len();
    let estimate = window.len() + 3 * (n_variants + cfg.seeds.len());
    let jobs: Vec<Job<'_>> = window
        .iter()
        .map(|&(_, _, v)| Job {
            inventory: inv,
            speed_m_per_s: v,
            seed: base_seed,
        })
        .collect();
    let scan = run_jobs(&jobs, cfg, &train.id, fra_class, &done, estimate, progress)?;
    let mut candidates: Vec<ResonanceCandidate> = Vec::new();
    for (&(n, v_n, v), h) in window.iter().zip(&scan) {
        let w = h.max_midspan_displacement_m;
        match candidates.iter_mut().find(|c| c.n == n) {
            Some(c) if w > c.max_midspan_displacement_m => {
                c.peak_m_per_s = v;
                c.max_midspan_displacement_m = w;
                c.contact_lost = h.contact_lost;
            }
            Some(_) => {}
            None => candidates.push(ResonanceCandidate {
                n,
                predicted_m_per_s: v_n,
                peak_m_per_s: v,
                max_midspan_displacement_m: w,
                contact_lost: h.contact_lost,
            }),
        }
    }
    let strongest = |keep_contact: bool| {
        candidates
            .iter()
            .filter(|c| !(keep_contact && c.contact_lost))
            .max_by(|a, b| {
                a.max_midspan_displacement_m
                    .total_cmp(&b.max_midspan_displacement_m)
            })
    };
    let governing = strongest(false)
        .ok_or_else(|| Error::Usage("no predicted resonance inside the sweep range".into()))?;
    let mut speeds = vec![StudySpeed {
        name: format!("governing resonance (n = {})", governing.n),
        tag: "res.",
        speed_m_per_s: governing.peak_m_per_s,
    }];
    if governing.contact_lost {
        if let Some(c) = strongest(true) {
            speeds.push(StudySpeed {
                name: format!("strongest resonance without contact loss (n = {})", c.n),
                tag: "res. kept",
                speed_m_per_s: c.peak_m_per_s,
            });
        }
    }
    speeds.push(StudySpeed {
        name: "proposed speed".into(),
        tag: "prop.",
        speed_m_per_s: proposed,
    });

    // 2. Baseline, variants and seeds at both speeds.
    let mut inventories: Vec<(&'static str, String, Inventory, u64)> =
        vec![("baseline", "as shipped".into(), inv.clone(), base_seed)];
    for (parameter, knob) in variants() {
        let mut v = inv.clone();
        apply(&mut v, cfg, knob)?;
        let label = describe(knob, &v, cfg);
        inventories.push((parameter, label, v, base_seed));
    }
    for &seed in &cfg.seeds[1..] {
        inventories.push(("seed", format!("seed {seed}"), inv.clone(), seed));
    }
    let jobs: Vec<Job<'_>> = inventories
        .iter()
        .flat_map(|(_, _, v, seed)| {
            speeds.iter().map(|s| Job {
                inventory: v,
                speed_m_per_s: s.speed_m_per_s,
                seed: *seed,
            })
        })
        .collect();
    let out = run_jobs(&jobs, cfg, &train.id, fra_class, &done, estimate, progress)?;
    let mut all: Vec<Variant> = inventories
        .iter()
        .zip(out.chunks(speeds.len()))
        .map(|((parameter, label, _, _), h)| Variant {
            parameter,
            label: label.clone(),
            at: h.to_vec(),
        })
        .collect();
    let seeds_rest = all.split_off(1 + n_variants);
    let variants = all.split_off(1);
    let baseline = all.remove(0);
    let mut seeds = vec![Variant {
        parameter: "seed",
        label: format!("seed {base_seed}"),
        ..baseline.clone()
    }];
    seeds.extend(seeds_rest);
    let track = pick_track(inv, Some(&cfg.track_id))?
        .ok_or_else(|| Error::Usage("the sensitivity study needs a track class".into()))?;
    let k_base = track.beam_foundation().0;
    let track_range = inv
        .tracks
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), t| {
            let k = t.beam_foundation().0 / k_base;
            (lo.min(k), hi.max(k))
        });
    let basis = match track.basis {
        TrackFoundationBasis::PerSupport {
            stiffness_n_per_m,
            damping_n_s_per_m,
            spacing_m,
        } => format!(
            "Table 4 per rail seat ({stiffness_n_per_m:.3e} N/m, {damping_n_s_per_m:.3e} \
             N·s/m) smeared over {spacing_m} m sleeper spacing"
        ),
        TrackFoundationBasis::PerMetre {
            stiffness_n_per_m2,
            damping_n_s_per_m2,
        } => format!(
            "foundation {stiffness_n_per_m2:.3e} N/m² and {damping_n_s_per_m2:.3e} N·s/m² per rail"
        ),
    };
    let baseline_settings = format!(
        "{} m approaches, {basis}, {} rails of I = {:.4e} m⁴ and {} kg/m each, {} m \
         elements, dt = {} ms",
        inv.analysis.approach_length_m,
        track.rails,
        track.rail_second_moment_m4,
        track.rail_mass_per_length_kg_per_m,
        bridge.element_length_m,
        inv.analysis.dt_s * 1e3,
    );
    Ok(Study {
        baseline_settings,
        track_range,
        config: cfg.clone(),
        train_id: train.id.clone(),
        fra_class,
        f1_hz: f1,
        lc_m: lc,
        candidates,
        speeds,
        baseline,
        variants,
        seeds,
        runs: done.into_inner(),
    })
}

const METRICS: [(&str, &str); 4] = [
    ("max w", "mm"),
    ("I", "-"),
    ("deck acc.", "m/s²"),
    ("Wz", "-"),
];

/// The change from the baseline: relative (%) for displacement, acceleration and Wz;
/// absolute for the impact factor, which is itself a relative quantity near zero at low
/// speed.
fn change(metric: usize, value: f64, base: f64) -> f64 {
    if metric == 1 {
        value - base
    } else {
        100.0 * (value - base) / base
    }
}

fn fmt_change(metric: usize, d: f64) -> String {
    if metric == 1 {
        format!("{d:+.3}")
    } else {
        format!("{d:+.1} %")
    }
}

fn fmt_value(metric: usize, x: f64) -> String {
    match metric {
        0 => format!("{x:.3}"),
        1 => format!("{x:.3}"),
        2 => format!("{x:.3}"),
        _ => format!("{x:.2}"),
    }
}

impl Study {
    /// Seed band at speed `k`: per metric (min, max).
    fn seed_band(&self, k: usize) -> [(f64, f64); 4] {
        std::array::from_fn(|m| {
            self.seeds
                .iter()
                .map(|v| v.at[k].values()[m])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                })
        })
    }

    /// `docs/sensitivity.md`. `elapsed` is the measured wall time of the study, if known.
    #[must_use]
    pub fn to_markdown(&self, elapsed: Option<Duration>) -> String {
        let c = &self.config;
        let mut s = String::new();
        let _ = writeln!(s, "# Sensitivity to what the seed paper leaves open\n");
        let _ = write!(
            s,
            "Every number below was produced by `{COMMAND}` ({} coupled runs",
            self.runs
        );
        match elapsed {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "; {:.1} min wall time on the 2-core project machine, shared with other \
                     builds, when this file was written).\n",
                    t.as_secs_f64() / 60.0
                );
            }
            None => s.push_str(").\n\n"),
        }
        let _ = writeln!(
            s,
            "**Case.** Span {} (seed Table 3; bare-span f1 = {:.3} Hz), track class {} (seed \
             Table 4), train {} as ten 10-DOF coaches (Lc = {:.1} m), FRA class {} \
             irregularity. {} is the track class of the verification cases (`WINKLER`, \
             `COACH-STATIC` in docs/verification.md); the inventory's track classes span \
             {:.2}–{:.2} × its foundation stiffness, for comparison with the \
             foundation-basis variants. **Baseline:** the inventory as shipped \
             (`bridges/indian-railways.toml`: {}), irregularity {}. One setting is changed at \
             a time.\n",
            c.bridge_id,
            self.f1_hz,
            c.track_id,
            self.train_id,
            self.lc_m,
            self.fra_class,
            c.track_id,
            self.track_range.0,
            self.track_range.1,
            self.baseline_settings,
            self.seeds
                .first()
                .map_or(String::new(), |v| v.label.clone()),
        );
        let _ = writeln!(
            s,
            "**Headline results:** max w = maximum deck midspan displacement (mm, down), I = \
             impact factor (d_dyn − d_sta)/d_sta (seed Eq. 15), deck acc. = EN 1990 A2 \
             filtered peak deck acceleration (m/s²), Wz = Sperling index of the worst coach. \
             Changes are relative to the baseline in %, except for I, whose change is \
             absolute (I itself is a relative quantity). † marks a run in which a wheel lost \
             contact (the bilateral contact makes what follows unphysical; docs/model.md §5). \
             Wz and the other comfort metrics are taken per coach over its window on the \
             bridge ± 20 m (docs/model.md §10); since the ends of the modelled track are \
             hidden from the vehicles and the lead-in is tied to the carbody's settling time \
             (docs/model.md §6, §7), the approach length moves Wz by at most 2.4 % over 72 \
             cases, under 2 % in 70 of them (docs/model.md §13.8). \
             Each variant runs at the baseline's speeds, not at its own resonance.\n"
        );

        // Governing resonance.
        let _ = writeln!(
            s,
            "## Speeds\n\nEvery v_n = f1·Lc/n (n ≤ {}) inside the sweep range, refined over \
             ±3 % in 1 % steps as `assess` does, baseline settings:\n",
            crate::assess::MAX_HARMONIC
        );
        s.push_str(
            "| n | f1·Lc/n (m/s) | peak in ±3 % (m/s) | max w (mm) | contact |\n\
             |---:|---:|---:|---:|---|\n",
        );
        for k in &self.candidates {
            let _ = writeln!(
                s,
                "| {} | {:.2} | {:.2} | {:.3} | {} |",
                k.n,
                k.predicted_m_per_s,
                k.peak_m_per_s,
                k.max_midspan_displacement_m * 1e3,
                if k.contact_lost { "lost †" } else { "kept" }
            );
        }
        s.push_str("\nEvaluated:\n\n");
        for sp in &self.speeds {
            let _ = writeln!(
                s,
                "- {}: **{:.2} m/s ({:.1} km/h)**",
                sp.name,
                sp.speed_m_per_s,
                sp.speed_m_per_s * 3.6
            );
        }

        // Summary: largest change per parameter.
        s.push_str(
            "\n## Summary: largest change per parameter\n\nThe largest change over the \
             variants of each parameter (signed, from the baseline); for the seed, the band \
             (max − min) over the seeds, as a share of the baseline (absolute for I).\n\n",
        );
        s.push_str("| parameter |");
        for sp in &self.speeds {
            for (m, _) in METRICS {
                let _ = write!(s, " {m} @ {} |", sp.tag);
            }
        }
        s.push_str("\n|---|");
        s.push_str(&"---:|".repeat(4 * self.speeds.len()));
        s.push('\n');
        let mut parameters: Vec<&str> = Vec::new();
        for v in &self.variants {
            if !parameters.contains(&v.parameter) {
                parameters.push(v.parameter);
            }
        }
        for p in &parameters {
            let _ = write!(s, "| {p} |");
            for k in 0..self.speeds.len() {
                let base = self.baseline.at[k].values();
                for (m, &b) in base.iter().enumerate() {
                    let worst = self
                        .variants
                        .iter()
                        .filter(|v| v.parameter == *p)
                        .map(|v| change(m, v.at[k].values()[m], b))
                        .max_by(|x, y| x.abs().total_cmp(&y.abs()))
                        .unwrap_or(f64::NAN);
                    let _ = write!(s, " {} |", fmt_change(m, worst));
                }
            }
            s.push('\n');
        }
        let _ = write!(
            s,
            "| irregularity seed ({} seeds, band) |",
            self.seeds.len()
        );
        for k in 0..self.speeds.len() {
            let base = self.baseline.at[k].values();
            for (m, (lo, hi)) in self.seed_band(k).into_iter().enumerate() {
                let cell = if m == 1 {
                    format!("{:.3}", hi - lo)
                } else {
                    format!("{:.1} %", 100.0 * (hi - lo) / base[m])
                };
                let _ = write!(s, " {cell} |");
            }
        }
        s.push('\n');

        // Per speed: every variant.
        for (k, sp) in self.speeds.iter().enumerate() {
            let _ = writeln!(
                s,
                "\n## At the {}, {:.2} m/s ({:.1} km/h)\n",
                sp.name,
                sp.speed_m_per_s,
                sp.speed_m_per_s * 3.6
            );
            s.push_str("| parameter | variant |");
            for (m, unit) in METRICS {
                let _ = write!(s, " {m} ({unit}) | change |");
            }
            s.push_str("\n|---|---|");
            s.push_str(&"---:|".repeat(8));
            s.push('\n');
            let base = self.baseline.at[k].values();
            let row = |s: &mut String, v: &Variant, show_change: bool| {
                let h = v.at[k];
                let _ = write!(
                    s,
                    "| {} | {}{} |",
                    v.parameter,
                    v.label,
                    if h.contact_lost { " †" } else { "" }
                );
                for (m, x) in h.values().into_iter().enumerate() {
                    let d = if show_change {
                        fmt_change(m, change(m, x, base[m]))
                    } else {
                        "—".into()
                    };
                    let _ = write!(s, " {} | {} |", fmt_value(m, x), d);
                }
                s.push('\n');
            };
            row(&mut s, &self.baseline, false);
            for v in &self.variants {
                row(&mut s, v, true);
            }
            for v in self.seeds.iter().skip(1) {
                row(&mut s, v, true);
            }
            let _ = write!(s, "| seed | band over {} seeds |", self.seeds.len());
            for (m, (lo, hi)) in self.seed_band(k).into_iter().enumerate() {
                let _ = write!(s, " {} – {} | |", fmt_value(m, lo), fmt_value(m, hi));
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::inventory;

    fn seed() -> Inventory {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("bridges")
            .join("indian-railways.toml");
        inventory::load(&path).expect("seed inventory loads")
    }

    #[test]
    fn every_knob_changes_only_its_setting() {
        let base = seed();
        let cfg = StudyConfig::default();
        let k_base = base.track("R2").unwrap().beam_foundation().0;
        for (parameter, knob) in variants() {
            let mut v = base.clone();
            apply(&mut v, &cfg, knob).unwrap();
            assert_ne!(
                format!("{v:?}"),
                format!("{base:?}"),
                "{parameter}: {knob:?} changed nothing"
            );
            let t = v.track("R2").unwrap();
            match knob {
                Knob::Approach(a) => assert_eq!(v.analysis.approach_length_m, a),
                Knob::Dt(dt) => assert_eq!(v.analysis.dt_s, dt),
                Knob::ElementLength(h) => {
                    assert_eq!(v.bridge("IR-25.28").unwrap().element_length_m, h);
                }
                Knob::RailMass(m) => assert_eq!(t.rail_mass_per_length_kg_per_m, m),
                Knob::RailSecondMomentScale(f) => assert!(
                    (t.rail_second_moment_m4 - f * 3.217e-5).abs() < 1e-15,
                    "{}",
                    t.rail_second_moment_m4
                ),
                Knob::FoundationPerMetre { per_track } => {
                    // Per support over 0.6 m → per metre: k falls to 0.6 (or 0.3 shared).
                    let want = if per_track { 0.3 } else { 0.6 };
                    let ratio = t.beam_foundation().0 / k_base;
                    assert!((ratio - want).abs() < 1e-12, "{ratio}");
                }
            }
            // The other bridges and tracks are untouched.
            assert_eq!(v.bridge("IR-19.4"), base.bridge("IR-19.4"));
            assert_eq!(v.track("R1"), base.track("R1"));
        }
    }

    #[test]
    fn unknown_ids_are_usage_errors() {
        let mut inv = seed();
        let cfg = StudyConfig {
            bridge_id: "nope".into(),
            ..StudyConfig::default()
        };
        assert!(matches!(
            apply(&mut inv, &cfg, Knob::ElementLength(0.25)),
            Err(Error::Usage(_))
        ));
        assert!(matches!(run(&inv, &cfg, &|_, _| {}), Err(Error::Usage(_))));
    }
}
