//! Simulation of single instances on the CPU reference path, and the backend interface.

pub mod backend;
pub mod cpu_backend;
pub mod evaluate;
pub mod lanes;
pub mod metrics;
pub mod regime;
pub mod road_columns;
pub mod scenario;
pub mod synthetic_backend;
pub mod vehicle_ode;

pub use backend::{Backend, BackendInfo, Divergence, InstanceOutcome};
pub use cpu_backend::{run_instance_cpu, CpuBackend};
pub use evaluate::InstanceEvaluator;
pub use metrics::{
    metric_count, metric_names, metric_names_cached, Channel, ChannelAt, CornerAccumulators,
    CHANNELS,
};
pub use scenario::{InstanceParams, Scenario};
pub use synthetic_backend::SyntheticBackend;
pub use vehicle_ode::{integrate_instance, road_grid, Sample, VehicleOde};
