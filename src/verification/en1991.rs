//! Cases of the EN 1991-2 dynamic analysis: the BeamDyn reference beam (frequencies, static
//! maxima under its freight load), HSLM-A1 on it against the exact modal series, and the
//! universal trains' geometry against the reference note's table.
//!
//! Source of the beam and its published values: BeamDyn (github.com/addeKTH/BeamDyn, README
//! "Validation", against the authors' MATLAB reference), as recorded in
//! `shared/reference/en1991-2-dynamic.md` §3.1(a): L = 25 m pinned–pinned, m = 15 000 kg/m,
//! EI = 30e9 N·m², ζ = 1 %, mesh dL = 1.25 m; f = 3.554308 / 14.217321 / 31.989846 Hz;
//! static d_max = 1.123341e-2 m and M_max = 5.077227e6 N·m under EN 15528 D2 (six wagons of
//! 22.5 t axles, per wagon overhang 1.5 m, axle spacings 1.8 / 7.45 / 1.8 m, overhang 1.5 m,
//! g = 9.81 m/s² as BeamDyn takes it).

use super::beam::fryba_engine_and_exact;
use super::{Case, CaseError, Row, Subject, Tolerance};
use crate::analytical::{BeamProps, MovingForce};
use crate::en1991_2::{hslm_a, HSLM_A};
use crate::fe::{modes::bridge_modes, Structure};
use crate::model::{Axle, Bridge};
use crate::solver::static_ref::max_static_midspan;

/// BeamDyn's published frequencies of its reference beam, Hz (FE, dL = 1.25 m).
pub const BEAMDYN_FREQUENCIES_HZ: [f64; 3] = [3.554308, 14.217321, 31.989846];
/// BeamDyn's published static peak deflection under D2, m.
pub const BEAMDYN_STATIC_DEFLECTION_M: f64 = 1.123341e-2;
/// BeamDyn's published static peak sagging moment under D2, N·m.
pub const BEAMDYN_STATIC_MOMENT_N_M: f64 = 5.077227e6;
/// BeamDyn's node spacing, m.
pub const BEAMDYN_NODE_SPACING_M: f64 = 1.25;
/// Speeds of the HSLM-A1 check besides the first resonance f1·D = 230.3 km/h (appended), km/h:
/// the second resonance f1·D/2 (115.2 km/h), one between, and one above.
pub const HSLM_SPEEDS_KMH: [f64; 3] = [115.16, 180.0, 300.0];

/// The BeamDyn reference beam with the production deck settings (0.5 m elements, Rayleigh
/// damping 1 % at f1 and f2).
#[must_use]
pub fn beamdyn_bridge() -> Bridge {
    Bridge {
        id: "BeamDyn-25".into(),
        name: Some("BeamDyn reference beam (25 m, 15 t/m, EI 30e9 N·m², 1 %)".into()),
        span_m: 25.0,
        youngs_modulus_pa: 30e9,
        second_moment_m4: 1.0,
        mass_per_length_kg_per_m: 15_000.0,
        damping_ratio: 0.01,
        element_length_m: 0.5,
        ..Default::default()
    }
}

/// The EN 15528 D2 freight train of the BeamDyn case: six wagons, axles at 1.5, 3.3, 10.75 and
/// 12.55 m of each 14.05 m wagon, 22.5 t·9.81 m/s² each, offsets from the first axle.
#[must_use]
pub fn beamdyn_d2_axles() -> Vec<Axle> {
    let wagon = [1.5, 3.3, 10.75, 12.55];
    let length = 1.5 + 1.8 + 7.45 + 1.8 + 1.5;
    (0..6)
        .flat_map(|i| wagon.map(|x| i as f64 * length + x - wagon[0]))
        .map(|offset_m| Axle {
            offset_m,
            load_n: 22_500.0 * 9.81,
        })
        .collect()
}

fn props(b: &Bridge) -> Result<BeamProps, CaseError> {
    Ok(BeamProps::new(
        b.span_m,
        b.flexural_rigidity_n_m2(),
        b.mass_per_length_kg_per_m,
    )?)
}

fn forces(axles: &[Axle]) -> Vec<MovingForce> {
    axles
        .iter()
        .map(|a| MovingForce::new(a.offset_m, a.load_n))
        .collect()
}

pub(super) const BEAMDYN: Case = Case {
    id: "BEAMDYN",
    title: "BeamDyn reference beam: frequencies and static maximum under EN 15528 D2",
    subject: Subject::Engine,
    about: "The published case of BeamDyn (en1991-2-dynamic.md §3.1(a): L = 25 m, 15 t/m, \
            EI = 30e9 N·m²). FE modes (`fe::modes`, 0.5 m elements) against BeamDyn's three \
            frequencies (its FE, 1.25 m mesh, lies 1e-6 / 7e-6 / 3.4e-5 above the exact \
            values, so 1e-4) and against the closed form f_n = n²π/(2L²)·√(EI/m) (1e-6). The \
            static maximum midspan deflection of the D2 train (`solver::static_ref`, the \
            impact factor's d_sta) against the exact maximum over position (piecewise-cubic \
            influence line, `analytical::beam`; 1e-6: Hermite elements are exact for point \
            loads and midspan is a node). BeamDyn's 11.23341 mm lies 0.18 % below that \
            continuous maximum because it steps the train by its 1.25 m node spacing; \
            `REF-BEAMDYN` reproduces it. Test: `tests/it/verification_beamdyn_hslm.rs`.",
    compute: |_| {
        let b = beamdyn_bridge();
        let exact = props(&b)?;
        let fe = bridge_modes(&b, 3)?;
        let mut rows = Vec::new();
        for (j, (&f, &published)) in fe
            .frequencies_hz
            .iter()
            .zip(&BEAMDYN_FREQUENCIES_HZ)
            .enumerate()
        {
            let n = j + 1;
            rows.push(Row::new(
                format!("BEAMDYN/f{n}"),
                format!("f{n} vs BeamDyn"),
                "BeamDyn README (7 digits)",
                (published, f),
                "Hz",
                Tolerance::rel(1e-4),
            ));
            rows.push(Row::new(
                format!("BEAMDYN/f{n}-exact"),
                format!("f{n} vs closed form"),
                "closed form (Clough & Penzien §18-2)",
                (exact.natural_frequency_hz(n), f),
                "Hz",
                Tolerance::rel(1e-6),
            ));
        }
        let axles = beamdyn_d2_axles();
        let s = Structure::bridge_only(&b)?;
        let (fe_static, _) = max_static_midspan(&s, &axles)?;
        let closed = exact.max_midspan_static_deflection_train(&forces(&axles))?;
        rows.push(Row::new(
            "BEAMDYN/static-D2".into(),
            format!(
                "max static midspan w, D2 ({} axles of 220.7 kN)",
                axles.len()
            ),
            "exact piecewise-cubic influence line",
            (closed.deflection_m * 1e3, fe_static * 1e3),
            "mm",
            Tolerance::rel(1e-6),
        ));
        Ok(rows)
    },
};

pub(super) const REF_BEAMDYN: Case = Case {
    id: "REF-BEAMDYN",
    title: "BeamDyn's static peaks under D2, reproduced",
    subject: Subject::Reference,
    about: "Anchors the reading of BeamDyn's D2 load (axle layout, 22.5 t, g = 9.81) to its \
            published static peaks: BeamDyn's own procedure (exact nodal influence lines at \
            its 1.25 m nodes, each axle split linearly between two nodes, the train moved by \
            whole node spacings, maxima over every node; `analytical::BeamProps::\
            stepped_static_peaks`, written from BeamDyn's description) gives its d_max and \
            M_max to their printed 7 digits (half a unit of the last digit).",
    compute: |_| {
        let b = props(&beamdyn_bridge())?;
        let (d, m) =
            b.stepped_static_peaks(&forces(&beamdyn_d2_axles()), BEAMDYN_NODE_SPACING_M)?;
        Ok(vec![
            Row::new(
                "REF-BEAMDYN/d_max".into(),
                "static d_max, D2, 1.25 m steps".into(),
                "BeamDyn README (7 digits)",
                (BEAMDYN_STATIC_DEFLECTION_M * 1e3, d * 1e3),
                "mm",
                Tolerance::abs(5e-6),
            ),
            Row::new(
                "REF-BEAMDYN/M_max".into(),
                "static M_max, D2, 1.25 m steps".into(),
                "BeamDyn README (7 digits)",
                (BEAMDYN_STATIC_MOMENT_N_M * 1e-6, m * 1e-6),
                "MN·m",
                Tolerance::abs(5e-7),
            ),
        ])
    },
};

pub(super) const HSLM_A1_MF: Case = Case {
    id: "HSLM-A1",
    title: "HSLM-A1 on the BeamDyn beam: moving-force engine vs exact modal series",
    subject: Subject::Engine,
    about: "The 50 axles of HSLM-A1 (EN 1991-2 Table 6.3, Fig. 6.12; `en1991_2::HslmA::axles`) \
            as constant forces crossing the BeamDyn beam (25 m, 15 t/m, EI 30e9 N·m²). Engine: \
            moving-force FE solver, 0.5 m elements, Newmark average acceleration, dt = 0.5 ms, \
            Rayleigh damping 1 % at f1 and f2, peak midspan deflection over the crossing and \
            the free-vibration tail. Reference: the exact modal series of the whole train \
            (`analytical::moving_force_peak`, 25 modes, the engine's Rayleigh damping, same \
            window). Speeds: the second resonance f1·D/2 (115.2 km/h), 180 km/h, the first \
            resonance f1·D (230.3 km/h, D = 18 m) and 300 km/h. Tolerance 1 % (the \
            moving-force cases' tolerance of issue 2; measured ≤ 1.2e-4). Test: \
            `tests/it/verification_beamdyn_hslm.rs` (also checks that the resonance peak \
            stands above the response at ±10 % of its speed).",
    compute: |_| {
        let b = beamdyn_bridge();
        let h = hslm_a(1).map_err(|e| CaseError::Engine(crate::Error::Usage(e.to_string())))?;
        let axles = h.axles();
        let f1 = props(&b)?.natural_frequency_hz(1);
        let v_res = f1 * h.coach_length_m;
        let mut rows = Vec::new();
        let speeds = HSLM_SPEEDS_KMH
            .iter()
            .map(|k| k / 3.6)
            .chain([v_res])
            .collect::<Vec<_>>();
        for v in speeds {
            let (fe, exact) = fryba_engine_and_exact(&b, &axles, v)?;
            rows.push(Row::new(
                format!("HSLM-A1/v={:.1}", v * 3.6),
                format!(
                    "peak midspan w at {:.1} km/h (v/(f1·D) = {:.3})",
                    v * 3.6,
                    v / v_res
                ),
                "exact modal series (Frýba 1999 ch. 1)",
                (exact * 1e3, fe * 1e3),
                "mm",
                Tolerance::rel(1e-2),
            ));
        }
        Ok(rows)
    },
};

/// The reference note's Table 6.3 C rows (en1991-2-dynamic.md §1.1): axles, first-to-last
/// axle distance (m) and total load (kN) of HSLM-A1 … A10.
pub const HSLM_A_NOTE_ROWS: [(usize, f64, f64); 10] = [
    (50, 397.525, 8500.0),
    (48, 398.525, 9600.0),
    (46, 397.525, 8280.0),
    (44, 394.525, 8360.0),
    (42, 389.525, 7140.0),
    (40, 382.525, 7200.0),
    (40, 397.525, 7600.0),
    (38, 387.525, 7220.0),
    (36, 375.525, 7560.0),
    (36, 388.525, 7560.0),
];

pub(super) const HSLM_TABLE: Case = Case {
    id: "HSLM-TABLE",
    title: "HSLM-A1 … A10: axles, lengths and total loads",
    subject: Subject::Engine,
    about: "The axle lists generated from Table 6.3 by the layout of Fig. 6.12 \
            (`en1991_2::HslmA::axles`, what the train library's `hslm_a = n` trains run) \
            against the reference note's table (en1991-2-dynamic.md §1.1: 2N + 14 axles, first \
            to last 2·17 + 3.525 + (N + 2)·D m, N·P totals, matching BeamDyn's range \
            375.5–398.5 m and 7140–9600 kN). Counts exact; lengths within 1e-9 m; totals \
            within 1e-9 kN. Test: `tests/it/train_library.rs` (also the A1 axle positions).",
    compute: |_| {
        let mut rows = Vec::new();
        for (h, &(n, len, total)) in HSLM_A.iter().zip(&HSLM_A_NOTE_ROWS) {
            let axles = h.axles();
            let id = h.id();
            let first_to_last = axles.last().map_or(0.0, |a| a.offset_m)
                - axles.first().map_or(0.0, |a| a.offset_m);
            let sum: f64 = axles.iter().map(|a| a.load_n).sum();
            rows.push(Row::new(
                format!("HSLM-TABLE/{id}/axles"),
                format!("{id} axle count"),
                "en1991-2-dynamic.md §1.1",
                (n as f64, axles.len() as f64),
                "-",
                Tolerance::abs(0.0),
            ));
            rows.push(Row::new(
                format!("HSLM-TABLE/{id}/length"),
                format!("{id} first to last axle"),
                "en1991-2-dynamic.md §1.1",
                (len, first_to_last),
                "m",
                Tolerance::abs(1e-9),
            ));
            rows.push(Row::new(
                format!("HSLM-TABLE/{id}/total"),
                format!("{id} total load"),
                "en1991-2-dynamic.md §1.1",
                (total, sum * 1e-3),
                "kN",
                Tolerance::abs(1e-9),
            ));
        }
        Ok(rows)
    },
};
