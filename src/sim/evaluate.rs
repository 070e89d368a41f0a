//! Turns an instance's stream of samples into its metric columns ([`metric_names`] order),
//! with constant memory: the CPU twin of the metric accumulation inside the GPU kernel.

use super::metrics::{metric_names, CornerAccumulators, BAND_LABELS, CHANNELS, CHANNEL_SCALARS};
use super::scenario::{InstanceParams, Scenario};
use super::vehicle_ode::Sample;

/// Streaming evaluator of one instance.
pub struct InstanceEvaluator {
    start_step: u64,
    sum_sq: [f64; CHANNELS.len()],
    count: u64,
    corners: CornerAccumulators,
}

impl InstanceEvaluator {
    /// For instance `p` of scenario `scn` (the metrics window starts at `scn.metrics_start`).
    pub fn new(scn: &Scenario, p: &InstanceParams) -> Self {
        InstanceEvaluator {
            start_step: (scn.metrics_start(p.speed) / scn.dt).ceil() as u64,
            sum_sq: [0.0; CHANNELS.len()],
            count: 0,
            corners: CornerAccumulators::default(),
        }
    }

    /// Consumes the sample at t_n.
    #[inline]
    pub fn push(&mut self, s: &Sample) {
        if s.step < self.start_step {
            return;
        }
        for (i, &(_, dof)) in CHANNELS.iter().enumerate() {
            let a = s.accel(dof);
            self.sum_sq[i] += a * a;
        }
        self.count += 1;
        self.corners
            .push([&s.extras.travel, &s.extras.tyre_force, &s.extras.actuator]);
    }

    /// The metric columns.
    pub fn finish(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(metric_names().len());
        for i in 0..CHANNELS.len() {
            let rms = (self.sum_sq[i] / self.count.max(1) as f64).sqrt();
            out.push(rms);
            out.extend(std::iter::repeat_n(0.0, CHANNEL_SCALARS.len() - 1));
            out.extend(std::iter::repeat_n(0.0, BAND_LABELS.len()));
        }
        out.extend([0.0; 3]);
        for q in 0..3 {
            for c in 0..4 {
                out.push(self.corners.rms(q, c));
                out.push(self.corners.peak[q][c]);
            }
        }
        out
    }
}
