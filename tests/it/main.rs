//! spancheck's integration and verification tests, built as one binary.
//!
//! Each verification module opens with its source, the test goal and the tolerance.

mod analytical;
mod assess;
mod calibration;
mod cli;
mod codes;
mod common;
mod deploy;
mod en1991_2;
mod fe_eigen;
mod fe_frequencies;
mod fe_matrices;
mod hostile;
mod impact;
mod inventory_errors;
mod moving_force_limits;
mod report;
mod response_quantities;
mod seed_study;
mod selftest;
mod shard;
mod signal;
mod static_deflection;
mod track_start;
mod train_library;
mod verification_beamdyn_hslm;
mod verification_coach_static;
mod verification_convective;
mod verification_crawl_and_convergence;
mod verification_fryba_moving_force;
mod verification_sprung_mass;
mod verification_three_axle_bogie;
mod verification_vbi2d;
mod verification_winkler;
