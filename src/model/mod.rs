//! The vehicle–occupant model: its data description, right-hand side, controller and
//! linearisation.

pub mod contact;
pub mod controller;
pub mod description;
pub mod eigen;
pub mod linearise;
pub mod passive_scales;
pub mod plausibility;
pub mod quotient;
pub mod rhs;
pub mod small_angle;
pub mod static_load;

pub use contact::{BumpStopsConfig, LinkLaw, Stops, TyreContact};
pub use controller::ControlParams;
pub use description::{ModelDescription, Point, DOF_NAMES, N_CTRL, N_DOF, N_STATE};
pub use linearise::{linearise, LinearModel};
pub use passive_scales::{LinkScale, PassiveScales};
pub use rhs::{rhs, RhsExtras};
pub use static_load::{static_loads, StaticLoads};
