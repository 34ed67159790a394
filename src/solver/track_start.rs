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
//! where `P_w` is the wheel's static load and `G(x)` the static deflection of the modelled
//! track at `x` under a unit load at `x` (the diagonal of the static flexibility, from the
//! structure's own stiffness matrix), tabulated every [`TABLE_STEP_M`] from each far end to
//! `x_ref`, [`REFERENCE_BEYOND_M`] past the end of the transition, where `G` is that of the
//! open track (within 0.1 %: the rail's influence decays as `e^(−βx)`, `β ≈ 1.4–1.7 /m`).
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
/// track ([`TrackStart::offset`] scales it by the wheel's static load).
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
        let mut x = vec![0.0; structure.n_dof];
        let mut flexibility = |at: f64| -> f64 {
            let Some((e, xi)) = rail.locate(at) else {
                return 0.0;
            };
            let sh = Shape::at(xi, rail.element_length(e));
            let dofs = rail.element_dofs(e);
            x.fill(0.0);
            for (d, n) in dofs.iter().zip(sh.n) {
                if let Some(g) = d {
                    x[*g] += n;
                }
            }
            k.solve_in_place(&mut x);
            dofs.iter()
                .zip(sh.n)
                .map(|(d, n)| d.map_or(0.0, |g| n * x[g]))
                .sum()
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
        if step > 0.0 {
            let Some((e, xi)) = rail.locate(x_ref) else {
                return Ok(None);
            };
            let sh = Shape::at(xi, rail.element_length(e));
            let mut u = vec![0.0; structure.n_dof];
            for (d, n) in rail.element_dofs(e).iter().zip(sh.n) {
                if let Some(g) = d {
                    u[*g] += n;
                }
            }
            k.solve_in_place(&mut u);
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
        let last = self.influence.len() - 1;
        let at = |d: f64| -> f64 {
            let t = d.abs() / self.step;
            if t >= last as f64 {
                return 0.0;
            }
            let j = t.floor() as usize;
            let f = t - j as f64;
            self.influence[j] + f * (self.influence[j + 1] - self.influence[j])
        };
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
        let last = table.len() - 1;
        if self.step == 0.0 || s >= last as f64 * self.step {
            return (0.0, 0.0);
        }
        let t = s / self.step;
        let j = (t.floor() as usize).min(last - 1);
        let f = t - j as f64;
        let (a, b) = (table[j], table[j + 1]);
        (a + f * (b - a), sign * (b - a) / self.step)
    }

    /// The table's reference deflection per newton at the entry, `G(x_ref)`, m/N: the static
    /// deflection of the open track under a unit load (for tests and the documentation).
    #[must_use]
    pub fn open_track_flexibility_m_per_n(&self) -> f64 {
        self.entry[0]
    }
}
