//! Rail-top vertical profile: samples plus a C2 cubic spline, so the engine gets the
//! irregularity `r`, its slope `r'` and curvature `r''` at any `x`.
//!
//! # Conventions
//!
//! * `z_m` is the elevation of the rail top relative to its nominal level, **positive
//!   upward**, metres; `x_m` is the distance along the track, metres.
//! * Interpolation: natural cubic spline through all samples (second derivative zero at
//!   both ends; C2 everywhere). For a smooth profile sampled at `h` the error is O(h⁴) in
//!   `z`, O(h³) in the slope and O(h²) in the curvature away from the ends; within a few
//!   samples of the ends the natural end condition biases the curvature toward 0.
//! * Outside `[x_start_m, x_end_m]` [`Profile::eval`] **clamps**: it returns the end
//!   elevation with zero slope and zero curvature (no step in `z`, so no impulse when a
//!   wheel enters). Generate the profile over the whole path the wheels travel; use
//!   [`Profile::contains`] to check.

use std::path::Path;

use super::{check_finite, check_positive, invalid, Result, SignalError};

/// Elevation and derivatives at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Elevation of the rail top, positive upward, m.
    pub z_m: f64,
    /// `dz/dx`, dimensionless (m/m).
    pub slope: f64,
    /// `d²z/dx²`, 1/m.
    pub curvature_per_m: f64,
}

/// A rail-top profile with its spline.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    x_m: Vec<f64>,
    z_m: Vec<f64>,
    /// `(x0, dx)` when the knots are uniform: O(1) interval lookup.
    uniform: Option<(f64, f64)>,
    /// Per interval, the spline as a cubic in power form ([`Segment`]).
    seg: Vec<Segment>,
}

/// The spline on one interval `[x0, x1]` as a cubic in `b = x − x0` (power form):
/// `z = z0 + b·(p1 + b·(p2 + b·p3))` with `p1 = (z1 − z0)/h − h·(2m0 + m1)/6`, `p2 = m0/2`,
/// `p3 = (m1 − m0)/(6h)`, which is the textbook form
/// `m0·a³/(6h) + m1·b³/(6h) + (z0/h − m0·h/6)·a + (z1/h − m1·h/6)·b` (`a = x1 − x`) multiplied
/// out. Evaluated by Horner's rule: no division per evaluation (the textbook form takes five),
/// the same values to rounding (a test holds them to a few units in the last place of the
/// profile's scale).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    x0: f64,
    /// `z0, p1, p2, p3`.
    p: [f64; 4],
    /// `2·p2 = m0`, `3·p3`, `6·p3` (slope and curvature).
    m0: f64,
    p3x3: f64,
    p3x6: f64,
}

impl Segment {
    fn new(x: [f64; 2], z: [f64; 2], m: [f64; 2]) -> Self {
        let ([x0, x1], [z0, z1], [m0, m1]) = (x, z, m);
        let h = x1 - x0;
        let p3 = (m1 - m0) / (6.0 * h);
        Self {
            x0,
            p: [z0, (z1 - z0) / h - h * (2.0 * m0 + m1) / 6.0, 0.5 * m0, p3],
            m0,
            p3x3: 3.0 * p3,
            p3x6: 6.0 * p3,
        }
    }
}

impl Profile {
    /// Profile from uniform samples `z_m[j]` at `x0_m + j·dx_m`.
    ///
    /// # Errors
    /// Fewer than 2 samples, non-finite sample or `x0_m`, `dx_m` not finite and > 0.
    pub fn from_samples(x0_m: f64, dx_m: f64, z_m: Vec<f64>) -> Result<Self> {
        check_positive("dx_m", dx_m)?;
        if !x0_m.is_finite() {
            return Err(invalid("x0_m", x0_m, "a finite position"));
        }
        let x_m: Vec<f64> = (0..z_m.len()).map(|j| x0_m + j as f64 * dx_m).collect();
        let mut p = Self::from_points(x_m, z_m)?;
        p.uniform = Some((x0_m, dx_m));
        Ok(p)
    }

    /// Profile through arbitrary points (`x_m` strictly increasing, non-uniform allowed).
    ///
    /// # Errors
    /// Length mismatch, fewer than 2 points, non-finite values, `x_m` not strictly
    /// increasing.
    pub fn from_points(x_m: Vec<f64>, z_m: Vec<f64>) -> Result<Self> {
        if x_m.len() != z_m.len() {
            return Err(SignalError::LengthMismatch {
                left_name: "x_m",
                left: x_m.len(),
                right_name: "z_m",
                right: z_m.len(),
            });
        }
        super::check_signal(&z_m, 2)?;
        check_finite(&x_m)?;
        if let Some(i) = (1..x_m.len()).find(|&i| x_m[i] <= x_m[i - 1]) {
            return Err(SignalError::NotIncreasing {
                name: "x_m",
                index: i,
            });
        }
        let m = natural_spline_second_derivatives(&x_m, &z_m);
        let seg = (0..x_m.len() - 1)
            .map(|i| Segment::new([x_m[i], x_m[i + 1]], [z_m[i], z_m[i + 1]], [m[i], m[i + 1]]))
            .collect();
        Ok(Self {
            x_m,
            z_m,
            uniform: None,
            seg,
        })
    }

    /// Reads a measured profile from a CSV file with header `x_m,z_m` (metres, `z`
    /// positive upward). `x` must be strictly increasing; spacing may be non-uniform (the
    /// spline goes through the points as given, no resampling).
    ///
    /// # Errors
    /// [`SignalError::Csv`] naming the file and the 1-based line: unreadable file, wrong
    /// header, a row without exactly two numeric fields, a non-finite value, `x` not
    /// strictly increasing, or fewer than two rows.
    pub fn from_csv(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let err = |line: u64, message: String| SignalError::Csv {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .flexible(true)
            .from_path(path)
            .map_err(|e| err(0, format!("failed to open ({e})")))?;
        let header = reader
            .headers()
            .map_err(|e| err(1, format!("failed to read header ({e})")))?
            .clone();
        if header.len() != 2 || &header[0] != "x_m" || &header[1] != "z_m" {
            return Err(err(
                1,
                format!(
                    "expected header `x_m,z_m`, found `{}`",
                    header.iter().collect::<Vec<_>>().join(",")
                ),
            ));
        }
        let mut x_m = Vec::new();
        let mut z_m = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, csv::Position::line);
                err(line, format!("failed to read row ({e})"))
            })?;
            let line = record.position().map_or(0, csv::Position::line);
            if record.len() != 2 {
                return Err(err(
                    line,
                    format!("expected 2 fields, found {}", record.len()),
                ));
            }
            let parse = |i: usize, name: &str| -> Result<f64> {
                let v: f64 = record[i]
                    .parse()
                    .map_err(|_| err(line, format!("{name} `{}` is not a number", &record[i])))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(err(line, format!("{name} `{}` is not finite", &record[i])))
                }
            };
            let x = parse(0, "x_m")?;
            let z = parse(1, "z_m")?;
            if let Some(&prev) = x_m.last() {
                if x <= prev {
                    return Err(err(
                        line,
                        format!("x_m = {x} is not greater than the previous x_m = {prev} (x must be strictly increasing)"),
                    ));
                }
            }
            x_m.push(x);
            z_m.push(z);
        }
        if x_m.len() < 2 {
            return Err(err(
                0,
                format!("needs at least 2 data rows, found {}", x_m.len()),
            ));
        }
        Self::from_points(x_m, z_m)
    }

    /// First knot, m.
    #[must_use]
    pub fn x_start_m(&self) -> f64 {
        self.x_m[0]
    }

    /// Last knot, m.
    #[must_use]
    pub fn x_end_m(&self) -> f64 {
        self.x_m[self.x_m.len() - 1]
    }

    /// Knot positions, m.
    #[must_use]
    pub fn x_m(&self) -> &[f64] {
        &self.x_m
    }

    /// Elevations at the knots, m (positive upward).
    #[must_use]
    pub fn z_m(&self) -> &[f64] {
        &self.z_m
    }

    /// Uniform spacing, if the profile was built from uniform samples.
    #[must_use]
    pub fn dx_m(&self) -> Option<f64> {
        self.uniform.map(|(_, dx)| dx)
    }

    /// Whether `x_m` lies inside `[x_start_m, x_end_m]`.
    #[must_use]
    pub fn contains(&self, x_m: f64) -> bool {
        x_m >= self.x_start_m() && x_m <= self.x_end_m()
    }

    /// RMS elevation about zero (not about the mean), m, by the trapezoid rule over the
    /// knots: `[∫z² dx / (x_end − x_start)]^½`. For uniform samples that is the plain
    /// sample RMS with half weight on the two end samples.
    #[must_use]
    pub fn rms_m(&self) -> f64 {
        let integral: f64 = self
            .x_m
            .windows(2)
            .zip(self.z_m.windows(2))
            .map(|(x, z)| 0.5 * (z[0] * z[0] + z[1] * z[1]) * (x[1] - x[0]))
            .sum();
        (integral / (self.x_end_m() - self.x_start_m())).sqrt()
    }

    /// Elevation, slope and curvature at `x_m` from the spline. Outside the sampled range
    /// the result is clamped (end elevation, zero slope and curvature); NaN gives NaN.
    #[must_use]
    pub fn eval(&self, x_m: f64) -> ProfilePoint {
        let n = self.x_m.len();
        if x_m < self.x_m[0] {
            return self.clamped(0);
        }
        if x_m > self.x_m[n - 1] {
            return self.clamped(n - 1);
        }
        let i = match self.uniform {
            // `as` truncates, which is the floor for the non-negative values `max` leaves
            // (and maps NaN to 0, as before).
            Some((x0, dx)) => ((x_m - x0) / dx).max(0.0) as usize,
            None => self.x_m.partition_point(|&k| k <= x_m).saturating_sub(1),
        }
        .min(n - 2);
        let Segment {
            x0,
            p: [z0, p1, p2, p3],
            m0,
            p3x3,
            p3x6,
        } = self.seg[i];
        let b = x_m - x0;
        ProfilePoint {
            z_m: z0 + b * (p1 + b * (p2 + b * p3)),
            slope: p1 + b * (m0 + b * p3x3),
            curvature_per_m: m0 + b * p3x6,
        }
    }

    fn clamped(&self, i: usize) -> ProfilePoint {
        ProfilePoint {
            z_m: self.z_m[i],
            slope: 0.0,
            curvature_per_m: 0.0,
        }
    }
}

/// Second derivatives of the natural cubic spline through `(x, z)` (n ≥ 2), by the
/// Thomas algorithm on the standard tridiagonal system
/// `h_{i−1}M_{i−1} + 2(h_{i−1}+h_i)M_i + h_i M_{i+1} = 6[(z_{i+1}−z_i)/h_i − (z_i−z_{i−1})/h_{i−1}]`,
/// `M_0 = M_{n−1} = 0` (de Boor, *A Practical Guide to Splines*, ch. IV).
fn natural_spline_second_derivatives(x: &[f64], z: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let k = n - 2; // unknowns M_1 ..= M_{n-2}
    let mut diag = vec![0.0; k];
    let mut upper = vec![0.0; k];
    let mut rhs = vec![0.0; k];
    for j in 0..k {
        let i = j + 1;
        let h0 = x[i] - x[i - 1];
        let h1 = x[i + 1] - x[i];
        diag[j] = 2.0 * (h0 + h1);
        upper[j] = h1;
        rhs[j] = 6.0 * ((z[i + 1] - z[i]) / h1 - (z[i] - z[i - 1]) / h0);
    }
    // Forward elimination; sub-diagonal element of row j is h_{j} = x[j+1] - x[j].
    for j in 1..k {
        let lower = x[j + 1] - x[j];
        let w = lower / diag[j - 1];
        diag[j] -= w * upper[j - 1];
        rhs[j] -= w * rhs[j - 1];
    }
    m[k] = rhs[k - 1] / diag[k - 1];
    for j in (0..k - 1).rev() {
        m[j + 1] = (rhs[j] - upper[j] * m[j + 2]) / diag[j];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The power-form evaluation gives the textbook spline expressions it replaced to a few
    /// units in the last place of the profile's scale (uniform and non-uniform knots, inside
    /// the intervals and on the knots), and the knot values themselves.
    #[test]
    fn power_form_gives_the_textbook_spline() {
        let n = 200;
        let z: Vec<f64> = (0..n)
            .map(|i| 1e-3 * ((i as f64 * 0.37).sin() + 0.3 * (i as f64 * 1.91).cos()))
            .collect();
        let uniform = Profile::from_samples(-3.0, 0.25, z.clone()).unwrap();
        let xs: Vec<f64> = (0..n)
            .map(|i| i as f64 * 0.3 + 0.01 * (i as f64).sin())
            .collect();
        let general = Profile::from_points(xs, z.clone()).unwrap();
        for p in [&uniform, &general] {
            let m = natural_spline_second_derivatives(&p.x_m, &p.z_m);
            let (lo, hi) = (p.x_start_m(), p.x_end_m());
            for k in 0..=4000 {
                let x_m = lo + (hi - lo) * k as f64 / 4000.0;
                let i = match p.uniform {
                    Some((x0, dx)) => ((x_m - x0) / dx).floor().max(0.0) as usize,
                    None => p.x_m.partition_point(|&k| k <= x_m).saturating_sub(1),
                }
                .min(n - 2);
                let (x0, x1) = (p.x_m[i], p.x_m[i + 1]);
                let (z0, z1) = (p.z_m[i], p.z_m[i + 1]);
                let (m0, m1) = (m[i], m[i + 1]);
                let h = x1 - x0;
                let a = x1 - x_m;
                let b = x_m - x0;
                let z_m = m0 * a * a * a / (6.0 * h)
                    + m1 * b * b * b / (6.0 * h)
                    + (z0 / h - m0 * h / 6.0) * a
                    + (z1 / h - m1 * h / 6.0) * b;
                let slope = -m0 * a * a / (2.0 * h) + m1 * b * b / (2.0 * h) + (z1 - z0) / h
                    - (m1 - m0) * h / 6.0;
                let curvature = (m0 * a + m1 * b) / h;
                let got = p.eval(x_m);
                // Scales: |z| ≤ 1.3e-3 m; slopes and curvatures of these knots ≲ 0.1 and 1.
                let close =
                    |a: f64, b: f64, scale: f64| (a - b).abs() <= 8.0 * f64::EPSILON * scale;
                assert!(
                    close(got.z_m, z_m, 1.3e-3),
                    "z at {x_m}: {} vs {z_m}",
                    got.z_m
                );
                assert!(close(got.slope, slope, 0.1), "slope at {x_m}");
                assert!(
                    close(got.curvature_per_m, curvature, 1.0),
                    "curvature at {x_m}"
                );
            }
            for (x, z) in p.x_m.iter().zip(&p.z_m) {
                assert!(
                    (p.eval(*x).z_m - z).abs() <= 4.0 * f64::EPSILON * 1.3e-3,
                    "knot {x}"
                );
            }
        }
    }
}
