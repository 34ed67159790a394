//! The rule tables' golden examples, one row per table.

use super::{Case, Row, Subject, Tolerance};
use crate::codes::rule::format_inputs;

pub(super) const GOLDEN: Case = Case {
    id: "GOLDEN",
    title: "Golden examples of the rule tables (codes/*.toml)",
    subject: Subject::Rules,
    about: "Every `[[rule.example]]` of every table is evaluated with the rule's limit formula \
            (the same evaluation `assess` uses) and compared with its expected value, each \
            worked by hand from the clause it cites, within the example's own absolute \
            tolerance. One row per table: the example with the largest difference relative \
            to its tolerance (all of them must hold). `spancheck codes check` runs the same \
            examples and lists each failure; tests: `tests/it/codes/`.",
    compute: |inputs| {
        let mut rows = Vec::new();
        for set in &inputs.codes.sets {
            let file = set.file.file_name().map_or_else(
                || set.file.display().to_string(),
                |f| f.to_string_lossy().into_owned(),
            );
            let mut n = 0;
            // (difference / tolerance, rule id, inputs, expected, got, tolerance, unit)
            let mut worst: Option<(f64, &str, String, f64, f64, f64, &str)> = None;
            for rule in &set.rules {
                for ex in &rule.examples {
                    n += 1;
                    let expected = ex.expected.bounds();
                    let got = rule
                        .limit_at(&ex.inputs)
                        .map_or_else(|_| vec![f64::NAN; expected.len()], |g| g.bounds());
                    for (e, g) in expected.iter().zip(&got) {
                        let d = (g - e).abs();
                        // Examples with tolerance 0 must hold exactly.
                        let score = if d.is_nan() || (d > 0.0 && ex.tolerance == 0.0) {
                            f64::INFINITY
                        } else if d == 0.0 {
                            0.0
                        } else {
                            d / ex.tolerance
                        };
                        if worst.as_ref().is_none_or(|w| score > w.0) {
                            worst = Some((
                                score,
                                &rule.id,
                                format_inputs(&ex.inputs),
                                *e,
                                *g,
                                ex.tolerance,
                                &rule.unit,
                            ));
                        }
                    }
                }
            }
            if let Some((_, id, at, expected, got, tol, unit)) = worst {
                rows.push(Row::new(
                    format!("GOLDEN/{}", set.code.id),
                    format!(
                        "{file}: {n} example{}; largest difference: {id} at {at}",
                        if n == 1 { "" } else { "s" }
                    ),
                    "worked example of the cited clause",
                    (expected, got),
                    unit,
                    Tolerance::abs(tol),
                ));
            }
        }
        Ok(rows)
    },
};
