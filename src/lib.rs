//! # spancheck
//!
//! Tells a railway whether its existing bridges can carry faster trains.
//!
//! ## Steps
//! 1. [`model`]: read and validate an inventory (`bridges/*.toml`): bridges, vehicles, trains,
//!    track classes, all in SI units with the unit in every key; with the train library
//!    (`trains/*.toml`, [`model::library`]) merged in.
//! 2. [`fe`]: build the finite-element structure — the simply supported deck (Hermite
//!    Euler–Bernoulli elements, consistent mass, Rayleigh damping fitted to modes 1 and 2) and,
//!    in the coupled model, the rail on its viscoelastic foundation — with banded matrices;
//!    natural frequencies and mode shapes ([`fe::modes`]).
//! 3. [`solver`]: integrate `M·ü + C·u̇ + K·u = F(t)` in time with Newmark-β — constant axle
//!    forces, or the coupled train–track–bridge model of seed Eq. 7 with 10-DOF coaches (12
//!    DOFs for vehicles with three-axle bogies) — and
//!    compute the exact static reference of the impact factor `I = (d_dyn − d_sta)/d_sta`
//!    (seed Eq. 15).
//! 4. [`signal`]: derive the metrics engineers judge by (Sperling Wz, ISO 2631-1 Wk level,
//!    GB 10070 VLz, FTA VdB, EN 1990 deck acceleration, spectra, resonance speeds) from time
//!    histories; and synthesise random track irregularity (FRA PSD).
//! 5. [`codes`]: load the rule tables of `codes/*.toml` and turn metrics into verdicts that cite
//!    their clause.
//!
//! [`en1991_2`] holds the EN 1991-2 dynamic-analysis data (universal trains HSLM-A/B, Table
//! 6.4, Table 6.6 damping, Δζ, φ″) with their clauses.
//!
//! [`analytical`] holds the closed-form and independent reference solutions the engine is
//! verified against; nothing on the production path calls it.
//!
//! Sign convention: vertical displacements, velocities, accelerations and forces are positive
//! **downward**; `x` runs in the direction of travel from the entry bearing of the span.
#![deny(missing_docs)]

pub mod analytical;
pub mod assess;
pub mod bounds;
pub mod codes;
pub mod compliance;
pub mod en1991_2;
pub mod error;
pub mod fe;
pub mod impact;
pub mod manifest;
pub mod metrics;
pub mod model;
pub mod numeric;
pub mod report;
pub mod shard;
pub mod signal;
pub mod simulate;
pub mod solver;
pub mod verification;
pub mod verify;

pub use error::{Error, InputError, Result};
