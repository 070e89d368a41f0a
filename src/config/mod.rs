//! Configuration files: schema, loading and validation. The layer owns every type a file
//! is read into — the `[sweep]` table's too (`sweep_schema`) — and the ISO 8608 class
//! table a `class` is read through (`road_class`), so it imports nothing above it.

pub mod bounds;
pub mod contact_schema;
pub mod controller_kind;
pub mod load;
pub mod optimize;
pub mod road_class;
pub mod schema;
pub mod sweep_schema;

pub use load::{key_line, load_config, parse_config, validate};
pub use schema::{
    AssessmentConfig, Config, ControllerConfig, ControllerKind, HarmonicPhase, ModelConfig,
    RoadConfig, SimulationConfig, TrackRelation,
};
