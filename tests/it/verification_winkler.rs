//! Static wheel load on the rail over the approach: the FE rail on its foundation vs the
//! infinite beam on a Winkler foundation (issue 3).
//!
//! Source: Hetényi, *Beams on Elastic Foundation*, 1946, §2: w(x) = (Pβ/2k)·e^{−β|x|}
//! (cos β|x| + sin β|x|), β = (k/4EI)^{1/4} (`spancheck::analytical::WinklerBeam`, checked in
//! `analytical/winkler_infinite_beam.rs`).
//!
//! Setup: the seed inventory's 25.28 m span with track R2 (both rails: EI = 2·210e9·3.217e-5
//! N·m², k = 2·94e6/0.6 N/m², so β = 1.55 1/m, 1/β = 0.64 m) and a 60 m approach on each side.
//! The load stands at x = −30 m: 20 m (31/β) from the stiffening transition zone that ends
//! 10 m before the pinned far end, and 30 m from the bearing, so the modelled rail is an
//! infinite beam there to e^{−31} ≈ 3e-14.
//!
//! TEST GOAL 1: a single sprung mass standing on the rail (`CoupledSystem::static_state`,
//! massless contact) presses with its weight and deflects the rail under it by Pβ/(2k)
//! within **1 %** (issue tolerance), and a direct static solve K·u = f with the consistent
//! point load gives the same deflection.
//! TEST GOAL 2: the deflected shape at 0.25 … 4 m either side matches the Winkler solution
//! within 1 % of w(0) (the shape crosses zero at βx = 3π/4 ≈ 1.5 m, so a pointwise relative
//! tolerance is meaningless there).
//!
//! Mesh: measured at the production 0.5 m elements (βh = 0.78; cubic Hermite elements are
//! not exact on a foundation, their error is O((βh)⁴)) and at 0.125 m (βh = 0.19). The error
//! at each mesh is printed; both are asserted at 1 %.

use spancheck::analytical::WinklerBeam;
use spancheck::fe::beam::Shape;
use spancheck::fe::Structure;
use spancheck::model::GRAVITY_M_PER_S2;
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::vehicle::Consist;

use crate::common::seed_inventory;

const X_LOAD: f64 = -30.0;
const APPROACH: f64 = 60.0;

fn structure(h: f64) -> (Structure, WinklerBeam) {
    let inv = seed_inventory();
    let mut b = inv.bridge("IR-25.28").unwrap().clone();
    b.element_length_m = h;
    let t = inv.track("R2").unwrap();
    let s = Structure::with_track(&b, t, APPROACH).unwrap();
    let (k, _) = t.beam_foundation();
    let w = WinklerBeam::new(t.beam_flexural_rigidity_n_m2(), k).unwrap();
    (s, w)
}

/// Rail deflection from a direct static solve of a point load `p` at `x`.
fn direct_static(s: &Structure, p: f64, x: f64) -> Vec<f64> {
    let rail = s.rail.as_ref().unwrap();
    let (e, xi) = rail.locate(x).unwrap();
    let sh = Shape::at(xi, rail.element_length(e));
    let mut f = vec![0.0; s.n_dof];
    for (j, d) in rail.element_dofs(e).iter().enumerate() {
        if let Some(i) = d {
            f[*i] += p * sh.n[j];
        }
    }
    s.stiffness.factor().unwrap().solve_in_place(&mut f);
    f
}

fn check(h: f64) -> (f64, f64) {
    let (s, wb) = structure(h);
    let rail = s.rail.as_ref().unwrap();
    // Sprung mass of 10 t on a 1e6 N/m spring (massless contact).
    let m = 10_000.0;
    let mut consist = Consist::empty();
    consist.push_sprung_mass(0.0, m, 1e6, 0.0);
    let st = CoupledSystem::static_state(&s, &consist, X_LOAD).unwrap();
    let p = st.contact_force_n[0];
    assert!(
        (p - m * GRAVITY_M_PER_S2).abs() < 1e-9 * p,
        "contact force {p} vs weight {}",
        m * GRAVITY_M_PER_S2
    );
    let w0 = wb.deflection_m(p, 0.0);
    let beta = wb.characteristic_wavenumber_per_m();
    assert!((w0 - p * beta / (2.0 * wb.foundation_modulus_n_per_m2)).abs() < 1e-15);
    let fe0 = rail.value_at(X_LOAD, &st.structure_u);
    let err0 = (fe0 - w0).abs() / w0;
    assert!(
        err0 < 1e-2,
        "h = {h} m: rail deflection under the load {fe0:.6e} m vs Pβ/2k = {w0:.6e} m ({:.3} %)",
        err0 * 100.0
    );
    // The direct static solve is the same linear problem.
    let u = direct_static(&s, p, X_LOAD);
    let d0 = rail.value_at(X_LOAD, &u);
    assert!(
        (d0 - fe0).abs() < 1e-9 * w0,
        "direct {d0} vs static_state {fe0}"
    );
    // Shape either side.
    let mut worst = 0.0_f64;
    for dx in [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0] {
        for sgn in [-1.0, 1.0] {
            let x = sgn * dx;
            let fe = rail.value_at(X_LOAD + x, &st.structure_u);
            let an = wb.deflection_m(p, x);
            let e = (fe - an).abs() / w0;
            worst = worst.max(e);
            assert!(
                e < 1e-2,
                "h = {h} m, x = {x} m from the load: FE {fe:.4e} vs Winkler {an:.4e} ({:.3} % of w0)",
                e * 100.0
            );
        }
    }
    // The deck does not feel a load 30 m away (47/β).
    assert!(s.deck_midspan(&st.structure_u).abs() < 1e-12 * w0);
    (err0, worst)
}

#[test]
fn rail_deflection_under_wheel_is_p_beta_over_2k() {
    for h in [0.5, 0.125] {
        let (e0, shape) = check(h);
        eprintln!("Winkler h = {h} m: w(0) error {e0:.2e}, shape error {shape:.2e} of w0");
    }
}
