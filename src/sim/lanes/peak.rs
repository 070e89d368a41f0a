//! The CPU's f64 FMA throughput on all cores, measured with a microkernel: the peak the
//! bench compares the lane path with (the twin of `gpu::peak` for the shader path), measured
//! rather than assumed from a clock and a pipe count.
//!
//! Each rayon thread runs [`PEAK_CHAINS`] independent FMA chains of one vector each
//! (acc = acc·m + c): enough chains to cover the FMA latency (4 cycles) times the pipes (2)
//! on current x86 cores, so the loop is bound by FMA throughput alone.

use pulp::{Simd, WithSimd};
use rayon::prelude::*;
use std::time::Instant;

use super::simd::lanes;

/// Independent FMA chains per thread.
pub const PEAK_CHAINS: usize = 12;
/// Iterations per measurement and thread (about 0.1 s at 2 GHz with 4 lanes, 37 ms at
/// 3.2 GHz with 8).
pub const PEAK_ITERATIONS: u64 = 20_000_000;

/// Timed repetitions, the best kept, after one untimed: measured at a process's start, three
/// repetitions with no warm-up read 1.63–2.06·10¹¹ flop/s on the 2-core development machine
/// (six processes), the low ones while the cores were still leaving idle or were lent to
/// another tenant; this many read within a few per cent of each other (issue 20's record).
pub const PEAK_REPETITIONS: usize = 7;

/// The measured f64 peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CpuPeak {
    /// Best f64 throughput of the repetitions, flop/s (an FMA counted as 2).
    pub flops: f64,
    /// Threads that ran the kernel (rayon's, all cores by default).
    pub threads: usize,
    /// f64 lanes per vector of the instruction set used (4: AVX2 + FMA).
    pub lanes: usize,
    /// Seconds of the best repetition.
    pub seconds: f64,
}

struct Kernel {
    iterations: u64,
}

impl WithSimd for Kernel {
    type Output = (f64, usize);
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> (f64, usize) {
        // Opaque constants: the optimiser must not see through the chains.
        let m = simd.splat_f64s(std::hint::black_box(0.999_999_9));
        let c = simd.splat_f64s(std::hint::black_box(1e-7));
        let iterations = std::hint::black_box(self.iterations);
        let mut acc = [simd.splat_f64s(1.0); PEAK_CHAINS];
        for _ in 0..iterations {
            for a in acc.iter_mut() {
                *a = simd.mul_add_f64s(*a, m, c);
            }
        }
        // The sum keeps the chains alive (and near 1: no denormals, no overflow).
        let mut sum = 0.0;
        for a in std::hint::black_box(acc) {
            sum += simd.reduce_sum_f64s(a);
        }
        (sum, lanes::<S>())
    }
}

/// Measures the peak: one untimed run, then [`PEAK_REPETITIONS`] on every rayon thread, the
/// best kept.
pub fn measure_cpu_peak() -> CpuPeak {
    let threads = rayon::current_num_threads();
    let mut best = CpuPeak {
        flops: 0.0,
        threads,
        lanes: 1,
        seconds: 0.0,
    };
    for rep in 0..=PEAK_REPETITIONS {
        let t0 = Instant::now();
        let runs: Vec<(f64, usize)> = (0..threads)
            .into_par_iter()
            .map(|_| {
                pulp::Arch::new().dispatch(Kernel {
                    iterations: PEAK_ITERATIONS,
                })
            })
            .collect();
        let seconds = t0.elapsed().as_secs_f64();
        let lanes = runs.first().map_or(1, |r| r.1);
        assert!(runs.iter().all(|r| r.0.is_finite()));
        let flops = (threads as u64 * PEAK_ITERATIONS * PEAK_CHAINS as u64 * lanes as u64 * 2)
            as f64
            / seconds;
        // Repetition 0 only wakes the cores.
        if rep > 0 && flops > best.flops {
            best = CpuPeak {
                flops,
                threads,
                lanes,
                seconds,
            };
        }
    }
    best
}
