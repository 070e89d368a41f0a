//! Which controller drives the actuators: named by the `[controller]` table
//! (`schema::ControllerConfig`) and by each `[[sweep.scenario]]` (`sweep_schema`), so it
//! is a file of its own that both import (`schema` re-exports it, where it always was).

use serde::{Deserialize, Serialize};

/// Which controller drives the actuators.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// No actuator force: the passive suspension.
    #[default]
    Passive,
    /// The paper's sliding-mode controller (eqs. 19–21).
    SlidingMode,
}
