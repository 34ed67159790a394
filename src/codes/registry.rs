//! The fixed registry of context variables and categorical selectors a rule may use.
//!
//! Formulas may only name variables listed here (plus the per-file `[constants]`), and `when`
//! selectors may only name selectors listed here with one of their allowed values. Both are
//! checked when a table is loaded, so a typo in a table is a load error, not a silent
//! "not applicable".

/// A numeric context variable known to the engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Name used in formulas, validity ranges and examples.
    pub name: &'static str,
    /// Unit the value is expressed in.
    pub unit: &'static str,
    /// What the variable means.
    pub description: &'static str,
    /// Value used to probe a formula at load time (clamped into the rule's validity range).
    pub probe: f64,
    /// True when the engine sets the value per spectrum band; never set from a `Context`.
    pub per_band: bool,
}

/// The known numeric variables.
pub const VARIABLES: &[Variable] = &[
    Variable {
        name: "L_m",
        unit: "m",
        description: "span or determinant length: the length the rule's clause defines \
                      (effective span, loaded length, EN 1991-2 Lφ)",
        probe: 20.0,
        per_band: false,
    },
    Variable {
        name: "v_kmh",
        unit: "km/h",
        description: "train speed (or maximum line speed where the clause says so)",
        probe: 100.0,
        per_band: false,
    },
    Variable {
        name: "v_m_per_s",
        unit: "m/s",
        description: "the same speed in m/s; set together with v_kmh",
        probe: 27.8,
        per_band: false,
    },
    Variable {
        name: "f1_hz",
        unit: "Hz",
        description: "first vertical bending frequency n0 of the loaded bridge",
        probe: 5.0,
        per_band: false,
    },
    Variable {
        name: "S_girder_m",
        unit: "m",
        description: "centre-to-centre spacing of girders or stringers (AREMA rocking effect)",
        probe: 2.0,
        per_band: false,
    },
    Variable {
        name: "f_hz",
        unit: "Hz",
        description: "band centre frequency; set by the engine for each band of a spectrum",
        probe: 16.0,
        per_band: true,
    },
];

/// A categorical selector known to the engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Selector {
    /// Name used in `when` tables and in `Context::with_selector`.
    pub name: &'static str,
    /// The values it may take.
    pub values: &'static [&'static str],
    /// What the selector means.
    pub description: &'static str,
}

/// The known selectors.
pub const SELECTORS: &[Selector] = &[
    Selector {
        name: "track_type",
        values: &["ballasted", "direct_fastened"],
        description: "track form on the deck (EN 1990 A2 deck acceleration limits)",
    },
    Selector {
        name: "track_maintenance",
        values: &["careful", "standard"],
        description: "track maintenance standard (EN 1991-2 Φ2/Φ3; Iranian 'good'/'other')",
    },
    Selector {
        name: "comfort_level",
        values: &["very_good", "good", "acceptable"],
        description: "target passenger comfort level (EN 1990 A2.4.4.3)",
    },
    Selector {
        name: "gb_zone",
        values: &[
            "special_residential",
            "residential_cultural_educational",
            "mixed_commercial",
            "industrial",
            "arterial_road",
            "railway_trunk",
        ],
        description: "GB 10070-88 application zone",
    },
    Selector {
        name: "period",
        values: &["day", "night"],
        description: "time of day (GB 10070-88; hours are set locally)",
    },
    Selector {
        name: "fta_land_use",
        values: &["category_1", "category_2", "category_3"],
        description: "FTA land-use category (1 sensitive equipment, 2 residences, 3 institutional)",
    },
    Selector {
        name: "event_frequency",
        values: &["frequent", "occasional", "infrequent"],
        description: "FTA events per day: frequent > 70, occasional 30–70, infrequent < 30",
    },
    Selector {
        name: "fta_curve",
        values: &[
            "workshop",
            "office",
            "residential_day",
            "residential_night",
            "vc_a",
            "vc_b",
            "vc_c",
            "vc_d",
            "vc_e",
        ],
        description: "FTA detailed-analysis criterion curve for the receiver",
    },
];

/// Looks a variable up by name.
#[must_use]
pub fn variable(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// Looks a selector up by name.
#[must_use]
pub fn selector(name: &str) -> Option<&'static Selector> {
    SELECTORS.iter().find(|s| s.name == name)
}

/// Names of all variables, comma-separated, for error messages.
#[must_use]
pub fn variable_names() -> String {
    VARIABLES
        .iter()
        .map(|v| v.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Names of all selectors, comma-separated, for error messages.
#[must_use]
pub fn selector_names() -> String {
    SELECTORS
        .iter()
        .map(|s| s.name)
        .collect::<Vec<_>>()
        .join(", ")
}
