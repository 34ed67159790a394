//! What the engine is told about a run: the [`Context`] (bridge, speed, site) and the
//! [`Metrics`] (response quantities computed from the simulation).

use std::collections::BTreeMap;

use super::error::ContextError;
use super::quantity::Quantity;
use super::registry;

/// Numeric variables and categorical selectors describing one assessment case.
///
/// Numeric names come from [`registry::VARIABLES`], selector names and values from
/// [`registry::SELECTORS`]. Setting `v_kmh` also sets `v_m_per_s` and vice versa.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Context {
    numbers: BTreeMap<String, f64>,
    selectors: BTreeMap<String, String>,
}

impl Context {
    /// An empty context.
    #[must_use]
    pub fn new() -> Context {
        Context::default()
    }

    /// Sets a registry variable by name.
    pub fn set(&mut self, name: &str, value: f64) -> Result<&mut Context, ContextError> {
        let Some(var) = registry::variable(name) else {
            return Err(ContextError::UnknownVariable {
                name: name.to_owned(),
                known: registry::variable_names(),
            });
        };
        if var.per_band {
            return Err(ContextError::PerBandVariable(name.to_owned()));
        }
        if !value.is_finite() {
            return Err(ContextError::NotFinite {
                name: name.to_owned(),
                value,
            });
        }
        match name {
            "v_kmh" => {
                self.numbers.insert("v_m_per_s".to_owned(), value / 3.6);
            }
            "v_m_per_s" => {
                self.numbers.insert("v_kmh".to_owned(), value * 3.6);
            }
            _ => {}
        }
        self.numbers.insert(name.to_owned(), value);
        Ok(self)
    }

    /// Builder form of [`Context::set`].
    pub fn with(mut self, name: &str, value: f64) -> Result<Context, ContextError> {
        self.set(name, value)?;
        Ok(self)
    }

    /// Sets a selector by name; the value must be one the registry allows.
    pub fn select(&mut self, name: &str, value: &str) -> Result<&mut Context, ContextError> {
        let Some(sel) = registry::selector(name) else {
            return Err(ContextError::UnknownSelector {
                name: name.to_owned(),
                known: registry::selector_names(),
            });
        };
        if !sel.values.contains(&value) {
            return Err(ContextError::UnknownSelectorValue {
                selector: name.to_owned(),
                value: value.to_owned(),
                allowed: sel.values.join(", "),
            });
        }
        self.selectors.insert(name.to_owned(), value.to_owned());
        Ok(self)
    }

    /// Builder form of [`Context::select`].
    pub fn with_selector(mut self, name: &str, value: &str) -> Result<Context, ContextError> {
        self.select(name, value)?;
        Ok(self)
    }

    /// Span or determinant length `L_m` in m.
    pub fn with_span_m(self, span_m: f64) -> Result<Context, ContextError> {
        self.with("L_m", span_m)
    }

    /// Speed in km/h (sets `v_kmh` and `v_m_per_s`).
    pub fn with_speed_kmh(self, v_kmh: f64) -> Result<Context, ContextError> {
        self.with("v_kmh", v_kmh)
    }

    /// First bending frequency `f1_hz` in Hz.
    pub fn with_f1_hz(self, f1_hz: f64) -> Result<Context, ContextError> {
        self.with("f1_hz", f1_hz)
    }

    /// A numeric variable, if set.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<f64> {
        self.numbers.get(name).copied()
    }

    /// A selector value, if set.
    #[must_use]
    pub fn selector(&self, name: &str) -> Option<&str> {
        self.selectors.get(name).map(String::as_str)
    }

    /// All numeric variables.
    #[must_use]
    pub fn numbers(&self) -> &BTreeMap<String, f64> {
        &self.numbers
    }

    /// All selectors.
    #[must_use]
    pub fn selectors(&self) -> &BTreeMap<String, String> {
        &self.selectors
    }
}

/// One band of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumBand {
    /// Band centre frequency in Hz.
    pub f_hz: f64,
    /// Level in the quantity's unit.
    pub level: f64,
}

/// A metric: a scalar, or a spectrum of bands.
#[derive(Debug, Clone, PartialEq)]
pub enum MetricValue {
    /// One number.
    Scalar(f64),
    /// Band centre frequency and level pairs.
    Spectrum(Vec<SpectrumBand>),
}

/// The response quantities of one run, in their canonical units ([`Quantity::unit`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Metrics {
    values: BTreeMap<Quantity, MetricValue>,
}

impl Metrics {
    /// No metrics.
    #[must_use]
    pub fn new() -> Metrics {
        Metrics::default()
    }

    /// Sets a scalar quantity.
    #[must_use]
    pub fn with_scalar(mut self, quantity: Quantity, value: f64) -> Metrics {
        self.values.insert(quantity, MetricValue::Scalar(value));
        self
    }

    /// Sets a spectrum quantity from (band centre Hz, level) pairs.
    #[must_use]
    pub fn with_spectrum(
        mut self,
        quantity: Quantity,
        bands: impl IntoIterator<Item = (f64, f64)>,
    ) -> Metrics {
        let bands = bands
            .into_iter()
            .map(|(f_hz, level)| SpectrumBand { f_hz, level })
            .collect();
        self.values.insert(quantity, MetricValue::Spectrum(bands));
        self
    }

    /// A metric, if provided.
    #[must_use]
    pub fn get(&self, quantity: Quantity) -> Option<&MetricValue> {
        self.values.get(&quantity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_is_kept_in_both_units() {
        let c = Context::new().with_speed_kmh(180.0).unwrap();
        assert_eq!(c.get("v_m_per_s"), Some(50.0));
        let c = Context::new().with("v_m_per_s", 44.4).unwrap();
        assert!((c.get("v_kmh").unwrap() - 159.84).abs() < 1e-9);
    }

    #[test]
    fn unknown_names_and_values_are_refused() {
        assert!(matches!(
            Context::new().with("span", 3.0),
            Err(ContextError::UnknownVariable { .. })
        ));
        assert!(matches!(
            Context::new().with("f_hz", 3.0),
            Err(ContextError::PerBandVariable(_))
        ));
        assert!(matches!(
            Context::new().with_span_m(f64::NAN),
            Err(ContextError::NotFinite { .. })
        ));
        let e = Context::new()
            .with_selector("track_type", "balasted")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "selector track_type has no value \"balasted\" (allowed: ballasted, direct_fastened)"
        );
    }
}
