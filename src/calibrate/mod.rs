//! Calibration of the occupant (and seat cushion) against the published seated-body
//! responses (issue 8): which parameters may change ([`groups`]), what is minimised
//! ([`residuals`]: against ISO 5982 and Fairley & Griffin), the bounded Levenberg–Marquardt
//! fit ([`fit`], crate `levenberg-marquardt`) and the config overlay it writes
//! ([`overlay`]). The responses themselves are [`crate::analysis::biodynamics`]'s.

pub mod fit;
pub mod groups;
pub mod overlay;
pub mod residuals;

pub use fit::{calibrate, Calibration, Start, SwapChoice};
pub use groups::{Group, Scales};
