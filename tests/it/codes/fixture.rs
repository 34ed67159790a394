//! Fixture format: context + metrics → expected verdicts, one file per shipped rule table.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use spancheck::codes::{load_dir, Context, LimitValue, Metrics, Quantity, Status};

/// Absolute tolerance on limit, utilisation and band values in fixtures.
const TOL: f64 = 1e-4;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Fixture {
    codes: Vec<String>,
    case: Vec<Case>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    #[serde(default)]
    context: BTreeMap<String, f64>,
    #[serde(default)]
    selectors: BTreeMap<String, String>,
    #[serde(default)]
    metrics: BTreeMap<String, f64>,
    #[serde(default)]
    spectra: BTreeMap<String, Vec<(f64, f64)>>,
    expect: Vec<Expect>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum ExpectLimit {
    One(f64),
    Range([f64; 2]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Expect {
    rule: String,
    status: String,
    limit: Option<ExpectLimit>,
    utilisation: Option<f64>,
    reason: Option<String>,
    band_hz: Option<f64>,
    bands_checked: Option<usize>,
    classification: Option<Vec<String>>,
}

fn quantity(id: &str) -> Quantity {
    Quantity::from_id(id).unwrap_or_else(|| panic!("fixture names unknown quantity {id}"))
}

fn close(what: &str, got: f64, want: f64) -> Result<(), String> {
    if (got - want).abs() <= TOL {
        Ok(())
    } else {
        Err(format!("{what}: got {got}, want {want}"))
    }
}

/// Runs every case of `tests/fixtures/codes/cases/<name>.toml` against the shipped `codes/`.
///
/// Every listed verdict must match; every verdict of the selected codes that the case does not
/// list must be not applicable (so a selector typo in a table shows up here).
pub fn run(name: &str) {
    let path = Path::new("tests/fixtures/codes/cases").join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let fixture: Fixture =
        toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let codes = load_dir(Path::new("codes")).unwrap_or_else(|e| panic!("{e}"));
    let ids: Vec<&str> = fixture.codes.iter().map(String::as_str).collect();
    let mut errors = Vec::new();
    for case in &fixture.case {
        let mut context = Context::new();
        for (k, v) in &case.context {
            context.set(k, *v).unwrap();
        }
        for (k, v) in &case.selectors {
            context.select(k, v).unwrap();
        }
        let mut metrics = Metrics::new();
        for (k, v) in &case.metrics {
            metrics = metrics.with_scalar(quantity(k), *v);
        }
        for (k, v) in &case.spectra {
            metrics = metrics.with_spectrum(quantity(k), v.iter().copied());
        }
        let assessment = codes.evaluate_selected(&ids, &context, &metrics).unwrap();
        let mut fail =
            |msg: String| errors.push(format!("{}: case \"{}\": {msg}", path.display(), case.name));
        for verdict in &assessment.verdicts {
            let Some(e) = case.expect.iter().find(|e| e.rule == verdict.rule_id) else {
                if verdict.applicable() {
                    fail(format!(
                        "{} is {} but the case does not expect it",
                        verdict.rule_id,
                        verdict.status.word()
                    ));
                }
                continue;
            };
            let mut checks: Vec<Result<(), String>> = Vec::new();
            if verdict.status.word().to_lowercase() != e.status {
                checks.push(Err(format!(
                    "status {:?}, want {}",
                    verdict.status, e.status
                )));
            }
            if let Some(want) = &e.reason {
                match &verdict.status {
                    Status::NotApplicable { reason } if &reason.to_string() == want => {}
                    other => checks.push(Err(format!("reason: got {other:?}, want {want:?}"))),
                }
            }
            match (&e.limit, verdict.limit) {
                (None, _) => {}
                (
                    Some(ExpectLimit::One(w)),
                    Some(LimitValue::AtMost(g) | LimitValue::AtLeast(g)),
                ) => {
                    checks.push(close("limit", g, *w));
                }
                (Some(ExpectLimit::Range([lo, hi])), Some(LimitValue::Within { low, high })) => {
                    checks.push(close("low", low, *lo));
                    checks.push(close("high", high, *hi));
                }
                (Some(w), g) => checks.push(Err(format!("limit: got {g:?}, want {w:?}"))),
            }
            if let Some(w) = e.utilisation {
                checks.push(match verdict.utilisation {
                    Some(g) => close("utilisation", g, w),
                    None => Err("no utilisation".to_owned()),
                });
            }
            if let Some(w) = e.band_hz {
                checks.push(close("band_hz", verdict.band_hz.unwrap_or(f64::NAN), w));
            }
            if let Some(w) = e.bands_checked {
                if verdict.bands_checked != w {
                    checks.push(Err(format!(
                        "bands_checked {}, want {w}",
                        verdict.bands_checked
                    )));
                }
            }
            if let Some(w) = &e.classification {
                if &verdict.classification != w {
                    checks.push(Err(format!(
                        "classification {:?}, want {w:?}",
                        verdict.classification
                    )));
                }
            }
            for c in checks {
                if let Err(msg) = c {
                    fail(format!("{}: {msg}", verdict.rule_id));
                }
            }
        }
        for e in &case.expect {
            if assessment.get(&e.rule).is_none() {
                fail(format!(
                    "expected rule {} is not in the selected codes",
                    e.rule
                ));
            }
        }
    }
    assert!(errors.is_empty(), "\n{}", errors.join("\n"));
}
