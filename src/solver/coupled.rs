//! The coupled train–track–bridge model (seed Eq. 7), integrated with Newmark-β.
//!
//! ## Equations
//! Structure (rail and deck, or deck alone): `M·ü + C·u̇ + K·u = Σ_w N_w·P_w`, where contact
//! `w` at `x_w = x_front − offset_w` presses on the running beam with
//!
//! `P_w = P_static,w + k_w·(gᵀq − z_w) + c_w·(gᵀq̇ − ż_w)`,
//!
//! a massless spring–dashpot between the vehicle point `gᵀq` (a wheelset DOF on its Hertzian
//! contact spring, or a benchmark sprung mass on its suspension) and the rail top under it,
//! which follows the deflected rail and its irregularity (direct coupling):
//! `z_w = N·u + r`, `ż_w = N·u̇ + v·N′·u + v·r′` (`r` the downward irregularity, `N` the
//! Hermite shape functions at the contact point, `v·N′·u` the convective term). Wheelset
//! inertia sits on its own vehicle DOF (see [`super::vehicle`] for why the mass is not put on
//! the rail's shape functions), so no acceleration of the contact point is needed. Vehicles:
//! `M_v·q̈ + C_v·q̇ + K_v·q = Σ_w g_w·(k_w·z_w + c_w·ż_w)`, where `K_v`, `C_v` hold the
//! suspensions and contact springs (seed Eq. 4, 6 for the body rows) and `g_w` picks the DOF
//! above contact `w`.
//!
//! ## Solution per step (why it is cheap)
//! Newmark turns each step into `S·u₊ = b` with `S = A + Σ_w N_w·z_wᵀ`, where
//! `A = K + a0·M + a1·C` is the constant structural matrix (banded, factorised once) and the
//! wheel terms are a rank-`r` update (`r` = wheels on the modelled track). The vehicle DOFs are
//! eliminated exactly first: `A_v = K_v + a0·M_v + a1·C_v` is constant and block-diagonal, so
//! `A_v⁻¹` and the wheel-to-wheel couplings `G = gᵀ·A_v⁻¹·g` of each coach are precomputed.
//! `S` is then solved by the Woodbury identity `S⁻¹b = y − A⁻¹U·(I + ZᵀA⁻¹U)⁻¹·Zᵀy`,
//! `y = A⁻¹b`. The `r × r` capacitance needs `A⁻¹` only between the DOFs of elements carrying
//! wheels; those entries come from a receptance table `R = A⁻¹` restricted to the running
//! beam's DOFs, computed once per structure and time step (one banded solve per DOF) and
//! shared by every speed of a sweep. A step therefore costs two banded mat-vecs, two banded
//! solves and `O(r²)` table work — no dense `n × n` operation, no refactorisation.
//!
//! Where every contact is undamped (a coach's wheelsets on their Hertzian springs), `z_w` is
//! `N_w` scaled, the update is `N·D·Nᵀ` with `D = K − K·G·K` symmetric, and the capacitance is
//! taken in the symmetric positive definite form `(D⁻¹ + NᵀA⁻¹N)·s = Nᵀy` (see
//! `SpdCapacitance`): half of its table part, no assembly, and an elimination without
//! pivoting in half the LU's operations.
//!
//! Wheels outside the modelled rail run on rigid ground (their `z` is the irregularity
//! alone). A contact force below zero (the wheel would lift) is reported with time and axle;
//! the linear model keeps the contact bilateral. Unbounded growth (|u| or |q| beyond 1 m) or a
//! non-finite value stops the run with [`Error::Diverged`] naming time and cause.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::profile::{ProfileSample, RailProfile};
use super::track_start::TrackStart;
use super::vehicle::{Consist, UnitKind, COACH_DOFS};
use super::{Newmark, NewmarkCoefficients, Stats};
use crate::error::{Error, Result};
use crate::fe::band::{dot, BlockLdl, FusedPair};
use crate::fe::beam::{dot4, Shape};
use crate::fe::{factor_error, Structure};

/// Speed-independent precomputation for one structure, consist and time step.
#[derive(Debug)]
pub struct CoupledSystem<'a> {
    structure: &'a Structure,
    consist: &'a Consist,
    newmark: Newmark,
    c: NewmarkCoefficients,
    a_s: BlockLdl,
    /// `M` and `C` fused for the right-hand side.
    mc: FusedPair,
    /// Receptance table `A⁻¹` among running-beam DOFs by pairs of nodes: entry `i·nn + j`
    /// holds the four receptances between node `i`'s DOFs (`w`, `θ`) and node `j`'s
    /// (constrained DOFs as zeros), so that the 4 × 4 block of two elements is four quads in
    /// at most four cache lines (a row-major table of DOFs took four rows of it, 4–6 lines).
    r_quads: Vec<Quad>,
    /// Nodes of the running beam.
    nn: usize,
    /// Per running-beam element: where its four DOFs sit in the padded structural vectors, a
    /// constrained DOF pointing at the first padding slot (which stays zero).
    elem_slots: Vec<[usize; 4]>,
    /// Per running-beam element: 1 for a free DOF, 0 for a constrained one. Shape functions
    /// are masked with it, so a constrained DOF contributes exact zeros and needs no branch.
    elem_mask: Vec<[f64; 4]>,
    /// Per unit: `A_v⁻¹` (row-major, `n_u × n_u`).
    unit_inv: Vec<Vec<f64>>,
    /// Per unit: `C_v` (row-major, `n_u × n_u`).
    unit_damping: Vec<Vec<f64>>,
    /// Rigid track before the running beam on which the train starts
    /// ([`CoupledSystem::with_lead_in`], [`CoupledSystem::with_irregularity_lead_in`]).
    lead: Lead,
    /// Per wheel: `A_v⁻¹·g_w` over its unit's DOFs.
    psi: Vec<Vec<f64>>,
    /// Per wheel: for each wheel of the same unit (by index into `consist.wheels`), `G_wl`.
    g_same: Vec<Vec<(usize, f64)>>,
    /// Where every contact is undamped (a coach's wheel–rail springs, an undamped sprung mass)
    /// and the step is dynamic, the symmetric positive definite form of the capacitance (see
    /// [`SpdCapacitance`]); `None` otherwise (the general form).
    spd: Option<SpdCapacitance>,
    /// The lowering of the wheels' contact points off the open track that hides the start
    /// and end of the modelled track from the vehicles ([`TrackStart`]); `None` without a
    /// modelled track and in a static solve.
    track_start: Option<TrackStart>,
    /// Per wheel, the load the lowering of [`TrackStart`] is scaled by
    /// ([`TrackStart::effective_loads_n`]); empty without a table.
    track_start_loads_n: Vec<f64>,
}

/// The Woodbury capacitance in symmetric positive definite form, for undamped contacts
/// (`h_w = κ_w·N_w`). The vehicles condensed onto the rail add `N·D·Nᵀ` to the structural
/// matrix, with `D = K − K·G·K` over the wheels on the beam (`K = diag κ`, `G` the
/// wheel-to-wheel couplings within a unit, zero between units), and the Woodbury identity
/// gives `u₊ = y − A⁻¹·N·s` with `(D⁻¹ + S)·s = Nᵀ·y`, `S = Nᵀ·A⁻¹·N` (the symmetric table
/// part): the same `s` as `(I + D·S)·s = D·Nᵀ·y` of the general form, but a symmetric positive
/// definite system (`D = (K⁻¹ + gᵀ·A_r⁻¹·g)⁻¹` with `A_r` the vehicle's effective matrix
/// without its contact springs, positive definite when `a0 > 0`; `S` is positive
/// semi-definite), solved without pivoting from its upper triangle in half the LU's
/// operations, with no capacitance to assemble. `D` is block diagonal by unit, and the block
/// of the unit's wheels on the beam is a principal submatrix of its full block, so its inverse
/// is tabulated for every subset of the unit's wheels.
#[derive(Debug)]
struct SpdCapacitance {
    /// Per wheel: its index among its unit's wheels.
    local: Vec<usize>,
    /// Per unit: its number of wheels `m` and, for every subset (bit `i` for its `i`-th
    /// wheel), `(D_sub)⁻¹` as an `m × m` row-major matrix, zero outside the subset.
    blocks: Vec<(usize, Vec<f64>)>,
}

impl SpdCapacitance {
    /// Largest number of wheels of one unit the tables are built for (a coach has 4, a vehicle
    /// with three-axle bogies 6: a table of 2⁶ subsets of 6 × 6 inverses).
    const MAX_UNIT_WHEELS: usize = 6;

    /// The tables, or `None` where the form does not apply: a unit's wheels not consecutive
    /// in the consist, more than [`Self::MAX_UNIT_WHEELS`] of them, or a block of `D` that is
    /// not positive definite (as in a static solve, `a0 = 0`, where the bodies' rigid modes
    /// make it singular).
    fn new(consist: &Consist, g_same: &[Vec<(usize, f64)>]) -> Option<Self> {
        let nu = consist.units.len();
        let mut wheels_of: Vec<Vec<usize>> = vec![Vec::new(); nu];
        for (wi, w) in consist.wheels.iter().enumerate() {
            let list = &mut wheels_of[w.unit];
            if list.last().is_some_and(|&l| l + 1 != wi) {
                return None;
            }
            list.push(wi);
        }
        let mut local = vec![0; consist.wheels.len()];
        let mut blocks = Vec::with_capacity(nu);
        for list in &wheels_of {
            let m = list.len();
            if m > Self::MAX_UNIT_WHEELS {
                return None;
            }
            for (i, &wi) in list.iter().enumerate() {
                local[wi] = i;
            }
            // D over all the unit's wheels, symmetrised (G is symmetric to rounding).
            let kappa = |i: usize| consist.wheels[list[i]].stiffness_n_per_m;
            let g = |i: usize, j: usize| {
                g_same[list[i]]
                    .iter()
                    .find(|&&(l, _)| l == list[j])
                    .map_or(0.0, |&(_, g)| g)
            };
            let d = DMatrix::from_fn(m, m, |i, j| {
                let dij = |i: usize, j: usize| {
                    let delta = if i == j { kappa(i) } else { 0.0 };
                    delta - kappa(i) * g(i, j) * kappa(j)
                };
                0.5 * (dij(i, j) + dij(j, i))
            });
            let mut table = vec![0.0; (1 << m) * m * m];
            for mask in 1..1usize << m {
                let members: Vec<usize> = (0..m).filter(|&i| mask & (1 << i) != 0).collect();
                let sub = DMatrix::from_fn(members.len(), members.len(), |i, j| {
                    d[(members[i], members[j])]
                });
                let inv = sub.cholesky()?.inverse();
                let block = &mut table[mask * m * m..(mask + 1) * m * m];
                for (i, &bi) in members.iter().enumerate() {
                    for (j, &bj) in members.iter().enumerate() {
                        block[bi * m + bj] = inv[(i, j)];
                    }
                }
            }
            blocks.push((m, table));
        }
        Some(Self { local, blocks })
    }
}

/// Accelerations recorded for one vehicle unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnitHistory {
    /// Where the unit is in the train: the mean offset of its wheels behind the train front,
    /// m (the windows of the comfort metrics follow it over the bridge).
    pub position_offset_m: f64,
    /// Carbody (or sprung mass) vertical acceleration at its centre, m/s², positive down.
    pub carbody_centre_m_per_s2: Vec<f64>,
    /// Carbody acceleration above the rear bogie (coach only), m/s².
    pub carbody_rear_m_per_s2: Vec<f64>,
    /// Carbody acceleration above the front bogie (coach only), m/s².
    pub carbody_front_m_per_s2: Vec<f64>,
    /// Rear bogie bounce acceleration (coach only), m/s².
    pub bogie_rear_m_per_s2: Vec<f64>,
    /// Front bogie bounce acceleration (coach only), m/s².
    pub bogie_front_m_per_s2: Vec<f64>,
    /// Carbody (or sprung mass) bounce displacement from static equilibrium, m, positive down.
    pub carbody_displacement_m: Vec<f64>,
}

/// The vehicle histories a run keeps ([`CoupledSystem::run_keeping`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Histories {
    /// Every history of [`UnitHistory`].
    All,
    /// Those the run metrics read ([`crate::metrics::compute`]): the carbody accelerations
    /// at the centre and above the bogies. The bogie and carbody displacement histories stay
    /// empty (an assessment's sweep keeps no more; a re-run for a report keeps all).
    Metrics,
}

/// First loss of wheel–rail contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactLoss {
    /// Time, s.
    pub time_s: f64,
    /// Wheel (axle) index, front first, from 0.
    pub axle: usize,
    /// Where the axle was, m from the entry bearing.
    pub x_m: f64,
    /// The (negative) contact force, N.
    pub contact_force_n: f64,
}

/// Results of a coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledResponse {
    /// Sample interval (= time step), s.
    pub dt_s: f64,
    /// Deck midspan displacement, m, positive downward.
    pub midspan_displacement_m: Vec<f64>,
    /// Deck midspan acceleration, m/s², positive downward.
    pub midspan_acceleration_m_per_s2: Vec<f64>,
    /// Rail midspan displacement, m (when a track is modelled).
    pub rail_midspan_displacement_m: Option<Vec<f64>>,
    /// Per vehicle unit, front first.
    pub units: Vec<UnitHistory>,
    /// Smallest contact force of each wheel over the run while on the modelled track (the
    /// running beam), N; its static load if it never was.
    pub min_contact_force_n: Vec<f64>,
    /// Largest contact force of each wheel over the run while on the modelled track, N.
    pub max_contact_force_n: Vec<f64>,
    /// First loss of contact on the modelled track, if any.
    pub contact_loss: Option<ContactLoss>,
    /// Static load of each wheel (axle), N: the Q₀ of the wheel-unloading ratio.
    pub static_load_n: Vec<f64>,
    /// Smallest contact force of each wheel while it is on the bridge or its transitions
    /// (within [`super::record::BRIDGE_TRANSITION_M`] of a bearing), N; `+∞` if it never was.
    pub min_contact_force_on_bridge_n: Vec<f64>,
    /// Smallest contact force of each wheel while it is on the plain track of the approaches
    /// (on the running beam, off the bridge and its transitions), N; `+∞` if it never was.
    /// Rigid ground (the lead-in) is in neither this nor the bridge's value.
    pub min_contact_force_off_bridge_n: Vec<f64>,
    /// First loss of contact on the bridge or its transitions, if any.
    pub contact_loss_on_bridge: Option<ContactLoss>,
    /// The whole deck: extremes of every node, acceleration histories.
    pub deck: super::record::DeckRecord,
    /// Train speed, m/s.
    pub speed_m_per_s: f64,
    /// Position of the train front (the reference of the wheel offsets) at t = 0, m from the
    /// entry bearing; at time t it is `front_start_x_m + speed·t`.
    pub front_start_x_m: f64,
    /// The bridge between its end bearings, m from the entry bearing.
    pub bridge_extent_m: (f64, f64),
    /// Counters.
    pub stats: Stats,
}

impl CoupledResponse {
    /// Largest downward deck midspan displacement, m.
    #[must_use]
    pub fn max_midspan_displacement_m(&self) -> f64 {
        self.midspan_displacement_m
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Largest deck midspan acceleration magnitude, m/s².
    #[must_use]
    pub fn max_midspan_acceleration_m_per_s2(&self) -> f64 {
        max_abs(&self.midspan_acceleration_m_per_s2)
    }

    /// Largest carbody acceleration magnitude over all units and recorded points, m/s².
    #[must_use]
    pub fn max_carbody_acceleration_m_per_s2(&self) -> f64 {
        self.units
            .iter()
            .map(|u| {
                max_abs(&u.carbody_centre_m_per_s2)
                    .max(max_abs(&u.carbody_rear_m_per_s2))
                    .max(max_abs(&u.carbody_front_m_per_s2))
            })
            .fold(0.0, f64::max)
    }

    /// Smallest contact force of any wheel, N.
    #[must_use]
    pub fn min_contact_force_n(&self) -> f64 {
        self.min_contact_force_n
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Writes the time histories as CSV with a header naming quantity and unit: deck midspan
    /// displacement and acceleration, rail midspan displacement (with a track) and the
    /// carbody-centre acceleration of every unit (vehicle models with bodies).
    ///
    /// # Errors
    /// Any error of the writer.
    pub fn write_history_csv(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        write!(
            w,
            "time_s,deck_midspan_displacement_m_positive_down,deck_midspan_acceleration_m_per_s2_positive_down"
        )?;
        if self.rail_midspan_displacement_m.is_some() {
            write!(w, ",rail_midspan_displacement_m_positive_down")?;
        }
        for i in 0..self.units.len() {
            write!(
                w,
                ",unit{}_carbody_acceleration_m_per_s2_positive_down",
                i + 1
            )?;
        }
        writeln!(w)?;
        for i in 0..self.midspan_displacement_m.len() {
            write!(
                w,
                "{:.6},{:.9e},{:.9e}",
                i as f64 * self.dt_s,
                self.midspan_displacement_m[i],
                self.midspan_acceleration_m_per_s2[i]
            )?;
            if let Some(r) = &self.rail_midspan_displacement_m {
                write!(w, ",{:.9e}", r[i])?;
            }
            for u in &self.units {
                write!(w, ",{:.9e}", u.carbody_centre_m_per_s2[i])?;
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, b| a.max(b.abs()))
}

/// Static state of a consist standing on the structure, solved from unstrained springs with
/// every body's weight applied (used to verify the coupling).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticState {
    /// Contact force of every wheel, N (positive: wheel presses on rail).
    pub contact_force_n: Vec<f64>,
    /// Vehicle DOFs (from unstrained springs), m and rad.
    pub vehicle_q: Vec<f64>,
    /// Structural DOFs, m and rad.
    pub structure_u: Vec<f64>,
}

/// One wheel on the running beam during a step.
#[derive(Debug, Clone, Copy)]
struct OnBeam {
    wheel: usize,
    /// Its element's first node (`e`), the receptance table's row of quads.
    node: usize,
    /// Its element's DOFs in the padded structural vectors (see `elem_slots`).
    slots: [usize; 4],
    /// Shape functions at the contact point, masked at constrained DOFs.
    n: [f64; 4],
    /// Row of the contact force on `u₊` (`P = β + κ·gᵀq₊ − h·u₊`); for a massless contact
    /// it is also the column through which `u₊` drives the suspension (`p = h`). Masked.
    h: [f64; 4],
    kappa: f64,
    beta: f64,
    /// The capacitance table rows' weights and `n` spread over a quad's lanes
    /// `(w w, w θ, θ w, θ θ)` ([`eta_row`]): per node `x` of the element, the row weights by
    /// the quad's row DOF (`[h₂ₓ, h₂ₓ, h₂ₓ₊₁, h₂ₓ₊₁]`) and `n` by its column DOF
    /// (`[n₂ₓ, n₂ₓ₊₁, n₂ₓ, n₂ₓ₊₁]`). The row weights are `h`, or `n` in the symmetric form
    /// (the table part is then `S`, see [`SpdCapacitance`]).
    row_weights: [[f64; 4]; 2],
    n_cols: [[f64; 4]; 2],
}

/// Four receptances between two nodes' DOFs, `[R(w, w), R(w, θ), R(θ, w), R(θ, θ)]`, aligned
/// so that a quad never straddles two cache lines.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
struct Quad([f64; 4]);

impl<'a> CoupledSystem<'a> {
    /// Precomputes the factorised structural matrix, the receptance table and the vehicle
    /// eliminations for time step `newmark.dt_s`. Use `Newmark { dt_s: f64::INFINITY, .. }`
    /// semantics via [`CoupledSystem::static_state`] for statics instead.
    ///
    /// # Errors
    /// Invalid Newmark parameters or a matrix that is not positive definite.
    pub fn new(structure: &'a Structure, consist: &'a Consist, newmark: Newmark) -> Result<Self> {
        newmark.validate()?;
        let mut sys = Self::with_coefficients(structure, consist, newmark, newmark.coefficients())?;
        sys.track_start = TrackStart::new(structure)?;
        if let Some(ts) = &sys.track_start {
            let offsets: Vec<f64> = consist.wheels.iter().map(|w| w.offset_m).collect();
            let loads: Vec<f64> = consist.wheels.iter().map(|w| w.static_load_n).collect();
            sys.track_start_loads_n = ts.effective_loads_n(&offsets, &loads);
        }
        Ok(sys)
    }

    /// How far wheel `wi`'s contact point at `x` is lowered, m, and its slope
    /// ([`TrackStart::offset`] times the wheel's load); zero without a table.
    #[inline(always)]
    fn lowering(&self, wi: usize, x: f64) -> (f64, f64) {
        match &self.track_start {
            Some(ts) => {
                let p = self.track_start_loads_n[wi];
                let (c0, c1) = ts.offset(x);
                (p * c0, p * c1)
            }
            None => (0.0, 0.0),
        }
    }

    /// The table that hides the ends of the modelled track from the vehicles, where there is
    /// one ([`TrackStart`]).
    #[must_use]
    pub fn track_start(&self) -> Option<&TrackStart> {
        self.track_start.as_ref()
    }

    fn with_coefficients(
        structure: &'a Structure,
        consist: &'a Consist,
        newmark: Newmark,
        c: NewmarkCoefficients,
    ) -> Result<Self> {
        let a = structure
            .stiffness
            .plus_scaled(c.a0, &structure.mass)
            .plus_scaled(c.a1, &structure.damping);
        let a_s = a
            .factor_block()
            .map_err(factor_error("effective structural matrix"))?;
        let mc = FusedPair::new(&structure.mass, &structure.damping);
        // The right-hand side is formed in the padded vector the solve works on.
        assert_eq!(mc.padding(), a_s.padding(), "M/C and A band widths");
        let beam = structure.running_beam();
        let pad = a_s.padding();
        let nr = 2 * beam.dofs.len();
        // A⁻¹ by unit loads, written straight into the quads of node pairs: DOF `li` is
        // node `li / 2`, lane row `li % 2`.
        let nn = nr / 2;
        let mut r_quads = vec![Quad::default(); nn * nn];
        let mut x = vec![0.0; structure.n_dof];
        let free: Vec<(usize, usize)> = (0..nr)
            .filter_map(|li| beam.dofs[li / 2][li % 2].map(|g| (li, g)))
            .collect();
        for &(lj, g) in &free {
            x.fill(0.0);
            x[g] = 1.0;
            a_s.solve_sparse_rhs_in_place(&mut x, g, g);
            for &(li, gi) in &free {
                r_quads[li / 2 * nn + lj / 2].0[2 * (li % 2) + lj % 2] = x[gi];
            }
        }
        let elem_dofs = (0..beam.n_elements()).map(|e| beam.element_dofs(e));
        let elem_slots = elem_dofs
            .clone()
            .map(|d| d.map(|g| g.map_or(0, |g| pad + g)))
            .collect();
        let elem_mask = elem_dofs
            .map(|d| d.map(|g| if g.is_some() { 1.0 } else { 0.0 }))
            .collect();
        let mut unit_inv = Vec::with_capacity(consist.units.len());
        for u in &consist.units {
            let n = u.mass.len();
            let mut av = &u.stiffness + &u.damping * c.a1;
            for i in 0..n {
                av[(i, i)] += c.a0 * u.mass[i];
            }
            let inv = av.try_inverse().ok_or(Error::Factorisation {
                what: "vehicle matrix",
                source: crate::fe::band::BandError::NonPositivePivot {
                    index: 0,
                    pivot: 0.0,
                },
            })?;
            unit_inv.push(inv);
        }
        let mut psi: Vec<DVector<f64>> = Vec::with_capacity(consist.wheels.len());
        for w in &consist.wheels {
            let u = &consist.units[w.unit];
            let n = u.mass.len();
            let mut g = DVector::zeros(n);
            g[w.dof - u.dof_offset] = 1.0;
            psi.push(&unit_inv[w.unit] * g);
        }
        let row_major = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
        let mut g_same = Vec::with_capacity(consist.wheels.len());
        for w in &consist.wheels {
            let off = consist.units[w.unit].dof_offset;
            let row: Vec<(usize, f64)> = consist
                .wheels
                .iter()
                .enumerate()
                .filter(|(_, l)| l.unit == w.unit)
                .map(|(li, _)| (li, psi[li][w.dof - off]))
                .collect();
            g_same.push(row);
        }
        let undamped_contacts = consist.wheels.iter().all(|w| w.damping_n_s_per_m == 0.0);
        let spd = if undamped_contacts && c.a0 > 0.0 {
            SpdCapacitance::new(consist, &g_same)
        } else {
            None
        };
        Ok(Self {
            structure,
            consist,
            newmark,
            c,
            a_s,
            mc,
            r_quads,
            nn,
            elem_slots,
            elem_mask,
            unit_inv: unit_inv.iter().map(row_major).collect(),
            unit_damping: consist
                .units
                .iter()
                .map(|u| row_major(&u.damping))
                .collect(),
            psi: psi.iter().map(|p| p.as_slice().to_vec()).collect(),
            g_same,
            spd,
            lead: Lead::Fixed(0.0),
            track_start: None,
            track_start_loads_n: Vec::new(),
        })
    }

    /// Degrees of freedom of the structure and of the vehicles.
    #[must_use]
    pub fn dofs(&self) -> (usize, usize) {
        (self.structure.n_dof, self.consist.n_dof)
    }

    /// Static equilibrium of the consist standing with its front at `front_x_m`, solved from
    /// unstrained springs with gravity on every body and wheelset (no irregularity).
    ///
    /// # Errors
    /// A matrix that is not positive definite.
    pub fn static_state(
        structure: &'a Structure,
        consist: &'a Consist,
        front_x_m: f64,
    ) -> Result<StaticState> {
        let zero = NewmarkCoefficients::STATIC;
        let nm = Newmark {
            dt_s: 1.0,
            beta: 0.25,
            gamma: 0.5,
        };
        let sys = Self::with_coefficients(structure, consist, nm, zero)?;
        let n = structure.n_dof;
        let zeros_s = vec![0.0; n + 2 * sys.a_s.padding()];
        let zeros_v = vec![0.0; consist.n_dof];
        let static_loads: Vec<f64> = consist.wheels.iter().map(|_| 0.0).collect();
        let body = consist.body_weights();
        let mut ws = Workspace::new(n, sys.a_s.padding(), consist.n_dof, consist.wheels.len());
        sys.solve_step(
            &mut ws,
            StepInputs {
                speed_m_per_s: 0.0,
                front_x_m,
                ua: &zeros_s,
                uv: &zeros_s,
                qa: &zeros_v,
                qv: &zeros_v,
                wheel_static_load_n: &static_loads,
                extra_vehicle_load: Some(body.as_slice()),
                profile: &super::profile::Smooth,
                structure_idle: false,
            },
        );
        let q = ws.q_new.clone();
        let u = ws.u().to_vec();
        Ok(StaticState {
            contact_force_n: ws.forces.clone(),
            vehicle_q: q,
            structure_u: u,
        })
    }

    /// The same system with the train starting `lead_in_m` before the running beam (on rigid
    /// ground over the profile there; see [`super::IRREGULARITY_LEAD_IN_M`]).
    ///
    /// # Errors
    /// [`Error::Usage`] for a negative or non-finite length.
    pub fn with_lead_in(mut self, lead_in_m: f64) -> Result<Self> {
        if !(lead_in_m.is_finite() && lead_in_m >= 0.0) {
            return Err(Error::Usage(format!(
                "lead-in must be a non-negative number of m, got {lead_in_m}"
            )));
        }
        self.lead = Lead::Fixed(lead_in_m);
        Ok(self)
    }

    /// The same system with the train starting, at each speed, on the lead-in of an irregular
    /// run ([`super::lead_in_m`]: the fade of the profile before the point from which the
    /// vehicles run [`super::IRREGULARITY_SETTLE_S`] over the whole profile before the first
    /// comfort window). Apply the profile with [`crate::simulate::windowed`] at the same speed.
    #[must_use]
    pub fn with_irregularity_lead_in(mut self) -> Self {
        self.lead = Lead::Irregularity;
        self
    }

    /// The lead-in of a run at `speed_m_per_s`, m before the start of the running beam.
    #[must_use]
    pub fn lead_in_at(&self, speed_m_per_s: f64) -> f64 {
        match self.lead {
            Lead::Fixed(m) => m,
            Lead::Irregularity => super::lead_in_m(
                true,
                true,
                self.structure.running_beam().extent().0,
                speed_m_per_s,
            ),
        }
    }

    /// Runs the consist across the structure at constant `speed_m_per_s` over `profile`.
    /// The first wheel starts at the entry end of the running beam (or the lead-in before it) with the whole train at
    /// rest relative to static equilibrium; the run ends [`super::free_vibration_tail_s`]
    /// after the last wheel has left the running beam.
    ///
    /// # Errors
    /// [`Error::Usage`] for a non-positive speed, [`Error::Diverged`] on unbounded growth.
    pub fn run(&self, speed_m_per_s: f64, profile: &dyn RailProfile) -> Result<CoupledResponse> {
        self.run_keeping(speed_m_per_s, profile, Histories::All)
    }

    /// [`CoupledSystem::run`] keeping only the vehicle histories `histories` asks for (the
    /// others are left empty); the dynamics, and every value kept, are the same.
    ///
    /// # Errors
    /// As [`CoupledSystem::run`].
    pub fn run_keeping(
        &self,
        speed_m_per_s: f64,
        profile: &dyn RailProfile,
        histories: Histories,
    ) -> Result<CoupledResponse> {
        #[cfg(target_arch = "x86_64")]
        if crate::numeric::has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA, checked on the line above.
            return unsafe { self.run_avx2(speed_m_per_s, profile, histories) };
        }
        self.run_portable(speed_m_per_s, profile, histories)
    }

    /// [`CoupledSystem::run`] compiled for AVX2 and FMA: the time loop and every kernel it
    /// inlines use 4-wide registers and fused multiply–add instructions. The floating-point
    /// operations and their order are those of [`CoupledSystem::run_portable`] (Rust neither
    /// reassociates nor fuses unless asked to; the kernels fix their summation order and ask
    /// for every fused multiply–add with `f64::mul_add`, which rounds once on any CPU — in a
    /// library routine where there is no FMA), so the results are the same bit for bit on any
    /// x86-64 machine; `avx2_run_equals_portable_run` checks it. Two kernels, the fused M/C
    /// product and the capacitance rows η, are written with AVX2 intrinsics and chosen at run
    /// time in both loops, so that test does not see their portable versions: their own tests
    /// (`fused_product_avx2_equals_portable_bit_for_bit`,
    /// `avx2_eta_row_equals_portable_bit_for_bit`) compare the two bit for bit.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2(
        &self,
        speed_m_per_s: f64,
        profile: &dyn RailProfile,
        histories: Histories,
    ) -> Result<CoupledResponse> {
        self.run_portable(speed_m_per_s, profile, histories)
    }

    /// The time loop of [`CoupledSystem::run`], for any CPU. Always inlined, so that
    /// [`CoupledSystem::run_avx2`] compiles its own copy.
    #[inline(always)]
    fn run_portable(
        &self,
        speed_m_per_s: f64,
        profile: &dyn RailProfile,
        histories: Histories,
    ) -> Result<CoupledResponse> {
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return Err(Error::Usage(format!(
                "speed must be a positive number of m/s, got {speed_m_per_s}"
            )));
        }
        let consist = self.consist;
        if consist.wheels.is_empty() {
            return Err(Error::Usage("the train has no axles".into()));
        }
        let s = self.structure;
        let (n, nq, nw) = (s.n_dof, consist.n_dof, consist.wheels.len());
        let (c, dt, gamma) = (self.c, self.newmark.dt_s, self.newmark.gamma);
        let beam = s.running_beam();
        let (x0, x1) = beam.extent();
        let first = consist
            .wheels
            .iter()
            .map(|w| w.offset_m)
            .fold(f64::INFINITY, f64::min);
        let last = consist
            .wheels
            .iter()
            .map(|w| w.offset_m)
            .fold(0.0, f64::max);
        let front0 = x0 + first - self.lead_in_at(speed_m_per_s);
        let t_exit = (x1 + last - front0) / speed_m_per_s;
        let steps = super::run_steps(t_exit, s.f1_hz, dt);

        let static_loads: Vec<f64> = consist.wheels.iter().map(|w| w.static_load_n).collect();
        // Start in static equilibrium on rigid ground (over the profile there).
        let mut q = self.initial_vehicle_state(profile, front0);
        let mut qd = vec![0.0; nq];
        let mut qdd = vec![0.0; nq];
        // Predictors ũa, ũv, padded for the fused M/C product (interior at offset `pad`).
        let pad = self.mc.padding();
        let mut ua = vec![0.0; n + 2 * pad];
        let mut uv = vec![0.0; n + 2 * pad];
        let mut qa = vec![0.0; nq];
        let mut qv = vec![0.0; nq];
        let mut ws = Workspace::new(n, self.a_s.padding(), nq, nw);

        let mid = 0.5 * s.span_m;
        let deck_probe = Probe::new(&s.deck, mid);
        let rail_probe = s.rail.as_ref().map(|r| Probe::new(r, mid));
        let cap = steps + 1;
        let all = histories == Histories::All;
        let mut disp = Vec::with_capacity(cap);
        let mut acc = Vec::with_capacity(cap);
        let mut rail_disp = rail_probe.as_ref().map(|_| Vec::with_capacity(cap));
        let mut units: Vec<UnitHistory> = consist
            .units
            .iter()
            .enumerate()
            .map(|(ui, unit)| {
                let coach = matches!(unit.kind, UnitKind::Coach { .. });
                let k = if coach { cap } else { 0 };
                let (kb, kd) = if all { (k, cap) } else { (0, 0) };
                let offsets: Vec<f64> = consist
                    .wheels
                    .iter()
                    .filter(|w| w.unit == ui)
                    .map(|w| w.offset_m)
                    .collect();
                // At their full lengths, written in place (an indexed store a value instead of
                // a push's length update).
                UnitHistory {
                    position_offset_m: offsets.iter().sum::<f64>() / offsets.len().max(1) as f64,
                    carbody_centre_m_per_s2: vec![0.0; cap],
                    carbody_rear_m_per_s2: vec![0.0; k],
                    carbody_front_m_per_s2: vec![0.0; k],
                    bogie_rear_m_per_s2: vec![0.0; kb],
                    bogie_front_m_per_s2: vec![0.0; kb],
                    carbody_displacement_m: vec![0.0; kd],
                }
            })
            .collect();
        let mut min_p = static_loads.clone();
        let mut max_p = static_loads.clone();
        let mut loss: Option<ContactLoss> = None;
        let bridge = (0.0, s.span_m);
        let window = (
            bridge.0 - super::record::BRIDGE_TRANSITION_M,
            bridge.1 + super::record::BRIDGE_TRANSITION_M,
        );
        let offsets: Vec<f64> = consist.wheels.iter().map(|w| w.offset_m).collect();
        let mut min_on_bridge = vec![f64::INFINITY; nw];
        let mut min_off_bridge = vec![f64::INFINITY; nw];
        let mut loss_on_bridge: Option<ContactLoss> = None;
        let mut deck_rec = super::record::DeckRecorder::new(&s.deck, cap);
        let record = |units: &mut Vec<UnitHistory>, t: usize, q: &[f64], qdd: &[f64]| {
            for (h, unit) in units.iter_mut().zip(&consist.units) {
                let o = unit.dof_offset;
                h.carbody_centre_m_per_s2[t] = qdd[o];
                if all {
                    h.carbody_displacement_m[t] = q[o];
                }
                if let UnitKind::Coach { rear_m, front_m } = unit.kind {
                    h.carbody_rear_m_per_s2[t] = qdd[o] - rear_m * qdd[o + 1];
                    h.carbody_front_m_per_s2[t] = qdd[o] + front_m * qdd[o + 1];
                    if all {
                        h.bogie_rear_m_per_s2[t] = qdd[o + 2];
                        h.bogie_front_m_per_s2[t] = qdd[o + 4];
                    }
                }
            }
        };
        disp.push(0.0);
        acc.push(0.0);
        if let Some(r) = rail_disp.as_mut() {
            r.push(0.0);
        }
        deck_rec.push(&vec![0.0; n], |_| 0.0);
        record(&mut units, 0, &q, &qdd);

        // Predictors of the first step (the structure starts at rest, so its stay zero).
        predict(&c, &q, &qd, &qdd, &mut qa, &mut qv);
        for step in 1..=steps {
            let t = step as f64 * dt;
            let front_x_m = front0 + speed_m_per_s * t;
            self.solve_step(
                &mut ws,
                StepInputs {
                    speed_m_per_s,
                    front_x_m,
                    // Until the leading wheel reaches the running beam the structure is at
                    // rest and unloaded, and stays so: its solve would return zeros.
                    structure_idle: front_x_m - first < x0,
                    ua: &ua,
                    uv: &uv,
                    qa: &qa,
                    qv: &qv,
                    wheel_static_load_n: &static_loads,
                    extra_vehicle_load: None,
                    profile,
                },
            );
            let (u, interior) = (&ws.u_new[pad..pad + n], pad..pad + n);
            // The deck's accelerations ẍ₊ = a0·x₊ − ũa (see `advance_predictors`), from the
            // predictors before they move on.
            let a_mid = deck_probe.value_with(|i| c.a0 * u[i] - ua[pad + i]);
            deck_rec.push(u, |i| c.a0 * u[i] - ua[pad + i]);
            advance_predictors(&c, u, [&mut ua[interior.clone()], &mut uv[interior]]);
            advance(
                &c,
                dt,
                gamma,
                &ws.q_new,
                [&mut q, &mut qd, &mut qdd],
                [&mut qa, &mut qv],
            );
            let d = deck_probe.value(u);
            // `within` is false for NaN as well. One pass without early exit (it
            // vectorises); the DOF is looked up only to report it.
            let within = |x: f64| x.abs() <= 1.0;
            let q_ok = q.iter().fold(true, |ok, &x| ok & within(x));
            let bad_q = if q_ok {
                None
            } else {
                q.iter().position(|&x| !within(x))
            };
            if !within(d) || bad_q.is_some() {
                let cause = if !d.is_finite() || bad_q.is_some_and(|i| !q[i].is_finite()) {
                    "non-finite values in the solution".to_string()
                } else if let Some(i) = bad_q {
                    format!(
                        "unbounded growth: vehicle DOF {i} reached {:.3e} m (limit 1 m)",
                        q[i]
                    )
                } else {
                    format!(
                        "unbounded growth: deck midspan displacement reached {d:.3e} m (limit 1 m)"
                    )
                };
                return Err(Error::Diverged {
                    step,
                    time_s: t,
                    cause,
                });
            }
            // The extremes in one pass (selects, no branches), over the wheels on the
            // modelled track: a wheel on the rigid ground of the lead-in meets the
            // irregularity on its contact spring alone, with no track compliance, which
            // makes its force a device of the start, not a result (`docs/model.md` §8); the
            // first tensile contact is looked for only when there is one.
            let front = front0 + speed_m_per_s * t;
            let on_track = |o: f64| {
                let x = front - o;
                x >= x0 && x <= x1
            };
            for (((lo, hi), &p), &o) in min_p
                .iter_mut()
                .zip(&mut max_p)
                .zip(&ws.forces)
                .zip(&offsets)
            {
                let on = on_track(o);
                *lo = if on { lo.min(p) } else { *lo };
                *hi = if on { hi.max(p) } else { *hi };
            }
            // The wheels on the bridge or its transitions.
            for (((on, off), &p), &o) in min_on_bridge
                .iter_mut()
                .zip(min_off_bridge.iter_mut())
                .zip(&ws.forces)
                .zip(&offsets)
            {
                let x = front - o;
                if x >= window.0 && x <= window.1 {
                    *on = on.min(p);
                } else if x >= x0 && x <= x1 {
                    // The modelled approach track (rail on its foundation); not the rigid
                    // ground of the lead-in, where a wheel on its contact spring meets the
                    // irregularity with no track compliance (a device to start the run, not
                    // a track).
                    *off = off.min(p);
                }
            }
            let tensile = ws
                .forces
                .iter()
                .zip(&offsets)
                .fold(false, |any, (&p, &o)| any | (p < 0.0 && on_track(o)));
            if tensile {
                let lost = |on_bridge: bool| {
                    ws.forces
                        .iter()
                        .zip(&offsets)
                        .position(|(&p, &o)| {
                            let x = front - o;
                            p < 0.0
                                && on_track(o)
                                && (!on_bridge || (x >= window.0 && x <= window.1))
                        })
                        .map(|axle| ContactLoss {
                            time_s: t,
                            axle,
                            x_m: front - offsets[axle],
                            contact_force_n: ws.forces[axle],
                        })
                };
                if loss.is_none() {
                    loss = lost(false);
                }
                if loss_on_bridge.is_none() {
                    loss_on_bridge = lost(true);
                }
            }
            disp.push(d);
            acc.push(a_mid);
            if let (Some(r), Some(pr)) = (rail_disp.as_mut(), rail_probe.as_ref()) {
                r.push(pr.value(u));
            }
            record(&mut units, step, &q, &qdd);
        }
        Ok(CoupledResponse {
            dt_s: dt,
            midspan_displacement_m: disp,
            midspan_acceleration_m_per_s2: acc,
            rail_midspan_displacement_m: rail_disp,
            units,
            min_contact_force_n: min_p,
            max_contact_force_n: max_p,
            contact_loss: loss,
            static_load_n: static_loads,
            min_contact_force_on_bridge_n: min_on_bridge,
            min_contact_force_off_bridge_n: min_off_bridge,
            contact_loss_on_bridge: loss_on_bridge,
            deck: deck_rec.finish(),
            speed_m_per_s,
            front_start_x_m: front0,
            bridge_extent_m: bridge,
            stats: Stats {
                steps,
                structure_dofs: n,
                bandwidth: s.mass.bandwidth(),
            },
        })
    }

    /// Static vehicle displacements (from equilibrium on a smooth rigid rail) of the train
    /// standing with every wheel on rigid ground over the profile: `K_v·q = Σ g_w·k_w·r_w`.
    fn initial_vehicle_state(&self, profile: &dyn RailProfile, front_x_m: f64) -> Vec<f64> {
        let consist = self.consist;
        let mut f = vec![0.0; consist.n_dof];
        for (wi, w) in consist.wheels.iter().enumerate() {
            let x = front_x_m - w.offset_m;
            let z = -profile.at(x).z_m + self.lowering(wi, x).0;
            f[w.dof] += w.stiffness_n_per_m * z;
        }
        let mut q = vec![0.0; consist.n_dof];
        for unit in &consist.units {
            let o = unit.dof_offset;
            let nu = unit.mass.len();
            let rhs = DVector::from_column_slice(&f[o..o + nu]);
            if let Some(x) = unit.stiffness.clone().lu().solve(&rhs) {
                q[o..o + nu].copy_from_slice(x.as_slice());
            }
        }
        q
    }

    /// Solves one step's coupled system; leaves `u₊`, `q₊` in the workspace and returns the
    /// contact force of every wheel.
    #[inline(always)]
    fn solve_step(&self, ws: &mut Workspace, inp: StepInputs<'_>) {
        let s = self.structure;
        let consist = self.consist;
        let c = self.c;
        let v = inp.speed_m_per_s;
        let beam = s.running_beam();
        let (n, pad) = (s.n_dof, ws.pad);
        // Structure right-hand side f_s = M·ũa + C·ũv, built in the padded vector the solve
        // works on (zero, and left as the zeros it is, while the structure is idle).
        if !inp.structure_idle {
            self.mc.mul2(inp.ua, inp.uv, &mut ws.u_new[pad..pad + n]);
        }
        // Vehicle right-hand side f_v = M_v·q̃a + C_v·q̃v (+ extra).
        for (unit, cv) in consist.units.iter().zip(&self.unit_damping) {
            let o = unit.dof_offset;
            let nu = unit.mass.len();
            rows_dot(cv, &inp.qv[o..o + nu], |i, d| {
                ws.fv[o + i] = unit.mass[i] * inp.qa[o + i] + d;
            });
        }
        if let Some(extra) = inp.extra_vehicle_load {
            for (f, e) in ws.fv.iter_mut().zip(extra) {
                *f += e;
            }
        }
        ws.on.clear();
        ws.on_index.fill(usize::MAX);
        for (x, w) in ws.x.iter_mut().zip(&consist.wheels) {
            *x = inp.front_x_m - w.offset_m;
        }
        inp.profile.sample_into(&ws.x, &mut ws.samples);
        if self.track_start.is_some() {
            // Off the open track the contact point is lowered by the static deflection the
            // open track would have there: elevation down, `r` up.
            for (wi, (pr, &x)) in ws.samples.iter_mut().zip(&ws.x).enumerate() {
                let (c0, c1) = self.lowering(wi, x);
                pr.z_m -= c0;
                pr.slope -= c1;
            }
        }
        for (wi, w) in consist.wheels.iter().enumerate() {
            let (x, pr) = (ws.x[wi], ws.samples[wi]);
            // Downward irregularity r = −z (z: elevation, up) and its slope.
            let (r, r1) = (-pr.z_m, -pr.slope);
            ws.r[wi] = (r, v * r1);
            let (k, cw) = (w.stiffness_n_per_m, w.damping_n_s_per_m);
            let Some((e, xi)) = beam.locate_near(x, &mut ws.elem_hint[wi]) else {
                // Rigid ground: z₊ = r, ż₊ = v·r′.
                ws.fv[w.dof] += k * r + cw * v * r1;
                continue;
            };
            let kappa = k + cw * c.a1;
            let sh = Shape::at(xi, beam.element_length(e));
            let (slots, mask) = (self.elem_slots[e], self.elem_mask[e]);
            let nn: [f64; 4] = std::array::from_fn(|j| sh.n[j] * mask[j]);
            let p_static = inp.wheel_static_load_n[wi];
            let (h, beta, gamma) = if cw == 0.0 {
                // An undamped contact (a coach's wheelset): the damping terms below are exact
                // zeros, so neither N′ nor the rail's velocity is needed.
                let h: [f64; 4] = std::array::from_fn(|j| kappa * sh.n[j] * mask[j]);
                (h, p_static - k * r, k * r)
            } else {
                // z₊ = N·u₊ + r, ż₊ = N·u̇₊ + v·N′·u₊ + v·r′ (with the convective term).
                let h: [f64; 4] =
                    std::array::from_fn(|j| (kappa * sh.n[j] + cw * v * sh.dn[j]) * mask[j]);
                let n_uv = dot4(&nn, &slots.map(|i| inp.uv[i]));
                let gq_v = inp.qv[w.dof];
                let beta = p_static - cw * gq_v + cw * (n_uv - v * r1) - k * r;
                (h, beta, k * r + cw * (v * r1 - n_uv))
            };
            ws.fv[w.dof] += gamma;
            ws.on_index[wi] = ws.on.len();
            ws.on.push(OnBeam {
                wheel: wi,
                node: e,
                slots,
                n: nn,
                h,
                kappa,
                beta,
                row_weights: {
                    let hw = if self.spd.is_some() { &nn } else { &h };
                    [0, 1].map(|x| [hw[2 * x], hw[2 * x], hw[2 * x + 1], hw[2 * x + 1]])
                },
                n_cols: [0, 1].map(|y| [nn[2 * y], nn[2 * y + 1], nn[2 * y], nn[2 * y + 1]]),
            });
        }
        // q0 = A_v⁻¹·f_v, unit by unit.
        for (unit, inv) in consist.units.iter().zip(&self.unit_inv) {
            let o = unit.dof_offset;
            let nu = unit.mass.len();
            let q_new = &mut ws.q_new[o..o + nu];
            rows_dot(inv, &ws.fv[o..o + nu], |i, d| q_new[i] = d);
        }
        // b = f_s + Σ N_w (β_w + κ_w·gᵀq0); a constrained DOF receives an exact zero in the
        // padding slot.
        for ob in &ws.on {
            let w = &consist.wheels[ob.wheel];
            let gq0 = ws.q_new[w.dof];
            let coef = ob.beta + ob.kappa * gq0;
            for (&i, &nj) in ob.slots.iter().zip(&ob.n) {
                ws.u_new[i] += coef * nj;
            }
        }
        // y = A⁻¹·b.
        if !inp.structure_idle {
            self.a_s.solve_padded(&mut ws.u_new);
        }
        if !ws.on.is_empty() {
            self.woodbury(ws);
        }
        // q₊ = q0 + Σ_l ψ_l·(p_l·u₊); `p_l·u₊` kept in `py` (the general form's `h·y` is used
        // up) for the contact forces.
        ws.py.clear();
        for ob in &ws.on {
            let w = &consist.wheels[ob.wheel];
            let pu = dot4(&ob.h, &ob.slots.map(|i| ws.u_new[i]));
            ws.py.push(pu);
            let o = consist.units[w.unit].dof_offset;
            for (q, psi) in ws.q_new[o..].iter_mut().zip(&self.psi[ob.wheel]) {
                *q += psi * pu;
            }
        }
        // Contact forces P = P_static + k·(gᵀq − z) + c·(gᵀq̇ − ż).
        for (wi, w) in consist.wheels.iter().enumerate() {
            let gq = ws.q_new[w.dof];
            let on = ws.on_index[wi];
            ws.forces[wi] = if on != usize::MAX {
                let ob = &ws.on[on];
                ob.beta + ob.kappa * gq - ws.py[on]
            } else {
                let (z, zd) = ws.r[wi];
                let gq_dot = c.a1 * ws.q_new[w.dof] - inp.qv[w.dof];
                inp.wheel_static_load_n[wi]
                    + w.stiffness_n_per_m * (gq - z)
                    + w.damping_n_s_per_m * (gq_dot - zd)
            };
        }
    }

    /// Applies the Woodbury correction to `ws.u_new` (which holds `y = A⁻¹b` on entry).
    #[inline(always)]
    fn woodbury(&self, ws: &mut Workspace) {
        let r = ws.on.len();
        let nn = self.nn;
        // η_ak = h_a·R[e_a, e_k]·N_k, from the 4 × 4 table block of the two elements; in the
        // symmetric form the upper triangle of S_ak = N_a·R[e_a, e_k]·N_k instead (R is
        // symmetric). Its rows, like the capacitance's, have the stride `rs`, a multiple of 4,
        // zeros after column `r` (see `lu_solve_in_place`), so that the row updates of the
        // solves are whole 4-wide multiply–adds.
        let sym = self.spd.is_some();
        let rs = r.next_multiple_of(4);
        ws.eta.clear();
        ws.eta.resize(r * rs, 0.0);
        #[cfg(target_arch = "x86_64")]
        let avx2 = crate::numeric::has_avx2_fma();
        for (a, oa) in ws.on.iter().enumerate() {
            let rows = [0, 1].map(|x| {
                let row = (oa.node + x) * nn;
                &self.r_quads[row..row + nn]
            });
            let from = if sym { a } else { 0 };
            let (out, cols) = (&mut ws.eta[a * rs + from..a * rs + r], &ws.on[from..]);
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (checked above).
                unsafe { eta_row_avx2(rows, &oa.row_weights, cols, out) };
                continue;
            }
            eta_row(rows, &oa.row_weights, cols, out);
        }
        if let Some(spd) = &self.spd {
            self.spd_capacitance_solve(spd, ws, rs);
        } else {
            // Capacitance I + Zᵀ·A⁻¹·U and Zᵀy, with z_w = h_w − κ_w·Σ_l G_wl·h_l over the wheels
            // of the same unit that are on the beam.
            ws.py.clear();
            ws.py.extend(
                ws.on
                    .iter()
                    .map(|ob| dot4(&ob.h, &ob.slots.map(|i| ws.u_new[i]))),
            );
            ws.cap.clone_from(&ws.eta);
            ws.zy.clear();
            for (w, ob) in ws.on.iter().enumerate() {
                ws.cap[w * rs + w] += 1.0;
                let mut zy = ws.py[w];
                for &(l, g) in &self.g_same[ob.wheel] {
                    let li = ws.on_index[l];
                    if li == usize::MAX {
                        continue;
                    }
                    let f = ob.kappa * g;
                    zy -= f * ws.py[li];
                    let cap = &mut ws.cap[w * rs..w * rs + rs];
                    let eta = &ws.eta[li * rs..li * rs + rs];
                    for (cv, ev) in cap.chunks_exact_mut(4).zip(eta.chunks_exact(4)) {
                        for (c, &e) in cv.iter_mut().zip(ev) {
                            *c -= f * e;
                        }
                    }
                }
                ws.zy.push(zy);
            }
            lu_solve_in_place(&mut ws.cap, &mut ws.zy, r, rs);
        }
        // u₊ = y − A⁻¹·(U·s). U·s is zero outside the DOFs of the wheels on the beam, so the
        // forward sweeps start at the first block where either of their two chains (one from
        // each end, see `BlockLdl`) meets a wheel, and a block without one skips its product
        // with the inverse pivot (both would only compute zeros).
        // `corr` is all zeros here: it starts so and the subtraction below clears it.
        debug_assert!(ws.corr.iter().all(|&c| c == 0.0));
        let (mut first, mut last) = (usize::MAX, 0);
        for (ob, &sk) in ws.on.iter().zip(&ws.zy) {
            for (&i, &nj) in ob.slots.iter().zip(&ob.n) {
                ws.corr[i] += sk * nj;
                if nj != 0.0 {
                    first = first.min(i);
                    last = last.max(i);
                }
            }
        }
        let n = ws.u_new.len() - 2 * ws.pad;
        let first = first.saturating_sub(ws.pad).min(n);
        let last = last.saturating_sub(ws.pad).min(n.saturating_sub(1));
        self.a_s.solve_padded_range(&mut ws.corr, first, last);
        // The subtraction leaves `corr` zero for the next step (one pass instead of a
        // separate fill).
        for (u, c) in ws.u_new.iter_mut().zip(ws.corr.iter_mut()) {
            *u -= *c;
            *c = 0.0;
        }
    }

    /// `s` of the Woodbury correction into `ws.zy` by [`SpdCapacitance`]: `ws.eta` holds the
    /// upper triangle of `S` on entry and `D⁻¹ + S` (eliminated) on return.
    #[inline(always)]
    fn spd_capacitance_solve(&self, spd: &SpdCapacitance, ws: &mut Workspace, rs: usize) {
        let (r, wheels) = (ws.on.len(), &self.consist.wheels);
        // D⁻¹ over each unit's wheels on the beam (consecutive in `on`, as in the consist),
        // upper triangle.
        let mut a = 0;
        while a < r {
            let unit = wheels[ws.on[a].wheel].unit;
            let end = a + ws.on[a..]
                .iter()
                .take_while(|ob| wheels[ob.wheel].unit == unit)
                .count();
            let mask = ws.on[a..end]
                .iter()
                .fold(0, |m, ob| m | 1 << spd.local[ob.wheel]);
            let (m, table) = &spd.blocks[unit];
            let block = &table[mask * m * m..(mask + 1) * m * m];
            for i in a..end {
                let li = spd.local[ws.on[i].wheel];
                for j in i..end {
                    let lj = spd.local[ws.on[j].wheel];
                    ws.eta[i * rs + j] += block[li * m + lj];
                }
            }
            a = end;
        }
        // Nᵀ·y.
        ws.zy.clear();
        ws.zy.extend(
            ws.on
                .iter()
                .map(|ob| dot4(&ob.n, &ob.slots.map(|i| ws.u_new[i]))),
        );
        spd_solve_in_place(&mut ws.eta, &mut ws.zy, r, rs);
    }
}

/// Solves the symmetric positive definite `r × r` system `A·x = b` in place (`b` becomes
/// `x`) by Gaussian elimination without pivoting that reads and updates only the upper
/// triangle (`A_ik = A_ki`): about `r³/6` multiply–adds, half the LU's, and no pivot search.
/// The layout is [`lu_solve_in_place`]'s (stride `rs`, zeros after column `r`); row `i`'s
/// update runs from the multiple of 4 at or before column `i`, and what it writes before
/// column `i` is never read. Each multiply–add rounds once (`f64::mul_add`).
#[inline(always)]
fn spd_solve_in_place(a: &mut [f64], b: &mut [f64], r: usize, rs: usize) {
    gauss_solve_with(a, b, r, rs, true, true);
}

/// One row of the capacitance's table part: `out[k] = h·R[e_a, e_k]·N_k` for every wheel `k`
/// on the beam, from the two quad rows `rows` of wheel `a`'s element nodes and its spread row
/// `hr` (see [`OnBeam::row_weights`]). Per wheel `k` and lane, over the element block's four quads
/// `Q_xy` (node `x` of `a`'s element, node `y` of `k`'s):
/// `u_y = Q_1y·hr_1 + Q_0y·hr_0`, `t = u_1·nc_1 + u_0·nc_0` (`nc = n_cols` of `k`), and
/// `out[k] = (t_0 + t_1) + (t_2 + t_3)`.
#[inline(always)]
fn eta_row(rows: [&[Quad]; 2], hr: &[[f64; 4]; 2], on: &[OnBeam], out: &mut [f64]) {
    for (eta, ok) in out.iter_mut().zip(on) {
        let q = |x: usize, y: usize| &rows[x][ok.node + y].0;
        let mut t = [0.0_f64; 4];
        for l in 0..4 {
            let u0 = q(1, 0)[l].mul_add(hr[1][l], q(0, 0)[l] * hr[0][l]);
            let u1 = q(1, 1)[l].mul_add(hr[1][l], q(0, 1)[l] * hr[0][l]);
            t[l] = u1.mul_add(ok.n_cols[1][l], u0 * ok.n_cols[0][l]);
        }
        *eta = (t[0] + t[1]) + (t[2] + t[3]);
    }
}

/// [`eta_row`] in AVX2 registers, four wheels `k` at a time: the same multiply–adds, products
/// and sums in the same order, so the same bits.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn eta_row_avx2(rows: [&[Quad]; 2], hr: &[[f64; 4]; 2], on: &[OnBeam], out: &mut [f64]) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm256_fmadd_pd,
        _mm256_hadd_pd, _mm256_load_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_permute2f128_pd,
        _mm256_storeu_pd, _mm_add_sd, _mm_cvtsd_f64, _mm_hadd_pd, _mm_unpackhi_pd,
    };
    assert!(out.len() == on.len());
    let nn = rows[0].len();
    assert!(rows[1].len() == nn);
    // SAFETY: `hr` rows have four elements.
    let (h0, h1) = unsafe {
        (
            _mm256_loadu_pd(hr[0].as_ptr()),
            _mm256_loadu_pd(hr[1].as_ptr()),
        )
    };
    // The lane products `t` of one wheel. A macro, not a closure: a closure is a function of
    // its own, which LLVM left out of line in some builds.
    macro_rules! products {
        ($ok:expr) => {{
            let ok: &OnBeam = $ok;
            assert!(ok.node + 1 < nn, "table quad outside its row");
            // SAFETY: the quads `node`, `node + 1` lie in both rows (asserted above) and are
            // 32-byte aligned (`Quad`); `n_cols` rows have four elements.
            unsafe {
                let q = |x: usize, y: usize| _mm256_load_pd(rows[x][ok.node + y].0.as_ptr());
                let u0 = _mm256_fmadd_pd(q(1, 0), h1, _mm256_mul_pd(q(0, 0), h0));
                let u1 = _mm256_fmadd_pd(q(1, 1), h1, _mm256_mul_pd(q(0, 1), h0));
                let n0 = _mm256_loadu_pd(ok.n_cols[0].as_ptr());
                let n1 = _mm256_loadu_pd(ok.n_cols[1].as_ptr());
                _mm256_fmadd_pd(u1, n1, _mm256_mul_pd(u0, n0))
            }
        }};
    }
    let quads = on.len() / 4;
    for g in 0..quads {
        let k = 4 * g;
        let (p, q, r, s) = (
            products!(&on[k]),
            products!(&on[k + 1]),
            products!(&on[k + 2]),
            products!(&on[k + 3]),
        );
        // hadd(p, q) = (p0 + p1, q0 + q1, p2 + p3, q2 + q3), likewise (r, s); the halves'
        // sum is ((p0 + p1) + (p2 + p3), …) in wheel order: the reduction of `eta_row`.
        let (pq, rs) = (_mm256_hadd_pd(p, q), _mm256_hadd_pd(r, s));
        let v = _mm256_add_pd(
            _mm256_permute2f128_pd::<0x20>(pq, rs),
            _mm256_permute2f128_pd::<0x31>(pq, rs),
        );
        let dst = &mut out[k..k + 4];
        // SAFETY: `dst` has four elements.
        unsafe { _mm256_storeu_pd(dst.as_mut_ptr(), v) };
    }
    // (Sliced, not `skip`ped: `Skip::next` stayed a function call per wheel.)
    for (eta, ok) in out[4 * quads..].iter_mut().zip(&on[4 * quads..]) {
        let p = products!(ok);
        // (p0 + p1, p2 + p3), then their sum.
        let u = _mm_hadd_pd(_mm256_castpd256_pd128(p), _mm256_extractf128_pd::<1>(p));
        *eta = _mm_cvtsd_f64(_mm_add_sd(u, _mm_unpackhi_pd(u, u)));
    }
}

/// `put(i, row_i · x)` for the rows of the row-major `n × n` matrix `m`, `n = x.len()`. A
/// coach's rows ([`COACH_DOFS`]) go through [`coacrow_weights_avx2`] where the CPU has AVX2 (LLVM
/// compiled their unrolled [`dot`]s into scalar operations), else through a copy with the
/// length known at compile time, so that [`dot`] unrolls completely; the operations, and so
/// the bits, are the same every way.
#[inline(always)]
fn rows_dot(m: &[f64], x: &[f64], mut put: impl FnMut(usize, f64)) {
    if let Ok(x) = <&[f64; COACH_DOFS]>::try_from(x) {
        #[cfg(target_arch = "x86_64")]
        if crate::numeric::has_avx2_fma() {
            let m: &[f64; COACH_DOFS * COACH_DOFS] = m.try_into().expect("a coach's matrix");
            let mut out = [0.0; COACH_DOFS];
            // SAFETY: the CPU supports AVX2 and FMA (checked on the line above).
            unsafe { coacrow_weights_avx2(m, x, &mut out) };
            for (i, &d) in out.iter().enumerate() {
                put(i, d);
            }
            return;
        }
        for (i, row) in m.chunks_exact(COACH_DOFS).enumerate() {
            let row: &[f64; COACH_DOFS] = row.try_into().expect("a coach's row");
            put(i, dot(row, x));
        }
    } else {
        for (i, row) in m.chunks_exact(x.len()).enumerate() {
            put(i, dot(row, x));
        }
    }
}

/// [`dot`] of each of a coach's rows of `m` with `x`, in AVX2 registers: a row's four lane
/// sums (lane `k mod 4`, terms in ascending `k`, each entering by one fused multiply–add, the
/// lanes starting at −0.0) in one register, the two tail terms in its low half, and four rows
/// reduced side by side as `(s0 + s2) + (s1 + s3)` (lane halves added, then `hadd`): the
/// operations of [`dot`] in its order, so the same bits
/// (`avx2_coacrow_weights_equal_portable_bit_for_bit`).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn coacrow_weights_avx2(
    m: &[f64; COACH_DOFS * COACH_DOFS],
    x: &[f64; COACH_DOFS],
    out: &mut [f64; COACH_DOFS],
) {
    use std::arch::x86_64::{
        _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm256_fmadd_pd, _mm256_insertf128_pd,
        _mm256_loadu_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm_add_pd, _mm_fmadd_pd, _mm_hadd_pd,
        _mm_loadu_pd, _mm_storeu_pd,
    };
    const _: () = assert!(COACH_DOFS == 10, "the kernel is written for 10 DOFs");
    let xp = x.as_ptr();
    let (x0, x1, x2) = (
        _mm256_loadu_pd(xp),
        _mm256_loadu_pd(xp.add(4)),
        _mm_loadu_pd(xp.add(8)),
    );
    let zero = _mm256_set1_pd(-0.0);
    // Row i's lane sums; a macro, so that nothing is left out of line.
    macro_rules! lanes {
        ($i:expr) => {{
            let r = m.as_ptr().add($i * COACH_DOFS);
            let s = _mm256_fmadd_pd(_mm256_loadu_pd(r), x0, zero);
            let s = _mm256_fmadd_pd(_mm256_loadu_pd(r.add(4)), x1, s);
            let lo = _mm_fmadd_pd(_mm_loadu_pd(r.add(8)), x2, _mm256_castpd256_pd128(s));
            _mm256_insertf128_pd::<0>(s, lo)
        }};
    }
    for i in [0, 4] {
        let v = crate::fe::band::reduce4(lanes!(i), lanes!(i + 1), lanes!(i + 2), lanes!(i + 3));
        _mm256_storeu_pd(out.as_mut_ptr().add(i), v);
    }
    let (p, q) = (lanes!(8), lanes!(9));
    let u = _mm_add_pd(_mm256_castpd256_pd128(p), _mm256_extractf128_pd::<1>(p));
    let w = _mm_add_pd(_mm256_castpd256_pd128(q), _mm256_extractf128_pd::<1>(q));
    _mm_storeu_pd(out.as_mut_ptr().add(8), _mm_hadd_pd(u, w));
}

/// Newmark predictors `ũa = a0·x + a2·ẋ + a3·ẍ`, `ũv = a1·x + a4·ẋ + a5·ẍ`: the old state
/// enters the step's right-hand side only as `M·ũa + C·ũv`.
#[inline(always)]
fn predict(
    c: &NewmarkCoefficients,
    x: &[f64],
    xd: &[f64],
    xdd: &[f64],
    pa: &mut [f64],
    pv: &mut [f64],
) {
    for ((((a, v), &x), &xd), &xdd) in pa.iter_mut().zip(pv).zip(x).zip(xd).zip(xdd) {
        *a = c.a0 * x + c.a2 * xd + c.a3 * xdd;
        *v = c.a1 * x + c.a4 * xd + c.a5 * xdd;
    }
}

/// The Newmark update of one block of DOFs from its new displacements `x_new`
/// (`ẍ₊ = a0·(x₊ − x) − a2·ẋ − a3·ẍ`, `ẋ₊ = ẋ + dt·((1 − γ)·ẍ + γ·ẍ₊)`), fused with
/// [`predict`] for the next step: one pass over the state instead of two.
#[inline(always)]
fn advance(
    c: &NewmarkCoefficients,
    dt: f64,
    gamma: f64,
    x_new: &[f64],
    [x, xd, xdd]: [&mut [f64]; 3],
    [pa, pv]: [&mut [f64]; 2],
) {
    let n = x_new.len();
    assert!([x.len(), xd.len(), xdd.len(), pa.len(), pv.len()] == [n; 5]);
    for i in 0..n {
        let xn = x_new[i];
        let a_new = c.a0 * (xn - x[i]) - c.a2 * xd[i] - c.a3 * xdd[i];
        let v_new = xd[i] + dt * ((1.0 - gamma) * xdd[i] + gamma * a_new);
        x[i] = xn;
        xd[i] = v_new;
        xdd[i] = a_new;
        pa[i] = c.a0 * xn + c.a2 * v_new + c.a3 * a_new;
        pv[i] = c.a1 * xn + c.a4 * v_new + c.a5 * a_new;
    }
}

/// The Newmark update of the structure in predictor form, fused with [`predict`]: with the
/// predictors of the step before, `ũa = a0·x + a2·ẋ + a3·ẍ` and `ũv = a1·x + a4·ẋ + a5·ẍ`,
/// the update of [`advance`] is `ẍ₊ = a0·x₊ − ũa` and `ẋ₊ = a1·x₊ − ũv` (its terms
/// rearranged with `a1 = γ·dt·a0`, `a4 = γ·dt·a2 − 1` and `a5 = −dt·(1 − γ − γ·a3)`, see
/// [`NewmarkCoefficients`]), so the predictors alone carry the state between steps: three
/// loads and two stores a DOF instead of four and five (6 % of the benchmark's step). The
/// result differs from [`advance`] by rounding only, but more of it: the acceleration takes the
/// cancellation of `a0·x₊ − ũa` (terms of about `a0·|x|`), about `1e-16·a0·|x|` a step,
/// 1e-12 m/s² for 2 mm at dt = 1 ms, and the undamped rule keeps such errors, so they add up
/// as a random walk: against the textbook form the seed study's deck accelerations moved by
/// 4e-10 m/s² at most (2 m/s, 160 k steps; 1.7e-6 of the crawl-speed value 2.6e-4 m/s²),
/// displacements by about 1e-11 of their value (the benchmark's peak by 8e-12). A test bounds
/// the difference over 50 steps.
#[inline(always)]
fn advance_predictors(c: &NewmarkCoefficients, x_new: &[f64], [pa, pv]: [&mut [f64]; 2]) {
    let n = x_new.len();
    assert!([pa.len(), pv.len()] == [n; 2]);
    for i in 0..n {
        let xn = x_new[i];
        let a_new = c.a0 * xn - pa[i];
        let v_new = c.a1 * xn - pv[i];
        pa[i] = c.a0 * xn + c.a2 * v_new + c.a3 * a_new;
        pv[i] = c.a1 * xn + c.a4 * v_new + c.a5 * a_new;
    }
}

/// Inputs of one step solve.
struct StepInputs<'a> {
    speed_m_per_s: f64,
    front_x_m: f64,
    /// Predictors `ũa`, `ũv`, padded for [`FusedPair::mul2`] (zero for a static solve: no
    /// inertia or damping forces on the structure).
    ua: &'a [f64],
    uv: &'a [f64],
    qa: &'a [f64],
    qv: &'a [f64],
    wheel_static_load_n: &'a [f64],
    extra_vehicle_load: Option<&'a [f64]>,
    profile: &'a dyn RailProfile,
    /// The structure is at rest (zero predictors) and no wheel is on the running beam: its
    /// part of the step is skipped (`u₊` stays the zeros it would be).
    structure_idle: bool,
}

/// Where a run's train starts ([`CoupledSystem::lead_in_at`]).
#[derive(Debug, Clone, Copy)]
enum Lead {
    /// This far before the running beam, m, at every speed.
    Fixed(f64),
    /// The lead-in of an irregular run at the run's speed ([`super::lead_in_m`]).
    Irregularity,
}

/// Scratch memory of the step solve, reused every step.
struct Workspace {
    /// Zeros on each side of the padded structural vectors ([`BlockLdl::solve_padded`]).
    pad: usize,
    /// `u₊` (and on the way `b`, then `y = A⁻¹·b`), padded.
    u_new: Vec<f64>,
    /// `A⁻¹·U·s`, padded; all zeros between steps (the subtraction in
    /// [`CoupledSystem::woodbury`] clears it).
    corr: Vec<f64>,
    fv: Vec<f64>,
    q_new: Vec<f64>,
    on: Vec<OnBeam>,
    on_index: Vec<usize>,
    /// Per wheel: the running-beam element it was last found on ([`BeamMesh::locate_near`]).
    ///
    /// [`BeamMesh::locate_near`]: crate::fe::BeamMesh::locate_near
    elem_hint: Vec<usize>,
    /// Per wheel: its position along the track and the profile there.
    x: Vec<f64>,
    samples: Vec<ProfileSample>,
    r: Vec<(f64, f64)>,
    forces: Vec<f64>,
    eta: Vec<f64>,
    cap: Vec<f64>,
    zy: Vec<f64>,
    /// Per wheel on the beam, `h·y` for the general capacitance, then `h·u₊` for `q₊` and the
    /// contact force.
    py: Vec<f64>,
}

impl Workspace {
    fn new(n: usize, pad: usize, nq: usize, nw: usize) -> Self {
        Self {
            pad,
            u_new: vec![0.0; n + 2 * pad],
            corr: vec![0.0; n + 2 * pad],
            fv: vec![0.0; nq],
            q_new: vec![0.0; nq],
            on: Vec::with_capacity(nw),
            on_index: vec![usize::MAX; nw],
            elem_hint: vec![0; nw],
            x: vec![0.0; nw],
            samples: vec![ProfileSample::default(); nw],
            r: vec![(0.0, 0.0); nw],
            forces: vec![0.0; nw],
            eta: Vec::new(),
            cap: Vec::new(),
            zy: Vec::new(),
            py: Vec::new(),
        }
    }

    /// `u₊` without its padding.
    fn u(&self) -> &[f64] {
        &self.u_new[self.pad..self.u_new.len() - self.pad]
    }
}

/// A fixed point on a beam where a field is sampled every step.
struct Probe {
    dofs: [Option<usize>; 4],
    n: [f64; 4],
}

impl Probe {
    fn new(beam: &crate::fe::BeamMesh, x: f64) -> Self {
        let (e, xi) = beam.locate(x).expect("probe lies on the beam");
        Self {
            dofs: beam.element_dofs(e),
            n: Shape::at(xi, beam.element_length(e)).n,
        }
    }

    #[inline(always)]
    fn value(&self, u: &[f64]) -> f64 {
        self.value_with(|i| u[i])
    }

    /// The field interpolated from its values `f(i)` at the probe's free DOFs.
    #[inline(always)]
    fn value_with(&self, f: impl Fn(usize) -> f64) -> f64 {
        let ue = self.dofs.map(|d| d.map_or(0.0, &f));
        dot4(&self.n, &ue)
    }
}

/// Solves the dense `r × r` system `A·x = b` in place by LU with partial pivoting
/// (`b` becomes `x`). `r` is the number of wheels on the modelled track (≤ a few dozen).
/// Each elimination scales by the pivot's reciprocal and rounds every multiply–add once.
///
/// `a` is stored by rows of stride `rs`, a multiple of 4 with zeros after column `r`, so that
/// a row update is whole 4-wide multiply–adds with no remainder loop: it starts at the
/// multiple of 4 at or before column `k + 1` and runs to the padded end. The columns before
/// `k + 1` that this also updates are no longer read (the pivot search and the back
/// substitution read columns after `k`), so every value used, and the result, is that of an
/// update of columns `k + 1 … r − 1` alone, bit for bit.
#[inline(always)]
fn lu_solve_in_place(a: &mut [f64], b: &mut [f64], r: usize, rs: usize) {
    gauss_solve_with(a, b, r, rs, true, false);
}

/// Gaussian elimination and back-substitution for [`lu_solve_in_place`] (partial pivoting)
/// and, with `symmetric`, [`spd_solve_in_place`] (no pivoting, the upper triangle only). The
/// row updates go through [`Elimination::rows_avx2`] where `avx2` is set, the updated rows
/// have at most 16 columns and the CPU has AVX2 (checked once here), else portable; the two
/// give the same bits.
#[inline(always)]
fn gauss_solve_with(
    a: &mut [f64],
    b: &mut [f64],
    r: usize,
    rs: usize,
    avx2: bool,
    symmetric: bool,
) {
    #[cfg(target_arch = "x86_64")]
    let avx2 = avx2 && crate::numeric::has_avx2_fma();
    #[cfg(not(target_arch = "x86_64"))]
    let _ = avx2;
    assert!(rs % 4 == 0 && rs >= r && a.len() == r * rs && b.len() == r);
    for k in 0..r {
        if !symmetric {
            let mut p = k;
            let mut best = a[k * rs + k].abs();
            for i in k + 1..r {
                let v = a[i * rs + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if p != k {
                let (top, bottom) = a.split_at_mut(p * rs);
                top[k * rs..k * rs + rs].swap_with_slice(&mut bottom[..rs]);
                b.swap(k, p);
            }
        }
        let (head, tail) = a.split_at_mut((k + 1) * rs);
        // The symmetric rows start at their own diagonal's multiple of 4 (see `Elimination`):
        // the pivot row is taken whole.
        let from = if symmetric { 0 } else { (k + 1) / 4 * 4 };
        let pivot_row = &head[k * rs..k * rs + rs];
        let (bk, b_tail) = {
            let (bh, bt) = b.split_at_mut(k + 1);
            (bh[k], bt)
        };
        let inv = 1.0 / pivot_row[k];
        let step = Elimination {
            k,
            from,
            inv,
            bk,
            symmetric,
        };
        #[cfg(target_arch = "x86_64")]
        if avx2 && rs - from <= 16 {
            // SAFETY: the CPU supports AVX2 and FMA (checked before the loop).
            unsafe { step.rows_avx2(pivot_row, tail, b_tail, rs) };
        } else {
            step.rows(pivot_row, tail, b_tail, rs);
        }
        #[cfg(not(target_arch = "x86_64"))]
        step.rows(pivot_row, tail, b_tail, rs);
        // The pivot's reciprocal takes its place (the diagonal is read again only by the
        // back-substitution).
        a[k * rs + k] = inv;
    }
    // Back-substitution, each row's terms from the last column to the first: all but the
    // last of them use values final long before, so only that term and the product with
    // the pivot's reciprocal wait on the row below (summed from the first column, the row's
    // whole chain of multiply–adds waited; a division there took 13 cycles more a row).
    for k in (0..r).rev() {
        let row = &a[k * rs + k + 1..k * rs + r];
        let mut s = b[k];
        for (&akj, &bj) in row.iter().zip(&b[k + 1..]).rev() {
            s = (-akj).mul_add(bj, s);
        }
        b[k] = s * a[k * rs + k];
    }
}

/// One elimination step `k` of [`gauss_solve_with`]: every row below the pivot row gets
/// `row −= (A_ik/pivot)·pivot_row` and its right-hand side the same, each update one fused
/// multiply–add `f·y + x`, `f = −(A_ik·inv)`. For the LU the rows run from column `from` (a
/// multiple of 4) on and `A_ik = row[k]`; for the symmetric elimination (`symmetric`,
/// `from = 0`) row `i` runs from the multiple of 4 at or before its own diagonal and
/// `A_ik = A_ki` is read from the pivot row (the lower triangle is not kept).
struct Elimination {
    k: usize,
    from: usize,
    inv: f64,
    bk: f64,
    symmetric: bool,
}

impl Elimination {
    /// Row `i`'s multiplier and first column.
    #[inline(always)]
    fn row_start(&self, i: usize, row: &[f64], pivot_row: &[f64]) -> (f64, usize) {
        if self.symmetric {
            (-(pivot_row[i] * self.inv), i / 4 * 4)
        } else {
            (-(row[self.k] * self.inv), self.from)
        }
    }

    #[inline(always)]
    fn rows(&self, pivot_row: &[f64], tail: &mut [f64], b_tail: &mut [f64], rs: usize) {
        let rows = tail.chunks_exact_mut(rs).zip(b_tail.iter_mut());
        for (i, (row, bi)) in (self.k + 1..).zip(rows) {
            let (f, start) = self.row_start(i, row, pivot_row);
            for (x, y) in row[start..]
                .chunks_exact_mut(4)
                .zip(pivot_row[start..].chunks_exact(4))
            {
                for l in 0..4 {
                    x[l] = f.mul_add(y[l], x[l]);
                }
            }
            *bi = f.mul_add(self.bk, *bi);
        }
    }

    /// [`Elimination::rows`] with the pivot row's (at most four) 4-wide pieces from `from` on
    /// held in registers for all the rows below: the same multiply–adds, so the same bits
    /// (LLVM reloaded the pivot row for every row, through a loop of zipped chunks, and
    /// compiled the symmetric rows' pieces into scalar multiply–adds).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn rows_avx2(&self, pivot_row: &[f64], tail: &mut [f64], b_tail: &mut [f64], rs: usize) {
        use std::arch::x86_64::{
            _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_storeu_pd,
        };
        let Self { k, from, bk, .. } = *self;
        let pieces = (rs - from) / 4;
        assert!(pivot_row.len() == rs && (rs - from) % 4 == 0 && pieces <= 4 && k < rs);
        let mut y = [_mm256_setzero_pd(); 4];
        for (c, yc) in y.iter_mut().enumerate().take(pieces) {
            // SAFETY: `from + 4·c + 4 <= rs`, the row's length (asserted).
            *yc = unsafe { _mm256_loadu_pd(pivot_row.as_ptr().add(from + 4 * c)) };
        }
        let rows = tail.chunks_exact_mut(rs).zip(b_tail.iter_mut());
        for (i, (row, bi)) in (k + 1..).zip(rows) {
            let (f, start) = self.row_start(i, row, pivot_row);
            let first = (start - from) / 4;
            let fb = _mm256_set1_pd(f);
            let x = row.as_mut_ptr();
            for (c, &yc) in y.iter().enumerate() {
                if c >= first && c < pieces {
                    // SAFETY: as above, for this row of length `rs`.
                    unsafe {
                        let at = x.add(from + 4 * c);
                        _mm256_storeu_pd(at, _mm256_fmadd_pd(fb, yc, _mm256_loadu_pd(at)));
                    }
                }
            }
            *bi = f.mul_add(bk, *bi);
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::signal::irregularity::IrregularityConfig;

    /// A xorshift64 sequence from `seed` (test data only).
    fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        }
    }

    /// The seed inventory and its 19.4 m span at 1 m elements on track R2 (with its
    /// approaches), the structure of the time-loop tests below.
    fn seed_19m_on_r2() -> (crate::model::Inventory, Structure) {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/bridges/indian-railways.toml");
        let inv = crate::model::inventory::load(std::path::Path::new(path)).unwrap();
        let mut bridge = inv.bridge("IR-19.4").unwrap().clone();
        bridge.element_length_m = 1.0;
        let track = inv.track("R2").unwrap();
        let s = Structure::with_track(&bridge, track, inv.analysis.approach_length_m).unwrap();
        (inv, s)
    }

    /// A class-6 FRA sample (seed 7) over the running beam of `s` and a metre beyond, split
    /// as runs split it.
    fn class6_profile(s: &Structure) -> crate::signal::irregularity::Irregularity {
        let (x0, x1) = s.running_beam().extent();
        let cfg = IrregularityConfig {
            fra_class: 6,
            seed: 7,
            ..IrregularityConfig::default()
        };
        // From where the last axle starts at 80 m/s, the fastest run of these tests.
        crate::signal::irregularity::generate_irregularity(
            &cfg,
            x0 - super::super::lead_in_m(true, true, x0, 80.0) - 260.0,
            x1 + 1.0,
            super::super::IRREGULARITY_SPLIT_WAVELENGTH_M,
        )
        .unwrap()
    }

    /// Average acceleration at dt = 1 ms, the shipped default.
    const NEWMARK_1MS: Newmark = Newmark {
        dt_s: 1e-3,
        beta: 0.25,
        gamma: 0.5,
    };

    /// `a·x = b` by [`gauss_solve_with`] with portable and with AVX2 row updates: asserts
    /// that both give the same bits, in the solution and in the eliminated matrix, and returns
    /// the solution.
    fn solve_both_ways(
        a: &[f64],
        b: &[f64],
        r: usize,
        rs: usize,
        symmetric: bool,
        what: &str,
    ) -> Vec<f64> {
        let (mut a1, mut b1) = (a.to_vec(), b.to_vec());
        let (mut a2, mut b2) = (a.to_vec(), b.to_vec());
        gauss_solve_with(&mut a1, &mut b1, r, rs, false, symmetric);
        gauss_solve_with(&mut a2, &mut b2, r, rs, true, symmetric);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&b1), bits(&b2), "{what}");
        assert_eq!(bits(&a1), bits(&a2), "{what}");
        b1
    }

    /// The LU's AVX2 row updates give the portable updates' bits, with and without row
    /// swaps, for sizes that are and are not multiples of 4, and the solution solves the
    /// system.
    #[test]
    fn avx2_lu_equals_portable_bit_for_bit() {
        if !crate::numeric::has_avx2_fma() {
            return;
        }
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut rnd = move || (next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        for r in [1_usize, 3, 4, 5, 8, 13, 14, 16] {
            for dominant in [true, false] {
                let rs = r.next_multiple_of(4);
                let mut a = vec![0.0; r * rs];
                for i in 0..r {
                    for j in 0..r {
                        a[i * rs + j] = rnd() + if dominant && i == j { 4.0 } else { 0.0 };
                    }
                }
                let b: Vec<f64> = (0..r).map(|_| rnd()).collect();
                let what = format!("r = {r}, dominant = {dominant}");
                let b1 = solve_both_ways(&a, &b, r, rs, false, &what);
                // And it solves the system: a backward-stable solve leaves a residual of a
                // few units in the last place of |A|·|x| (r ≤ 16 terms a row; 1e-13 holds
                // it with a margin of ten or more).
                for i in 0..r {
                    let row = &a[i * rs..i * rs + r];
                    let ax: f64 = row.iter().zip(&b1).map(|(p, q)| p * q).sum();
                    let mag: f64 = row.iter().zip(&b1).map(|(p, q)| (p * q).abs()).sum();
                    assert!(
                        (ax - b[i]).abs() <= 1e-13 * mag.max(b[i].abs()),
                        "r = {r}, dominant = {dominant}, row {i}: {ax} vs {}",
                        b[i]
                    );
                }
            }
        }
    }

    /// The symmetric elimination's AVX2 row updates give the portable updates' bits, for
    /// sizes that are and are not multiples of 4 (and beyond the AVX2 kernel's 16 columns,
    /// where both take the portable path), on symmetric positive definite matrices of which
    /// only the upper triangle is given (the lower holds garbage that must not matter), and the
    /// solution solves the full symmetric system: residual within 1e-13 of |A|·|x| as for the
    /// LU above (the matrices are well conditioned: B·Bᵀ/r plus the identity).
    #[test]
    fn spd_solve_avx2_equals_portable_and_solves() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut rnd = move || (next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        for r in [1_usize, 2, 3, 4, 5, 8, 10, 13, 16, 17] {
            let rs = r.next_multiple_of(4);
            let bm: Vec<f64> = (0..r * r).map(|_| rnd()).collect();
            let full = |i: usize, j: usize| {
                let dot: f64 = (0..r).map(|l| bm[i * r + l] * bm[j * r + l]).sum();
                dot / r as f64 + if i == j { 1.0 } else { 0.0 }
            };
            let mut a = vec![0.0; r * rs];
            for i in 0..r {
                for j in 0..r {
                    a[i * rs + j] = if j >= i { full(i, j) } else { rnd() * 1e3 };
                }
            }
            let b: Vec<f64> = (0..r).map(|_| rnd()).collect();
            let b1 = solve_both_ways(&a, &b, r, rs, true, &format!("r = {r}"));
            for (i, &bi) in b.iter().enumerate() {
                let ax: f64 = b1.iter().enumerate().map(|(j, x)| full(i, j) * x).sum();
                let mag: f64 = b1
                    .iter()
                    .enumerate()
                    .map(|(j, x)| (full(i, j) * x).abs())
                    .sum();
                assert!(
                    (ax - bi).abs() <= 1e-13 * mag.max(bi.abs()),
                    "r = {r}, row {i}: {ax} vs {bi}"
                );
            }
        }
    }

    /// The symmetric positive definite form is built for a dynamic step with undamped
    /// contacts, and not for a static solve (`a0 = 0`: a unit's rigid modes make `D` singular)
    /// or for damped contacts; its tabulated inverses invert the principal blocks of `D`.
    #[test]
    fn spd_capacitance_applies_where_d_is_positive_definite() {
        let (inv, s) = seed_19m_on_r2();
        let newmark = NEWMARK_1MS;
        let coaches = Consist::coaches(&inv.trains[0], &inv.vehicles);
        let sys = CoupledSystem::new(&s, &coaches, newmark).unwrap();
        let spd = sys.spd.as_ref().expect("dynamic, undamped contacts");
        // D over a coach's four wheels, and the block of wheels 0, 2, 3 times its tabulated
        // inverse is the identity.
        let kappa: Vec<f64> = (0..4)
            .map(|i| coaches.wheels[i].stiffness_n_per_m)
            .collect();
        let g = |i: usize, j: usize| {
            sys.g_same[i]
                .iter()
                .find(|&&(l, _)| l == j)
                .map(|&(_, g)| g)
                .unwrap()
        };
        let d = |i: usize, j: usize| {
            let delta = if i == j { kappa[i] } else { 0.0 };
            delta - kappa[i] * g(i, j) * kappa[j]
        };
        let (m, table) = &spd.blocks[0];
        assert_eq!(*m, 4);
        let members = [0, 2, 3];
        let mask = 0b1101;
        let block = &table[mask * 16..mask * 16 + 16];
        for &i in &members {
            for &j in &members {
                let prod: f64 = members.iter().map(|&l| d(i, l) * block[l * 4 + j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((prod - want).abs() < 1e-9, "({i}, {j}): {prod}");
            }
            assert_eq!(block[i * 4 + 1], 0.0, "outside the subset");
        }
        // A static solve's coefficients (a0 = 0): none.
        let zero = NewmarkCoefficients::STATIC;
        let stat = CoupledSystem::with_coefficients(&s, &coaches, newmark, zero).unwrap();
        assert!(stat.spd.is_none());
        // A damped contact (a sprung mass on its suspension): none.
        let mut sprung = Consist::empty();
        sprung.push_sprung_mass(0.0, 5_000.0, 1e6, 1e4);
        let sys = CoupledSystem::new(&s, &sprung, newmark).unwrap();
        assert!(sys.spd.is_none());
    }

    /// The AVX2 coach rows must give `dot`'s bits, over values of many magnitudes, signed
    /// zeros and rows whose lane sums are all zero (the time-loop test cannot see this kernel
    /// either, see below).
    #[test]
    fn avx2_coacrow_weights_equal_portable_bit_for_bit() {
        if !crate::numeric::has_avx2_fma() {
            return;
        }
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut rnd = move || {
            // Values over many magnitudes, both signs, and some exact zeros of either sign.
            let seed = next();
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            match seed % 16 {
                0 => 0.0,
                1 => -0.0,
                _ => (u - 0.5) * 10f64.powi((seed % 13) as i32 - 6),
            }
        };
        for case in 0..200 {
            let m: [f64; COACH_DOFS * COACH_DOFS] = std::array::from_fn(|_| rnd());
            let mut x: [f64; COACH_DOFS] = std::array::from_fn(|_| rnd());
            if case % 10 == 0 {
                x = [0.0; COACH_DOFS]; // every lane sum an exact zero
            }
            let mut avx = [0.0; COACH_DOFS];
            // SAFETY: AVX2 and FMA checked above.
            unsafe { coacrow_weights_avx2(&m, &x, &mut avx) };
            for (i, row) in m.chunks_exact(COACH_DOFS).enumerate() {
                let portable = dot(row, &x);
                assert_eq!(avx[i].to_bits(), portable.to_bits(), "case {case} row {i}");
            }
        }
    }

    /// The AVX2 capacitance rows must give the portable rows' bits, for a count of wheels on
    /// the beam that is and one that is not a multiple of four. (The time-loop test below
    /// cannot see this kernel: both of its loops call the AVX2 kernels where the CPU has
    /// them, as for the fused product, whose kernels `fe::band` tests the same way.)
    #[test]
    fn avx2_eta_row_equals_portable_bit_for_bit() {
        if !crate::numeric::has_avx2_fma() {
            return;
        }
        let nn = 20;
        let table: Vec<Quad> = (0..nn * nn)
            .map(|i| {
                Quad(std::array::from_fn(|l| {
                    ((((4 * i + l) * 7919) % 1013) as f64) * 1.37e-9 - 6.1e-7
                }))
            })
            .collect();
        let wheel = |k: usize| {
            let n: [f64; 4] = std::array::from_fn(|j| 0.1 + 0.37 * ((k + j) % 5) as f64);
            let h: [f64; 4] =
                std::array::from_fn(|j| 1.1e8 * (1.0 + 0.3 * ((2 * k + j) % 3) as f64) - 3.0e7);
            OnBeam {
                wheel: k,
                node: (5 * k + 3) % (nn - 1),
                slots: [0; 4],
                n,
                h,
                kappa: 0.0,
                beta: 0.0,
                row_weights: [0, 1].map(|x| [h[2 * x], h[2 * x], h[2 * x + 1], h[2 * x + 1]]),
                n_cols: [0, 1].map(|y| [n[2 * y], n[2 * y + 1], n[2 * y], n[2 * y + 1]]),
            }
        };
        for count in [7, 12] {
            let on: Vec<OnBeam> = (0..count).map(wheel).collect();
            for a in &on {
                let rows = [0, 1].map(|x| &table[(a.node + x) * nn..(a.node + x + 1) * nn]);
                let (mut fast, mut portable) = (vec![0.0; count], vec![0.0; count]);
                // SAFETY: AVX2 support was checked above.
                unsafe { eta_row_avx2(rows, &a.row_weights, &on, &mut fast) };
                eta_row(rows, &a.row_weights, &on, &mut portable);
                let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&portable), "{count} wheels");
                // And the value is h·R·N over the 4 × 4 block.
                for (k, ok) in on.iter().enumerate() {
                    let r = |i: usize, l: usize| {
                        table[(a.node + i / 2) * nn + ok.node + l / 2].0[2 * (i % 2) + l % 2]
                    };
                    let want: f64 = (0..4)
                        .flat_map(|i| (0..4).map(move |l| (i, l)))
                        .map(|(i, l)| a.h[i] * r(i, l) * ok.n[l])
                        .sum();
                    assert!(
                        (fast[k] - want).abs() <= 1e-12 * want.abs().max(1e-3),
                        "{k}"
                    );
                }
            }
        }
    }

    /// The AVX2 copy of the time loop must give the portable loop's results bit for bit, or
    /// results would depend on the machine that ran them.
    /// The predictor-form update gives the textbook update's predictors and acceleration to
    /// rounding over 50 steps from random states of a deck's size (mm, cm/s, m/s²), for the
    /// average-acceleration rule and a damped one.
    #[test]
    fn predictor_form_update_equals_the_textbook_update() {
        let mut next = xorshift(11);
        let mut uniform = move || (next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        for (beta, gamma) in [(0.25, 0.5), (0.3025, 0.6)] {
            let newmark = Newmark {
                dt_s: 1e-3,
                beta,
                gamma,
            };
            let c = newmark.coefficients();
            let n = 64;
            let mut x: Vec<f64> = (0..n).map(|_| 3e-3 * uniform()).collect();
            let mut xd: Vec<f64> = (0..n).map(|_| 5e-2 * uniform()).collect();
            let mut xdd: Vec<f64> = (0..n).map(|_| 2.0 * uniform()).collect();
            let (mut pa, mut pv) = (vec![0.0; n], vec![0.0; n]);
            predict(&c, &x, &xd, &xdd, &mut pa, &mut pv);
            let (mut qa, mut qv) = (pa.clone(), pv.clone());
            let mut worst = 0.0_f64;
            for _ in 0..50 {
                let x_new: Vec<f64> = x.iter().map(|v| v + 4e-5 * uniform()).collect();
                let a_pred: Vec<f64> = (0..n).map(|i| c.a0 * x_new[i] - qa[i]).collect();
                advance(
                    &c,
                    newmark.dt_s,
                    gamma,
                    &x_new,
                    [&mut x, &mut xd, &mut xdd],
                    [&mut pa, &mut pv],
                );
                advance_predictors(&c, &x_new, [&mut qa, &mut qv]);
                for i in 0..n {
                    // Rounding of the terms of a predictor (a0·|x| is about 1e4 m/s² here).
                    let scale = c.a0 * x[i].abs() + c.a2 * xd[i].abs() + c.a3.abs() * xdd[i].abs();
                    let vscale =
                        c.a1 * x[i].abs() + c.a4.abs() * xd[i].abs() + c.a5.abs() * xdd[i].abs();
                    worst = worst
                        .max((a_pred[i] - xdd[i]).abs() / scale)
                        .max((qa[i] - pa[i]).abs() / scale)
                        .max((qv[i] - pv[i]).abs() / vscale);
                }
            }
            // Each update rounds at about 1e-16 of its terms; the two recursions keep their
            // roundings (average acceleration damps nothing), 6e-14 seen after 50 steps.
            assert!(worst <= 2e-13, "β {beta}: {worst:e} of the terms' size");
        }
    }

    #[test]
    fn avx2_run_equals_portable_run() {
        if !crate::numeric::has_avx2_fma() {
            return;
        }
        let (inv, s) = seed_19m_on_r2();
        let consist = Consist::coaches(&inv.trains[0], &inv.vehicles);
        let newmark = NEWMARK_1MS;
        // With the irregularity's lead-in, so that the steps before the train reaches the
        // track (the structure idle) are compared as well.
        let sys = CoupledSystem::new(&s, &consist, newmark)
            .unwrap()
            .with_irregularity_lead_in();
        let profile = class6_profile(&s);
        let profile = crate::simulate::windowed(&s, &profile, 80.0);
        let portable = sys.run_portable(80.0, &profile, Histories::All).unwrap();
        // SAFETY: AVX2 support was checked above.
        let avx2 = unsafe { sys.run_avx2(80.0, &profile, Histories::All) }.unwrap();
        // Debug prints every f64 exactly (and tells −0.0 from 0.0): a bitwise comparison.
        assert_eq!(format!("{portable:?}"), format!("{avx2:?}"));

        // Keeping fewer histories changes nothing else: the full response with the bogie
        // and displacement histories emptied is the lean one, bit for bit.
        let lean = sys.run_keeping(80.0, &profile, Histories::Metrics).unwrap();
        let mut full = avx2;
        assert!(full
            .units
            .iter()
            .all(|u| !u.bogie_front_m_per_s2.is_empty()));
        for u in &mut full.units {
            u.bogie_rear_m_per_s2.clear();
            u.bogie_front_m_per_s2.clear();
            u.carbody_displacement_m.clear();
        }
        assert!(lean
            .units
            .iter()
            .all(|u| !u.carbody_rear_m_per_s2.is_empty()));
        assert_eq!(format!("{full:?}"), format!("{lean:?}"));
    }

    /// With undamped contacts (a coach's wheelsets) the symmetric positive definite form
    /// `(D⁻¹ + S)·s = Nᵀy` ([`SpdCapacitance`], the default) equals the general capacitance
    /// `I + Zᵀ·A⁻¹·U` (table part `h·R·N` over all pairs, LU) to rounding: the same run both
    /// ways, over the R2 track with a class-6 profile at 80 m/s (so that the capacitance is far
    /// from the identity and wheels enter and leave the beam), with contact stiffnesses that
    /// differ between wheels. Tolerance, of each history's largest value: 1e-10 for
    /// displacements and forces (measured 3e-13 and 9e-13) and 1e-9 for accelerations
    /// (measured 4e-12 for the deck, 5e-11 for the carbodies, whose `a0·(q₊ − q)` carries the
    /// rounding of `q` times `a0 = 4/dt²`). Adding only the diagonal of `D⁻¹` moves the deck
    /// displacement by 2e-3 of its peak.
    #[test]
    fn symmetric_form_equals_the_general_one() {
        let (inv, s) = seed_19m_on_r2();
        let mut consist = Consist::coaches(&inv.trains[0], &inv.vehicles);
        // Contact stiffnesses that differ from wheel to wheel (by up to 30 %, the wheelsets'
        // stiffness entries with them), so that a κ of one wheel taken for another's (in `D`
        // or in the table part) would show.
        for (i, w) in consist.wheels.iter_mut().enumerate() {
            let unit = &mut consist.units[w.unit];
            let extra = 0.1 * (i % 4) as f64 * w.stiffness_n_per_m;
            let d = w.dof - unit.dof_offset;
            unit.stiffness[(d, d)] += extra;
            w.stiffness_n_per_m += extra;
        }
        let newmark = NEWMARK_1MS;
        let mut sys = CoupledSystem::new(&s, &consist, newmark).unwrap();
        let profile = class6_profile(&s);
        let profile = crate::simulate::windowed(&s, &profile, 80.0);
        assert!(sys.spd.is_some(), "a dynamic step with undamped contacts");
        let spd = sys.run(80.0, &profile).unwrap();
        sys.spd = None;
        let full = sys.run(80.0, &profile).unwrap();
        let close = |a: &[f64], b: &[f64], tol: f64, what: &str| {
            assert_eq!(a.len(), b.len());
            let scale = max_abs(b);
            assert!(scale > 0.0, "{what} is all zeros");
            let err = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(err <= tol * scale, "{what}: {err:e} of {scale:e}");
        };
        close(
            &spd.midspan_displacement_m,
            &full.midspan_displacement_m,
            1e-10,
            "deck displacement",
        );
        close(
            &spd.midspan_acceleration_m_per_s2,
            &full.midspan_acceleration_m_per_s2,
            1e-9,
            "deck acceleration",
        );
        close(
            &spd.min_contact_force_n,
            &full.min_contact_force_n,
            1e-10,
            "minimum contact forces",
        );
        for (h, f) in spd.units.iter().zip(&full.units) {
            close(
                &h.carbody_centre_m_per_s2,
                &f.carbody_centre_m_per_s2,
                1e-9,
                "carbody acceleration",
            );
        }
    }
    /// A vehicle with three-axle bogies (12 DOFs, six wheels per unit: the general row path,
    /// not the 10-DOF kernel, and a [`SpdCapacitance`] table of 2⁶ subsets) ahead of two
    /// coaches: the symmetric positive definite form equals the general capacitance to
    /// rounding, as for coaches (`symmetric_form_equals_the_general_one`; same tolerances).
    #[test]
    fn three_axle_bogies_symmetric_form_equals_the_general_one() {
        let (inv, s) = seed_19m_on_r2();
        let mut loco = inv.vehicles[0].clone();
        loco.id = "CO-CO".into();
        loco.coach.axles_per_bogie = 3;
        loco.coach.axle_base_m = 3.7;
        loco.coach.rear_bogie_distance_m = 6.0;
        loco.coach.front_bogie_distance_m = 6.0;
        loco.coach.wheelset_mass_kg = 3200.0;
        let vehicles = vec![loco, inv.vehicles[0].clone()];
        let train = crate::model::Train {
            id: "T".into(),
            name: None,
            coaches: vec![
                crate::model::TrainCoach {
                    vehicle: 0,
                    count: 1,
                },
                crate::model::TrainCoach {
                    vehicle: 1,
                    count: 2,
                },
            ],
            axle_loads: None,
        };
        let consist = Consist::coaches(&train, &vehicles);
        assert_eq!(consist.units[0].mass.len(), 12);
        assert_eq!(consist.wheels.len(), 6 + 8);
        let mut sys = CoupledSystem::new(&s, &consist, NEWMARK_1MS).unwrap();
        assert_eq!(sys.spd.as_ref().map(|t| t.blocks[0].0), Some(6));
        let profile = class6_profile(&s);
        let profile = crate::simulate::windowed(&s, &profile, 60.0);
        let spd = sys.run(60.0, &profile).unwrap();
        sys.spd = None;
        let full = sys.run(60.0, &profile).unwrap();
        let close = |a: &[f64], b: &[f64], tol: f64, what: &str| {
            assert_eq!(a.len(), b.len());
            let scale = max_abs(b);
            assert!(scale > 0.0, "{what} is all zeros");
            let err = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(err <= tol * scale, "{what}: {err:e} of {scale:e}");
        };
        close(
            &spd.midspan_displacement_m,
            &full.midspan_displacement_m,
            1e-10,
            "deck displacement",
        );
        close(
            &spd.min_contact_force_n,
            &full.min_contact_force_n,
            1e-10,
            "minimum contact forces",
        );
        for (h, f) in spd.units.iter().zip(&full.units) {
            close(
                &h.carbody_centre_m_per_s2,
                &f.carbody_centre_m_per_s2,
                1e-9,
                "carbody acceleration",
            );
        }
    }
}
