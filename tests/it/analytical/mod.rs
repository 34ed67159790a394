//! Closed-form and independent reference solutions (`spancheck::analytical`) checked
//! against the published benchmarks of `benchmarks.md`.

mod beam_ss_closed_forms;
mod benchmark_1a_single_force_25m;
mod dormand_prince_ode;
mod fryba_moving_force_ss_beam;
mod sprung_mass_cantero_vbi2d;
mod sprung_mass_identities;
mod sprung_mass_yang_yau_1997;
mod train_resonance_cancellation;
mod winkler_infinite_beam;
