//! The vehicle–occupant model: its data description, right-hand side, controller and
//! linearisation.

pub mod controller;
pub mod description;
pub mod eigen;
pub mod linearise;
pub mod passive_scales;
pub mod quotient;
pub mod rhs;
pub mod small_angle;

pub use controller::ControlParams;
pub use description::{ModelDescription, Point, DOF_NAMES, N_CTRL, N_DOF, N_STATE};
pub use linearise::{linearise, LinearModel};
pub use passive_scales::{LinkScale, PassiveScales};
pub use rhs::{rhs, RhsExtras};
