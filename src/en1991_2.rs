//! EN 1991-2 dynamic-analysis data as functions, each with its clause, source and confidence:
//! the universal trains HSLM-A1 … A10 and HSLM-B, the Table 6.4 choice between them, the
//! Table 6.6 lower-bound damping, the additional damping Δζ of Fig. 6.15 and the Annex C
//! dynamic increment φ″.
//!
//! Why code and not a rule table: these are inputs of the analysis (trains, damping) rather
//! than limits a response is checked against, and HSLM-A is a generated layout; the limits stay
//! in `codes/*.toml`. Every number below is from `shared/reference/en1991-2-dynamic.md` (called
//! "the note") with the note's confidence tag: **V2** two independent sources agree, **V1** one
//! source, **U** recalled from the standard and found in no searchable source (check the
//! printed EN 1991-2:2003 before relying on it), **C** computed for the note. Clause numbers are
//! EN 1991-2:2003 (the 2023/2024 edition renumbers them, e.g. HSLM-A is its Fig. 8.12 and
//! Table 8.4).
//!
//! Units: SI inside (m, N, Hz, m/s); damping ratios as **fractions** of critical (the standard
//! tabulates per cent: 1 % is 0.01 here).

use thiserror::Error;

use crate::model::Axle;

/// Where a number comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Source {
    /// Clause, figure or table of EN 1991-2:2003.
    pub clause: &'static str,
    /// Confidence tag of the note: `V2`, `V1`, `U`, `C` (or a combination, e.g. `V1 + U`).
    pub confidence: &'static str,
    /// What the tag rests on, in words.
    pub note: &'static str,
}

/// A parameter outside the range a clause covers.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("EN 1991-2 {clause}: {name} = {value} is outside its range: expected {expected}")]
pub struct En1991Error {
    /// The clause whose range is exceeded.
    pub clause: &'static str,
    /// Parameter name as spelled in the API (e.g. `"span_m"`).
    pub name: &'static str,
    /// The offending value.
    pub value: f64,
    /// The valid range, in words.
    pub expected: &'static str,
}

fn check(
    ok: bool,
    clause: &'static str,
    name: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), En1991Error> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(En1991Error {
            clause,
            name,
            value,
            expected,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// HSLM-A
// ---------------------------------------------------------------------------------------------

/// One universal train HSLM-A of Table 6.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HslmA {
    /// 1 … 10 (HSLM-A1 … A10).
    pub number: u8,
    /// N: number of intermediate coaches.
    pub intermediate_coaches: usize,
    /// D: coach length, m (the articulated bogies' pitch).
    pub coach_length_m: f64,
    /// d: axle spacing within a bogie, m.
    pub bogie_axle_spacing_m: f64,
    /// P: point force per axle, N.
    pub axle_load_n: f64,
}

/// Source of [`HSLM_A`].
pub const HSLM_A_SOURCE: Source = Source {
    clause: "§6.4.6.1.1, Fig. 6.12 and Table 6.3",
    confidence: "V2",
    note: "N, D, d, P coded alike by four independent implementations (BeamDyn HSLMA_TABLE, \
           SincBridgeDynamics.jl axle lists, hslm-viewer train_properties.py, a Rust registry \
           citing Table 6.3); the note, §1.1",
};

/// Table 6.3: N, D (m), d (m), P (N) of HSLM-A1 … A10 (**V2**, see [`HSLM_A_SOURCE`]).
pub const HSLM_A: [HslmA; 10] = [
    hslm(1, 18, 18.0, 2.0, 170e3),
    hslm(2, 17, 19.0, 3.5, 200e3),
    hslm(3, 16, 20.0, 2.0, 180e3),
    hslm(4, 15, 21.0, 3.0, 190e3),
    hslm(5, 14, 22.0, 2.0, 170e3),
    hslm(6, 13, 23.0, 2.0, 180e3),
    hslm(7, 13, 24.0, 2.0, 190e3),
    hslm(8, 12, 25.0, 2.5, 190e3),
    hslm(9, 11, 26.0, 2.0, 210e3),
    hslm(10, 11, 27.0, 2.0, 210e3),
];

const fn hslm(number: u8, n: usize, d_coach: f64, d_bogie: f64, p: f64) -> HslmA {
    HslmA {
        number,
        intermediate_coaches: n,
        coach_length_m: d_coach,
        bogie_axle_spacing_m: d_bogie,
        axle_load_n: p,
    }
}

/// Axles of the leading power car of every HSLM-A train, m from the leading axle (Fig. 6.12).
pub const HSLM_A_POWER_CAR_AXLES_M: [f64; 4] = [0.0, 3.0, 14.0, 17.0];
/// Gap from the power car's last axle to the end coach's first axle, m (Fig. 6.12).
pub const HSLM_A_POWER_CAR_GAP_M: f64 = 3.525;

/// The universal train HSLM-A`number` (1 … 10).
///
/// # Errors
/// [`En1991Error`] for a number outside 1 … 10.
pub fn hslm_a(number: u8) -> Result<&'static HslmA, En1991Error> {
    HSLM_A
        .iter()
        .find(|h| h.number == number)
        .ok_or(En1991Error {
            clause: "Table 6.3",
            name: "hslm_a",
            value: f64::from(number),
            expected: "a universal train 1 … 10",
        })
}

impl HslmA {
    /// `"HSLM-A<n>"`.
    #[must_use]
    pub fn id(&self) -> String {
        format!("HSLM-A{}", self.number)
    }

    /// The axle list by the layout of Fig. 6.12 (the note, §1.1, **V2 + C**: BeamDyn's
    /// `TL.hslmA` and the Rust registry build it the same way, and SincBridgeDynamics.jl's
    /// listed axles agree to 1e-4 m), x from the leading axle:
    ///
    /// * leading power car: axles at 0, 3, 14, 17 m;
    /// * leading end coach: its own bogie 3.525 m behind, axles at 20.525 and 20.525 + d;
    /// * N + 1 articulated bogies with centres at c0 + i·D (i = 1 … N + 1),
    ///   c0 = 17 + 3.525/2 = 18.7625 m, axles at centre ± d/2;
    /// * the rear end coach and power car mirror the front.
    ///
    /// So 2N + 14 axles of load P, and first to last 2·17 + 3.525 + (N + 2)·D. (The
    /// hslm-viewer's layout, which puts the first articulated axle D − 1.5·d behind the end
    /// coach's bogie, is 1.7625 m off and not used.)
    #[must_use]
    pub fn axles(&self) -> Vec<Axle> {
        let (n, dc, d, p) = (
            self.intermediate_coaches,
            self.coach_length_m,
            self.bogie_axle_spacing_m,
            self.axle_load_n,
        );
        let c0 = HSLM_A_POWER_CAR_AXLES_M[3] + 0.5 * HSLM_A_POWER_CAR_GAP_M;
        let end_bogie = HSLM_A_POWER_CAR_AXLES_M[3] + HSLM_A_POWER_CAR_GAP_M;
        let mut front: Vec<f64> = HSLM_A_POWER_CAR_AXLES_M.to_vec();
        front.extend([end_bogie, end_bogie + d]);
        let total = self.first_to_last_axle_m();
        let mut x = front.clone();
        for i in 1..=n + 1 {
            let c = c0 + i as f64 * dc;
            x.extend([c - 0.5 * d, c + 0.5 * d]);
        }
        // The rear end coach and power car: the front mirrored about the train's middle.
        x.extend(front.iter().rev().map(|&f| total - f));
        x.into_iter()
            .map(|offset_m| Axle {
                offset_m,
                load_n: p,
            })
            .collect()
    }

    /// First-to-last axle distance 2·17 + 3.525 + (N + 2)·D, m (Fig. 6.12).
    #[must_use]
    pub fn first_to_last_axle_m(&self) -> f64 {
        2.0 * HSLM_A_POWER_CAR_AXLES_M[3]
            + HSLM_A_POWER_CAR_GAP_M
            + (self.intermediate_coaches + 2) as f64 * self.coach_length_m
    }
}

// ---------------------------------------------------------------------------------------------
// HSLM-B
// ---------------------------------------------------------------------------------------------

/// HSLM-B for one span: N point forces of 170 kN at the uniform spacing d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HslmB {
    /// The span it was chosen for, m.
    pub span_m: f64,
    /// N, number of point forces (10 … 20).
    pub axle_count: usize,
    /// d, their spacing, m (2.5 … 3.5).
    pub spacing_m: f64,
    /// Force per axle, N (170 kN).
    pub axle_load_n: f64,
    /// The span label of Fig. 6.14 whose reading was taken (the nearest), m.
    pub chart_span_m: f64,
}

/// Source of [`HSLM_B_CHART`] and [`hslm_b`].
pub const HSLM_B_SOURCE: Source = Source {
    clause: "§6.4.6.1.1(5), Figs. 6.13 and 6.14",
    confidence: "V1 (chart reading)",
    note: "170 kN forces, 10 ≤ N ≤ 20, 2.5 ≤ d ≤ 3.5 m as enforced by one Rust registry and \
           recalled; the (L, N, d) pairs are that registry's reading of Fig. 6.14 at the \
           chart's span labels, not a digitised curve: digitise Fig. 6.14 before use (the \
           note, §1.2 and §7 item 2)",
};

/// Fig. 6.14 read at its span labels: (L m, N, d m) (**V1, a chart reading**; see
/// [`HSLM_B_SOURCE`]).
pub const HSLM_B_CHART: [(f64, usize, f64); 13] = [
    (1.0, 10, 3.5),
    (1.6, 10, 3.0),
    (2.5, 10, 3.0),
    (2.8, 15, 3.0),
    (3.2, 15, 3.0),
    (3.5, 20, 3.0),
    (3.8, 20, 3.25),
    (4.2, 20, 3.25),
    (4.5, 15, 3.5),
    (4.8, 20, 2.5),
    (5.5, 10, 2.5),
    (5.8, 15, 3.5),
    (6.5, 10, 3.5),
];

/// HSLM-B force per axle, N (§6.4.6.1.1(5), **V1 + recall**).
pub const HSLM_B_AXLE_LOAD_N: f64 = 170e3;

/// HSLM-B for a simply supported span `span_m` < 7 m: N and d from the Fig. 6.14 reading at
/// the **nearest** span label of [`HSLM_B_CHART`] (ties to the shorter), flagged as a chart
/// reading (the readings are not monotonic in L, so they are not interpolated).
///
/// # Errors
/// [`En1991Error`] unless 0 < `span_m` < 7 m (Table 6.4 uses HSLM-A from 7 m).
pub fn hslm_b(span_m: f64) -> Result<HslmB, En1991Error> {
    check(
        span_m > 0.0 && span_m < 7.0,
        "Table 6.4 / Fig. 6.14",
        "span_m",
        span_m,
        "0 < L < 7 m (HSLM-B is for spans below 7 m)",
    )?;
    let mut best = HSLM_B_CHART[0];
    for row in HSLM_B_CHART {
        if (row.0 - span_m).abs() < (best.0 - span_m).abs() {
            best = row;
        }
    }
    Ok(HslmB {
        span_m,
        axle_count: best.1,
        spacing_m: best.2,
        axle_load_n: HSLM_B_AXLE_LOAD_N,
        chart_span_m: best.0,
    })
}

impl HslmB {
    /// The axle list: N forces at 0, d, 2d, … m.
    #[must_use]
    pub fn axles(&self) -> Vec<Axle> {
        (0..self.axle_count)
            .map(|i| Axle {
                offset_m: i as f64 * self.spacing_m,
                load_n: self.axle_load_n,
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------------------------
// Table 6.4: which universal trains
// ---------------------------------------------------------------------------------------------

/// The structural configuration of Table 6.4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StructureKind {
    /// A simply supported span (line-beam behaviour).
    SimplySupported,
    /// A continuous or otherwise complex structure.
    ContinuousOrComplex,
    /// A complex structure with significant local (floor or deck-plate) modes.
    ComplexWithLocalModes,
}

/// Which universal trains apply, by Table 6.4.
#[derive(Debug, Clone, PartialEq)]
pub struct UniversalTrains {
    /// HSLM-A applies: all of A1 … A10 (Annex E's single critical train for a simple span is
    /// not encoded, see [`Self::note`]).
    pub hslm_a: bool,
    /// HSLM-B applies (generated for the span by [`hslm_b`]).
    pub hslm_b: bool,
    /// The clause and its confidence.
    pub source: Source,
    /// What the row says beyond the flags.
    pub note: &'static str,
}

/// Source of [`universal_trains`].
pub const TABLE_6_4_SOURCE: Source = Source {
    clause: "§6.4.6.1.1(6), Table 6.4",
    confidence: "V1 + U",
    note: "encoded by one Rust registry (load_model_selection), wording recalled; the note, §1.3",
};

/// Table 6.4: the universal trains for a structure of span `span_m` (the span L of the member,
/// m) — simply supported: HSLM-B below 7 m, HSLM-A from 7 m; continuous or complex: HSLM-A
/// (all ten) at any span; with significant local modes: HSLM-A and HSLM-B. Annex E.2's single
/// critical HSLM-A for a simple span (ERRI D214 aggressivity) was not found, so all ten are
/// asked for, which the table allows (the note, §1.3 and §7 item 1).
///
/// # Errors
/// [`En1991Error`] for a span that is not finite and > 0.
pub fn universal_trains(
    span_m: f64,
    structure: StructureKind,
) -> Result<UniversalTrains, En1991Error> {
    check(
        span_m > 0.0,
        "Table 6.4",
        "span_m",
        span_m,
        "finite and > 0 m",
    )?;
    let short = span_m < 7.0;
    let (hslm_a, hslm_b, note) = match structure {
        StructureKind::SimplySupported if short => {
            (false, true, "simply supported, L < 7 m: HSLM-B")
        }
        StructureKind::SimplySupported => (
            true,
            false,
            "simply supported, L ≥ 7 m: HSLM-A, all of A1–A10 (Annex E's single critical train \
             not encoded)",
        ),
        StructureKind::ContinuousOrComplex => (
            true,
            false,
            "continuous or complex: all of A1–A10; check project and national requirements",
        ),
        StructureKind::ComplexWithLocalModes => (
            true,
            true,
            "complex with significant local modes: all of A1–A10 and HSLM-B",
        ),
    };
    Ok(UniversalTrains {
        hslm_a,
        hslm_b,
        source: TABLE_6_4_SOURCE,
        note,
    })
}

// ---------------------------------------------------------------------------------------------
// Damping: Table 6.6 and Fig. 6.15
// ---------------------------------------------------------------------------------------------

/// The bridge types of Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum BridgeType {
    /// Steel and composite.
    SteelComposite,
    /// Prestressed concrete.
    PrestressedConcrete,
    /// Filler beam and reinforced concrete.
    FillerBeamReinforcedConcrete,
}

impl BridgeType {
    /// Every type, in Table 6.6's order.
    pub const ALL: [BridgeType; 3] = [
        BridgeType::SteelComposite,
        BridgeType::PrestressedConcrete,
        BridgeType::FillerBeamReinforcedConcrete,
    ];

    /// The key value naming the type in an input file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            BridgeType::SteelComposite => "steel_composite",
            BridgeType::PrestressedConcrete => "prestressed_concrete",
            BridgeType::FillerBeamReinforcedConcrete => "filler_beam_reinforced_concrete",
        }
    }

    /// The type of a key value ([`Self::name`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// Source of [`lower_bound_damping_ratio`].
pub const TABLE_6_6_SOURCE: Source = Source {
    clause: "§6.4.6.3.1(3), Table 6.6",
    confidence: "V2",
    note: "SincBridgeDynamics.jl ec1damping and the MIDAS rail-bridge plugin's damping() \
           ('per EN1991-2:2003, Clause 6.4.6.3 (2)') agree with recall; the note, §1.5",
};

/// Table 6.6, the lower limit of the damping ratio for the dynamic analysis, as a **fraction**
/// (the table is in per cent), of a span `span_m` (the span L of the member, m):
///
/// | type | L < 20 m | L ≥ 20 m |
/// |---|---|---|
/// | steel and composite | 0.5 + 0.125·(20 − L) % | 0.5 % |
/// | prestressed concrete | 1.0 + 0.07·(20 − L) % | 1.0 % |
/// | filler beam and reinforced concrete | 1.5 + 0.07·(20 − L) % | 1.5 % |
///
/// The same ζ applies to every mode up to the highest frequency considered.
///
/// # Errors
/// [`En1991Error`] for a span that is not finite and > 0.
pub fn lower_bound_damping_ratio(bridge_type: BridgeType, span_m: f64) -> Result<f64, En1991Error> {
    check(
        span_m > 0.0,
        "Table 6.6",
        "span_m",
        span_m,
        "finite and > 0 m",
    )?;
    let (base, slope) = match bridge_type {
        BridgeType::SteelComposite => (0.5, 0.125),
        BridgeType::PrestressedConcrete => (1.0, 0.07),
        BridgeType::FillerBeamReinforcedConcrete => (1.5, 0.07),
    };
    let percent = if span_m < 20.0 {
        base + slope * (20.0 - span_m)
    } else {
        base
    };
    Ok(percent / 100.0)
}

/// Source of [`additional_damping_ratio`].
pub const FIG_6_15_SOURCE: Source = Source {
    clause: "§6.4.6.3.1(4), Fig. 6.15 / Eq. 6.12 (ζ_total = ζ + Δζ, Eq. 6.13: number U)",
    confidence: "V2− (formula); U (where it applies); C (the clamp at 0)",
    note: "the MIDAS plugin and recall agree exactly on the formula; it applies to simply \
           supported spans L < 30 m loaded by moving forces (HSLM or real trains), not with a \
           vehicle–bridge interaction model (U); the numerator changes sign at \
           L = 0.0187/0.00064 = 29.22 m, so Δζ is clamped at 0 (C; the MIDAS plugin does not \
           clamp); L is the span, not the bridge length; the note, §1.5",
};

/// Fig. 6.15 / Eq. 6.12, the additional damping Δζ for the train–bridge interaction, as a
/// **fraction** (the formula is in per cent), of a simply supported span `span_m` (m):
///
/// `Δζ = (0.0187·L − 0.00064·L²) / (1 − 0.0441·L − 0.0044·L² + 0.000255·L³)` %, for L < 30 m,
/// clamped at 0 (it turns negative above 29.22 m); 0 for L ≥ 30 m. To be added to the Table 6.6
/// ζ only for moving-force analyses (see [`FIG_6_15_SOURCE`]).
///
/// # Errors
/// [`En1991Error`] for a span that is not finite and > 0.
pub fn additional_damping_ratio(span_m: f64) -> Result<f64, En1991Error> {
    check(
        span_m > 0.0,
        "Fig. 6.15",
        "span_m",
        span_m,
        "finite and > 0 m",
    )?;
    if span_m >= 30.0 {
        return Ok(0.0);
    }
    let l = span_m;
    let percent = (0.0187 * l - 0.00064 * l * l)
        / (1.0 - 0.0441 * l - 0.0044 * l * l + 0.000_255 * l.powi(3));
    Ok(percent.max(0.0) / 100.0)
}

// ---------------------------------------------------------------------------------------------
// Annex C: φ″
// ---------------------------------------------------------------------------------------------

/// Source of [`phi_double_prime`].
pub const ANNEX_C_PHI2_SOURCE: Source = Source {
    clause: "Annex C, Eq. C.4 (equation number U)",
    confidence: "V2",
    note: "an EN 15528 implementation (bacadra), a second UIC 776-1 implementation and recall \
           agree; standards.md §1.4 and the note, §1.6",
};

/// Annex C, the dynamic increment for track irregularities,
/// `φ″ = (a/100)·[56·e^(−(Lφ/10)²) + 50·(Lφ·n0/80 − 1)·e^(−(Lφ/20)²)]`, φ″ ≥ 0, with
/// a = min(v/22, 1) (v in m/s), for the determinant length `l_phi_m` (Lφ, m), the first bending
/// frequency of the loaded bridge `n0_hz` (Hz) and the maximum permitted speed `speed_m_per_s`.
///
/// # Errors
/// [`En1991Error`] unless Lφ > 0, n0 > 0 and v ≥ 0, all finite.
pub fn phi_double_prime(l_phi_m: f64, n0_hz: f64, speed_m_per_s: f64) -> Result<f64, En1991Error> {
    check(
        l_phi_m > 0.0,
        "Annex C",
        "l_phi_m",
        l_phi_m,
        "finite and > 0 m",
    )?;
    check(n0_hz > 0.0, "Annex C", "n0_hz", n0_hz, "finite and > 0 Hz")?;
    check(
        speed_m_per_s >= 0.0,
        "Annex C",
        "speed_m_per_s",
        speed_m_per_s,
        "finite and >= 0 m/s",
    )?;
    let a = (speed_m_per_s / 22.0).min(1.0);
    let l = l_phi_m;
    let value = a / 100.0
        * (56.0 * (-(l / 10.0).powi(2)).exp()
            + 50.0 * (l * n0_hz / 80.0 - 1.0) * (-(l / 20.0).powi(2)).exp());
    Ok(value.max(0.0))
}
