//! Road profiles: the counter-based generator, the spectrum and the sampled profile.

pub mod rng;
