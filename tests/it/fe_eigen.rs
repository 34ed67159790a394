//! The banded modal analysis (`spancheck::fe::eigen`, shift-invert Lanczos with a Sturm-count
//! check) against closed forms and against the dense solver it replaced.
//!
//! Sources and tolerances:
//! * Simply supported span, λ_n = ω_n² = (nπ/L)⁴·EI/m (Clough & Penzien, *Dynamics of
//!   Structures*, §18-2). Tolerance [`tolerance`]: the discretisation error of cubic Hermite
//!   elements with consistent mass, whose leading term (k·h)⁴/720 (k = nπ/L, or βL/L) this
//!   solver reproduces to three digits (5.85e-8 for the 19.4 m span at 0.5 m, observed; taken
//!   with a 20 % margin), plus the rounding floor of the assembled matrices, ε·(L/h)⁴/π⁴
//!   (rounding breaks each element's rigid-body null space by ~ε·EI/h³: about 1e-4 at 2,800
//!   elements on one span, where 3e-6 is observed and the result changes by that much when EI
//!   changes in its 5th digit), plus 1e-10.
//! * Equal continuous spans on rigid intermediate supports: the lowest mode is every span in
//!   its simply supported mode with alternating sign (zero moment over the supports), so
//!   f1 = f_ss; N spans have exactly N modes below the clamped–clamped frequency
//!   (λL = 4.730040745, root of cos λ·cosh λ = 1; Blevins, *Formulas for Natural Frequency and
//!   Mode Shape*, 1979, Table 8-1) and the next one is every span in its second simply
//!   supported mode in phase, 4·f_ss. Two equal spans: mode 2 is the clamped–pinned span
//!   (λL = 3.926602312, root of tan λ = tanh λ; Blevins Table 8-1).
//! * The dense Cholesky reduction and symmetric eigensolver the modal analysis used before
//!   (`spancheck::analytical::dense_eigen`, independent: dense storage, no shift, no Krylov
//!   space): eigenvalues to 1e-9 relative (the brief's figure; observed up to 8e-10 here, the
//!   dense reduction's own rounding: 2e-9 on the 64-element 31.9 m seed span), eigenvectors
//!   of distinct eigenvalues to 1e-9 in 1 − |φᵀ·M·φ_dense|.
//!
//! TEST GOAL: the lowest modes of any banded structure — one span, a span with its track on
//! approaches, continuous spans on rigid or elastic bearings, decoupled identical spans whose
//! eigenvalues are repeated — are found, none missed.

use std::time::Instant;

use spancheck::analytical::dense_eigen::dense_eigenpairs;
use spancheck::fe::band::SymBand;
use spancheck::fe::{beam, eigen, modes::bridge_modes, Structure};

use crate::common::{rel, seed_inventory};

const EI: f64 = 3.786e10; // seed Table 3, 19.4 m span (31.6 GPa × 1.198 m⁴)
const MU: f64 = 6498.0; // kg/m

/// ω² of the simply supported span, mode n.
fn lambda_ss(n: f64, l: f64) -> f64 {
    ((n * std::f64::consts::PI / l).powi(2)).powi(2) * EI / MU
}

/// Relative tolerance on λ of a mode of wavenumber parameter `beta_l` on a span `l` meshed at
/// `h` (see the header).
fn tolerance(beta_l: f64, l: f64, h: f64) -> f64 {
    1.2 * (beta_l * h / l).powi(4) / 720.0
        + f64::EPSILON * (l / h).powi(4) / std::f64::consts::PI.powi(4)
        + 1e-10
}

/// ω² for a frequency parameter λL.
fn lambda_of(beta_l: f64, l: f64) -> f64 {
    (beta_l / l).powi(4) * EI / MU
}

/// Continuous (or, with `connected = false`, decoupled) spans of the given lengths at element
/// length about `h`: `w = 0` at every support, or an elastic bearing of stiffness `bearing`
/// (N/m) there. Returns (K, M).
fn spans(lengths: &[f64], h: f64, connected: bool, bearing: Option<f64>) -> (SymBand, SymBand) {
    let mut dofs: Vec<[Option<usize>; 2]> = Vec::new();
    let mut supports = Vec::new();
    let mut elements = Vec::new(); // (node a, node b, length)
    let mut next = 0;
    let mut node = |support: bool, dofs: &mut Vec<[Option<usize>; 2]>| {
        let w = (!support || bearing.is_some()).then(|| {
            next += 1;
            next - 1
        });
        next += 1;
        dofs.push([w, Some(next - 1)]);
        if support {
            supports.push(dofs.len() - 1);
        }
        dofs.len() - 1
    };
    let mut last = None;
    for &l in lengths {
        let ne = (l / h).round() as usize;
        let mut prev = match last {
            Some(p) if connected => p,
            _ => node(true, &mut dofs),
        };
        for i in 1..=ne {
            let here = node(i == ne, &mut dofs);
            elements.push((prev, here, l / ne as f64));
            prev = here;
        }
        last = Some(prev);
    }
    let n = next;
    let (mut k, mut m) = (SymBand::zeros(n, 3), SymBand::zeros(n, 3));
    for &(a, b, le) in &elements {
        let d = [dofs[a][0], dofs[a][1], dofs[b][0], dofs[b][1]];
        k.add_element(&d, &beam::stiffness(EI, le));
        m.add_element(&d, &beam::consistent(MU, le));
    }
    if let Some(kb) = bearing {
        for &i in &supports {
            let w = dofs[i][0].expect("an elastic bearing keeps w");
            k.add(w, w, kb);
        }
    }
    (k, m)
}

/// Compares the lowest `count` pairs with the dense solver: eigenvalues to 1e-9, vectors of
/// distinct eigenvalues to 1e-9.
fn against_dense(what: &str, k: &SymBand, m: &SymBand, count: usize) {
    let e = eigen::lowest(k, m, count).unwrap();
    let (values, vectors) = dense_eigenpairs(&k.to_dense(), &m.to_dense()).unwrap();
    let md = m.to_dense();
    for i in 0..count {
        assert!(
            rel(e.values[i], values[i]) < 1e-9,
            "{what}: λ{} = {} vs dense {}",
            i + 1,
            e.values[i],
            values[i]
        );
        let distinct = (i == 0 || rel(values[i], values[i - 1]) > 1e-6)
            && rel(values[i + 1], values[i]) > 1e-6;
        if distinct {
            let c: f64 = (0..k.n())
                .map(|r| {
                    e.vectors[i][r] * (0..k.n()).map(|s| md[r][s] * vectors[i][s]).sum::<f64>()
                })
                .sum();
            assert!(1.0 - c.abs() < 1e-9, "{what}: mode {} overlap {c}", i + 1);
        }
    }
    // Near the unit roundoff for the lowest pairs, larger for the higher ones (whose
    // residual the criterion bounds relative to θ₁).
    assert!(e.info.max_backward_error < 1e-9, "{what}: {:?}", e.info);
    assert_eq!(e.info.below_shift, count, "{what}: {:?}", e.info);
}

#[test]
fn matches_the_dense_solver_on_small_structures() {
    let (k, m) = spans(&[19.4], 0.5, true, None);
    against_dense("19.4 m span", &k, &m, 8);
    let (k, m) = spans(&[12.0, 15.0, 12.0], 0.5, true, Some(5e8));
    against_dense("3 spans on elastic bearings", &k, &m, 10);
    let (k, m) = spans(&[10.0, 10.0, 10.0, 10.0], 1.0, true, None);
    against_dense("4 equal continuous spans", &k, &m, 9);
    // The coupled rail–deck structure (two beams on a viscoelastic foundation, half-bandwidth
    // 7): the modes of the structure the time loop integrates.
    let inv = seed_inventory();
    let mut b = inv.bridge("IR-19.4").unwrap().clone();
    b.element_length_m = 1.0;
    let s = Structure::with_track(&b, inv.track("R2").unwrap(), 8.0).unwrap();
    against_dense("19.4 m span with R2 track", &s.stiffness, &s.mass, 8);
}

#[test]
fn simply_supported_span_matches_the_closed_form() {
    for (l, h) in [(19.4, 0.5), (31.9, 0.25), (300.0, 0.5)] {
        let (k, m) = spans(&[l], h, true, None);
        let e = eigen::lowest(&k, &m, 3).unwrap();
        for j in 0..3 {
            let n = j as f64 + 1.0;
            let exact = lambda_ss(n, l);
            let tol = tolerance(n * std::f64::consts::PI, l, h);
            assert!(
                rel(e.values[j], exact) < tol,
                "L = {l}: λ{} = {} vs {exact} (tolerance {tol:.1e})",
                j + 1,
                e.values[j]
            );
        }
    }
}

/// The 1,400 m beam of the brief at 0.5 m elements (5,598 DOFs), through `bridge_modes`.
/// Measured on this machine (`--profile iter`): 25–35 ms; the dense solver needed two
/// 5,598² matrices (0.5 GB) and an O(n³) eigensolve.
#[test]
fn a_1400_m_beam_at_half_metre_elements_takes_milliseconds() {
    let mut b = seed_inventory().bridge("IR-19.4").unwrap().clone();
    let (l, h) = (1400.0, 0.5);
    b.span_m = l;
    b.element_length_m = h;
    let t = Instant::now();
    let m = bridge_modes(&b, 3).unwrap();
    eprintln!("1,400 m beam, 3 modes: {:?}", t.elapsed());
    let ei = b.flexural_rigidity_n_m2();
    for (j, f) in m.frequencies_hz.iter().enumerate() {
        let n = (j + 1) as f64;
        let exact =
            n * n * std::f64::consts::PI / (2.0 * l * l) * (ei / b.mass_per_length_kg_per_m).sqrt();
        // f ∝ √λ: half the relative tolerance of λ.
        let tol = 0.5 * tolerance(n * std::f64::consts::PI, l, h);
        assert!(rel(*f, exact) < tol, "f{} = {f} vs {exact}", j + 1);
    }
}

#[test]
fn continuous_spans_follow_the_band_structure() {
    let (l, h) = (25.0, 0.5);
    let pi = std::f64::consts::PI;
    let (k, m) = spans(&[l, l], h, true, None);
    let e = eigen::lowest(&k, &m, 2).unwrap();
    let cp = 3.926_602_312;
    assert!(
        rel(e.values[0], lambda_ss(1.0, l)) < tolerance(pi, l, h),
        "{:?}",
        e.values
    );
    assert!(
        rel(e.values[1], lambda_of(cp, l)) < tolerance(cp, l, h),
        "{:?}",
        e.values
    );

    // The 28-span viaduct of a later issue (700 m, 2,800 elements).
    let (k, m) = spans(&[l; 28], h, true, None);
    let e = eigen::lowest(&k, &m, 30).unwrap();
    assert!(
        rel(e.values[0], lambda_ss(1.0, l)) < tolerance(pi, l, h),
        "{:?}",
        e.values
    );
    let cc = lambda_of(4.730_040_745, l);
    assert!(e.values[27] < cc && e.values[28] > cc, "{:?}", e.values);
    let second = lambda_ss(2.0, l);
    assert!(
        rel(e.values[28], second) < tolerance(2.0 * pi, l, h),
        "{:?}",
        e.values
    );
}

/// Two identical spans that share no element: every eigenvalue is double. In exact arithmetic
/// a single Krylov space holds one vector of each eigenspace (rounding usually seeds the
/// other, as here); the Sturm count confirms both copies of λ1 and λ2 below the shift. (The
/// unit test `repeated_eigenvalue_is_found_with_its_multiplicity` in `src/fe/eigen.rs` has a
/// triple eigenvalue that rounding cannot seed, which only the deflated passes find.)
#[test]
fn repeated_eigenvalues_of_identical_decoupled_spans_are_all_found() {
    let (l, h) = (19.4, 0.5);
    let (k, m) = spans(&[l, l], h, false, None);
    let e = eigen::lowest(&k, &m, 4).unwrap();
    for (got, n) in e.values.iter().zip([1.0, 1.0, 2.0, 2.0]) {
        let tol = tolerance(n * std::f64::consts::PI, l, h);
        assert!(rel(*got, lambda_ss(n, l)) < tol, "{:?}", e.values);
    }
    assert_eq!(e.info.below_shift, 4, "{:?}", e.info);
}
