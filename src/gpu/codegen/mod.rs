//! The WGSL the generator writes, by what it generates (each piece is spliced into a stage
//! template at its `#generated NAME` line by `gpu::shader_source`):
//!
//! - `rhs.rs`: the model's right-hand side `model_rhs` and the unrolled state helpers, from
//!   the [`crate::model::ModelDescription`] (`chains.rs`: the occupant chain's relative
//!   coordinates; `points.rs`: point expressions and force terms), for `integrate.wgsl` and
//!   `probe_rhs.wgsl`;
//! - `accumulate.rs`: the integrate stage's corner accumulators and channel accelerations
//!   (`integrate.wgsl`);
//! - `iso_eval.rs`: the ISO stage's phases — `IsoChannel`, the front `iso_run` and the band
//!   pyramid's levels 1 … 6 (`iso_writer.rs`: the straight-line filter sections they are
//!   made of), for `iso_eval.wgsl`;
//! - `emit.rs`: literals and other text helpers every generator shares; `flops.rs`: flop
//!   counts; `generate.rs`: all of them together ([`generate`]).

mod accumulate;
mod chains;
mod emit;
mod flops;
mod generate;
mod iso_eval;
mod iso_writer;
mod points;
mod rhs;

pub use emit::{count_flops, lit};
pub use flops::{CONTROLLER_FLOPS, ROAD_LOOKUP_FLOPS};
pub use generate::{generate, GeneratedWgsl};
