//! Configuration files: schema, loading and validation. The layer owns every type a file
//! is read into — the `[sweep]` table's too (`sweep_schema`) — and the ISO 8608 class
//! table a `class` is read through (`road_class`), so it imports nothing above it.
//!
//! - [`schema`]: one struct per TOML section, every parameter with its unit, default and
//!   reason; [`contact_schema`]: the contact choices of `[model]`; [`sweep_schema`]: the
//!   `[sweep]` table's, which the sweep names `sweep::config`; [`optimize`]: the
//!   `[optimize]` table's; [`controller_kind`]: the controller kind that `[controller]` and
//!   each `[[sweep.scenario]]` name.
//! - [`road_class`]: the ISO 8608 class table and C ↔ Gd(n0), re-exported by
//!   `road::spectrum`.
//! - [`load`]: loading and validation (every error names the file, the key and the line);
//!   [`bounds`]: the range of values a vehicle and its occupant can have.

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
