//! Simulation of single instances on the CPU reference path, and the backend interface.
//!
//! - [`scenario`]: a config compiled into a [`Scenario`], and [`InstanceParams`] (what a
//!   sweep varies).
//! - [`backend`]: the [`Backend`] trait; [`cpu_backend`]: the CPU backend (lane groups on all
//!   cores, [`lanes`], and the scalar one-instance path they are checked against);
//!   [`vehicle_ode`]: the model on one road and the loop that integrates one instance;
//!   [`synthetic_backend`]: the rehearsal backend (`--backend synthetic`: closed-form rows,
//!   not physics, for runs at 10⁵…10⁸ instances and statistics with known answers).
//! - [`metrics`]: the metric columns (channels are linear combinations of DOF
//!   accelerations: the `floor` channel is the body at the seat mount); [`evaluate`]: their
//!   streaming evaluation; [`road_columns`]: the road columns (IRI); [`regime`]: the regime
//!   columns (lift-off, stop contact, DLC).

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
