//! The start (and end) of the modelled track, made invisible to the vehicles.
//!
//! A coupled run models a finite stretch of track: rigid ground, then the 10 m over which the
//! rail's foundation softens from 100× to its open-track stiffness
//! ([`crate::fe::transition_factor`]), then the open track and the bridge, and the same in
//! reverse at the far end. Under its static load a wheel on the open track sits lower than on
//! rigid ground by the track's static deflection (0.3–0.5 mm under a 161 kN wheelset on the seed
//! track classes), so every wheel that enters the modelled track descends by that much over
//! the transition, and climbs back at the far end. That is a change of support no real train
//! meets (it comes from kilometres of the same track), and the carbody, ≈ 1 Hz with a decay
//! time of ≈ 1 s, carried it into its comfort window: Sperling's Wz moved by 2–7 % on smooth
//! track when the modelled approach doubled (issue 24; `docs/model.md` §6, §13 limitation 8).
//!
//! The cure here: each wheel's contact point is lowered, off the open track, by the static
//! deflection the open track would have under it and the modelled track does not,
//!
//! `c_w(x) = P_w · (G(x_ref) − G(x))`  on the transition (`x` within `x_ref` of a far end),
//! `c_w(x) = P_w · G(x_ref)`            on the rigid ground beyond the far ends,
//! `c_w(x) = 0`                         elsewhere (the open track and the bridge),
//!
//! where `P_w` is the wheel's load (below) and `G(x)` the static deflection of the modelled
//! track at `x` under a unit load at `x` (the diagonal of the static flexibility, from the
//! structure's own stiffness matrix), tabulated every [`TABLE_STEP_M`] from each far end to
//! `x_ref`, [`REFERENCE_BEYOND_M`] past the end of the transition, where `G` is that of the
//! open track (the stiffened zone's influence decays as `e^(−βx)`, `β ≈ 1.4–1.7 /m`; the
//! lowering is within 0.2 % of Hetényi's closed form on R2, test
//! `track_start::a_coach_enters_the_modelled_track_at_the_open_tracks_level`).
//! The wheel's static path is then level from the rigid ground through the transition onto
//! the open track. `c_w` is continuous (`G` is zero at the pinned end and equals `G(x_ref)` at
//! `x_ref`) and piecewise linear between table points.
//!
//! `P_w` is the wheel's effective load ([`TrackStart::effective_loads_n`]): the open track's
//! static deflection under the wheel with the whole train on it (from the model's own
//! influence line at `x_ref`) over the deflection under a unit load; a bogie's second axle
//! 2.5 m away lifts the rail under the first by about 3 %. What it neglects: how the
//! neighbours' share changes inside the transition, and the dynamic part of the deflection;
//! both are below the change of support by a factor of 30 or more. It adds nothing on the open track or the bridge, so every response there is the
//! model's own. A vehicle standing on rigid ground (the start of a run) is in equilibrium
//! with its wheels lowered by `c_w`, as it would be on the open track.
//!
//! Written by hand: a table of a few hundred banded solves at set-up and a linear
//! interpolation per wheel and step; no crate does this model-specific job.

use crate::error::Result;
use crate::fe::{beam::Shape, factor_error, Structure, TRANSITION_LENGTH_M};

/// Spacing of the flexibility table, m.
pub const TABLE_STEP_M: f64 = 0.05;

/// How far past the end of the transition the reference deflection `G(x_ref)` is taken, m
/// (about 3/β on the seed tracks).
pub const REFERENCE_BEYOND_M: f64 = 2.0;

/// The per-unit-load lowering of a wheel's contact point at the two ends of the modelled
/// track (scaled by the wheel's load of [`TrackStart::effective_loads_n`]).
#[derive(Debug, Clone)]
pub struct TrackStart {
    /// Entry end of the running beam, m.
    xa: f64,
    /// Exit end of the running beam, m.
    xb: f64,
    /// `G(x_ref) − G(xa + j·step)`, m/N, `j = 0..`, the last entry zero.
    entry: Vec<f64>,
    /// `G(x_ref) − G(xb − j·step)`, m/N.
    exit: Vec<f64>,
    /// The table spacing, m.
    step: f64,
    /// The open track's static influence line from `x_ref` towards the bridge, per newton:
    /// `I(j·step)`, `j = 0..`, over [`NEIGHBOUR_REACH_M`] (or the room there is).
    influence: Vec<f64>,
}

/// Distance over which another wheel's load adds to the open track's deflection under a
/// wheel, m: `e^(−βx)` is 1e-3 at 7/β, 4.9 m on the softest seed track (R1, β = 1.41 /m).
pub const NEIGHBOUR_REACH_M: f64 = 6.0;

impl TrackStart {
    /// The table of a structure with a modelled track, or `None` without one (the axles then
    /// run on the deck, whose ends are its bearings: no change of support to hide).
    ///
    /// # Errors
    /// The static stiffness matrix not positive definite.
    pub fn new(structure: &Structure) -> Result<Option<Self>> {
        let Some(rail) = structure.rail.as_ref() else {
            return Ok(None);
        };
        let (xa, xb) = rail.extent();
        let k = structure
            .stiffness
            .factor()
            .map_err(factor_error("static stiffness matrix"))?;
        // x_ref within the approach (the bearings sit at 0 and span_m), on the far side of
        // the transition where the approach is long enough.
        let approach = (0.0 - xa).min(xb - structure.span_m).max(0.0);
        let reach = (TRANSITION_LENGTH_M + REFERENCE_BEYOND_M).min(approach);
        let m = (reach / TABLE_STEP_M).floor() as usize;
        let step = if m == 0 { 0.0 } else { reach / m as f64 };
        // The static deflection under a unit load at `at` (zero off the rail), in `u`.
        let deflect = |at: f64, u: &mut Vec<f64>| -> bool {
            u.clear();
            u.resize(structure.n_dof, 0.0);
            let Some((e, xi)) = rail.locate(at) else {
                return false;
            };
            let sh = Shape::at(xi, rail.element_length(e));
            for (d, n) in rail.element_dofs(e).iter().zip(sh.n) {
                if let Some(g) = d {
                    u[*g] += n;
                }
            }
            k.solve_in_place(u);
            true
        };
        let mut u = Vec::new();
        let mut flexibility = |at: f64| -> f64 {
            if deflect(at, &mut u) {
                rail.value_at(at, &u)
            } else {
                0.0
            }
        };
        let mut table = |sign: f64, end: f64| -> Vec<f64> {
            let g: Vec<f64> = (0..=m)
                .map(|j| flexibility(end + sign * j as f64 * step))
                .collect();
            let g_ref = g[m];
            g.iter().map(|gj| g_ref - gj).collect()
        };
        let entry = table(1.0, xa);
        let exit = table(-1.0, xb);
        // The influence line of a unit load at x_ref, read towards the bridge.
        let x_ref = xa + m as f64 * step;
        let mut influence = Vec::new();
        let mut u = Vec::new();
        if step > 0.0 && deflect(x_ref, &mut u) {
            let reach = NEIGHBOUR_REACH_M.min(0.0 - x_ref).max(0.0);
            let n = (reach / step).floor() as usize;
            influence = (0..=n)
                .map(|j| rail.value_at(x_ref + j as f64 * step, &u))
                .collect();
        }
        Ok(Some(Self {
            xa,
            xb,
            entry,
            exit,
            step,
            influence,
        }))
    }

    /// Per wheel, the load whose lowering [`TrackStart::offset`] scales: the open track's
    /// static deflection under the wheel with every wheel of the train standing on it,
    /// divided by the deflection under a unit load, N. A bogie's second axle 2.5 m away lifts
    /// the rail under the first by about 3 % (`e^(−βa)(cos βa + sin βa)` < 0 there), so this
    /// is a little below the wheel's own load. `offsets_m` are the wheels' distances behind
    /// the front, `loads_n` their static loads.
    #[must_use]
    pub fn effective_loads_n(&self, offsets_m: &[f64], loads_n: &[f64]) -> Vec<f64> {
        let i0 = self.influence.first().copied().unwrap_or(0.0);
        if i0 <= 0.0 || self.step == 0.0 {
            return loads_n.to_vec();
        }
        let at = |d: f64| interpolate(&self.influence, self.step, d.abs()).0;
        offsets_m
            .iter()
            .map(|&xw| {
                offsets_m
                    .iter()
                    .zip(loads_n)
                    .map(|(&xj, &pj)| pj * at(xw - xj) / i0)
                    .sum()
            })
            .collect()
    }

    /// The lowering of a contact point at `x` per newton of static wheel load, m/N, and its
    /// slope d/dx, 1/N.
    #[must_use]
    #[inline(always)]
    pub fn offset(&self, x: f64) -> (f64, f64) {
        if x <= self.xa {
            return (self.entry[0], 0.0);
        }
        if x >= self.xb {
            return (self.exit[0], 0.0);
        }
        let (table, s, sign) = if x - self.xa < self.xb - x {
            (&self.entry, x - self.xa, 1.0)
        } else {
            (&self.exit, self.xb - x, -1.0)
        };
        let (value, slope) = interpolate(table, self.step, s);
        (value, sign * slope)
    }

    /// The table's reference deflection per newton at the entry, `G(x_ref)`, m/N: the static
    /// deflection of the open track under a unit load (for tests and the documentation).
    #[must_use]
    pub fn open_track_flexibility_m_per_n(&self) -> f64 {
        self.entry[0]
    }
}

/// Linear interpolation of `table`, sampled every `step` from 0, at `s ≥ 0`: the value and
/// its slope d/ds; zero from the last sample on (the lowering tables end at zero there, the
/// influence line is taken as zero beyond its reach) and for an empty table or a zero step.
#[inline(always)]
fn interpolate(table: &[f64], step: f64, s: f64) -> (f64, f64) {
    let last = table.len().saturating_sub(1);
    if step == 0.0 || last == 0 || s >= last as f64 * step {
        return (0.0, 0.0);
    }
    let t = s / step;
    let j = (t.floor() as usize).min(last - 1);
    let f = t - j as f64;
    let (a, b) = (table[j], table[j + 1]);
    (a + f * (b - a), (b - a) / step)
}
