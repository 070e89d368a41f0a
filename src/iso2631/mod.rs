//! ISO 2631 evaluation: frequency weightings, one-third-octave bands, the streaming per-channel
//! evaluator (a_w, VDV, MTVV, MSDV, crest factor, band rms) that the GPU kernel mirrors, and the
//! assessments (older ISO 2631 fatigue-decreased proficiency, ISO 2631-1 health, comfort,
//! motion sickness, validity of the basic method).
//!
//! - [`weighting`], [`biquad`]: the weighting filters and the sections they run as;
//!   [`bands`]: the one-third-octave bands; [`octaves`]: the band bank's multirate octave
//!   pyramid (each octave at half the rate of the one above, after a decimating low-pass;
//!   the GPU's `iso_eval.wgsl` runs the same structure in phases).
//! - [`evaluator`]: the streaming evaluators (rms, a_w, VDV, MTVV, MSDV, crest, band rms);
//!   [`csv_eval`]: a CSV file of accelerations through them, streaming.
//! - [`assess`]: the assessments; [`exposure`]: the EU Directive 2002/44/EC figures and the
//!   SEAT value.

pub mod assess;
pub mod bands;
pub mod biquad;
pub mod csv_eval;
pub mod evaluator;
pub mod exposure;
pub mod octaves;
pub mod weighting;

pub use assess::{
    comfort_label, fdp_allowed_exposure, fdp_boundary_ratio, health_zone, health_zone_vdv,
    motion_sickness_percent, AssessmentLimits, BasicMethodValidity, FdpCriterion, FdpRange,
    FdpResult, HealthZone,
};
pub use bands::{band_centre_hz, band_edges_hz, BAND_LABELS, BAND_NOMINAL_HZ, NUM_BANDS};
pub use csv_eval::{
    evaluate_csv, evaluate_csv_columns, evaluate_csv_reader, CsvChannel, CsvEvaluation,
    SkippedColumn,
};
pub use evaluator::{
    state_len, AccumulatedCounts, ChannelAccumulators, ChannelMetrics, Evaluator, EvaluatorConfig,
    EvaluatorDesign,
};
pub use weighting::{analog_response, Weighting};
