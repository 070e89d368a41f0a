//! Simulation of single instances on the CPU reference path.

pub mod metrics;
pub mod scenario;
pub mod vehicle_ode;

pub use metrics::{CornerAccumulators, CHANNELS};
pub use scenario::{InstanceParams, Scenario};
pub use vehicle_ode::{integrate_instance, road_grid, Sample, VehicleOde};
