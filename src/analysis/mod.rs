//! Linear analysis of the linearised model: natural frequencies and eigenvalues
//! ([`modes`]), the parameter sanity report ([`sanity`]), frequency responses to the road
//! ([`freq_response`]), 1/3-octave band integration ([`bands`]), the exact steady-state
//! response to one seeded road ([`steady_state`]), the CSV/SVG files of `ridesweep freq`
//! ([`freq_report`]) and the SVG charts ([`plots`]). The second-order matrices M, C, K come
//! from the linearisation itself ([`mechanics`]). The occupant's biodynamic responses against
//! the published references are in [`biodynamics`] (files: [`biodynamics_report`]).
//!
//! These are the fast, exact answers for a stationary road that the time-domain Monte Carlo
//! sweep is checked against (`tests/physics/analysis_crosscheck.rs`).

pub mod bands;
pub mod biodynamics;
pub mod biodynamics_plots;
pub mod biodynamics_refs;
pub mod biodynamics_report;
pub mod freq_report;
pub mod freq_response;
pub mod mechanics;
pub mod modes;
pub mod plots;
pub mod sanity;
pub mod steady_state;

pub use freq_report::{FreqResults, FreqSetup};
pub use freq_response::{FreqModel, RoadInput};
pub use mechanics::{mechanical_matrices, MechanicalMatrices};
pub use modes::{modal_report, ModalReport};
pub use sanity::{sanity_report, SanityReport};
