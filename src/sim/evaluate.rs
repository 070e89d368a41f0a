//! Turns an instance's stream of samples into its metric columns ([`metric_names`] order),
//! with constant memory: the CPU twin of the metric accumulation inside the GPU kernel.
//! Both paths end in [`finish_metrics`], so the columns are computed by one piece of code.

pub use super::metrics::SEAT_CHANNEL;
use super::metrics::{CornerAccumulators, CHANNELS, FLOOR_CHANNEL};
use super::regime::{regime_columns, RegimeAccumulators};
use super::road_columns::road_iri;
use super::scenario::{InstanceParams, Scenario};
use super::vehicle_ode::Sample;
use crate::error::Result;
use crate::iso2631::exposure::{eu_exposure_of, seat_value_pct};
use crate::iso2631::{
    fdp_allowed_exposure, fdp_boundary_ratio, health_zone, motion_sickness_percent,
    AssessmentLimits, ChannelMetrics, Evaluator, EvaluatorConfig, EvaluatorDesign, FdpCriterion,
    HealthZone, Weighting,
};

/// The ISO 2631 evaluator design of an instance: Wk (seated, vertical) at the simulation's
/// rate, metrics from the scenario's metrics start at this instance's speed.
pub fn evaluator_design(scn: &Scenario, p: &InstanceParams) -> Result<EvaluatorDesign> {
    scn.check_window(p.speed)?;
    EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: 1.0 / scn.dt,
        weighting: Weighting::Wk,
        start_s: scn.metrics_start(p.speed),
    })
}

/// Streaming evaluator of one instance.
pub struct InstanceEvaluator {
    design: EvaluatorDesign,
    channels: Vec<Evaluator<f64>>,
    start_step: u64,
    corners: CornerAccumulators,
    params: InstanceParams,
    /// Each channel's (dof, weight) terms ([`super::metrics::Channel::terms`]).
    terms: Vec<Vec<(usize, f64)>>,
}

impl InstanceEvaluator {
    /// For instance `p` of scenario `scn`.
    pub fn new(scn: &Scenario, p: &InstanceParams) -> Result<Self> {
        let design = evaluator_design(scn, p)?;
        Ok(InstanceEvaluator {
            channels: (0..CHANNELS.len())
                .map(|_| Evaluator::new(&design))
                .collect(),
            start_step: design.start_index(),
            design,
            corners: CornerAccumulators::new(RegimeAccumulators::new(
                scn.tyre_static_loads(&p.passive),
                scn.model.contact.stops,
            )),
            params: *p,
            terms: CHANNELS.iter().map(|c| c.terms(&scn.model)).collect(),
        })
    }

    /// Consumes the sample at t_n (samples must arrive in step order from n = 0).
    #[inline]
    pub fn push(&mut self, s: &Sample) {
        for (ev, terms) in self.channels.iter_mut().zip(&self.terms) {
            ev.push(terms.iter().map(|&(d, w)| w * s.accel(d)).sum());
        }
        if s.step >= self.start_step {
            self.corners
                .push([&s.extras.travel, &s.extras.tyre_force, &s.extras.actuator]);
        }
    }

    /// The metric columns.
    pub fn finish(&self, scn: &Scenario) -> Vec<f64> {
        let channels: Vec<ChannelMetrics> = self.channels.iter().map(|e| e.finish()).collect();
        finish_metrics(scn, &self.params, &channels, &self.corners)
    }

    /// The design (for callers that need the sample counts or rates).
    pub fn design(&self) -> &EvaluatorDesign {
        &self.design
    }
}

/// The most severe comfort category (0 "not uncomfortable" … 5 "extremely uncomfortable")
/// whose range starts at or below a_w (the scale's ranges overlap on purpose).
pub fn comfort_index(a_w: f64, lower_bounds: &[[f64; 2]; 6]) -> f64 {
    lower_bounds.iter().rposition(|r| a_w >= r[0]).unwrap_or(0) as f64
}

/// Assembles an instance's metric columns from its channel metrics and corner accumulators.
/// Shared by the CPU and GPU paths.
pub fn finish_metrics(
    scn: &Scenario,
    p: &InstanceParams,
    channels: &[ChannelMetrics],
    corners: &CornerAccumulators,
) -> Vec<f64> {
    finish_metrics_with_iri(scn, channels, corners, road_iri(scn, p))
}

/// [`finish_metrics`] with the road's IRI (m/km, left and right track) already known: the
/// GPU path computes it from the road grid it synthesised.
pub fn finish_metrics_with_iri(
    scn: &Scenario,
    channels: &[ChannelMetrics],
    corners: &CornerAccumulators,
    iri: [f64; 2],
) -> Vec<f64> {
    finish_metrics_fdp_of(scn, channels, corners, iri, &|_| true)
}

/// [`finish_metrics_with_iri`] computing the FDP assessment (allowed hours and boundary
/// ratio, the costly part) only of the channels `c` with `fdp(c)`; the others' two FDP
/// columns are NaN. For the rehearsal backend, whose tables may not keep them.
pub fn finish_metrics_fdp_of(
    scn: &Scenario,
    channels: &[ChannelMetrics],
    corners: &CornerAccumulators,
    iri: [f64; 2],
    fdp: &dyn Fn(usize) -> bool,
) -> Vec<f64> {
    let limits = &scn.config.assessment.limits;
    let mut out = Vec::with_capacity(super::metrics::metric_count());
    for (c, m) in channels.iter().enumerate() {
        channel_columns(&mut out, m, limits, fdp(c));
    }
    seat_columns(&mut out, scn, channels);
    for q in 0..3 {
        for c in 0..4 {
            out.push(corners.rms(q, c));
            out.push(corners.peak[q][c]);
        }
    }
    let tyre_rms = std::array::from_fn(|c| corners.rms(1, c));
    out.extend(regime_columns(
        &corners.regime,
        corners.count,
        scn.dt,
        tyre_rms,
    ));
    out.extend(iri);
    debug_assert_eq!(out.len(), super::metrics::metric_count());
    out
}

/// One channel's metric columns, its band rms last; the two FDP columns (allowed hours,
/// boundary ratio) NaN unless `with_fdp`.
fn channel_columns(
    out: &mut Vec<f64>,
    m: &ChannelMetrics,
    limits: &AssessmentLimits,
    with_fdp: bool,
) {
    let (hours, ratio) = if with_fdp {
        (
            fdp_allowed_exposure(
                &m.band_rms,
                FdpCriterion::FatigueDecreasedProficiency,
                limits,
            )
            .allowed_hours,
            fdp_boundary_ratio(
                &m.band_rms,
                limits.fdp_durations_h.len() - 1,
                FdpCriterion::FatigueDecreasedProficiency,
                limits,
            ),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    out.extend([
        m.rms,
        m.a_w,
        m.vdv,
        m.mtvv,
        m.msdv,
        m.peak,
        m.crest_factor,
        hours,
        ratio,
    ]);
    out.extend(m.band_rms);
}

/// The seat's assessment columns: health zone, comfort, motion sickness, SEAT values
/// against the floor, and the EU directive's exposure.
fn seat_columns(out: &mut Vec<f64>, scn: &Scenario, channels: &[ChannelMetrics]) {
    let limits = &scn.config.assessment.limits;
    let seat = &channels[SEAT_CHANNEL];
    let zone = match health_zone(
        seat.a_w * limits.health_k_z,
        scn.config.assessment.daily_exposure_h,
        limits,
    ) {
        HealthZone::Below => 0.0,
        HealthZone::Inside => 1.0,
        HealthZone::Above => 2.0,
    };
    out.push(zone);
    out.push(comfort_index(seat.a_w, &limits.comfort_ranges_ms2));
    out.push(motion_sickness_percent(seat.msdv, limits));
    let floor = &channels[FLOOR_CHANNEL];
    out.push(seat_value_pct(seat.a_w, floor.a_w));
    out.push(seat_value_pct(seat.vdv, floor.vdv));
    let eu = eu_exposure_of(seat, scn.config.assessment.daily_exposure_h);
    out.extend([
        eu.a8,
        eu.vdv_exp,
        eu.hours_to_eav,
        eu.hours_to_elv,
        eu.eav_form.code(),
        eu.elv_form.code(),
    ]);
}
