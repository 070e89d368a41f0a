//! Road profiles: the counter-based generator, the spectrum, the exact profile and its
//! sampled grid.

pub mod grid;
pub mod iri;
pub mod measured;
pub mod profile;
pub mod rng;
pub mod spectrum;

pub use grid::{corner_inputs, RoadGrid, CORNER_TRACK};
pub use measured::MeasuredProfile;
pub use profile::{PhaseTable, RoadModel};
pub use spectrum::RoadSpectrum;
