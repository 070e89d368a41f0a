//! The f64 CPU path in SIMD lanes: a group of instances (8 under AVX-512, 4 under AVX2 + FMA,
//! chosen at run time) integrated and
//! evaluated together, one instance per lane, equal to the scalar reference bit for bit.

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
