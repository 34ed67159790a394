//! Small numerical utilities shared by the production path and the reference solutions.

/// Golden-section search for a maximum of `f` on `[a, b]`, narrowed to an interval of width
/// `tol` (same unit as `a`, `b`). Returns the best of the final bracket's four points as
/// `(x, f(x))`. Assumes `f` is unimodal on `[a, b]`; callers bracket the maximum first.
pub fn golden_max(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a) > tol {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let (fa, fb) = (f(a), f(b));
    [(a, fa), (c, fc), (d, fd), (b, fb)]
        .into_iter()
        .fold(
            (a, f64::NEG_INFINITY),
            |acc, p| if p.1 > acc.1 { p } else { acc },
        )
}

/// Whether this CPU runs the AVX2 + FMA copies of the time loops
/// (`CoupledSystem::run_avx2`, `moving_force::run_fma`): both features, checked at run time.
#[cfg(target_arch = "x86_64")]
#[must_use]
pub fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_the_vertex_of_a_parabola() {
        let (x, v) = super::golden_max(&|x: f64| 3.0 - (x - 0.3).powi(2), -2.0, 5.0, 1e-10);
        // Near a smooth maximum f changes by (δx)², so x is only resolvable to ~√ε ≈ 1.5e-8.
        assert!((x - 0.3).abs() < 1e-7, "{x}");
        assert!((v - 3.0).abs() < 1e-14, "{v}");
    }
}
