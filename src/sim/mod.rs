//! Simulation of single instances on the CPU reference path, and the backend interface.

pub mod backend;
pub mod metrics;
pub mod scenario;
pub mod vehicle_ode;

pub use backend::{Backend, BackendInfo, Divergence, InstanceOutcome};
pub use metrics::{metric_names, CornerAccumulators, CHANNELS};
pub use scenario::{InstanceParams, Scenario};
pub use vehicle_ode::{integrate_instance, road_grid, Sample, VehicleOde};
