//! Reading rule tables: TOML → raw serde types → validated [`RuleSet`]s.
//!
//! Each `[[rule]]` entry is deserialised on its own, so a type error, a missing field or an
//! unknown key is reported with the file, line, rule id and key path. Semantic checks (units,
//! variables, selectors, formulas, probes, examples) follow, each naming the rule and key.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::error::{CodesError, Location, Problem};
use super::expr::{format_number, Formula};
use super::quantity::{Confidence, Kind, Quantity};
use super::registry;
use super::rule::{
    format_inputs, Band, CodeInfo, Condition, Constant, Discrepancy, Example, LimitSpec,
    LimitValue, Rule, RuleSet, ValidRange,
};

/// A limit written as a TOML number or as a formula string.
#[derive(Debug, Clone, PartialEq)]
enum RawExpr {
    Number(f64),
    Formula(String),
}

impl<'de> Deserialize<'de> for RawExpr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = RawExpr;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or a formula string")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawExpr, E> {
                Ok(RawExpr::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawExpr, E> {
                Ok(RawExpr::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawExpr, E> {
                Ok(RawExpr::Number(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawExpr, E> {
                Ok(RawExpr::Formula(v.to_owned()))
            }
        }
        d.deserialize_any(V)
    }
}

/// A selector value: one string or a list of strings.
#[derive(Debug, Clone, PartialEq)]
struct OneOrMany(Vec<String>);

impl<'de> Deserialize<'de> for OneOrMany {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = OneOrMany;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a string or an array of strings")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<OneOrMany, E> {
                Ok(OneOrMany(vec![v.to_owned()]))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<OneOrMany, A::Error> {
                let mut out = Vec::new();
                while let Some(s) = seq.next_element::<String>()? {
                    out.push(s);
                }
                Ok(OneOrMany(out))
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCode {
    id: String,
    title: String,
    document: String,
    edition: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstant {
    value: f64,
    unit: Option<String>,
    description: String,
}

#[derive(Debug, Clone, Copy, Deserialize)]
enum RawCompare {
    #[serde(rename = "<=")]
    AtMost,
    #[serde(rename = ">=")]
    AtLeast,
    #[serde(rename = "within")]
    Within,
}

#[derive(Debug, Clone, Copy, Deserialize)]
enum RawQuantity {
    #[serde(rename = "impact_factor")]
    ImpactFactor,
    #[serde(rename = "deck_acceleration")]
    DeckAcceleration,
    #[serde(rename = "carbody_acceleration")]
    CarbodyAcceleration,
    #[serde(rename = "sperling_wz")]
    SperlingWz,
    #[serde(rename = "iso2631_aw")]
    Iso2631Aw,
    #[serde(rename = "gb10070_vlz")]
    Gb10070Vlz,
    #[serde(rename = "fta_vdb")]
    FtaVdb,
    #[serde(rename = "fta_third_octave_vdb")]
    FtaThirdOctaveVdb,
    #[serde(rename = "f1")]
    F1,
    #[serde(rename = "wheel_unloading_ratio")]
    WheelUnloading,
}

impl From<RawQuantity> for Quantity {
    fn from(q: RawQuantity) -> Quantity {
        match q {
            RawQuantity::ImpactFactor => Quantity::ImpactFactor,
            RawQuantity::DeckAcceleration => Quantity::DeckAcceleration,
            RawQuantity::CarbodyAcceleration => Quantity::CarbodyAcceleration,
            RawQuantity::SperlingWz => Quantity::SperlingWz,
            RawQuantity::Iso2631Aw => Quantity::Iso2631Aw,
            RawQuantity::Gb10070Vlz => Quantity::Gb10070Vlz,
            RawQuantity::FtaVdb => Quantity::FtaVdb,
            RawQuantity::FtaThirdOctaveVdb => Quantity::FtaThirdOctaveVdb,
            RawQuantity::F1 => Quantity::F1,
            RawQuantity::WheelUnloading => Quantity::WheelUnloading,
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RawKind {
    Limit,
    Comfort,
    Environmental,
    Screening,
    Informative,
}

impl From<RawKind> for Kind {
    fn from(k: RawKind) -> Kind {
        match k {
            RawKind::Limit => Kind::Limit,
            RawKind::Comfort => Kind::Comfort,
            RawKind::Environmental => Kind::Environmental,
            RawKind::Screening => Kind::Screening,
            RawKind::Informative => Kind::Informative,
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize)]
enum RawConfidence {
    V2,
    V1,
    U,
}

impl From<RawConfidence> for Confidence {
    fn from(c: RawConfidence) -> Confidence {
        match c {
            RawConfidence::V2 => Confidence::V2,
            RawConfidence::V1 => Confidence::V1,
            RawConfidence::U => Confidence::U,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRule {
    id: String,
    kind: Option<RawKind>,
    quantity: RawQuantity,
    unit: Option<String>,
    compare: RawCompare,
    limit: Option<Spanned<RawExpr>>,
    low: Option<Spanned<RawExpr>>,
    high: Option<Spanned<RawExpr>>,
    document: Option<String>,
    edition: Option<String>,
    clause: String,
    confidence: RawConfidence,
    description: String,
    notes: Option<String>,
    #[serde(default)]
    when: BTreeMap<String, Spanned<OneOrMany>>,
    #[serde(default)]
    valid: Vec<Spanned<RawValid>>,
    #[serde(default)]
    band: Vec<Spanned<RawBand>>,
    #[serde(default)]
    example: Vec<Spanned<RawExample>>,
    #[serde(default)]
    discrepancy: Vec<Spanned<RawDiscrepancy>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawValid {
    var: String,
    min: Option<f64>,
    max: Option<f64>,
    reason: Option<String>,
    confidence: Option<RawConfidence>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBand {
    low: Option<f64>,
    high: Option<f64>,
    label: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExample {
    #[serde(default)]
    inputs: BTreeMap<String, f64>,
    expected: Option<f64>,
    expected_low: Option<f64>,
    expected_high: Option<f64>,
    tolerance: f64,
    source: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDiscrepancy {
    source: String,
    #[serde(default)]
    inputs: BTreeMap<String, f64>,
    reported: f64,
    explanation: String,
}

/// Reads and validates one table file.
pub fn load_file(path: &Path) -> Result<RuleSet, CodesError> {
    let text = std::fs::read_to_string(path).map_err(|source| CodesError::Io {
        path: path.to_owned(),
        source,
    })?;
    load_str(path, &text)
}

/// Validates one table given as text; `file` is used in error messages and verdicts.
pub fn load_str(file: &Path, text: &str) -> Result<RuleSet, CodesError> {
    Loader {
        file: file.to_owned(),
        text,
    }
    .load()
}

struct Loader<'a> {
    file: PathBuf,
    text: &'a str,
}

impl Loader<'_> {
    fn at(&self, offset: usize) -> Location {
        Location::at_offset(self.file.clone(), self.text, offset)
    }

    fn toml_error(
        &self,
        err: &toml::de::Error,
        rule: Option<&str>,
        table: Option<&DeTable<'_>>,
        prefix: &str,
    ) -> CodesError {
        let span = err.span();
        let location = span
            .clone()
            .map_or_else(|| Location::file(self.file.clone()), |s| self.at(s.start));
        let key = match (table, span) {
            (Some(t), Some(s)) => key_path(t, &s).map(|k| join_key(prefix, &k)),
            _ => None,
        }
        .or_else(|| (!prefix.is_empty()).then(|| prefix.to_owned()));
        CodesError::Toml {
            location,
            rule: rule.map(str::to_owned),
            key,
            message: err.message().trim().to_owned(),
        }
    }

    fn load(self) -> Result<RuleSet, CodesError> {
        let root = DeTable::parse(self.text).map_err(|e| self.toml_error(&e, None, None, ""))?;
        let root_span = root.span();
        let root = root.into_inner();

        let mut code: Option<(CodeInfo, usize)> = None;
        let mut constants = Vec::new();
        let mut raw_rules = Vec::new();
        for (key, value) in root {
            let key_span = key.span();
            match key.get_ref().as_ref() {
                "code" => code = Some((self.code(value)?, key_span.start)),
                "constants" => constants = self.constants(value)?,
                "rule" => raw_rules = self.raw_rules(value)?,
                other => {
                    return Err(CodesError::Toml {
                        location: self.at(key_span.start),
                        rule: None,
                        key: Some(other.to_owned()),
                        message: format!(
                            "unknown field `{other}`, expected one of `code`, `constants`, `rule`"
                        ),
                    })
                }
            }
        }
        let Some((code, _)) = code else {
            return Err(CodesError::Toml {
                location: self.at(root_span.start),
                rule: None,
                key: Some("code".to_owned()),
                message: "missing table `[code]` (id, title, document, edition)".to_owned(),
            });
        };
        let constant_values: BTreeMap<String, f64> = constants
            .iter()
            .map(|c: &Constant| (c.name.clone(), c.value))
            .collect();

        let mut rules: Vec<Rule> = Vec::new();
        for (raw, start) in raw_rules {
            let rule = self.rule(raw, start, &code, &constant_values)?;
            if let Some(first) = rules.iter().find(|r| r.id == rule.id) {
                return Err(CodesError::DuplicateId {
                    id: rule.id.clone(),
                    location: self.at(start),
                    first: Location {
                        file: self.file.clone(),
                        line: u32::try_from(first.line).ok(),
                        column: None,
                    },
                });
            }
            rules.push(rule);
        }
        Ok(RuleSet {
            code,
            file: self.file.clone(),
            constants,
            rules,
        })
    }

    fn code(&self, value: Spanned<DeValue<'_>>) -> Result<CodeInfo, CodesError> {
        let table = as_table(&value);
        let raw = RawCode::deserialize(ValueDeserializer::from(value.clone()))
            .map_err(|e| self.toml_error(&e, None, table, "code"))?;
        if raw.id.trim().is_empty() || raw.id.contains(char::is_whitespace) {
            return Err(CodesError::File {
                location: self.at(value.span().start),
                key: "code.id".to_owned(),
                problem: Box::new(Problem::Invalid(format!(
                    "code id \"{}\" must be non-empty without spaces",
                    raw.id
                ))),
            });
        }
        Ok(CodeInfo {
            id: raw.id,
            title: raw.title,
            document: raw.document,
            edition: raw.edition,
        })
    }

    fn constants(&self, value: Spanned<DeValue<'_>>) -> Result<Vec<Constant>, CodesError> {
        let span = value.span();
        let DeValue::Table(table) = value.into_inner() else {
            return Err(CodesError::Toml {
                location: self.at(span.start),
                rule: None,
                key: Some("constants".to_owned()),
                message: "`constants` must be a table of `name = { value, unit, description }`"
                    .to_owned(),
            });
        };
        let mut out = Vec::new();
        for (name, entry) in table {
            let name_span = name.span();
            let name = name.get_ref().to_string();
            let prefix = format!("constants.{name}");
            let inner = as_table(&entry);
            let raw = RawConstant::deserialize(ValueDeserializer::from(entry.clone()))
                .map_err(|e| self.toml_error(&e, None, inner, &prefix))?;
            let location = self.at(name_span.start);
            if registry::variable(&name).is_some() {
                return Err(CodesError::File {
                    location,
                    key: prefix,
                    problem: Box::new(Problem::Invalid(format!(
                        "constant `{name}` shadows a context variable"
                    ))),
                });
            }
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(CodesError::File {
                    location,
                    key: prefix,
                    problem: Box::new(Problem::Invalid(format!(
                        "constant name `{name}` must be letters, digits and `_`"
                    ))),
                });
            }
            let Some(unit) = raw.unit.filter(|u| !u.trim().is_empty()) else {
                return Err(CodesError::File {
                    location,
                    key: format!("{prefix}.unit"),
                    problem: Box::new(Problem::ConstantWithoutUnit(name)),
                });
            };
            if !raw.value.is_finite() {
                return Err(CodesError::File {
                    location,
                    key: format!("{prefix}.value"),
                    problem: Box::new(Problem::Invalid("value must be finite".to_owned())),
                });
            }
            out.push(Constant {
                name,
                value: raw.value,
                unit,
                description: raw.description,
            });
        }
        Ok(out)
    }

    fn raw_rules(&self, value: Spanned<DeValue<'_>>) -> Result<Vec<(RawRule, usize)>, CodesError> {
        let span = value.span();
        let DeValue::Array(items) = value.into_inner() else {
            return Err(CodesError::Toml {
                location: self.at(span.start),
                rule: None,
                key: Some("rule".to_owned()),
                message: "`rule` must be an array of tables (`[[rule]]`)".to_owned(),
            });
        };
        let mut out = Vec::new();
        for (index, item) in items.into_iter().enumerate() {
            let start = item.span().start;
            let table = as_table(&item);
            let id = table
                .and_then(|t| t.iter().find(|(k, _)| k.get_ref().as_ref() == "id"))
                .and_then(|(_, v)| v.get_ref().as_str().map(str::to_owned));
            let label = id.clone().unwrap_or_else(|| format!("#{}", index + 1));
            let raw = RawRule::deserialize(ValueDeserializer::from(item.clone()))
                .map_err(|e| self.toml_error(&e, Some(&label), table, ""))?;
            out.push((raw, start));
        }
        Ok(out)
    }

    fn rule(
        &self,
        raw: RawRule,
        start: usize,
        code: &CodeInfo,
        constants: &BTreeMap<String, f64>,
    ) -> Result<Rule, CodesError> {
        let id = raw.id.clone();
        let rule_location = self.at(start);
        let err = |location: Location, key: &str, problem: Problem| CodesError::Rule {
            location,
            rule: id.clone(),
            key: key.to_owned(),
            problem: Box::new(problem),
        };
        if id.trim().is_empty() || id.contains(char::is_whitespace) {
            return Err(err(
                rule_location,
                "id",
                Problem::Invalid(format!("rule id \"{id}\" must be non-empty without spaces")),
            ));
        }
        let Some(kind) = raw.kind.map(Kind::from) else {
            return Err(err(
                rule_location,
                "kind",
                Problem::Invalid(format!(
                    "every rule must declare its kind: one of {} (see codes/README.md)",
                    Kind::ALL.map(|k| format!("\"{k}\"")).join(", ")
                )),
            ));
        };
        let quantity = Quantity::from(raw.quantity);
        let canonical = quantity.unit();
        let unit = match raw.unit {
            None => {
                return Err(err(
                    rule_location,
                    "unit",
                    Problem::MissingUnit {
                        quantity: quantity.id().to_owned(),
                        canonical: canonical.to_owned(),
                    },
                ))
            }
            Some(u) if u != canonical => {
                return Err(err(
                    rule_location,
                    "unit",
                    Problem::UnitMismatch {
                        unit: u,
                        quantity: quantity.id().to_owned(),
                        canonical: canonical.to_owned(),
                    },
                ))
            }
            Some(u) => u,
        };

        // Comparison and formulas.
        let formula = |key: &str, expr: &Spanned<RawExpr>| -> Result<Formula, CodesError> {
            let location = self.at(expr.span().start);
            let f = match expr.get_ref() {
                RawExpr::Number(x) if x.is_finite() => Formula::number(*x),
                RawExpr::Number(x) => {
                    return Err(err(
                        location,
                        key,
                        Problem::Invalid(format!("limit {x} is not finite")),
                    ))
                }
                RawExpr::Formula(s) => {
                    Formula::parse(s).map_err(|e| err(location.clone(), key, e.into()))?
                }
            };
            for name in f.variables() {
                check_variable(name, quantity, constants)
                    .map_err(|p| err(self.at(expr.span().start), key, p))?;
            }
            Ok(f)
        };
        let required = |key: &str, v: &Option<Spanned<RawExpr>>| -> Result<Formula, CodesError> {
            match v {
                Some(expr) => formula(key, expr),
                None => Err(err(
                    rule_location.clone(),
                    key,
                    Problem::Invalid(format!(
                        "compare = \"{}\" needs `{key}`",
                        compare_word(raw.compare)
                    )),
                )),
            }
        };
        let forbid = |key: &str, v: &Option<Spanned<RawExpr>>| -> Result<(), CodesError> {
            match v {
                Some(expr) => Err(err(
                    self.at(expr.span().start),
                    key,
                    Problem::Invalid(format!(
                        "compare = \"{}\" does not use `{key}`",
                        compare_word(raw.compare)
                    )),
                )),
                None => Ok(()),
            }
        };
        let limit = match raw.compare {
            RawCompare::AtMost | RawCompare::AtLeast => {
                forbid("low", &raw.low)?;
                forbid("high", &raw.high)?;
                let f = required("limit", &raw.limit)?;
                if matches!(raw.compare, RawCompare::AtMost) {
                    LimitSpec::AtMost(f)
                } else {
                    LimitSpec::AtLeast(f)
                }
            }
            RawCompare::Within => {
                forbid("limit", &raw.limit)?;
                LimitSpec::Within {
                    low: required("low", &raw.low)?,
                    high: required("high", &raw.high)?,
                }
            }
        };

        // Selectors.
        let mut when = Vec::new();
        for (name, values) in &raw.when {
            let key = format!("when.{name}");
            let location = self.at(values.span().start);
            let Some(sel) = registry::selector(name) else {
                return Err(err(
                    location,
                    &key,
                    Problem::UnknownSelector {
                        name: name.clone(),
                        known: registry::selector_names(),
                    },
                ));
            };
            let values = &values.get_ref().0;
            if values.is_empty() {
                return Err(err(
                    location,
                    &key,
                    Problem::Invalid("empty list of selector values".to_owned()),
                ));
            }
            for v in values {
                if !sel.values.contains(&v.as_str()) {
                    return Err(err(
                        location,
                        &key,
                        Problem::UnknownSelectorValue {
                            selector: name.clone(),
                            value: v.clone(),
                            allowed: sel.values.join(", "),
                        },
                    ));
                }
            }
            when.push(Condition {
                selector: name.clone(),
                values: values.clone(),
            });
        }

        // Validity ranges.
        let mut valid = Vec::new();
        for (i, v) in raw.valid.iter().enumerate() {
            let key = format!("valid[{i}]");
            let location = self.at(v.span().start);
            let r = v.get_ref();
            let var = match registry::variable(&r.var) {
                Some(var) => var,
                None => {
                    return Err(err(
                        location,
                        &key,
                        Problem::UnknownVariable {
                            name: r.var.clone(),
                            known: registry::variable_names(),
                        },
                    ))
                }
            };
            if var.per_band && !quantity.is_spectrum() {
                return Err(err(location, &key, Problem::PerBandVariable(r.var.clone())));
            }
            let bad = match (r.min, r.max) {
                (None, None) => Some("needs `min` or `max`".to_owned()),
                (Some(a), Some(b)) if a > b => Some(format!("min {a} > max {b}")),
                (a, b)
                    if a.is_some_and(|x| !x.is_finite()) || b.is_some_and(|x| !x.is_finite()) =>
                {
                    Some("bounds must be finite".to_owned())
                }
                _ => None,
            };
            if let Some(msg) = bad {
                return Err(err(location, &key, Problem::Invalid(msg)));
            }
            valid.push(ValidRange {
                variable: r.var.clone(),
                unit: var.unit.to_owned(),
                min: r.min,
                max: r.max,
                reason: r.reason.clone(),
                confidence: r.confidence.map(Confidence::from),
            });
        }

        // Bands.
        let mut bands = Vec::new();
        for (i, b) in raw.band.iter().enumerate() {
            let r = b.get_ref();
            if let (Some(l), Some(h)) = (r.low, r.high) {
                if l >= h {
                    return Err(err(
                        self.at(b.span().start),
                        &format!("band[{i}]"),
                        Problem::Invalid(format!("low {l} must be below high {h}")),
                    ));
                }
            }
            bands.push(Band {
                low: r.low,
                high: r.high,
                label: r.label.clone(),
            });
        }

        let mut rule = Rule {
            id: id.clone(),
            code: code.id.clone(),
            file: self.file.clone(),
            line: rule_location.line.map_or(1, |l| l as usize),
            kind,
            quantity,
            unit,
            limit,
            document: raw.document.unwrap_or_else(|| code.document.clone()),
            edition: raw.edition.unwrap_or_else(|| code.edition.clone()),
            clause: raw.clause,
            confidence: raw.confidence.into(),
            description: raw.description,
            notes: raw.notes,
            when,
            valid,
            bands,
            examples: Vec::new(),
            discrepancies: Vec::new(),
            constants: constants.clone(),
        };

        // Probe: the limit must be a finite number at a representative point.
        let probe: BTreeMap<String, f64> = rule
            .formula_variables()
            .into_iter()
            .filter_map(|name| {
                let var = registry::variable(&name)?;
                let x = rule
                    .valid
                    .iter()
                    .filter(|r| r.variable == name)
                    .fold(var.probe, |x, r| r.clamp(x));
                Some((name, x))
            })
            .collect();
        let limit_location = raw
            .limit
            .as_ref()
            .or(raw.low.as_ref())
            .map_or_else(|| rule_location.clone(), |e| self.at(e.span().start));
        let limit_key = if raw.limit.is_some() {
            "limit"
        } else {
            "low/high"
        };
        self.check_limit(&rule, &probe, limit_key, limit_location)?;

        // Examples.
        let mut examples = Vec::new();
        for (i, e) in raw.example.iter().enumerate() {
            let key = format!("example[{i}]");
            let location = self.at(e.span().start);
            let r = e.get_ref();
            self.check_inputs(&rule, &r.inputs, &key, location.clone())?;
            let expected =
                match (&rule.limit, r.expected, r.expected_low, r.expected_high) {
                    (LimitSpec::AtMost(_), Some(x), None, None) => LimitValue::AtMost(x),
                    (LimitSpec::AtLeast(_), Some(x), None, None) => LimitValue::AtLeast(x),
                    (LimitSpec::Within { .. }, None, Some(low), Some(high)) => {
                        LimitValue::Within { low, high }
                    }
                    (LimitSpec::Within { .. }, ..) => return Err(err(
                        location,
                        &key,
                        Problem::Invalid(
                            "a `within` rule's example needs `expected_low` and `expected_high` \
                             (and no `expected`)"
                                .to_owned(),
                        ),
                    )),
                    _ => {
                        return Err(err(
                            location,
                            &key,
                            Problem::Invalid(
                                "a `<=`/`>=` rule's example needs `expected` (and no \
                             `expected_low`/`expected_high`)"
                                    .to_owned(),
                            ),
                        ))
                    }
                };
            if !(r.tolerance >= 0.0 && r.tolerance.is_finite()) {
                return Err(err(
                    location,
                    &format!("{key}.tolerance"),
                    Problem::Invalid("tolerance must be a finite number >= 0".to_owned()),
                ));
            }
            self.check_limit(&rule, &r.inputs, &key, location.clone())?;
            examples.push(Example {
                inputs: r.inputs.clone(),
                expected,
                tolerance: r.tolerance,
                source: r.source.clone(),
                line: location.line.map_or(1, |l| l as usize),
            });
        }
        if examples.is_empty() {
            return Err(err(
                rule_location,
                "example",
                Problem::Invalid(
                    "every rule needs at least one golden `[[rule.example]]`".to_owned(),
                ),
            ));
        }
        rule.examples = examples;

        // Discrepancies.
        for (i, d) in raw.discrepancy.iter().enumerate() {
            let key = format!("discrepancy[{i}]");
            let location = self.at(d.span().start);
            let r = d.get_ref();
            self.check_inputs(&rule, &r.inputs, &key, location.clone())?;
            self.check_limit(&rule, &r.inputs, &key, location)?;
            rule.discrepancies.push(Discrepancy {
                source: r.source.clone(),
                inputs: r.inputs.clone(),
                reported: r.reported,
                explanation: r.explanation.clone(),
            });
        }
        Ok(rule)
    }

    /// Inputs must name known variables and cover every formula variable.
    fn check_inputs(
        &self,
        rule: &Rule,
        inputs: &BTreeMap<String, f64>,
        key: &str,
        location: Location,
    ) -> Result<(), CodesError> {
        let err = |problem| CodesError::Rule {
            location: location.clone(),
            rule: rule.id.clone(),
            key: format!("{key}.inputs"),
            problem: Box::new(problem),
        };
        for name in inputs.keys() {
            check_variable(name, rule.quantity, &BTreeMap::new()).map_err(err)?;
        }
        for name in rule.formula_variables() {
            if !inputs.contains_key(&name) {
                return Err(err(Problem::MissingInput(name)));
            }
        }
        Ok(())
    }

    /// The limit must evaluate to finite numbers, and a range must not be inverted.
    fn check_limit(
        &self,
        rule: &Rule,
        inputs: &BTreeMap<String, f64>,
        key: &str,
        location: Location,
    ) -> Result<(), CodesError> {
        let err = |problem| CodesError::Rule {
            location: location.clone(),
            rule: rule.id.clone(),
            key: key.to_owned(),
            problem: Box::new(problem),
        };
        match rule.limit_at(inputs) {
            Ok(LimitValue::Within { low, high }) if low > high => {
                Err(err(Problem::Invalid(format!(
                    "low {} exceeds high {} at {}",
                    format_number(low),
                    format_number(high),
                    format_inputs(inputs)
                ))))
            }
            Ok(_) => Ok(()),
            Err(cause) => Err(err(Problem::NotFinite {
                at: format_inputs(inputs),
                cause,
            })),
        }
    }
}

fn compare_word(c: RawCompare) -> &'static str {
    match c {
        RawCompare::AtMost => "<=",
        RawCompare::AtLeast => ">=",
        RawCompare::Within => "within",
    }
}

fn check_variable(
    name: &str,
    quantity: Quantity,
    constants: &BTreeMap<String, f64>,
) -> Result<(), Problem> {
    if constants.contains_key(name) {
        return Ok(());
    }
    match registry::variable(name) {
        Some(v) if v.per_band && !quantity.is_spectrum() => {
            Err(Problem::PerBandVariable(name.to_owned()))
        }
        Some(_) => Ok(()),
        None => {
            let mut known = registry::variable_names();
            for c in constants.keys() {
                known.push_str(", ");
                known.push_str(c);
            }
            Err(Problem::UnknownVariable {
                name: name.to_owned(),
                known,
            })
        }
    }
}

fn as_table<'a, 'i>(value: &'a Spanned<DeValue<'i>>) -> Option<&'a DeTable<'i>> {
    match value.get_ref() {
        DeValue::Table(t) => Some(t),
        _ => None,
    }
}

fn join_key(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The dotted key path (with `[i]` for array items) of the innermost key or value whose span
/// contains the error span. Containers are searched even when their own span does not cover the
/// error, because an array of tables (`[[rule.example]]`) has no span of its own that does.
pub(crate) fn key_path(table: &DeTable<'_>, span: &Range<usize>) -> Option<String> {
    for (key, value) in table {
        let name = key.get_ref().to_string();
        if contains(&key.span(), span) {
            return Some(name);
        }
        if let Some(inner) = value_path(value, span) {
            return Some(format!("{name}{inner}"));
        }
    }
    None
}

fn value_path(value: &Spanned<DeValue<'_>>, span: &Range<usize>) -> Option<String> {
    match value.get_ref() {
        DeValue::Table(t) => key_path(t, span)
            .map(|k| format!(".{k}"))
            .or_else(|| contains(&value.span(), span).then(String::new)),
        DeValue::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, item)| value_path(item, span).map(|inner| format!("[{i}]{inner}"))),
        _ => contains(&value.span(), span).then(String::new),
    }
}

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.start < outer.end.max(outer.start + 1)
}

/// All loaded rule sets, in file-name order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Codes {
    /// The rule sets.
    pub sets: Vec<RuleSet>,
}

/// Reads and validates every `*.toml` file in `dir` (not recursive), sorted by file name.
///
/// Rule ids must be unique across all files, and code ids must be unique too.
pub fn load_dir(dir: &Path) -> Result<Codes, CodesError> {
    let entries = std::fs::read_dir(dir).map_err(|source| CodesError::Io {
        path: dir.to_owned(),
        source,
    })?;
    let mut paths = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|source| CodesError::Io {
            path: dir.to_owned(),
            source,
        })?;
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "toml") && path.is_file() {
            paths.push(path);
        }
    }
    if paths.is_empty() {
        return Err(CodesError::NoTables {
            dir: dir.to_owned(),
        });
    }
    paths.sort();
    let sets = paths
        .iter()
        .map(|p| load_file(p))
        .collect::<Result<Vec<_>, _>>()?;
    Codes::from_sets(sets)
}

impl Codes {
    /// The code ids of the loaded sets, in load order, comma-separated (for messages that
    /// say what could have been named).
    #[must_use]
    pub fn ids_text(&self) -> String {
        self.sets
            .iter()
            .map(|s| s.code.id.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Combines rule sets, checking that rule ids and code ids are unique across them.
    pub fn from_sets(sets: Vec<RuleSet>) -> Result<Codes, CodesError> {
        let mut seen: BTreeMap<&str, Location> = BTreeMap::new();
        let mut codes: BTreeMap<&str, &Path> = BTreeMap::new();
        for set in &sets {
            if let Some(first) = codes.insert(&set.code.id, &set.file) {
                return Err(CodesError::DuplicateCode {
                    id: set.code.id.clone(),
                    location: Location::file(set.file.clone()),
                    first: Location::file(first.to_owned()),
                });
            }
            for rule in &set.rules {
                let here = Location {
                    file: rule.file.clone(),
                    line: u32::try_from(rule.line).ok(),
                    column: None,
                };
                if let Some(first) = seen.insert(&rule.id, here.clone()) {
                    return Err(CodesError::DuplicateId {
                        id: rule.id.clone(),
                        location: here,
                        first,
                    });
                }
            }
        }
        Ok(Codes { sets })
    }

    /// Every rule, in file order then rule order.
    pub fn rules(&self) -> impl Iterator<Item = &Rule> {
        self.sets.iter().flat_map(|s| s.rules.iter())
    }

    /// A rule by id.
    #[must_use]
    pub fn rule(&self, id: &str) -> Option<&Rule> {
        self.rules().find(|r| r.id == id)
    }

    /// The rule sets named by `ids` (code id or file stem), in file order; empty `ids` means all.
    pub fn select(&self, ids: &[&str]) -> Result<Vec<&RuleSet>, CodesError> {
        for id in ids {
            if !self.sets.iter().any(|s| set_matches(s, id)) {
                return Err(CodesError::UnknownCode {
                    id: (*id).to_owned(),
                    loaded: self.ids_text(),
                });
            }
        }
        Ok(self
            .sets
            .iter()
            .filter(|s| ids.is_empty() || ids.iter().any(|id| set_matches(s, id)))
            .collect())
    }
}

fn set_matches(set: &RuleSet, id: &str) -> bool {
    set.code.id == id || set.file.file_stem().is_some_and(|s| s == id)
}
