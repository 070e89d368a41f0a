//! Robust design under road uncertainty (`ridesweep optimize`): CMA-ES over controller
//! settings, each generation's population × common roads one backend batch, chance
//! constraints judged with the sweep's intervals, a linear-stability filter before any
//! simulation, an out-of-sample check of the answer, ε-constraint fronts.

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
