//! Time integration: fixed-step RK4 and its stability limit.

pub mod rk4;
pub mod stability;

pub use rk4::{OdeModel, Rk4};
pub use stability::{max_stable_step, rk4_step_limit};
