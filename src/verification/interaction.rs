//! Cases with wheels: the rail on its foundation (Winkler), the coach standing still, sprung
//! masses crossing a beam (Yang & Yau; Cantero's VBI-2D set).

use super::{bridge, track, Case, CaseError, Row, Subject, Tolerance};
use crate::analytical::{
    sprung_mass_response, time_grid, BeamProps, Irregularity, SprungMass, SprungMassOptions,
    SprungMassResponse, VehicleRun, WinklerBeam,
};
use crate::fe::Structure;
use crate::model::{Bridge, TrackClass, Train, TrainCoach, GRAVITY_M_PER_S2};
use crate::solver::coupled::{CoupledSystem, StaticState};
use crate::solver::profile::{RailProfile, Ramp, Smooth};
use crate::solver::vehicle::Consist;
use crate::solver::Newmark;

/// The production time step of the coupled solver, s (seed §2.3).
const DT_S: f64 = 1e-3;

fn newmark() -> Newmark {
    Newmark {
        dt_s: DT_S,
        beta: 0.25,
        gamma: 0.5,
    }
}

/// An undamped, pinned–pinned benchmark deck with the production 0.5 m elements.
fn benchmark_deck(id: &str, span_m: f64, e_pa: f64, i_m4: f64, m_kg_per_m: f64) -> Bridge {
    Bridge {
        id: id.into(),
        name: None,
        span_m,
        youngs_modulus_pa: e_pa,
        second_moment_m4: i_m4,
        mass_per_length_kg_per_m: m_kg_per_m,
        damping_ratio: 0.0,
        element_length_m: 0.5,
        ..Default::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Winkler

/// Where the Winkler load stands, m: 30 m (≈ 47/β) before the bearing and 20 m (31/β) from
/// the stiffened transition zone that ends 10 m before the pinned far end of a 60 m approach,
/// so the modelled rail is an infinite beam there to e^(−31) ≈ 3e-14.
const WINKLER_X_M: f64 = -30.0;
/// Approach length of the Winkler case, m.
const WINKLER_APPROACH_M: f64 = 60.0;
/// Mass of the sprung mass standing on the rail, kg (on a 1e6 N/m spring, massless contact).
const WINKLER_MASS_KG: f64 = 10_000.0;
/// Distances from the load at which the deflected shape is compared, m.
const WINKLER_SHAPE_DX_M: [f64; 7] = [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0];

/// A sprung mass standing on the rail over the approach, and the Winkler solution there.
#[derive(Debug, Clone)]
pub struct WinklerStatic {
    /// The structure (deck, rail on its foundation, `WINKLER_APPROACH_M` approaches).
    pub structure: Structure,
    /// The static equilibrium of the sprung mass standing at [`Self::load_x_m`].
    pub state: StaticState,
    /// The infinite beam on a Winkler foundation with the rail beam's EI and foundation k.
    pub winkler: WinklerBeam,
    /// Position of the load, m.
    pub load_x_m: f64,
    /// Weight of the sprung mass, N.
    pub weight_n: f64,
}

impl WinklerStatic {
    /// FE rail deflection at `dx` from the load, m.
    #[must_use]
    pub fn rail_deflection_m(&self, dx_m: f64) -> f64 {
        self.structure.rail.as_ref().map_or(f64::NAN, |r| {
            r.value_at(self.load_x_m + dx_m, &self.state.structure_u)
        })
    }

    /// Winkler deflection at `dx` from the load under the FE contact force, m.
    #[must_use]
    pub fn winkler_deflection_m(&self, dx_m: f64) -> f64 {
        self.winkler
            .deflection_m(self.state.contact_force_n[0], dx_m)
    }
}

/// A 10 t sprung mass standing on the rail of `track` over the approach of `deck`, with
/// rail elements of `element_length_m` (deck and rail share nodes).
///
/// # Errors
/// An engine or reference failure.
pub fn winkler_static(
    deck: &Bridge,
    track: &TrackClass,
    element_length_m: f64,
) -> Result<WinklerStatic, CaseError> {
    let b = Bridge {
        element_length_m,
        ..deck.clone()
    };
    let structure = Structure::with_track(&b, track, WINKLER_APPROACH_M)?;
    let mut consist = Consist::empty();
    consist.push_sprung_mass(0.0, WINKLER_MASS_KG, 1e6, 0.0);
    let state = CoupledSystem::static_state(&structure, &consist, WINKLER_X_M)?;
    let (k, _) = track.beam_foundation();
    let winkler = WinklerBeam::new(track.beam_flexural_rigidity_n_m2(), k)?;
    Ok(WinklerStatic {
        structure,
        state,
        winkler,
        load_x_m: WINKLER_X_M,
        weight_n: WINKLER_MASS_KG * GRAVITY_M_PER_S2,
    })
}

pub(super) const WINKLER: Case = Case {
    id: "WINKLER",
    title: "Static wheel on the rail over the approach (track R2)",
    subject: Subject::Engine,
    about: "A 10 t sprung mass stands on the two-rail beam of track R2 (EI = 2·210e9·3.217e-5 \
            N·m², k = 2·94e6/0.6 N/m², β = 1.55 1/m) 30 m before the bearing of the 25.28 m \
            span, with 60 m approaches, so the rail is an infinite beam there to 3e-14. \
            Reference: Hetényi (1946) §2, w(x) = (Pβ/2k)·e^(−β|x|)(cos β|x| + sin β|x|) \
            (`analytical::winkler`). Tolerance 1 % (issue 3); Hermite elements on a \
            foundation are O((βh)⁴) off: βh = 0.78 at the production 0.5 m, 0.19 at 0.125 m. \
            The shape row is the worst of ±0.25 … 4 m, against 1 % of w(0) (the shape crosses \
            zero at βx = 3π/4). Test: `tests/it/verification_winkler.rs`.",
    compute: |inputs| {
        let deck = bridge(inputs, super::SPAN_ID)?;
        let t = track(inputs, super::TRACK_ID)?;
        let mut rows = Vec::new();
        for h in [0.5, 0.125] {
            let w = winkler_static(deck, t, h)?;
            if h == 0.5 {
                rows.push(Row::new(
                    "WINKLER/contact".into(),
                    "contact force of the standing mass".into(),
                    "its weight m·g",
                    (w.weight_n * 1e-3, w.state.contact_force_n[0] * 1e-3),
                    "kN",
                    Tolerance::rel(1e-9),
                ));
            }
            let w0 = w.winkler_deflection_m(0.0);
            rows.push(Row::new(
                format!("WINKLER/w0/h={h}"),
                format!("rail deflection under the load, {h} m elements"),
                "Pβ/2k (Hetényi 1946 §2)",
                (w0 * 1e3, w.rail_deflection_m(0.0) * 1e3),
                "mm",
                Tolerance::rel(1e-2),
            ));
            if h == 0.5 {
                let worst = WINKLER_SHAPE_DX_M
                    .iter()
                    .flat_map(|&d| [-d, d])
                    .map(|x| (x, w.winkler_deflection_m(x), w.rail_deflection_m(x)))
                    .max_by(|a, b| (a.2 - a.1).abs().total_cmp(&(b.2 - b.1).abs()))
                    .unwrap_or((0.0, f64::NAN, f64::NAN));
                rows.push(Row::new(
                    "WINKLER/shape/h=0.5".into(),
                    format!(
                        "deflected shape, worst of ±0.25…4 m (at {:+.2} m), 0.5 m elements",
                        worst.0
                    ),
                    "Hetényi 1946 §2",
                    (worst.1 * 1e3, worst.2 * 1e3),
                    "mm",
                    Tolerance::abs(1e-2 * w0 * 1e3),
                ));
            }
        }
        Ok(rows)
    },
};

// ---------------------------------------------------------------------------------------------
// Coach statics

pub(super) const COACH_STATIC: Case = Case {
    id: "COACH-STATIC",
    title: "LHB coach standing still: contact forces = lever-rule axle loads",
    subject: Subject::Engine,
    about: "One 10-DOF LHB coach (seed Table 1) in static equilibrium on the coupled structure \
            (`CoupledSystem::static_state`): the carbody weight splits between the bogies by \
            the lever rule, each bogie passes half of its share and of its own weight to each \
            wheelset, each wheelset adds its own (161.12 kN per axle). A linear static solve is \
            exact up to round-off, hence 1e-9; the row shows the wheel furthest from its load. \
            Test: `tests/it/verification_coach_static.rs` (also the spring compressions).",
    compute: |inputs| {
        let inv = inputs.inventory;
        let deck = bridge(inputs, super::SPAN_ID)?;
        let t = track(inputs, super::TRACK_ID)?;
        let vehicle =
            inv.vehicles
                .iter()
                .position(|v| v.id == "LHB")
                .ok_or(CaseError::MissingInput {
                    kind: "[[vehicle]]",
                    id: "LHB",
                })?;
        let one = Train {
            id: "LHB-1".into(),
            name: None,
            coaches: vec![TrainCoach { vehicle, count: 1 }],
            axle_loads: None,
        };
        let consist = Consist::coaches(&one, &inv.vehicles);
        let axles = inv.vehicles[vehicle].coach.axles();
        let on_track = Structure::with_track(deck, t, inv.analysis.approach_length_m)?;
        let bare = Structure::bridge_only(deck)?;
        let mut rows = Vec::new();
        // Front at 24 m: every wheel on the span; at −1 m: every wheel on the approach.
        for (s, front, what, tag) in [
            (&on_track, 24.0, "on the span, track R2", "span-R2"),
            (&on_track, -1.0, "on the approach, track R2", "approach-R2"),
            (&bare, 24.0, "on the bare deck", "deck"),
        ] {
            let st = CoupledSystem::static_state(s, &consist, front)?;
            let worst = st
                .contact_force_n
                .iter()
                .zip(&axles)
                .map(|(&f, &(_, load))| (load, f))
                .max_by(|a, b| (a.1 - a.0).abs().total_cmp(&(b.1 - b.0).abs()))
                .unwrap_or((f64::NAN, f64::NAN));
            rows.push(Row::new(
                format!("COACH-STATIC/{tag}"),
                format!("contact force, worst of 4 wheelsets, coach {what}"),
                "lever-rule statics (seed Fig. 1, Table 1)",
                (worst.0 * 1e-3, worst.1 * 1e-3),
                "kN",
                Tolerance::rel(1e-9),
            ));
        }
        Ok(rows)
    },
};

// ---------------------------------------------------------------------------------------------
// Yang & Yau (1997) / Biggs (1964)

const YY_L: f64 = 25.0;
const YY_E: f64 = 2.87e9;
const YY_I: f64 = 2.90;
const YY_M: f64 = 2303.0;
const YY_MV: f64 = 5750.0;
const YY_KV: f64 = 1595e3;
/// The benchmarks' g (Yang & Yau; VBI-2D), m/s².
const G_BENCH: f64 = 9.81;
const YY_V: f64 = 100.0 / 3.6;
/// Converged values of benchmarks.md §2 (20–50 modes): w_mid,max mm, |ÿ_v|max m/s².
const YY_W_MM: f64 = 2.4073;
const YY_A: f64 = 0.1480;

fn yy_beam() -> Result<BeamProps, CaseError> {
    Ok(BeamProps::new(YY_L, YY_E * YY_I, YY_M)?)
}

fn yy_vehicle() -> SprungMass {
    SprungMass {
        mass_kg: YY_MV,
        stiffness_n_per_m: YY_KV,
        damping_n_s_per_m: 0.0,
    }
}

/// The coupled engine on the Yang & Yau sprung mass (no track, massless contact, 0.5 m
/// elements, dt 1 ms): maxima over the crossing t ≤ L/v of the midspan deflection (m) and of
/// |vehicle acceleration| (m/s²). The wheel's static load is M_v·9.81 (the benchmark's g).
///
/// # Errors
/// An engine failure.
pub fn yang_yau_engine() -> Result<(f64, f64), CaseError> {
    let s = Structure::bridge_only(&benchmark_deck("YY97", YY_L, YY_E, YY_I, YY_M))?;
    let mut consist = Consist::empty();
    consist.push_sprung_mass(0.0, YY_MV, YY_KV, 0.0);
    consist.wheels[0].static_load_n = YY_MV * G_BENCH;
    let sys = CoupledSystem::new(&s, &consist, newmark())?;
    let r = sys.run(YY_V, &Smooth)?;
    let n_cross = ((YY_L / YY_V) / DT_S + 1e-9).floor() as usize + 1;
    let w = r.midspan_displacement_m[..n_cross]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let a = r.units.first().map_or(f64::NAN, |u| {
        u.carbody_centre_m_per_s2[..n_cross]
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()))
    });
    Ok((w, a))
}

/// The modal reference (`n_modes` modes, Dormand–Prince at rtol 1e-10) of the Yang & Yau
/// case, on `output_times_s`.
fn yang_yau_solve(
    n_modes: usize,
    output_times_s: Vec<f64>,
) -> Result<SprungMassResponse, CaseError> {
    let mut opts = SprungMassOptions::new(output_times_s);
    opts.n_modes = n_modes;
    opts.gravity_m_per_s2 = G_BENCH;
    Ok(sprung_mass_response(
        &yy_beam()?,
        &yy_vehicle(),
        &VehicleRun::constant_speed(0.0, YY_V),
        &opts,
    )?)
}

/// The modal reference's maxima over the crossing on the engine's 1 ms grid: (w m, |ÿ_v| m/s²).
///
/// # Errors
/// A reference failure.
pub fn yang_yau_reference() -> Result<(f64, f64), CaseError> {
    let r = yang_yau_solve(20, time_grid(YY_L / YY_V, DT_S)?)?;
    Ok((
        r.max_beam_displacement.value,
        r.max_abs_vehicle_acceleration.value,
    ))
}

pub(super) const YANG_YAU: Case = Case {
    id: "YANG-YAU",
    title: "Sprung mass crossing a simple beam (Yang & Yau 1997): coupled engine",
    subject: Subject::Engine,
    about: "L = 25 m, E = 2.87e9 Pa, I = 2.90 m⁴, m = 2303 kg/m, undamped; M_v = 5750 kg, \
            k_v = 1595 kN/m, c_v = 0; v = 100 km/h, smooth, g = 9.81 (Yang & Yau 1997, J. \
            Struct. Eng. 123(11):1512, after Biggs 1964; benchmarks.md §2). Engine: coupled \
            solver, no track, massless contact, 0.5 m elements, dt = 1 ms; maxima over the \
            crossing. References: the converged values of benchmarks.md §2 ([computed]; the \
            papers give only figures) and the modal reference recomputed on the engine's grid. \
            Tolerance 2 % (issue 3); the deflection is also held to 0.5 % of the reference. \
            Test: `tests/it/verification_sprung_mass.rs`.",
    compute: |_| {
        let (w, a) = yang_yau_engine()?;
        let (w_ref, a_ref) = yang_yau_reference()?;
        Ok(vec![
            Row::new(
                "YANG-YAU/w-bench".into(),
                "max midspan deflection".into(),
                "benchmarks.md §2 (converged, 5 digits)",
                (YY_W_MM, w * 1e3),
                "mm",
                Tolerance::rel(2e-2),
            ),
            Row::new(
                "YANG-YAU/w-ref".into(),
                "max midspan deflection, same 1 ms grid".into(),
                "modal reference, 20 modes, rtol 1e-10",
                (w_ref * 1e3, w * 1e3),
                "mm",
                Tolerance::rel(5e-3),
            ),
            Row::new(
                "YANG-YAU/a-bench".into(),
                "max |vehicle acceleration|".into(),
                "benchmarks.md §2 (converged, 4 digits)",
                (YY_A, a),
                "m/s²",
                Tolerance::rel(2e-2),
            ),
            Row::new(
                "YANG-YAU/a-ref".into(),
                "max |vehicle acceleration|, same 1 ms grid".into(),
                "modal reference, 20 modes, rtol 1e-10",
                (a_ref, a),
                "m/s²",
                Tolerance::rel(2e-2),
            ),
        ])
    },
};

pub(super) const REF_YANG_YAU: Case = Case {
    id: "REF-YANG-YAU",
    title: "The sprung-mass reference against benchmarks.md §2",
    subject: Subject::Reference,
    about: "Anchors the modal sprung-mass reference (`analytical::sprung_mass`: modal Galerkin \
            beam, Dormand–Prince 5(4) at rtol 1e-10, output every 0.1 ms over t ∈ [0, 0.9 s]) \
            against the [computed] values of benchmarks.md §2, at half a unit of their last \
            printed digit: the converged (20-mode) and the one-mode (Biggs-type) maxima, and \
            the static M_v·g·L³/48EI. Fuller version: \
            `tests/it/analytical/sprung_mass_yang_yau_1997.rs`.",
    compute: |_| {
        let grid = time_grid(0.9, 1e-4)?;
        let r20 = yang_yau_solve(20, grid.clone())?;
        let r1 = yang_yau_solve(1, grid)?;
        let st = yy_beam()?.midspan_static_deflection_central_load_m(YY_MV * G_BENCH);
        let src = "benchmarks.md §2";
        Ok(vec![
            Row::new(
                "REF-YANG-YAU/static".into(),
                "static midspan deflection M_v·g·L³/48EI".into(),
                src,
                (2.2062, st * 1e3),
                "mm",
                Tolerance::abs(5e-5),
            ),
            Row::new(
                "REF-YANG-YAU/w-20".into(),
                "20 modes: max midspan deflection".into(),
                src,
                (YY_W_MM, r20.max_beam_displacement.value * 1e3),
                "mm",
                Tolerance::abs(5e-5),
            ),
            Row::new(
                "REF-YANG-YAU/a-20".into(),
                "20 modes: max |vehicle acceleration|".into(),
                src,
                (YY_A, r20.max_abs_vehicle_acceleration.value),
                "m/s²",
                Tolerance::abs(5e-5),
            ),
            Row::new(
                "REF-YANG-YAU/y-20".into(),
                "20 modes: max vehicle displacement".into(),
                src,
                (2.590, r20.max_vehicle_displacement.value * 1e3),
                "mm",
                Tolerance::abs(5e-4),
            ),
            Row::new(
                "REF-YANG-YAU/w-1".into(),
                "1 mode (Biggs): max midspan deflection".into(),
                src,
                (2.3839, r1.max_beam_displacement.value * 1e3),
                "mm",
                Tolerance::abs(5e-5),
            ),
            Row::new(
                "REF-YANG-YAU/a-1".into(),
                "1 mode (Biggs): max |vehicle acceleration|".into(),
                src,
                (0.1836, r1.max_abs_vehicle_acceleration.value),
                "m/s²",
                Tolerance::abs(5e-5),
            ),
        ])
    },
};

// ---------------------------------------------------------------------------------------------
// Cantero's VBI-2D verification set

const VBI_L: f64 = 25.0;
const VBI_E: f64 = 3.5e10;
const VBI_I: f64 = 1.3901;
const VBI_M: f64 = 18358.0;
const VBI_MV: f64 = 5750.0;
const VBI_KV: f64 = 1595e3;
const VBI_V: f64 = 25.0;
/// The published sample times, s.
pub const VBI2D_SAMPLE_T_S: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

/// One VBI-2D variant with its published values (benchmarks.md §4.1; midspan displacement in
/// mm, **upward positive** as published).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vbi2dVariant {
    /// Variant name as in VBI-2D.
    pub name: &'static str,
    /// Linear ramp 0 → +10 mm (rail-top elevation) between L/3 and L/2.
    pub ramp: bool,
    /// Vehicle damping c_V, N·s/m.
    pub damping_n_s_per_m: f64,
    /// Published w at [`VBI2D_SAMPLE_T_S`], mm.
    pub published_mm: [f64; 4],
    /// Published minimum over the crossing, mm.
    pub published_min_mm: f64,
    /// Index of a published sample that carries the time-step error of VBI-2D's own 1 ms
    /// scheme (shown with a replica of that scheme in
    /// `tests/it/analytical/sprung_mass_cantero_vbi2d.rs`): checked against the converged
    /// reference instead.
    pub published_outlier: Option<usize>,
}

/// SprungVeh, RampOn and DampOn. AccOn (a = 10 m/s²) is not here: the engine runs at constant
/// speed only (docs/model.md §13).
pub const VBI2D_VARIANTS: [Vbi2dVariant; 3] = [
    Vbi2dVariant {
        name: "SprungVeh",
        ramp: false,
        damping_n_s_per_m: 0.0,
        published_mm: [-0.25925, -0.39784, -0.35263, -0.17334],
        published_min_mm: -0.41855,
        published_outlier: None,
    },
    Vbi2dVariant {
        name: "RampOn",
        ramp: true,
        damping_n_s_per_m: 0.0,
        published_mm: [-0.25925, -0.41324, -0.22940, -0.32629],
        published_min_mm: -0.46721,
        published_outlier: None,
    },
    Vbi2dVariant {
        name: "DampOn",
        ramp: true,
        damping_n_s_per_m: 4e5,
        published_mm: [-0.25961, -0.44363, -0.30384, -0.08529],
        published_min_mm: -0.46260,
        published_outlier: Some(2),
    },
];

/// The coupled engine on a VBI-2D variant (no track, massless contact, 0.5 m elements,
/// dt 1 ms, static load M_v·9.81): midspan displacement at [`VBI2D_SAMPLE_T_S`] and its
/// minimum over the crossing t ≤ L/v, mm, upward positive.
///
/// # Errors
/// An engine failure.
pub fn vbi2d_engine(c: &Vbi2dVariant) -> Result<([f64; 4], f64), CaseError> {
    let s = Structure::bridge_only(&benchmark_deck("VBI2D", VBI_L, VBI_E, VBI_I, VBI_M))?;
    let mut consist = Consist::empty();
    consist.push_sprung_mass(0.0, VBI_MV, VBI_KV, c.damping_n_s_per_m);
    consist.wheels[0].static_load_n = VBI_MV * G_BENCH;
    let sys = CoupledSystem::new(&s, &consist, newmark())?;
    let ramp = Ramp {
        start_m: VBI_L / 3.0,
        end_m: VBI_L / 2.0,
        rise_m: 0.01,
    };
    let profile: &dyn RailProfile = if c.ramp { &ramp } else { &Smooth };
    let r = sys.run(VBI_V, profile)?;
    let n_cross = (VBI_L / VBI_V / DT_S).round() as usize + 1;
    let w = &r.midspan_displacement_m;
    let min = w[..n_cross.min(w.len())]
        .iter()
        .map(|w| -w * 1e3)
        .fold(f64::INFINITY, f64::min);
    let at = VBI2D_SAMPLE_T_S.map(|t| {
        w.get((t / DT_S).round() as usize)
            .map_or(f64::NAN, |w| -w * 1e3)
    });
    Ok((at, min))
}

/// The converged modal reference (20 modes, rtol 1e-10, g = 9.81) at [`VBI2D_SAMPLE_T_S`],
/// mm, upward positive.
///
/// # Errors
/// A reference failure.
pub fn vbi2d_reference(c: &Vbi2dVariant) -> Result<[f64; 4], CaseError> {
    let beam = BeamProps::new(VBI_L, VBI_E * VBI_I, VBI_M)?;
    let vehicle = SprungMass {
        mass_kg: VBI_MV,
        stiffness_n_per_m: VBI_KV,
        damping_n_s_per_m: c.damping_n_s_per_m,
    };
    let mut run = VehicleRun::constant_speed(0.0, VBI_V);
    if c.ramp {
        run.irregularity = Irregularity::Ramp {
            start_m: VBI_L / 3.0,
            end_m: VBI_L / 2.0,
            rise_m: 0.01,
        };
    }
    let mut opts = SprungMassOptions::new(VBI2D_SAMPLE_T_S.to_vec());
    opts.n_modes = 20;
    opts.gravity_m_per_s2 = G_BENCH;
    let r = sprung_mass_response(&beam, &vehicle, &run, &opts)?;
    Ok(std::array::from_fn(|i| -r.beam_displacement_m[i] * 1e3))
}

pub(super) const VBI2D: Case = Case {
    id: "VBI2D",
    title: "Cantero's VBI-2D set: sprung mass with ramp and damping, coupled engine",
    subject: Subject::Engine,
    about: "L = 25 m, E = 3.5e10 Pa, I = 1.3901 m⁴, m = 18 358 kg/m, undamped; m_V = 5750 kg, \
            k_V = 1595e3 N/m; v = 25 m/s from x = 0 in static equilibrium, g = 9.81 \
            (github.com/DanielCanteroNTNU/VBI-2D, `V01_Analytical_Verification_Examples.m`, \
            values as tabulated in benchmarks.md §4.1, upward positive). SprungVeh: c_V = 0, \
            smooth; RampOn: +10 mm ramp between L/3 and L/2; DampOn: RampOn with c_V = 4e5 \
            N·s/m. Engine: coupled solver, no track, 0.5 m elements, dt = 1 ms. Tolerance \
            0.5 %. The published DampOn w(0.6 s) carries the time-step error of VBI-2D's own \
            1 ms Newmark scheme (a replica of that scheme reproduces the published table to \
            2e-5 mm and converges onto the modal reference at 0.1 ms: \
            `tests/it/analytical/sprung_mass_cantero_vbi2d.rs`), so that sample is checked \
            against the converged modal reference. AccOn (braking) is not run: the engine \
            runs at constant speed. Test: `tests/it/verification_vbi2d.rs` (also every sample \
            against the modal reference).",
    compute: |_| {
        let mut rows = Vec::new();
        for c in &VBI2D_VARIANTS {
            let (w, min) = vbi2d_engine(c)?;
            rows.push(Row::new(
                format!("VBI2D/{}/min", c.name),
                format!("{}: min midspan w over the crossing", c.name),
                "VBI-2D published (5 decimals)",
                (c.published_min_mm, min),
                "mm",
                Tolerance::rel(5e-3),
            ));
            let reference = if c.published_outlier.is_some() {
                Some(vbi2d_reference(c)?)
            } else {
                None
            };
            for (i, t) in VBI2D_SAMPLE_T_S.iter().enumerate() {
                let (value, source) = match (c.published_outlier, reference) {
                    (Some(k), Some(r)) if k == i => (
                        r[i],
                        "modal reference (published value has VBI-2D's dt error)",
                    ),
                    _ => (c.published_mm[i], "VBI-2D published (5 decimals)"),
                };
                rows.push(Row::new(
                    format!("VBI2D/{}/w({t})", c.name),
                    format!("{}: midspan w at {t} s", c.name),
                    source,
                    (value, w[i]),
                    "mm",
                    Tolerance::rel(5e-3),
                ));
            }
        }
        Ok(rows)
    },
};
