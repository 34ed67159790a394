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
}

/// A perfectly smooth rail.
#[derive(Debug, Clone, Copy, Default)]
pub struct Smooth;

impl RailProfile for Smooth {
    fn at(&self, _x_m: f64) -> ProfileSample {
        ProfileSample::default()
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
