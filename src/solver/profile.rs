//! Vertical rail-top profiles (irregularity) as the coupled solver reads them.
//!
//! A profile gives the rail-top **elevation** relative to the nominal level, positive upward,
//! with its first two derivatives along the track. The solver converts to its downward
//! convention: a wheel on a rail of deflection `w` over an elevation `z` sits at `w − z`.

/// Elevation of the rail top at one point and its derivatives along the track.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProfileSample {
    /// Elevation, m, positive upward.
    pub z_m: f64,
    /// dz/dx (dimensionless).
    pub slope: f64,
    /// d²z/dx², 1/m.
    pub curvature_per_m: f64,
}

/// A rail-top profile along the track.
pub trait RailProfile: Sync {
    /// Elevation and derivatives at `x_m` (m, along the track, `x = 0` at the entry bearing).
    fn at(&self, x_m: f64) -> ProfileSample;

    /// [`RailProfile::at`] at every point of `xs`, into `out` (as many as `xs`): the coupled
    /// solver samples all its wheels so, with one dynamic call a step instead of one a wheel.
    fn sample_into(&self, xs: &[f64], out: &mut [ProfileSample]) {
        for (o, &x) in out.iter_mut().zip(xs) {
            *o = self.at(x);
        }
    }
}

/// A perfectly smooth rail.
#[derive(Debug, Clone, Copy, Default)]
pub struct Smooth;

impl RailProfile for Smooth {
    fn at(&self, _x_m: f64) -> ProfileSample {
        ProfileSample::default()
    }

    fn sample_into(&self, _xs: &[f64], out: &mut [ProfileSample]) {
        out.fill(ProfileSample::default());
    }
}

/// A linear ramp of the rail top: level before `start_m`, rising linearly by `rise_m` up to
/// `end_m`, level (raised) after. The curvature is zero except at the two kinks, where it is a
/// Dirac impulse that a spring–dashpot wheel contact does not feel (it enters only through the
/// unsprung mass's `v²·z''`, so use the ramp with massless contacts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    /// Start of the ramp, m.
    pub start_m: f64,
    /// End of the ramp, m.
    pub end_m: f64,
    /// Change of elevation over the ramp, m (positive: a rise).
    pub rise_m: f64,
}

impl RailProfile for Ramp {
    fn at(&self, x: f64) -> ProfileSample {
        let slope = self.rise_m / (self.end_m - self.start_m);
        if x <= self.start_m {
            ProfileSample::default()
        } else if x >= self.end_m {
            ProfileSample {
                z_m: self.rise_m,
                ..ProfileSample::default()
            }
        } else {
            ProfileSample {
                z_m: slope * (x - self.start_m),
                slope,
                curvature_per_m: 0.0,
            }
        }
    }
}

impl RailProfile for crate::signal::profile::Profile {
    /// The spline of a sampled (synthetic or measured) profile; outside its range the end value
    /// is held with zero slope (see [`crate::signal::profile::Profile::eval`]).
    fn at(&self, x_m: f64) -> ProfileSample {
        let p = self.eval(x_m);
        ProfileSample {
            z_m: p.z_m,
            slope: p.slope,
            curvature_per_m: p.curvature_per_m,
        }
    }
}

/// A profile faded in and out with raised-cosine tapers inside `[start_m, end_m]` and zero
/// outside, so that a train that starts in static equilibrium on smooth rigid ground meets it
/// gradually. `end_m` may be `f64::INFINITY` (a fade-in only).
#[derive(Clone, Copy)]
pub struct Windowed<'a> {
    /// The underlying profile.
    pub inner: &'a dyn RailProfile,
    /// Start of the window, m.
    pub start_m: f64,
    /// End of the window, m.
    pub end_m: f64,
    /// Length of each taper, m.
    pub taper_m: f64,
}

impl Windowed<'_> {
    /// Window weight and its first two derivatives at `x`.
    fn weight(&self, x: f64) -> (f64, f64, f64) {
        let t = self.taper_m;
        let pi = std::f64::consts::PI;
        let ramp = |s: f64, dir: f64| {
            // w = ½(1 − cos(π s/t)) for s ∈ [0, t], s measured inward.
            let a = pi / t;
            (
                0.5 * (1.0 - (a * s).cos()),
                0.5 * a * (a * s).sin() * dir,
                0.5 * a * a * (a * s).cos(),
            )
        };
        if x <= self.start_m || x >= self.end_m {
            (0.0, 0.0, 0.0)
        } else if x < self.start_m + t {
            ramp(x - self.start_m, 1.0)
        } else if x > self.end_m - t {
            ramp(self.end_m - x, -1.0)
        } else {
            (1.0, 0.0, 0.0)
        }
    }
}

impl RailProfile for Windowed<'_> {
    fn at(&self, x_m: f64) -> ProfileSample {
        let (w, w1, w2) = self.weight(x_m);
        if w == 0.0 && w1 == 0.0 {
            return ProfileSample::default();
        }
        let p = self.inner.at(x_m);
        if (w, w1, w2) == (1.0, 0.0, 0.0) {
            // Between the tapers the products below would give `p` itself (1·z = z and
            // 0·z + s = s for finite values; `Profile` rejects non-finite samples and the
            // analytic profiles are finite at finite x; NaN stays NaN either way).
            return p;
        }
        ProfileSample {
            z_m: w * p.z_m,
            slope: w1 * p.z_m + w * p.slope,
            curvature_per_m: w2 * p.z_m + 2.0 * w1 * p.slope + w * p.curvature_per_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sample_into` gives `at`'s values point by point, for the overriding `Smooth` and for
    /// the default method (a ramp inside a window, so that every branch of both is taken).
    #[test]
    fn sampling_many_points_equals_sampling_each() {
        let ramp = Ramp {
            start_m: 2.0,
            end_m: 6.0,
            rise_m: 0.01,
        };
        let windowed = Windowed {
            inner: &ramp,
            start_m: 1.0,
            end_m: 9.0,
            taper_m: 1.5,
        };
        let xs: Vec<f64> = (0..41).map(|i| 0.25 * i as f64).collect();
        let profiles: [&dyn RailProfile; 3] = [&Smooth, &ramp, &windowed];
        for p in profiles {
            let mut out = vec![
                ProfileSample {
                    z_m: f64::NAN,
                    ..ProfileSample::default()
                };
                xs.len()
            ];
            p.sample_into(&xs, &mut out);
            for (&x, o) in xs.iter().zip(&out) {
                assert_eq!(*o, p.at(x), "at x = {x}");
            }
        }
    }
}
