//! The report layer: reads a finished run's derived results (`sweep::output::Derived`)
//! and writes `report.md` with its SVG figures. Nothing in `src/sweep/` imports it.
//!
//! - [`markdown`]: `report.md`, its tables and the number format for people.
//! - [`stability`], [`validity`], [`grid_report`], [`iri_report`], [`paper`], [`companion`] (this run beside a companion run of other settings): report sections; [`plots`]: the SVG charts.
//! - [`aggregate_report`]: the report of a run whose rows do not fit the memory budget.
//! - [`mod@write`]: the report of a finished run folder ([`write_report`]), by `run`, `merge`
//!   and `ridesweep report DIR`.

pub mod aggregate_report;
pub mod companion;
pub mod grid_report;
pub mod iri_report;
pub mod markdown;
pub mod paper;
pub mod paper_hours;
pub mod paper_statements;
pub mod plots;
pub mod stability;
pub mod validity;
pub mod write;

pub use write::{write_report, write_report_with};
