//! Vehicle models as the coupled solver sees them: rigid bodies with bounce/pitch degrees of
//! freedom ("units"), joined to wheels that follow the rail through primary suspensions.
//!
//! * **coach** (seed Fig. 1, Eq. 1–6): per coach the DOFs `[y_c, φ_c, y_br, φ_br, y_bf, φ_bf,
//!   z_1 … z_4]` (carbody, rear bogie, front bogie, wheelsets front first; bounce positive
//!   downward, pitch such that a point `e` ahead of the centre moves by `y + e·φ`), secondary
//!   spring–dashpots at `−L1` and `+L2`, primary spring–dashpots between each bogie and its
//!   wheelsets at `±Lb`. The six body rows are exactly seed Eq. 4 and 6. A vehicle with
//!   three-axle bogies (`axles_per_bogie = 3`, a Co-Co locomotive) is the same model with a
//!   third wheelset under each bogie pivot (`e = 0`): 12 DOFs `[y_c, φ_c, y_br, φ_br, y_bf,
//!   φ_bf, z_1 … z_6]`, the same body rows, one more primary spring–dashpot per bogie. A
//!   four-axle coach is built exactly as before (10 DOFs, the same matrices bit for bit).
//! * **sprung-mass**: per axle one mass on one spring–dashpot (the classic moving
//!   spring–damper); from a coach entry the sprung mass is the axle's static load over g less
//!   the wheelset, on the primary suspension, above the wheelset.
//!
//! ## How a wheelset follows the rail
//! Every wheelset keeps its mass on its own DOF and touches the rail through the linearised
//! Hertzian contact spring `k_H` of the vehicle (the wheel follows the deflected rail up to the
//! contact compression, P/k_H ≈ 0.06 mm for the LHB axle). The strict constraint `z = N·u + r`
//! with the wheelset mass moved onto the rail's shape functions was implemented first and
//! measured unstable with Newmark at dt = 1 ms on the seed track (a 1,600 kg wheelset over
//! 60 kg rail elements: contact forces growing to ±700 kN within one crossing, worse as dt and
//! the elements shrink; a known failure of moving-mass formulations with large mass ratios).
//! With the mass on its own DOF the mass matrices are constant and only the contact stiffness
//! moves, which Newmark handles stably; the contact spring reads the rail deflection at the
//! moving point, so the wheel's convective kinematics (`v·∂w/∂x`, `v²·∂²w/∂x²`) enter through
//! the wheelset's own inertia without being differentiated explicitly. A massless contact
//! (a benchmark sprung mass on its suspension) is the strict constraint, with the convective
//! velocity term `v·N′·u` in the contact damping.
//!
//! Displacements of the units are measured from static equilibrium on a rigid, smooth rail,
//! so gravity enters only as each wheel's static load on the structure; the train therefore
//! starts in equilibrium (springs pre-compressed) with no start-up transient.

use nalgebra::{DMatrix, DVector};

use crate::model::{CoachParams, Train, Vehicle, GRAVITY_M_PER_S2};

/// Degrees of freedom of a four-axle coach: carbody and two bogies in bounce and pitch, four
/// wheelsets (the case the coupled solver's kernels are specialised for; a vehicle with
/// three-axle bogies has [`BODY_DOFS`] + 6 = 12 and takes the general path).
pub const COACH_DOFS: usize = 10;

/// Body DOFs of a vehicle: carbody, rear bogie and front bogie, each in bounce and pitch.
pub const BODY_DOFS: usize = 6;

/// A rigid-body group with its own DOFs (a coach, or one sprung mass).
#[derive(Debug, Clone)]
pub struct Unit {
    /// First DOF of this unit in the consist's vehicle vector.
    pub dof_offset: usize,
    /// Diagonal mass matrix (kg, kg·m²).
    pub mass: Vec<f64>,
    /// Stiffness matrix including the primary springs to the wheels (seed Eq. 4).
    pub stiffness: DMatrix<f64>,
    /// Damping matrix including the primary dampers (seed Eq. 6).
    pub damping: DMatrix<f64>,
    /// What the unit is, for outputs.
    pub kind: UnitKind,
}

/// The kind of a unit, with what is needed to report its accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UnitKind {
    /// A coach (10 DOFs, or 12 with three-axle bogies); distances of the rear and front bogie
    /// centres from the carbody centre.
    Coach {
        /// L1, m.
        rear_m: f64,
        /// L2, m.
        front_m: f64,
    },
    /// A single sprung mass.
    SprungMass,
}

/// A massless wheel–rail contact: a spring–dashpot between one DOF of a unit (`dof`: a
/// wheelset, or a sprung mass that rides on its suspension) and the rail top under the wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Distance behind the train front, m.
    pub offset_m: f64,
    /// Contact stiffness, N/m (Hertzian for a wheelset; the suspension for a massless wheel).
    pub stiffness_n_per_m: f64,
    /// Contact damping, N·s/m.
    pub damping_n_s_per_m: f64,
    /// Static wheel load, N (weight carried in static equilibrium, positive downward).
    pub static_load_n: f64,
    /// Index of the unit the suspension attaches to.
    pub unit: usize,
    /// The global vehicle DOF at the contact's upper end (its displacement is the end's).
    pub dof: usize,
}

/// A train as rigid units and wheels.
#[derive(Debug, Clone)]
pub struct Consist {
    /// The units, front first.
    pub units: Vec<Unit>,
    /// All wheels, front first.
    pub wheels: Vec<Wheel>,
    /// Total vehicle DOFs.
    pub n_dof: usize,
    /// Length over couplers, m.
    pub length_m: f64,
}

/// The vehicle model of an analysis (`--model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum VehicleModel {
    /// Constant axle forces.
    MovingForce,
    /// One sprung mass per axle.
    SprungMass,
    /// The vehicle with its bodies: the 10-DOF four-axle coach, or 12 DOFs with three-axle
    /// bogies.
    Coach,
}

impl VehicleModel {
    /// The command-line name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            VehicleModel::MovingForce => "moving-force",
            VehicleModel::SprungMass => "sprung-mass",
            VehicleModel::Coach => "coach",
        }
    }
}

impl Consist {
    /// The train as coaches (10 DOFs each, 12 with three-axle bogies). A train given as axle
    /// loads has no vehicles and gives an empty consist.
    #[must_use]
    pub fn coaches(train: &Train, vehicles: &[Vehicle]) -> Self {
        let layout = train.layout(vehicles);
        let mut c = Consist {
            units: Vec::new(),
            wheels: Vec::new(),
            n_dof: 0,
            length_m: layout.length_m,
        };
        for &(vi, front) in &layout.coaches {
            c.push_coach(&vehicles[vi].coach, front);
        }
        c
    }

    /// The train as one sprung mass per axle (see the module docs for the reduction).
    #[must_use]
    pub fn sprung_masses(train: &Train, vehicles: &[Vehicle]) -> Self {
        let layout = train.layout(vehicles);
        let mut c = Consist {
            units: Vec::new(),
            wheels: Vec::new(),
            n_dof: 0,
            length_m: layout.length_m,
        };
        for &(vi, front) in &layout.coaches {
            let p = &vehicles[vi].coach;
            for (off, load) in p.axles() {
                let sprung = load / GRAVITY_M_PER_S2 - p.wheelset_mass_kg;
                c.push_sprung_mass_on_wheelset(front + off, sprung, p);
            }
        }
        c
    }

    /// An empty consist, to be filled with [`Consist::push_sprung_mass`] (benchmarks).
    #[must_use]
    pub fn empty() -> Self {
        Consist {
            units: Vec::new(),
            wheels: Vec::new(),
            n_dof: 0,
            length_m: 0.0,
        }
    }

    /// Appends one sprung mass `mass_kg` on a massless spring–dashpot (`k`, `c`) whose lower
    /// end follows the rail exactly, `offset_m` behind the train front (the benchmark "moving
    /// spring–damper").
    pub fn push_sprung_mass(&mut self, offset_m: f64, mass_kg: f64, k: f64, c: f64) {
        let unit = self.units.len();
        let o = self.n_dof;
        self.units.push(Unit {
            dof_offset: o,
            mass: vec![mass_kg],
            stiffness: DMatrix::from_element(1, 1, k),
            damping: DMatrix::from_element(1, 1, c),
            kind: UnitKind::SprungMass,
        });
        self.wheels.push(Wheel {
            offset_m,
            stiffness_n_per_m: k,
            damping_n_s_per_m: c,
            static_load_n: mass_kg * GRAVITY_M_PER_S2,
            unit,
            dof: o,
        });
        self.n_dof += 1;
        self.length_m = self.length_m.max(offset_m);
    }

    /// Appends one sprung mass on the primary suspension of a coach's wheelset, which rides on
    /// the rail through the coach's Hertzian contact stiffness. DOFs `[y_s, z_w]`.
    fn push_sprung_mass_on_wheelset(&mut self, offset_m: f64, mass_kg: f64, p: &CoachParams) {
        let unit = self.units.len();
        let o = self.n_dof;
        let (kp, cp, kh) = (
            p.primary_stiffness_n_per_m,
            p.primary_damping_n_s_per_m,
            p.contact_stiffness_n_per_m,
        );
        let link = [(0usize, 1.0), (1usize, -1.0)];
        let mut k = DMatrix::zeros(2, 2);
        let mut c = DMatrix::zeros(2, 2);
        for &(i, a) in &link {
            for &(j, b) in &link {
                k[(i, j)] += kp * a * b;
                c[(i, j)] += cp * a * b;
            }
        }
        k[(1, 1)] += kh;
        self.units.push(Unit {
            dof_offset: o,
            mass: vec![mass_kg, p.wheelset_mass_kg],
            stiffness: k,
            damping: c,
            kind: UnitKind::SprungMass,
        });
        self.wheels.push(Wheel {
            offset_m,
            stiffness_n_per_m: kh,
            damping_n_s_per_m: 0.0,
            static_load_n: (mass_kg + p.wheelset_mass_kg) * GRAVITY_M_PER_S2,
            unit,
            dof: o + 1,
        });
        self.n_dof += 2;
        self.length_m = self.length_m.max(offset_m);
    }

    fn push_coach(&mut self, p: &CoachParams, front_m: f64) {
        let unit = self.units.len();
        let o = self.n_dof;
        let (l1, l2) = (p.rear_bogie_distance_m, p.front_bogie_distance_m);
        let (ks, cs, kp, cp) = (
            p.secondary_stiffness_n_per_m,
            p.secondary_damping_n_s_per_m,
            p.primary_stiffness_n_per_m,
            p.primary_damping_n_s_per_m,
        );
        // Local DOFs: 0 y_c, 1 φ_c, 2 y_br, 3 φ_br, 4 y_bf, 5 φ_bf.
        // Secondary springs: rear joins (y_c − L1·φ_c) to y_br, front joins (y_c + L2·φ_c) to y_bf.
        let mut k = DMatrix::zeros(6, 6);
        let mut c = DMatrix::zeros(6, 6);
        let rear = [(0usize, 1.0), (1, -l1), (2, -1.0)];
        let front = [(0usize, 1.0), (1, l2), (4, -1.0)];
        for link in [rear, front] {
            for &(i, a) in &link {
                for &(j, b) in &link {
                    k[(i, j)] += ks * a * b;
                    c[(i, j)] += cs * a * b;
                }
            }
        }
        // Primary springs join the bogie point e (±Lb, and 0 for the centre axle of a three-axle
        // bogie) to wheelset DOF 6 + w; each wheelset touches the rail through the Hertzian
        // contact spring.
        let nd = BODY_DOFS + p.axle_count();
        let mut k = k.resize(nd, nd, 0.0);
        let mut c = c.resize(nd, nd, 0.0);
        let axles = p.axles(); // front axle first: front bogie (front … rear axle), rear bogie (…)
        let offsets = p.bogie_axle_offsets_m();
        let wheel_defs: Vec<(usize, usize, f64)> = [(4usize, 5usize), (2, 3)]
            .iter()
            .flat_map(|&(yb, pb)| offsets.iter().map(move |&e| (yb, pb, e)))
            .collect();
        debug_assert_eq!(wheel_defs.len(), axles.len());
        for (w, &(yb, pb, e)) in wheel_defs.iter().enumerate() {
            let link = [(yb, 1.0), (pb, e), (6 + w, -1.0)];
            for &(i, a) in &link {
                for &(j, b) in &link {
                    k[(i, j)] += kp * a * b;
                    c[(i, j)] += cp * a * b;
                }
            }
            k[(6 + w, 6 + w)] += p.contact_stiffness_n_per_m;
            self.wheels.push(Wheel {
                offset_m: front_m + axles[w].0,
                stiffness_n_per_m: p.contact_stiffness_n_per_m,
                damping_n_s_per_m: 0.0,
                static_load_n: axles[w].1,
                unit,
                dof: o + 6 + w,
            });
        }
        let mut mass = vec![
            p.carbody_mass_kg,
            p.carbody_pitch_inertia_kg_m2,
            p.bogie_mass_kg,
            p.bogie_pitch_inertia_kg_m2,
            p.bogie_mass_kg,
            p.bogie_pitch_inertia_kg_m2,
        ];
        mass.resize(nd, p.wheelset_mass_kg);
        self.units.push(Unit {
            dof_offset: o,
            mass,
            stiffness: k,
            damping: c,
            kind: UnitKind::Coach {
                rear_m: l1,
                front_m: l2,
            },
        });
        self.n_dof += nd;
    }

    /// The static weight of every body in the consist as a vehicle-DOF load vector (N, and
    /// N·m = 0 for pitch), for static solves from unstrained springs.
    #[must_use]
    pub fn body_weights(&self) -> DVector<f64> {
        let mut f = DVector::zeros(self.n_dof);
        for u in &self.units {
            match u.kind {
                UnitKind::Coach { .. } => {
                    // Bounce DOFs of carbody, bogies and wheelsets; pitch DOFs carry no weight.
                    let wheelsets = BODY_DOFS..u.mass.len();
                    for i in [0, 2, 4].into_iter().chain(wheelsets) {
                        f[u.dof_offset + i] = u.mass[i] * GRAVITY_M_PER_S2;
                    }
                }
                UnitKind::SprungMass => {
                    for (i, m) in u.mass.iter().enumerate() {
                        f[u.dof_offset + i] = m * GRAVITY_M_PER_S2;
                    }
                }
            }
        }
        f
    }
}
