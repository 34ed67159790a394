//! The compliance engine: context + metrics → one [`Verdict`] per rule.
//!
//! For each rule, in order:
//! 1. every `when` selector must be set in the context and match;
//! 2. every validity range must hold for the context's value (for spectrum rules a range on
//!    `f_hz` selects the bands instead);
//! 3. the metric must be provided, of the right kind, and finite;
//! 4. the limit is evaluated at the context values (per band for spectra) and compared.
//!
//! The first step that does not hold gives `NotApplicable` with its reason.

use std::collections::BTreeMap;

use super::context::{Context, MetricValue, Metrics};
use super::error::CodesError;
use super::rule::{LimitValue, Rule, RuleSet};
use super::table::Codes;
use super::verdict::{meets, utilisation, Assessment, NotApplicable, Status, Verdict};

impl Codes {
    /// Evaluates every loaded rule.
    #[must_use]
    pub fn evaluate(&self, context: &Context, metrics: &Metrics) -> Assessment {
        evaluate_sets(self.sets.iter(), context, metrics)
    }

    /// Evaluates the rule sets named by `ids` (code ids or file stems; empty means all).
    pub fn evaluate_selected(
        &self,
        ids: &[&str],
        context: &Context,
        metrics: &Metrics,
    ) -> Result<Assessment, CodesError> {
        Ok(evaluate_sets(
            self.select(ids)?.into_iter(),
            context,
            metrics,
        ))
    }
}

fn evaluate_sets<'a>(
    sets: impl Iterator<Item = &'a RuleSet>,
    context: &Context,
    metrics: &Metrics,
) -> Assessment {
    Assessment {
        verdicts: sets
            .flat_map(|s| s.rules.iter())
            .map(|r| evaluate_rule(r, context, metrics))
            .collect(),
    }
}

/// Evaluates one rule.
#[must_use]
pub fn evaluate_rule(rule: &Rule, context: &Context, metrics: &Metrics) -> Verdict {
    let mut verdict = Verdict {
        rule_id: rule.id.clone(),
        code: rule.code.clone(),
        document: rule.document.clone(),
        edition: rule.edition.clone(),
        clause: rule.clause.clone(),
        kind: rule.kind,
        quantity: rule.quantity,
        unit: rule.unit.clone(),
        confidence: rule.confidence,
        status: Status::Pass,
        value: None,
        limit: None,
        utilisation: None,
        band_hz: None,
        bands_checked: 0,
        classification: Vec::new(),
    };
    match judge(rule, context, metrics, &mut verdict) {
        Ok(status) => verdict.status = status,
        Err(reason) => verdict.status = Status::NotApplicable { reason },
    }
    verdict
}

fn judge(
    rule: &Rule,
    context: &Context,
    metrics: &Metrics,
    verdict: &mut Verdict,
) -> Result<Status, NotApplicable> {
    for cond in &rule.when {
        match context.selector(&cond.selector) {
            None => {
                return Err(NotApplicable::SelectorNotSet {
                    selector: cond.selector.clone(),
                    required: cond.values.clone(),
                })
            }
            Some(v) if !cond.values.iter().any(|c| c == v) => {
                return Err(NotApplicable::SelectorMismatch {
                    selector: cond.selector.clone(),
                    required: cond.values.clone(),
                    actual: v.to_owned(),
                })
            }
            Some(_) => {}
        }
    }
    let per_band = |name: &str| super::registry::variable(name).is_some_and(|v| v.per_band);
    for range in rule.valid.iter().filter(|r| !per_band(&r.variable)) {
        let value = context
            .get(&range.variable)
            .ok_or_else(|| NotApplicable::VariableNotSet {
                variable: range.variable.clone(),
                needed_for: "validity range",
            })?;
        if !range.contains(value) {
            return Err(NotApplicable::OutOfRange {
                range: range.clone(),
                value,
            });
        }
    }
    let mut inputs: BTreeMap<String, f64> = BTreeMap::new();
    for name in rule
        .formula_variables()
        .into_iter()
        .filter(|n| !per_band(n))
    {
        let value = context
            .get(&name)
            .ok_or_else(|| NotApplicable::VariableNotSet {
                variable: name.clone(),
                needed_for: "limit",
            })?;
        inputs.insert(name, value);
    }
    let quantity = rule.quantity;
    let metric = metrics
        .get(quantity)
        .ok_or(NotApplicable::MetricNotProvided { quantity })?;
    let decibel = quantity.is_decibel();
    let undefined = |e: super::expr::EvalError| NotApplicable::LimitUndefined {
        cause: e.to_string(),
    };
    match (metric, quantity.is_spectrum()) {
        (MetricValue::Scalar(value), false) => {
            if !value.is_finite() {
                return Err(NotApplicable::MetricNotFinite { quantity });
            }
            let limit = rule.limit_at(&inputs).map_err(undefined)?;
            record(verdict, rule, *value, limit, decibel);
            Ok(status(*value, limit))
        }
        (MetricValue::Spectrum(bands), true) => {
            if bands
                .iter()
                .any(|b| !b.f_hz.is_finite() || !b.level.is_finite())
            {
                return Err(NotApplicable::MetricNotFinite { quantity });
            }
            let band_ranges: Vec<_> = rule
                .valid
                .iter()
                .filter(|r| per_band(&r.variable))
                .collect();
            let mut worst: Option<(f64, f64, LimitValue, f64)> = None;
            let mut checked = 0;
            let mut any_fail = false;
            for band in bands {
                if !band_ranges.iter().all(|r| r.contains(band.f_hz)) {
                    continue;
                }
                checked += 1;
                let mut at = inputs.clone();
                at.insert("f_hz".to_owned(), band.f_hz);
                let limit = rule.limit_at(&at).map_err(undefined)?;
                any_fail |= !meets(band.level, limit);
                let u = utilisation(band.level, limit, decibel).unwrap_or(f64::NEG_INFINITY);
                if worst.is_none_or(|(.., wu)| u > wu) {
                    worst = Some((band.f_hz, band.level, limit, u));
                }
            }
            let Some((f_hz, level, limit, _)) = worst else {
                let range = band_ranges
                    .iter()
                    .map(|r| r.to_string())
                    .collect::<Vec<_>>()
                    .join(" and ");
                return Err(NotApplicable::NoBandInRange {
                    range: if range.is_empty() {
                        "(empty spectrum)".to_owned()
                    } else {
                        range
                    },
                });
            };
            record(verdict, rule, level, limit, decibel);
            verdict.band_hz = Some(f_hz);
            verdict.bands_checked = checked;
            Ok(if any_fail { Status::Fail } else { Status::Pass })
        }
        (_, expected_spectrum) => Err(NotApplicable::MetricKind {
            quantity,
            expected_spectrum,
        }),
    }
}

fn record(verdict: &mut Verdict, rule: &Rule, value: f64, limit: LimitValue, decibel: bool) {
    verdict.value = Some(value);
    verdict.limit = Some(limit);
    verdict.utilisation = utilisation(value, limit, decibel);
    verdict.classification = rule
        .bands
        .iter()
        .filter(|b| b.contains(value))
        .map(|b| b.label.clone())
        .collect();
}

fn status(value: f64, limit: LimitValue) -> Status {
    if meets(value, limit) {
        Status::Pass
    } else {
        Status::Fail
    }
}
