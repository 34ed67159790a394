//! Finite-element models of the bridge and of the track over it.
//!
//! * [`beam`]: the Hermite Euler–Bernoulli element.
//! * [`band`]: symmetric banded storage, LDLᵀ and inertia.
//! * [`eigen`]: the lowest eigenpairs of banded `K·φ = λ·M·φ` (shift-invert Lanczos with a
//!   Sturm-count check), for any structure.
//! * [`BeamMesh`]: nodes and degree-of-freedom numbers of one beam.
//! * [`Structure`]: the assembled deck (and, with a track class, the rail beam over approach –
//!   span – approach on its viscoelastic foundation), with M, C and K banded.
//! * [`modes`]: natural frequencies and mode shapes of the bare span.

pub mod band;
pub mod beam;
pub mod eigen;
pub mod modes;

use serde::Serialize;

use self::band::SymBand;
use crate::error::{Error, Result};
use crate::model::{Bridge, TrackClass};

/// Nodes of one beam and the global numbers of their `[w, θ]` degrees of freedom
/// (`None` where a support removes it).
#[derive(Debug, Clone, PartialEq)]
pub struct BeamMesh {
    /// Node coordinates along the track, m, strictly increasing.
    pub x_m: Vec<f64>,
    /// Global DOF numbers `[w, θ]` of each node.
    pub dofs: Vec<[Option<usize>; 2]>,
}

impl BeamMesh {
    /// Number of elements.
    #[must_use]
    pub fn n_elements(&self) -> usize {
        self.x_m.len() - 1
    }

    /// Global DOFs `[w₁, θ₁, w₂, θ₂]` of element `e`.
    #[must_use]
    pub fn element_dofs(&self, e: usize) -> [Option<usize>; 4] {
        let (a, b) = (self.dofs[e], self.dofs[e + 1]);
        [a[0], a[1], b[0], b[1]]
    }

    /// Length of element `e`, m.
    #[must_use]
    pub fn element_length(&self, e: usize) -> f64 {
        self.x_m[e + 1] - self.x_m[e]
    }

    /// First and last node coordinate, m.
    #[must_use]
    pub fn extent(&self) -> (f64, f64) {
        (self.x_m[0], self.x_m[self.x_m.len() - 1])
    }

    /// The element containing `x` and the local coordinate `ξ ∈ [0, 1]`, or `None` outside
    /// the beam.
    #[must_use]
    #[inline]
    pub fn locate(&self, x: f64) -> Option<(usize, f64)> {
        // Bisection for the element (partition_point: the first node with x_m > x; the
        // element starts one before it), then the walk of `locate_near` has nothing to do.
        let mut e = self.x_m.partition_point(|&xn| xn <= x).saturating_sub(1);
        self.locate_near(x, &mut e)
    }

    /// [`BeamMesh::locate`] for a point that moves a little between calls: the search walks
    /// from the element `hint` (any index; on return the element found, left unchanged
    /// outside the beam), a step or none for a wheel that advances less than an element per
    /// time step, where the bisection of `locate` takes about log₂(elements) dependent loads.
    /// The same element and `ξ` as `locate`, bit for bit.
    #[must_use]
    #[inline(always)]
    pub fn locate_near(&self, x: f64, hint: &mut usize) -> Option<(usize, f64)> {
        let (x0, x1) = self.extent();
        if !(x >= x0 && x <= x1) {
            return None;
        }
        let last = self.n_elements() - 1;
        let mut e = (*hint).min(last);
        // The last element whose start node is at or before x (the element of `locate`).
        while e < last && self.x_m[e + 1] <= x {
            e += 1;
        }
        while e > 0 && self.x_m[e] > x {
            e -= 1;
        }
        *hint = e;
        let xi = (x - self.x_m[e]) / self.element_length(e);
        Some((e, xi.clamp(0.0, 1.0)))
    }

    /// Element values of a global vector (constrained DOFs read as zero).
    #[must_use]
    pub fn gather(&self, e: usize, u: &[f64]) -> [f64; 4] {
        self.element_dofs(e).map(|d| d.map_or(0.0, |i| u[i]))
    }

    /// Interpolated field value of global vector `u` at `x` (zero outside the beam).
    #[must_use]
    pub fn value_at(&self, x: f64, u: &[f64]) -> f64 {
        match self.locate(x) {
            Some((e, xi)) => beam::Shape::at(xi, self.element_length(e)).value(&self.gather(e, u)),
            None => 0.0,
        }
    }
}

/// Uniform node coordinates from `x0` to `x1` with element length as close to `target` as
/// an integer count allows (at least `min_elements`).
#[must_use]
pub fn uniform_nodes(x0: f64, x1: f64, target: f64, min_elements: usize) -> Vec<f64> {
    let len = x1 - x0;
    let n = element_count(len, target, min_elements);
    (0..=n)
        .map(|i| {
            if i == n {
                x1
            } else {
                x0 + len * i as f64 / n as f64
            }
        })
        .collect()
}

/// Number of elements [`uniform_nodes`] puts on a length `len` for target element length
/// `target` (at least `min_elements`, at least 1).
#[must_use]
pub fn element_count(len: f64, target: f64, min_elements: usize) -> usize {
    ((len / target).round() as usize).max(min_elements).max(1)
}

/// Number of nodes of the beam the axles run on, as [`Structure`] builds it: the deck alone,
/// or (`with_track`) the rail over approach – span – approach of `approach_m` each. Lets a
/// resource estimate size a structure without building it.
#[must_use]
pub fn running_nodes(bridge: &Bridge, with_track: bool, approach_m: f64) -> usize {
    let h = bridge.element_length_m;
    let deck = element_count(bridge.span_m, h, 2) + 1;
    if with_track {
        // The lengths as `build` computes them (the right approach's in floating point).
        let l = bridge.span_m;
        deck + element_count(0.0 - (-approach_m), h, 1) + element_count((l + approach_m) - l, h, 1)
    } else {
        deck
    }
}

/// Rayleigh damping coefficients `C = α·M + β·K` (seed Eq. 8–9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rayleigh {
    /// Mass-proportional coefficient α, 1/s.
    pub alpha_per_s: f64,
    /// Stiffness-proportional coefficient β, s.
    pub beta_s: f64,
}

impl Rayleigh {
    /// Coefficients giving damping ratio `zeta` at circular frequencies `w1` and `w2`
    /// (seed Eq. 9: α = 2ζω₁ω₂/(ω₁+ω₂), β = 2ζ/(ω₁+ω₂)).
    #[must_use]
    pub fn fit(zeta: f64, w1: f64, w2: f64) -> Self {
        Self {
            alpha_per_s: 2.0 * zeta * w1 * w2 / (w1 + w2),
            beta_s: 2.0 * zeta / (w1 + w2),
        }
    }

    /// Damping ratio this Rayleigh pair gives at circular frequency `w`.
    #[must_use]
    pub fn ratio_at(&self, w: f64) -> f64 {
        0.5 * (self.alpha_per_s / w + self.beta_s * w)
    }
}

/// The assembled structure: deck beam, optional rail beam, banded M, C, K.
#[derive(Debug, Clone)]
pub struct Structure {
    /// Number of free degrees of freedom.
    pub n_dof: usize,
    /// Mass matrix, kg (and kg·m for rotations).
    pub mass: SymBand,
    /// Damping matrix.
    pub damping: SymBand,
    /// Stiffness matrix.
    pub stiffness: SymBand,
    /// The bridge deck, simply supported at `x = 0` and `x = span_m`.
    pub deck: BeamMesh,
    /// The rail beam over approach – span – approach, if a track is modelled.
    pub rail: Option<BeamMesh>,
    /// Span, m.
    pub span_m: f64,
    /// Rayleigh damping of the deck (fitted to the bare span's modes 1 and 2).
    pub rayleigh: Rayleigh,
    /// First natural frequency of the bare span, Hz.
    pub f1_hz: f64,
}

impl Structure {
    /// The beam the axles run on: the rail if modelled, else the deck.
    #[must_use]
    pub fn running_beam(&self) -> &BeamMesh {
        self.rail.as_ref().unwrap_or(&self.deck)
    }

    /// Builds the bare simply supported span (`track = "none"`).
    ///
    /// # Errors
    /// If the modal analysis needed for Rayleigh damping fails.
    pub fn bridge_only(bridge: &Bridge) -> Result<Self> {
        Self::build(bridge, None, 0.0)
    }

    /// Builds deck plus rail on its foundation; the rail extends `approach_m` beyond each
    /// bearing, where its foundation rests on rigid ground; on the span the foundation ties it
    /// to the deck. The far rail ends are pinned (w = 0) and the outer
    /// [`TRANSITION_LENGTH_M`] of each approach stiffen towards them (see
    /// [`transition_factor`]), so that an axle coming from rigid ground is let down onto the
    /// elastic track gradually instead of meeting a hard point.
    ///
    /// # Errors
    /// If the modal analysis needed for Rayleigh damping fails.
    pub fn with_track(bridge: &Bridge, track: &TrackClass, approach_m: f64) -> Result<Self> {
        Self::build(bridge, Some(track), approach_m)
    }

    fn build(bridge: &Bridge, track: Option<&TrackClass>, approach_m: f64) -> Result<Self> {
        let l = bridge.span_m;
        let h = bridge.element_length_m;
        let deck_x = uniform_nodes(0.0, l, h, 2);
        // Station list: (x, has rail, deck node index).
        let mut stations: Vec<(f64, bool, Option<usize>)> = Vec::new();
        if track.is_some() {
            let left = uniform_nodes(-approach_m, 0.0, h, 1);
            let right = uniform_nodes(l, l + approach_m, h, 1);
            stations.extend(left[..left.len() - 1].iter().map(|&x| (x, true, None)));
            stations.extend(deck_x.iter().enumerate().map(|(i, &x)| (x, true, Some(i))));
            stations.extend(right[1..].iter().map(|&x| (x, true, None)));
        } else {
            stations.extend(deck_x.iter().enumerate().map(|(i, &x)| (x, false, Some(i))));
        }
        let n_st = stations.len();
        let mut next = 0usize;
        let mut take = |free: bool| {
            if free {
                next += 1;
                Some(next - 1)
            } else {
                None
            }
        };
        let mut rail_dofs = Vec::new();
        let mut deck_dofs = vec![[None, None]; deck_x.len()];
        for (s, &(_, has_rail, deck)) in stations.iter().enumerate() {
            if has_rail {
                let pinned = s == 0 || s == n_st - 1;
                rail_dofs.push([take(!pinned), take(true)]);
            }
            if let Some(i) = deck {
                let support = i == 0 || i == deck_x.len() - 1;
                deck_dofs[i] = [take(!support), take(true)];
            }
        }
        let n = next;
        let deck = BeamMesh {
            x_m: deck_x,
            dofs: deck_dofs,
        };
        let rail = track.map(|_| BeamMesh {
            x_m: stations.iter().map(|s| s.0).collect(),
            dofs: rail_dofs,
        });

        // Half-bandwidth: the largest DOF distance inside any element or rail–deck pair.
        let mut bw = 0usize;
        let mut widen = |d: &[Option<usize>]| {
            let v: Vec<usize> = d.iter().flatten().copied().collect();
            if let (Some(lo), Some(hi)) = (v.iter().min(), v.iter().max()) {
                bw = bw.max(hi - lo);
            }
        };
        for e in 0..deck.n_elements() {
            widen(&deck.element_dofs(e));
        }
        if let Some(r) = &rail {
            for e in 0..r.n_elements() {
                widen(&r.element_dofs(e));
            }
            let offset = rail_offset(r);
            for e in 0..deck.n_elements() {
                let mut d = deck.element_dofs(e).to_vec();
                d.extend(r.element_dofs(e + offset));
                widen(&d);
            }
        }

        // Bare-span modes fix the Rayleigh coefficients: modes 1 and 2 (seed Eq. 9), or f1
        // and the deck filter's cut-off (the EN 1991-2 damping, `DampingFit::F1AndCutoff`;
        // only then a third mode, which would otherwise change the Lanczos subspace and with
        // it the last bits of f1 and f2).
        let two_pi = 2.0 * std::f64::consts::PI;
        let (bare, f_second) = match bridge.damping_fit {
            crate::model::DampingFit::Modes12 => {
                let bare = modes::bridge_modes(bridge, 2)?;
                let f2 = bare.frequencies_hz[1];
                (bare, f2)
            }
            crate::model::DampingFit::F1AndCutoff => {
                let bare = modes::bridge_modes(bridge, 3)?;
                let f = &bare.frequencies_hz;
                let cut = crate::signal::deck::cutoff_hz(f[0], Some(f[2]))?;
                (bare, cut)
            }
        };
        let w1 = two_pi * bare.frequencies_hz[0];
        let w2 = two_pi * f_second;
        let rayleigh = Rayleigh::fit(bridge.damping_ratio, w1, w2);

        let mut mass = SymBand::zeros(n, bw);
        let mut stiffness = SymBand::zeros(n, bw);
        let mut damping = SymBand::zeros(n, bw);
        let ei = bridge.flexural_rigidity_n_m2();
        let mu = bridge.mass_per_length_kg_per_m;
        for e in 0..deck.n_elements() {
            let le = deck.element_length(e);
            let d = deck.element_dofs(e);
            let ke = beam::stiffness(ei, le);
            let me = beam::consistent(mu, le);
            stiffness.add_element(&d, &ke);
            mass.add_element(&d, &me);
            let ce = combine(rayleigh.alpha_per_s, &me, rayleigh.beta_s, &ke);
            damping.add_element(&d, &ce);
        }
        if let (Some(r), Some(t)) = (&rail, track) {
            let (kf, cf) = t.beam_foundation();
            let ei_r = t.beam_flexural_rigidity_n_m2();
            let mu_r = t.beam_mass_per_length_kg_per_m();
            let offset = rail_offset(r);
            for e in 0..r.n_elements() {
                let le = r.element_length(e);
                let d = r.element_dofs(e);
                stiffness.add_element(&d, &beam::stiffness(ei_r, le));
                mass.add_element(&d, &beam::consistent(mu_r, le));
                let xm = 0.5 * (r.x_m[e] + r.x_m[e + 1]);
                let (xa, xb) = r.extent();
                let tf = transition_factor((xm - xa).min(xb - xm));
                let kfe = beam::consistent(kf * tf, le);
                let cfe = beam::consistent(cf * tf.sqrt(), le);
                let on_span = e >= offset && e < offset + deck.n_elements();
                if on_span {
                    // Foundation between rail (r) and deck (d): energy ½∫k(w_r − w_d)².
                    let dd = deck.element_dofs(e - offset);
                    let pair = [d[0], d[1], d[2], d[3], dd[0], dd[1], dd[2], dd[3]];
                    stiffness.add_element(&pair, &coupling(&kfe));
                    damping.add_element(&pair, &coupling(&cfe));
                } else {
                    stiffness.add_element(&d, &kfe);
                    damping.add_element(&d, &cfe);
                }
            }
        }
        Ok(Self {
            n_dof: n,
            mass,
            damping,
            stiffness,
            deck,
            rail,
            span_m: l,
            rayleigh,
            f1_hz: bare.frequencies_hz[0],
        })
    }

    /// Midspan deck displacement of a global vector, m (positive downward).
    #[must_use]
    pub fn deck_midspan(&self, u: &[f64]) -> f64 {
        self.deck.value_at(0.5 * self.span_m, u)
    }
}

/// Length over which each far end of the modelled approach stiffens towards rigid ground, m.
pub const TRANSITION_LENGTH_M: f64 = 10.0;

/// Foundation stiffness multiplier at distance `d` (m) from a far rail end: rises smoothly
/// (quadratically) from 1 at [`TRANSITION_LENGTH_M`] to 100 at the end, where the rail is
/// pinned. The static deflection under an axle (∝ k^(−3/4)) then falls from its open-track
/// value to 3 % of it over 10 m, so a wheel coming off rigid ground descends onto the elastic
/// track over ~10 m, not over the ~1/β ≈ 0.6 m of a bare pinned end (which, measured, drives
/// wheel–rail force swings of ±60 kN at 100 m/s on the seed track). Damping scales with the
/// square root (constant damping ratio of the foundation).
#[must_use]
pub fn transition_factor(d: f64) -> f64 {
    if d >= TRANSITION_LENGTH_M {
        1.0
    } else {
        let s = 1.0 - d.max(0.0) / TRANSITION_LENGTH_M;
        1.0 + 99.0 * s * s
    }
}

/// Index of the rail element that starts at the left bearing.
fn rail_offset(rail: &BeamMesh) -> usize {
    rail.x_m
        .iter()
        .position(|&x| x == 0.0)
        .expect("rail mesh contains the bearing x = 0")
}

fn combine(a: f64, m: &[[f64; 4]; 4], b: f64, k: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = a * m[i][j] + b * k[i][j];
        }
    }
    c
}

/// `[[F, −F], [−F, F]]` for a foundation element matrix `F` joining two beams.
fn coupling(f: &[[f64; 4]; 4]) -> [[f64; 8]; 8] {
    let mut c = [[0.0; 8]; 8];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = f[i][j];
            c[i + 4][j + 4] = f[i][j];
            c[i][j + 4] = -f[i][j];
            c[i + 4][j] = -f[i][j];
        }
    }
    c
}

/// Converts a factorisation failure into the library error.
pub(crate) fn factor_error(what: &'static str) -> impl Fn(band::BandError) -> Error {
    move |source| Error::Factorisation { what, source }
}

#[cfg(test)]
mod tests {
    use super::BeamMesh;

    /// `locate_near` (and `locate`, which starts it from a bisection) finds the element and ξ
    /// of the bisection, bit for bit, from any hint: a mesh
    /// with unequal elements (an approach, a span of another length, an approach), points
    /// on nodes, between them, at both ends and outside, walked forward in small steps (as a
    /// wheel moves) and visited in a scrambled order (hints far off).
    #[test]
    fn locate_near_finds_what_locate_finds() {
        let mut x_m: Vec<f64> = (0..=60).map(|i| -30.0 + 0.5 * f64::from(i)).collect();
        x_m.extend((1..=51).map(|i| 25.28 * f64::from(i) / 51.0));
        x_m.extend((1..=60).map(|i| 25.28 + 0.5 * f64::from(i)));
        let mesh = BeamMesh {
            dofs: vec![[None, None]; x_m.len()],
            x_m,
        };
        let (x0, x1) = mesh.extent();
        let mut points: Vec<f64> = mesh.x_m.clone();
        points.extend((0..2000).map(|i| x0 - 1.0 + f64::from(i) * 0.043));
        points.extend([x0, x1, x0 - 1e-12, x1 + 1e-12, f64::NAN]);
        // The bisection written out on its own (what `locate` computed before it shared
        // `locate_near`'s tail).
        let bisection = |x: f64| {
            if !(x >= x0 && x <= x1) {
                return None;
            }
            let p = mesh.x_m.partition_point(|&xn| xn <= x);
            let e = p.saturating_sub(1).min(mesh.n_elements() - 1);
            let xi = (x - mesh.x_m[e]) / mesh.element_length(e);
            Some((e, xi.clamp(0.0, 1.0)))
        };
        let mut walked = 0;
        for &x in &points {
            assert_eq!(mesh.locate(x), bisection(x), "locate, x = {x}");
            assert_eq!(
                mesh.locate_near(x, &mut walked),
                bisection(x),
                "walked, x = {x}"
            );
        }
        for (k, &x) in points.iter().enumerate() {
            let mut hint = (k * 7919) % (mesh.n_elements() + 5);
            let got = mesh.locate_near(x, &mut hint);
            assert_eq!(got, bisection(x), "scrambled, x = {x}");
            if let Some((e, _)) = got {
                assert_eq!(hint, e);
            }
        }
    }
}
