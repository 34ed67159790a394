//! Response quantities the engine checks, their canonical units, and confidence tags.

use std::fmt;

/// A response quantity a rule applies to.
///
/// The ids and canonical units are fixed: a rule table naming a quantity must state exactly the
/// canonical unit, or loading fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// Impact factor `I = (d_dyn − d_sta)/d_sta` (seed paper Eq. 15), dimensionless.
    ImpactFactor,
    /// Deck vertical acceleration, filtered peak per EN 1990 A2.4.4.2.1, m/s².
    DeckAcceleration,
    /// Peak vertical carbody acceleration, m/s².
    CarbodyAcceleration,
    /// Sperling ride index Wz, dimensionless.
    SperlingWz,
    /// ISO 2631-1 Wk-weighted RMS acceleration a_w, m/s².
    Iso2631Aw,
    /// GB 10070-88 vertical vibration level VLz, dB re 1e-6 m/s².
    Gb10070Vlz,
    /// FTA ground-borne vibration level: maximum 1-s running RMS velocity, VdB re 1 µin/s.
    FtaVdb,
    /// FTA 1/3-octave velocity spectrum, VdB per band (a spectrum quantity).
    FtaThirdOctaveVdb,
    /// First vertical bending frequency n0 of the bridge, Hz.
    F1,
    /// Wheel unloading ratio ΔQ/Q₀ = (Q₀ − Q_min)/Q₀ of the worst wheelset while it is on the
    /// bridge or its transitions, dimensionless (1 or more: the wheel lost contact).
    WheelUnloading,
}

impl Quantity {
    /// Every quantity, in declaration order.
    pub const ALL: [Quantity; 10] = [
        Quantity::ImpactFactor,
        Quantity::DeckAcceleration,
        Quantity::CarbodyAcceleration,
        Quantity::SperlingWz,
        Quantity::Iso2631Aw,
        Quantity::Gb10070Vlz,
        Quantity::FtaVdb,
        Quantity::FtaThirdOctaveVdb,
        Quantity::F1,
        Quantity::WheelUnloading,
    ];

    /// The id used in rule tables (`quantity = "..."`).
    #[must_use]
    pub fn id(self) -> &'static str {
        match self {
            Quantity::ImpactFactor => "impact_factor",
            Quantity::DeckAcceleration => "deck_acceleration",
            Quantity::CarbodyAcceleration => "carbody_acceleration",
            Quantity::SperlingWz => "sperling_wz",
            Quantity::Iso2631Aw => "iso2631_aw",
            Quantity::Gb10070Vlz => "gb10070_vlz",
            Quantity::FtaVdb => "fta_vdb",
            Quantity::FtaThirdOctaveVdb => "fta_third_octave_vdb",
            Quantity::F1 => "f1",
            Quantity::WheelUnloading => "wheel_unloading_ratio",
        }
    }

    /// The canonical unit a rule on this quantity must declare.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::ImpactFactor | Quantity::SperlingWz | Quantity::WheelUnloading => "-",
            Quantity::DeckAcceleration | Quantity::CarbodyAcceleration | Quantity::Iso2631Aw => {
                "m/s^2"
            }
            Quantity::Gb10070Vlz => "dB",
            Quantity::FtaVdb | Quantity::FtaThirdOctaveVdb => "VdB",
            Quantity::F1 => "Hz",
        }
    }

    /// True for spectrum quantities (a list of band centre frequency and level).
    #[must_use]
    pub fn is_spectrum(self) -> bool {
        matches!(self, Quantity::FtaThirdOctaveVdb)
    }

    /// True when the quantity is a level in decibels; utilisation is then a ratio of linear
    /// amplitudes, `10^((value − limit)/20)`.
    #[must_use]
    pub fn is_decibel(self) -> bool {
        matches!(
            self,
            Quantity::Gb10070Vlz | Quantity::FtaVdb | Quantity::FtaThirdOctaveVdb
        )
    }

    /// Looks a quantity up by its table id.
    #[must_use]
    pub fn from_id(id: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.id() == id)
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

/// How well a number is sourced, as tagged in the standards notes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Confidence {
    /// Two independent public sources, or one plus an exact numerical self-consistency check.
    V2,
    /// Exactly one public source.
    V1,
    /// Uncertain: recollection, not found in a searchable source. Check before relying on it.
    U,
}

impl Confidence {
    /// Parses `"V2"`, `"V1"` or `"U"`.
    #[must_use]
    pub fn from_tag(tag: &str) -> Option<Confidence> {
        match tag {
            "V2" => Some(Confidence::V2),
            "V1" => Some(Confidence::V1),
            "U" => Some(Confidence::U),
            _ => None,
        }
    }

    /// The tag as written in the tables.
    #[must_use]
    pub fn tag(self) -> &'static str {
        match self {
            Confidence::V2 => "V2",
            Confidence::V1 => "V1",
            Confidence::U => "U",
        }
    }
}

impl fmt::Display for Confidence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.tag())
    }
}

/// What kind of limit a rule is: it decides what a failure of the rule means for the bridge
/// (see `docs/assessment.md` and the rule-kind table of `codes/README.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// A safety or serviceability limit state: a failure of a governing rule fails the bridge.
    Limit,
    /// A passenger comfort level: fails the bridge only where the inventory asks for that
    /// comfort level (`comfort_level`).
    Comfort,
    /// A receptor criterion for people or buildings near the line: its own verdict table;
    /// governs only where the inventory says so and names the receptor basis.
    Environmental,
    /// Decides whether a further analysis or check is needed: reported as information with its
    /// reason, never a failure.
    Screening,
    /// Shown for information only: never a failure.
    Informative,
}

impl Kind {
    /// Every kind, in declaration order.
    pub const ALL: [Kind; 5] = [
        Kind::Limit,
        Kind::Comfort,
        Kind::Environmental,
        Kind::Screening,
        Kind::Informative,
    ];

    /// The word used in rule tables and results (`kind = "limit"`).
    #[must_use]
    pub fn id(self) -> &'static str {
        match self {
            Kind::Limit => "limit",
            Kind::Comfort => "comfort",
            Kind::Environmental => "environmental",
            Kind::Screening => "screening",
            Kind::Informative => "informative",
        }
    }

    /// Looks a kind up by its table word.
    #[must_use]
    pub fn from_id(id: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.id() == id)
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

/// Serialised as its table id (`"impact_factor"`), the same word the tables use.
impl serde::Serialize for Quantity {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.id())
    }
}

impl<'de> serde::Deserialize<'de> for Quantity {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Quantity::from_id(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown quantity {s:?}")))
    }
}

/// Serialised as its table word (`"limit"`).
impl serde::Serialize for Kind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.id())
    }
}

impl<'de> serde::Deserialize<'de> for Kind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Kind::from_id(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown rule kind {s:?}")))
    }
}

/// Serialised as its tag (`"V2"`).
impl serde::Serialize for Confidence {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.tag())
    }
}

impl<'de> serde::Deserialize<'de> for Confidence {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Confidence::from_tag(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown confidence tag {s:?}")))
    }
}
