//! Limit formulas: parsed and evaluated by `evalexpr`, never by hand-written code.
//!
//! A formula is a string such as `min(0.15 + 8.0/(6.0 + L_m), 1.0)`. Parsing checks, once:
//! - the syntax (evalexpr's own parser);
//! - that every function is on a small allow-list (arithmetic, `min`, `max`, `if`, `math::*`);
//! - that no number is written as an integer literal, because evalexpr evaluates integer
//!   arithmetic exactly (`1/2` is `0`), a trap in a limit formula;
//! - that nothing is assigned.
//!
//! Which variable names are allowed is decided by the caller ([`Formula::variables`]).

use std::collections::BTreeMap;
use std::fmt;

use evalexpr::{
    build_operator_tree, ContextWithMutableVariables, DefaultNumericTypes, HashMapContext, Node,
    Operator, Value,
};

/// Functions a formula may call.
pub const ALLOWED_FUNCTIONS: &[&str] = &[
    "min",
    "max",
    "if",
    "math::sqrt",
    "math::exp",
    "math::ln",
    "math::log10",
    "math::pow",
    "math::abs",
];

/// Why a formula could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FormulaError {
    /// evalexpr rejected the text.
    #[error("syntax error in formula `{formula}` ({cause})")]
    Syntax {
        /// The formula text.
        formula: String,
        /// evalexpr's message.
        cause: String,
    },
    /// A function outside [`ALLOWED_FUNCTIONS`].
    #[error("formula `{formula}` calls unknown function `{function}` (allowed: {})", ALLOWED_FUNCTIONS.join(", "))]
    UnknownFunction {
        /// The formula text.
        formula: String,
        /// The function name.
        function: String,
    },
    /// An integer literal, which evalexpr would evaluate with integer arithmetic.
    #[error(
        "formula `{formula}` contains the integer literal {literal}; write {literal}.0 \
         (evalexpr divides integers exactly, so 1/2 = 0)"
    )]
    IntegerLiteral {
        /// The formula text.
        formula: String,
        /// The literal.
        literal: String,
    },
    /// An assignment or a non-numeric constant.
    #[error("formula `{formula}` is not a plain expression ({what})")]
    NotAnExpression {
        /// The formula text.
        formula: String,
        /// What was found.
        what: String,
    },
}

/// Why a parsed formula could not be evaluated to a number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// A variable the formula uses has no value.
    #[error("variable {0} is not set")]
    MissingVariable(String),
    /// evalexpr failed (wrong argument type, a boolean result where a number was expected...).
    #[error("{0}")]
    Eval(String),
    /// The result is not a number.
    #[error("result is not a number ({0})")]
    NotANumber(String),
    /// The result is NaN or infinite.
    #[error("result is not finite ({0})")]
    NotFinite(f64),
}

/// A parsed limit formula, or a plain number.
#[derive(Debug, Clone)]
pub struct Formula {
    source: String,
    node: Option<Node<DefaultNumericTypes>>,
    constant: f64,
    variables: Vec<String>,
}

impl PartialEq for Formula {
    fn eq(&self, other: &Self) -> bool {
        self.source == other.source
    }
}

impl Formula {
    /// A constant limit (a TOML number).
    #[must_use]
    pub fn number(value: f64) -> Formula {
        Formula {
            source: format_number(value),
            node: None,
            constant: value,
            variables: Vec::new(),
        }
    }

    /// Parses and lints a formula string.
    pub fn parse(source: &str) -> Result<Formula, FormulaError> {
        let node = build_operator_tree::<DefaultNumericTypes>(source).map_err(|e| {
            FormulaError::Syntax {
                formula: source.to_owned(),
                cause: e.to_string(),
            }
        })?;
        let mut variables: Vec<String> = Vec::new();
        for n in node.iter() {
            match n.operator() {
                Operator::FunctionIdentifier { identifier }
                    if !ALLOWED_FUNCTIONS.contains(&identifier.as_str()) =>
                {
                    return Err(FormulaError::UnknownFunction {
                        formula: source.to_owned(),
                        function: identifier.clone(),
                    });
                }
                Operator::Const { value } => match value {
                    Value::Int(i) => {
                        return Err(FormulaError::IntegerLiteral {
                            formula: source.to_owned(),
                            literal: i.to_string(),
                        })
                    }
                    Value::Float(_) | Value::Boolean(_) | Value::Empty => {}
                    other => {
                        return Err(FormulaError::NotAnExpression {
                            formula: source.to_owned(),
                            what: format!("constant {other}"),
                        })
                    }
                },
                Operator::VariableIdentifierRead { identifier }
                    if !variables.contains(identifier) =>
                {
                    variables.push(identifier.clone());
                }
                Operator::VariableIdentifierWrite { identifier } => {
                    return Err(FormulaError::NotAnExpression {
                        formula: source.to_owned(),
                        what: format!("assignment to `{identifier}`"),
                    })
                }
                Operator::Chain => {
                    return Err(FormulaError::NotAnExpression {
                        formula: source.to_owned(),
                        what: "`;` chain".to_owned(),
                    })
                }
                _ => {}
            }
        }
        Ok(Formula {
            source: source.to_owned(),
            node: Some(node),
            constant: f64::NAN,
            variables,
        })
    }

    /// The formula as written (a number is shown in its shortest form).
    #[must_use]
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The variable names the formula reads, in order of first use.
    #[must_use]
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// True for a plain number.
    #[must_use]
    pub fn is_constant(&self) -> bool {
        self.node.is_none()
    }

    /// Evaluates the formula with the given variable values; the result must be finite.
    pub fn eval(&self, values: &BTreeMap<String, f64>) -> Result<f64, EvalError> {
        let Some(node) = &self.node else {
            return Ok(self.constant);
        };
        let mut context = HashMapContext::<DefaultNumericTypes>::new();
        for name in &self.variables {
            let value = values
                .get(name)
                .ok_or_else(|| EvalError::MissingVariable(name.clone()))?;
            context
                .set_value(name.clone(), Value::Float(*value))
                .map_err(|e| EvalError::Eval(e.to_string()))?;
        }
        let result = node
            .eval_with_context(&context)
            .map_err(|e| EvalError::Eval(e.to_string()))?;
        let number = match result {
            Value::Float(x) => x,
            // Integer results are impossible without integer literals, but stay exact if any.
            Value::Int(i) => i as f64,
            other => return Err(EvalError::NotANumber(other.to_string())),
        };
        if number.is_finite() {
            Ok(number)
        } else {
            Err(EvalError::NotFinite(number))
        }
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.source)
    }
}

/// Shortest round-trip form of a number, e.g. `0.3`, `65`.
#[must_use]
pub fn format_number(value: f64) -> String {
    format!("{value}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(pairs: &[(&str, f64)]) -> BTreeMap<String, f64> {
        pairs.iter().map(|(k, v)| ((*k).to_owned(), *v)).collect()
    }

    #[test]
    fn evaluates_rdso_cda() {
        let f = Formula::parse("min(0.15 + 8.0/(6.0 + L_m), 1.0)").unwrap();
        assert_eq!(f.variables(), ["L_m"]);
        let got = f.eval(&vars(&[("L_m", 19.4)])).unwrap();
        assert!((got - (0.15 + 8.0 / 25.4)).abs() < 1e-12);
        assert_eq!(f.eval(&vars(&[("L_m", 2.0)])).unwrap(), 1.0);
    }

    #[test]
    fn rejects_integer_literals_and_unknown_functions() {
        assert!(matches!(
            Formula::parse("1/2 + L_m"),
            Err(FormulaError::IntegerLiteral { .. })
        ));
        assert!(matches!(
            Formula::parse("sqrt(L_m)"),
            Err(FormulaError::UnknownFunction { .. })
        ));
        assert!(matches!(
            Formula::parse("0.15 + (8.0/"),
            Err(FormulaError::Syntax { .. })
        ));
        assert!(matches!(
            Formula::parse("a = 3.0"),
            Err(FormulaError::NotAnExpression { .. })
        ));
    }

    #[test]
    fn if_negative_exponent_and_boolean_results() {
        let f = Formula::parse("if(L_m <= 20.0, 80.0/L_m, 23.58*L_m^(-0.592))").unwrap();
        assert!((f.eval(&vars(&[("L_m", 10.0)])).unwrap() - 8.0).abs() < 1e-12);
        let x = f.eval(&vars(&[("L_m", 50.0)])).unwrap();
        assert!((x - 23.58 * 50f64.powf(-0.592)).abs() < 1e-12);
        let b = Formula::parse("L_m > 3.0").unwrap();
        assert!(matches!(
            b.eval(&vars(&[("L_m", 4.0)])),
            Err(EvalError::NotANumber(_))
        ));
        let missing = Formula::parse("L_m + v_kmh").unwrap();
        assert_eq!(
            missing.eval(&vars(&[("L_m", 4.0)])),
            Err(EvalError::MissingVariable("v_kmh".into()))
        );
    }
}
