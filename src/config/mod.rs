//! Configuration files: schema, loading and validation.

pub mod bounds;
pub mod load;
pub mod schema;

pub use load::{key_line, load_config, parse_config, validate};
pub use schema::{
    AssessmentConfig, Config, ControllerConfig, ControllerKind, HarmonicPhase, ModelConfig,
    RoadConfig, SimulationConfig, TrackRelation,
};
