//! The report layer: reads a finished run's derived results (`sweep::output::Derived`)
//! and writes `report.md` with its SVG figures. Nothing in `src/sweep/` imports it.
//!
//! - [`markdown`]: `report.md`, its tables and the number format for people.
//! - [`stability`], [`grid_report`], [`paper`]: report sections; [`plots`]: the SVG charts.

pub mod grid_report;
pub mod markdown;
pub mod paper;
pub mod plots;
pub mod stability;
