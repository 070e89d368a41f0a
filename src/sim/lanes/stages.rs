//! Where the CPU path's time goes: road synthesis (wall clock of the batch's parallel
//! synthesis, clocked by the thread that waits for it), and, summed over the threads,
//! integration (RK4, right-hand side, road lookups) and the ISO stage (channel evaluators, corner
//! accumulators). Filled only when a caller asks (the bench's second, timed run, as the
//! shader path's timestamps): the clock reads cost a few percent of a step.

use std::sync::atomic::{AtomicU64, Ordering};

/// Nanoseconds per stage, added by every thread.
#[derive(Debug, Default)]
pub struct StageTimes {
    road_ns: AtomicU64,
    integrate_ns: AtomicU64,
    iso_ns: AtomicU64,
}

/// A snapshot, in seconds (road: wall clock; integrate and ISO: thread time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageSeconds {
    /// Synthesising the batch's unit roads (and their IRI).
    pub road_s: f64,
    /// RK4 steps: right-hand sides and road lookups.
    pub integrate_s: f64,
    /// The ISO evaluators and corner accumulators, per sample.
    pub iso_s: f64,
}

impl StageTimes {
    /// Adds to the road stage.
    pub fn add_road(&self, ns: u64) {
        self.road_ns.fetch_add(ns, Ordering::Relaxed);
    }
    /// Adds to the integration stage.
    pub fn add_integrate(&self, ns: u64) {
        self.integrate_ns.fetch_add(ns, Ordering::Relaxed);
    }
    /// Adds to the ISO stage.
    pub fn add_iso(&self, ns: u64) {
        self.iso_ns.fetch_add(ns, Ordering::Relaxed);
    }
    /// The sums so far.
    pub fn seconds(&self) -> StageSeconds {
        let s = |a: &AtomicU64| a.load(Ordering::Relaxed) as f64 * 1e-9;
        StageSeconds {
            road_s: s(&self.road_ns),
            integrate_s: s(&self.integrate_ns),
            iso_s: s(&self.iso_ns),
        }
    }
}
