//! The metric columns of a group's instances from their lanes' samples: the lane twin of
//! `sim::evaluate::InstanceEvaluator` (14 ISO channels, the corner accumulators), finished
//! per lane by the same `sim::evaluate::finish_metrics` as every other path.

use pulp::Simd;

use super::iso::{LaneChannel, LaneCoefficients};
use super::regime::LaneRegime;
use super::rhs::LaneExtras;
use super::simd::V;
use crate::iso2631::evaluator::EvaluatorDesign;
use crate::model::N_DOF;
use crate::sim::evaluate::finish_metrics;
use crate::sim::metrics::{CornerAccumulators, CHANNELS};
use crate::sim::regime::RegimeAccumulators;
use crate::sim::{InstanceParams, Scenario};

/// The streaming evaluators of a group's lanes.
///
/// On a cache-line boundary, its vectors first (`repr(C)`: declaration order), so that
/// every vector it reads and writes per sample is one line (`lanes::simd::CacheAligned`).
#[repr(C, align(64))]
pub struct LaneEvaluator<S: Simd> {
    /// Σ value² per quantity (travel, tyre force, actuator force) and corner.
    sum_sq: [[V<S>; 4]; 3],
    /// max |value| per quantity and corner.
    peak: [[V<S>; 4]; 3],
    /// Lift-offs and stop contact (`sim::regime`).
    regime: LaneRegime<S>,
    coeffs: LaneCoefficients<S>,
    channels: Vec<LaneChannel<S>>,
    /// Each channel's (dof, weight) terms (`Channel::terms`).
    terms: Vec<Vec<(usize, f64)>>,
}

impl<S: Simd> LaneEvaluator<S> {
    /// For a group whose lanes share `design`'s rate and weighting (one scenario).
    #[inline(always)]
    pub fn new(simd: S, scn: &Scenario, design: &EvaluatorDesign) -> Self {
        let zero = V::splat(simd, 0.0);
        LaneEvaluator {
            coeffs: LaneCoefficients::new(simd, design),
            channels: (0..CHANNELS.len())
                .map(|_| LaneChannel::new(simd))
                .collect(),
            terms: CHANNELS.iter().map(|c| c.terms(&scn.model)).collect(),
            sum_sq: [[zero; 4]; 3],
            peak: [[zero; 4]; 3],
            // The group's car (one scaled scenario per group): its static loads and stops.
            regime: LaneRegime::new(
                simd,
                RegimeAccumulators::new(scn.static_tyre, scn.model.contact.stops),
            ),
        }
    }

    /// Takes sample `n`: the derivative `dx` (accelerations at `N_DOF..`) and extras at t_n;
    /// `on` marks the lanes inside their metrics window (and alive).
    #[inline(always)]
    pub fn push(&mut self, n: u64, on: S::m64s, dx: &[V<S>], extras: &LaneExtras<S>) {
        let simd = dx[0].simd;
        let ticks = super::iso::Ticks::new(&self.coeffs, n);
        for (ch, terms) in self.channels.iter_mut().zip(&self.terms) {
            // `Iterator::sum` of f64 folds from −0.0: the same here.
            let mut x = V::splat(simd, -0.0);
            for &(d, w) in terms {
                x = x + V::splat(simd, w) * dx[N_DOF + d];
            }
            ch.push_ticks(&self.coeffs, ticks, on, x);
        }
        for (q, vals) in [&extras.travel, &extras.tyre_force, &extras.actuator]
            .into_iter()
            .enumerate()
        {
            for c in 0..4 {
                let v = vals[c];
                let s = self.sum_sq[q][c];
                self.sum_sq[q][c] = s.select_where(on, s + v * v);
                let p = self.peak[q][c];
                self.peak[q][c] = p.select_where(on, p.max(v.abs()));
            }
        }
        self.regime.push(on, &extras.tyre_force, &extras.travel);
    }

    /// Lane l's metric columns after `n_total` samples, `corner_count` of them in its
    /// window, with its own design (its metrics start).
    pub fn finish(
        &self,
        scn: &Scenario,
        p: &InstanceParams,
        l: usize,
        n_total: u64,
        corner_count: u64,
        design: &EvaluatorDesign,
    ) -> Vec<f64> {
        let channels: Vec<_> = self
            .channels
            .iter()
            .map(|ch| ch.finish(l, n_total, design))
            .collect();
        let corners = CornerAccumulators {
            sum_sq: self.sum_sq.map(|q| q.map(|v| v.lane(l))),
            peak: self.peak.map(|q| q.map(|v| v.lane(l))),
            count: corner_count,
            regime: self.regime.lane(l),
        };
        finish_metrics(scn, p, &channels, &corners)
    }
}
