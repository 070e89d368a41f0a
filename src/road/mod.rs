//! Road profiles: the counter-based generator, the spectrum, the exact profile and its
//! sampled grid.
//!
//! - [`rng`]: the counter-based generator rs-hash32, the project's one random source.
//! - [`spectrum`]: the PSD, its variance D0 and the harmonics (naming the config layer's
//!   ISO 8608 class table).
//! - [`profile`]: the road as a pure function of (seed, track, distance), with fixed-point
//!   phases.
//! - [`grid`]: the sampled grid and its Catmull–Rom lookup; [`measured`]: measured profiles
//!   read and resampled onto that grid.
//! - [`iri`]: the International Roughness Index of a track.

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
