//! Integration tests of the `codes` module: one binary, one module per concern.
//!
//! - `tables`: one test per shipped rule file, driven by `tests/fixtures/codes/cases/<file>.toml`
//!   (context + metrics → expected verdicts).
//! - `malformed`: each malformed table gives the expected error naming file, rule and key.
//! - `check`: `check_dir` on the shipped tables and on an edited copy; `list` output.

pub mod check;
pub mod fixture;
pub mod malformed;
pub mod tables;
