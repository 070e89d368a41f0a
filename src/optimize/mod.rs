//! Robust design under road uncertainty (`ridesweep optimize`): CMA-ES over controller
//! settings, each generation's population × common roads one backend batch, chance
//! constraints judged with the sweep's intervals, a linear-stability filter before any
//! simulation, an out-of-sample check of the answer, ε-constraint fronts.
//!
//! - [`space`]: the design space and its unit cube; [`columns`]: metric columns and corner
//!   maxima; [`risk`]: risk measures and their intervals.
//! - [`ask_tell`]: CMA-ES ask/tell by deterministic replay of the `cmaes` crate;
//!   [`evaluate`]: one generation's stability filter, batch and judgement; [`search`],
//!   [`history`]: the search loop with common roads, growing road sets and resume.
//! - [`check`]: the out-of-sample check; [`validity`]: which regime each checked design ran in; [`front`]: ε-constraint fronts; [`resonance`]:
//!   closed-loop modes against the road's harmonic.
//! - [`validate`]: the config's `[sweep]` and `[optimize]` tables loaded and checked together
//!   (the `[optimize]` schema is `config/optimize.rs`); [`driver`], [`outputs`], [`report`],
//!   [`plots`]: the folder and its files.

pub mod ask_tell;
pub mod check;
pub mod columns;
pub mod driver;
pub mod evaluate;
pub mod front;
pub mod history;
pub mod outputs;
pub mod plots;
pub mod report;
pub mod resonance;
pub mod risk;
pub mod search;
pub mod space;
pub mod validate;
pub mod validity;

pub use driver::{optimize, Options, Results};
pub use front::FrontSpec;
pub use search::STOP_AFTER_ENV;
pub use validate::{load, Loaded};
