//! The vehicle–occupant model: its data description, right-hand side, controller and
//! linearisation.
//!
//! - [`description`]: the model **defined once, as data** (degrees of freedom, points,
//!   links), which the CPU right-hand side, the linearisation and the WGSL generator walk.
//! - [`mod@rhs`]: the CPU (f64) right-hand side; [`controller`]: the sliding-mode controller and
//!   the distribution of its forces to the corners; [`passive_scales`]: the per-instance
//!   factors on the passive suspension and seat that the description's links are marked for.
//! - [`contact`]: the links' contact laws (unilateral tyres, bump stops); [`static_load`]:
//!   the static solve and the constructors that set the tyres' preloads from it;
//!   [`plausibility`]: the bounds of plausibility.
//! - [`small_angle`]: the body angles' sin and cos, one kernel for the scalar and the lane
//!   path; [`quotient`]: the lane path's division-free g / m, equal to the scalar `/`.
//! - [`mod@linearise`]: the linearisation about rest; [`eigen`]: its eigenvalues.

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
