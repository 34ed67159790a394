//! Signal metrics (`spancheck::signal`): spectra, irregularity, Sperling, ISO 2631, GB 10070,
//! FTA, deck acceleration, resonance.

pub mod common;
mod signal_deck;
mod signal_filter_bands;
mod signal_fta;
mod signal_gb10070;
mod signal_irregularity;
mod signal_iso2631;
mod signal_profile;
mod signal_resonance;
mod signal_robustness;
mod signal_spectrum;
mod signal_sperling;
mod signal_stats;
