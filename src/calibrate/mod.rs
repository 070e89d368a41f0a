//! Calibration of the occupant (and seat cushion) against the published seated-body
//! responses (issue 8): which parameters may change ([`groups`]), what is minimised
//! ([`residuals`]), the bounded Levenberg–Marquardt fit ([`fit`]) and the config overlay it
//! writes ([`overlay`]).

pub mod fit;
pub mod groups;
pub mod overlay;
pub mod residuals;

pub use fit::{calibrate, Calibration, Start, SwapChoice};
pub use groups::{Group, Scales};
