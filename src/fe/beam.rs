//! The Euler–Bernoulli beam element: cubic Hermite shape functions, consistent mass and
//! stiffness, and the Winkler-foundation matrix.
//!
//! Element degrees of freedom are `[w₁, θ₁, w₂, θ₂]` with `w` positive **downward** and
//! `θ = ∂w/∂x`. For the Euler–Bernoulli beam these elements give exact nodal displacements under
//! point loads and consistent nodal loads (Hermite cubics are the exact homogeneous solutions),
//! which is why the static reference and the static tests can be tight.

/// Cubic Hermite shape functions and their first two derivatives at one point of an element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    /// `N(ξ)`: weights of `[w₁, θ₁, w₂, θ₂]` for the displacement.
    pub n: [f64; 4],
    /// `∂N/∂x` (1/m for translations, dimensionless for rotations).
    pub dn: [f64; 4],
    /// `∂²N/∂x²`.
    pub d2n: [f64; 4],
}

impl Shape {
    /// Shape functions at local coordinate `xi = (x − x₁)/l ∈ [0, 1]` of an element of length `l`.
    #[must_use]
    #[inline]
    pub fn at(xi: f64, l: f64) -> Self {
        let x2 = xi * xi;
        let x3 = x2 * xi;
        let n = [
            1.0 - 3.0 * x2 + 2.0 * x3,
            l * (xi - 2.0 * x2 + x3),
            3.0 * x2 - 2.0 * x3,
            l * (-x2 + x3),
        ];
        let dn = [
            (-6.0 * xi + 6.0 * x2) / l,
            1.0 - 4.0 * xi + 3.0 * x2,
            (6.0 * xi - 6.0 * x2) / l,
            -2.0 * xi + 3.0 * x2,
        ];
        let d2n = [
            (-6.0 + 12.0 * xi) / (l * l),
            (-4.0 + 6.0 * xi) / l,
            (6.0 - 12.0 * xi) / (l * l),
            (-2.0 + 6.0 * xi) / l,
        ];
        Self { n, dn, d2n }
    }

    /// Interpolates a field from its element values.
    #[must_use]
    pub fn value(&self, ue: &[f64; 4]) -> f64 {
        dot4(&self.n, ue)
    }
}

/// `a·b` for element vectors.
#[inline]
#[must_use]
pub fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// Bending stiffness matrix `EI/l³·[…]` of a Hermite element.
#[must_use]
pub fn stiffness(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / (l * l * l);
    let l2 = l * l;
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [6.0 * l * c, 4.0 * l2 * c, -6.0 * l * c, 2.0 * l2 * c],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [6.0 * l * c, 2.0 * l2 * c, -6.0 * l * c, 4.0 * l2 * c],
    ]
}

/// `∫ N·Nᵀ dx · q` over an element: the consistent mass matrix for `q` = mass per length
/// (kg/m), or the Winkler foundation matrix for `q` = foundation modulus (N/m per m).
#[must_use]
pub fn consistent(q: f64, l: f64) -> [[f64; 4]; 4] {
    let c = q * l / 420.0;
    let l2 = l * l;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_partition_unity_and_interpolate_cubic() {
        let l = 0.7;
        for &xi in &[0.0, 0.21, 0.5, 0.93, 1.0] {
            let s = Shape::at(xi, l);
            // Rigid translation: w = 1 everywhere.
            assert!((s.n[0] + s.n[2] - 1.0).abs() < 1e-14);
            // w(x) = x³ on [0, l]: nodal values (0, 0, l³, 3l²) reproduce it exactly.
            let ue = [0.0, 0.0, l * l * l, 3.0 * l * l];
            let x = xi * l;
            assert!((s.value(&ue) - x * x * x).abs() < 1e-14);
            assert!((dot4(&s.dn, &ue) - 3.0 * x * x).abs() < 1e-13);
            assert!((dot4(&s.d2n, &ue) - 6.0 * x).abs() < 1e-12);
        }
    }

    #[test]
    fn consistent_matrix_integrates_total_mass() {
        let m = consistent(2.0, 3.0);
        // Rigid translation vector (1, 0, 1, 0): uᵀ M u = total mass.
        let total = m[0][0] + m[0][2] + m[2][0] + m[2][2];
        assert!((total - 6.0).abs() < 1e-12);
    }
}
