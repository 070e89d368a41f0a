//! The f64 CPU path in SIMD lanes: a group of instances (8 under AVX-512, 4 under AVX2 + FMA,
//! chosen at run time) integrated and
//! evaluated together, one instance per lane, equal to the scalar reference bit for bit.
//!
//! The vectors are `pulp`'s (run-time AVX-512 / AVX2 dispatch); every file walks the same
//! `ModelDescription` and designs as the scalar reference (issue 20; checked lane by lane in
//! `tests/physics/lanes_*.rs` and `tests/lanes_auto.rs`):
//!
//! - [`integrate`]: RK4 over a group ([`run_group`]); [`rk4_stages`]: its stage updates
//!   formed as the right-hand side hands over each derivative.
//! - [`rhs`]: the right-hand side. Its link walk is straight-line code from a `const`
//!   topology table where the description has the model's topology ([`straight`]), else the
//!   generic walk over the links. The body angles' sines come from the kernel of
//!   [`crate::model::small_angle`] that the scalar path shares (generic over `KernelArith`),
//!   the accelerations from the division-free quotient of [`crate::model::quotient`] (equal
//!   to the scalar `/`).
//! - [`road_inputs`]: the corner road lookups; [`road_block`]: those of the midpoints and
//!   step ends, a block of steps ahead, vectorised over time (its AVX-512 window permutes and
//!   transpose in [`road_block_avx512`]); [`road`]: road synthesis.
//! - [`contact`]: the links' contact laws and the bounds of plausibility; [`regime`]: the
//!   regime accumulators.
//! - [`iso`], [`evaluate`]: the ISO channel evaluators and the metric columns.
//! - [`simd`]: one lane vector and cache-line-aligned arrays of them (`CacheAligned`).
//! - For `bench`: [`flops`] (flop counts), [`peak`] (the CPU FMA microkernel), [`stages`]
//!   (stage clocks); [`auto`]: the bench record `--backend auto` chooses by.

pub mod auto;
pub mod contact;
pub mod evaluate;
pub mod flops;
pub mod integrate;
pub mod iso;
pub mod peak;
pub mod regime;
pub mod rhs;
pub mod rk4_stages;
pub mod road;
pub mod road_block;
pub mod road_block_avx512;
pub mod road_inputs;
pub mod simd;
pub mod stages;
pub mod straight;

pub use integrate::{lane_width, run_group, Member};
pub use peak::{measure_cpu_peak, CpuPeak};
pub use stages::{StageSeconds, StageTimes};
