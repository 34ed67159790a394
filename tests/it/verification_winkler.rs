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
//! The core rows (contact force, w(0) at both meshes, the worst shape point at 0.5 m) are the
//! catalogue case `WINKLER` of `spancheck::verification` (`spancheck selftest`).
//!
//! Mesh: measured at the production 0.5 m elements (βh = 0.78; cubic Hermite elements are
//! not exact on a foundation, their error is O((βh)⁴)) and at 0.125 m (βh = 0.19). The error
//! at each mesh is printed; both are asserted at 1 %.

use spancheck::fe::beam::Shape;
use spancheck::fe::Structure;
use spancheck::verification::{winkler_static, WinklerStatic};

use crate::common::{assert_case, seed_inventory};

fn solve(h: f64) -> WinklerStatic {
    let inv = seed_inventory();
    winkler_static(inv.bridge("IR-25.28").unwrap(), inv.track("R2").unwrap(), h).unwrap()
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

/// Goals 1 and 2 beyond the catalogue rows: the direct static solve, the shape at every
/// point at both meshes, and a deck that does not feel the load.
fn check(h: f64) -> (f64, f64) {
    let w = solve(h);
    let p = w.state.contact_force_n[0];
    let w0 = w.winkler_deflection_m(0.0);
    let beta = w.winkler.characteristic_wavenumber_per_m();
    assert!((w0 - p * beta / (2.0 * w.winkler.foundation_modulus_n_per_m2)).abs() < 1e-15);
    let fe0 = w.rail_deflection_m(0.0);
    let err0 = (fe0 - w0).abs() / w0;
    assert!(err0 < 1e-2, "h = {h} m: {fe0:.6e} m vs Pβ/2k = {w0:.6e} m");
    // The direct static solve is the same linear problem.
    let u = direct_static(&w.structure, p, w.load_x_m);
    let d0 = w.structure.rail.as_ref().unwrap().value_at(w.load_x_m, &u);
    assert!(
        (d0 - fe0).abs() < 1e-9 * w0,
        "direct {d0} vs static_state {fe0}"
    );
    let mut worst = 0.0_f64;
    for dx in [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0] {
        for x in [-dx, dx] {
            let (fe, an) = (w.rail_deflection_m(x), w.winkler_deflection_m(x));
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
    assert!(w.structure.deck_midspan(&w.state.structure_u).abs() < 1e-12 * w0);
    (err0, worst)
}

/// The catalogue case `WINKLER`, then the fuller checks at both meshes.
#[test]
fn rail_deflection_under_wheel_is_p_beta_over_2k() {
    assert_case("WINKLER");
    for h in [0.5, 0.125] {
        let (e0, shape) = check(h);
        eprintln!("Winkler h = {h} m: w(0) error {e0:.2e}, shape error {shape:.2e} of w0");
    }
}
