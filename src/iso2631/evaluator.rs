//! The streaming evaluator of one acceleration channel: a fixed-size state updated per sample,
//! written so that a WGSL kernel can mirror it line by line (f32), and generic over the float
//! type so the CPU runs the very same arithmetic in f32 or f64.
//!
//! # Multirate scheme
//! The input at fs (2–10 kHz in the simulation) passes a 6th-order Butterworth anti-alias
//! low-pass at [`AA_CUTOFF_HZ`], then is decimated by plain sample dropping:
//! - the weighting path (a_w, VDV, running rms, peak) runs every D_w = ⌊fs/1000 Hz⌋ samples,
//!   at fw = fs/D_w ∈ [1000, 2000) Hz: the magnitude-matched weighting (`weighting.rs`) is
//!   within 0.8 % of the analog Wk up to 80 Hz there, but 3 % off at 500 Hz;
//! - the band path takes every D_b = ⌊fs/500 Hz⌋-th sample, at fb ∈ [500, 1000) Hz, into an
//!   octave pyramid (`octaves.rs`, the structure of IEC 61260 / ANSI S1.11 analysers): level k
//!   runs at fb/2^k, holds the three one-third-octave bands of octave k (80–50 Hz at level 0 …
//!   1.25–1 Hz at level 6) and feeds level k + 1 through a decimating 6th-order low-pass whose
//!   every second output is kept; Wf (MSDV) runs at level [`WF_LEVEL`].
//!
//! (D_w = 1 below 2 kHz, D_b = 1 below 1 kHz; the anti-alias filter is a pass-through when
//! D_b = 1.) At 4 kHz D_w = 4 and D_b = 8: per input sample 3 + 4/4 + (9 + 3)·(1 + ½ + ¼ + …)/8
//! + 4/64 ≈ 7 section updates per channel, against 12 with every band at fb.
//! Content that aliases onto ≤ 89 Hz (≥ fb − 89 ≥ 411 Hz) is attenuated ≥ 49 dB by the
//! anti-alias filter, whose droop is 1.2e-4 at 80 Hz; each decimator leaves ≥ 81 dB on what
//! would alias onto its next octave. The f32 accumulators are plain sums; for records much
//! longer than 10⁶ samples, flush them into f64 on the host per dispatch chunk.
//!
//! # Per-sample update (transcribe in this order)
//! Input: sample x (m/s²) with index n = 0, 1, 2 … counted from the first sample; `on` = (n ≥
//! `start_index`). `tick(s, v)` is [`Svf::tick`] of section s (coefficients at `6s .. 6s+6`
//! of [`EvaluatorDesign::coefficient_table`], states at `2s .. 2s+2` of the state array).
//! ```text
//! 1. if on { st[SUM_X2] += x*x }
//! 2. u = tick(0, x); u = tick(1, u); u = tick(2, u)             // anti-alias, every sample
//! 3. if n % Dw == Dw - 1 {                                       // weighting instant
//!      w = u; for s in 3..7 { w = tick(s, w) }                  // selected weighting
//!      st[MS] += c_run * (w*w - st[MS])                         // running mean square, τ = 1 s
//!      if on { st[SUM_W2] += w*w; st[SUM_W4] += (w*w)*(w*w);
//!              st[MAX_MS] = max(st[MAX_MS], st[MS]); st[PEAK] = max(st[PEAK], abs(w)) }
//!    }
//! 4. y = u; for k in 0..7 {                                      // the octave pyramid
//!      P = Db·2^k; if n % P != P - 1 { break }                  // not a level-k instant
//!      for i in bands of octave k (ascending) {
//!        b = y; for j in 0..3 { b = tick(SEC_BANDS + 3i + j, b) }
//!        if on { st[BANDS + i] += b*b } }
//!      if k == WF_LEVEL { f = y; for s in 7..11 { f = tick(s, f) }   // Wf, for MSDV
//!                         if on { st[SUM_WF2] += f*f } }
//!      if k < 6 { for j in 0..3 { y = tick(SEC_DECIMATORS + 3k + j, y) } }  // feeds level k+1
//!    }
//! ```
//! (Level k + 1's instants are every second instant of level k, so step 4 is the pyramid with
//! every second decimator output kept.) Control flow depends only on n, Dw, Db, `start_index`
//! and fixed counts; c_run is the last entry of the coefficient table. The GPU runs the update
//! in phases (`gpu::codegen`, one invocation per channel): steps 1–3 with level 0 of step 4
//! sample by sample, storing decimator 0's kept outputs in a pyramid buffer; then levels
//! 1 … 6 one after the other over the chunk's samples of each, each storing its decimator's
//! kept outputs for the next. A phase loads and stores only its own sections' states and
//! accumulators ([`EvaluatorDesign::invocation_states`]), so no more than 47 values are live
//! at once.
//! In WGSL write the section and band loops out with constant
//! indices: llvmpipe silently stops a shader's loops after 65 535 iterations in all
//! (`shared/spec/platform.md`), and unrolled code keeps indices static on real GPUs. Samples before `start_index` move every filter and the
//! running mean square (the simulation's start transient settles them) but no accumulator.
//!
//! The host turns the accumulators into metrics with [`ChannelAccumulators::from_state`] and
//! [`ChannelMetrics::from_accumulators`]; the sample counts follow from n and are computed
//! there, so the kernel need not store them.

use super::bands::{design_band, BAND_SECTIONS, NUM_BANDS};
use super::biquad::{cascade_response, Biquad, Svf, SVF_COEFFS, SVF_STATES};
use super::octaves::{
    band_level, butterworth_lowpass6, decimator, level_bands, level_period, DECIMATOR_SECTIONS,
    NUM_DECIMATORS, NUM_LEVELS, WF_LEVEL,
};
use super::weighting::{Weighting, WEIGHTING_SECTIONS};
use crate::{Error, Result};
use num_complex::Complex64;
use num_traits::Float;
use serde::Serialize;

/// Lowest weighting-path rate in Hz: D_w = ⌊fs / this⌋. At ≥ 1 kHz the matched weightings are
/// within 0.8 % of the analog ones up to 80 Hz.
pub const WEIGHTING_RATE_HZ: f64 = 1000.0;
/// Lowest band-path rate in Hz: D_b = ⌊fs / this⌋. 500 Hz keeps the 80 Hz band (edge 89 Hz) well
/// inside Nyquist while decimating as much as possible.
pub const BAND_RATE_HZ: f64 = 500.0;
/// Anti-alias cutoff in Hz (6th-order Butterworth): droop 1.2e-4 at 80 Hz, −49 dB at 411 Hz.
pub const AA_CUTOFF_HZ: f64 = 160.0;
/// Running rms time constant τ in s (ISO 2631-1 recommends 1 s for MTVV). Exponential
/// averaging, which ISO 2631-1 allows, because it needs one state instead of a 1 s buffer.
pub const RUNNING_RMS_TAU_S: f64 = 1.0;
/// Lowest accepted input rate in Hz: the 80 Hz band's upper edge (89 Hz) and the weightings'
/// 100 Hz band limit need a Nyquist frequency well above 100 Hz.
pub const MIN_SAMPLE_RATE_HZ: f64 = 250.0;

/// Anti-alias sections (input rate).
pub const AA_SECTIONS: usize = 3;
/// First section of the selected weighting (weighting rate).
pub const SEC_WEIGHTING: usize = AA_SECTIONS;
/// First section of the Wf cascade for MSDV (level [`WF_LEVEL`]).
pub const SEC_WF: usize = SEC_WEIGHTING + WEIGHTING_SECTIONS;
/// First section of band 0 (its level's rate); band i section j is `SEC_BANDS + 3i + j`.
pub const SEC_BANDS: usize = SEC_WF + WEIGHTING_SECTIONS;
/// First section of the decimator that feeds level 1 (runs at level 0's rate); decimator k
/// section j is `SEC_DECIMATORS + 3k + j`.
pub const SEC_DECIMATORS: usize = SEC_BANDS + NUM_BANDS * BAND_SECTIONS;
/// Total number of sections (89).
pub const NUM_SECTIONS: usize = SEC_DECIMATORS + NUM_DECIMATORS * DECIMATOR_SECTIONS;
/// Index of c_run in the coefficient table (534).
pub const COEFF_RUN: usize = NUM_SECTIONS * SVF_COEFFS;
/// Length of the flat coefficient table: 6 per section, then c_run (535).
pub const COEFF_LEN: usize = COEFF_RUN + 1;

/// State index of the running mean square (m²/s⁴); section s owns `2s .. 2s+2` before it.
pub const ST_MS: usize = NUM_SECTIONS * SVF_STATES;
/// Σ x² of the raw input over accumulated input samples.
pub const ST_SUM_X2: usize = ST_MS + 1;
/// Σ a_w² over accumulated weighting instants.
pub const ST_SUM_W2: usize = ST_MS + 2;
/// Σ a_w⁴.
pub const ST_SUM_W4: usize = ST_MS + 3;
/// Σ a_wf² (Wf-weighted) over accumulated instants of level [`WF_LEVEL`].
pub const ST_SUM_WF2: usize = ST_MS + 4;
/// Maximum running mean square.
pub const ST_MAX_MS: usize = ST_MS + 5;
/// Peak |a_w|.
pub const ST_PEAK: usize = ST_MS + 6;
/// First of the 20 band Σ b² (instants of each band's level).
pub const ST_BANDS: usize = ST_MS + 7;
/// State length per channel (205): section states, running ms, accumulators.
pub const STATE_LEN: usize = ST_BANDS + NUM_BANDS;

/// The length of one channel's state array, for the shader's buffer layout.
pub const fn state_len() -> usize {
    STATE_LEN
}

/// What an evaluator needs to know.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluatorConfig {
    /// Input sampling rate in Hz (≥ [`MIN_SAMPLE_RATE_HZ`]).
    pub fs_hz: f64,
    /// Weighting of a_w, VDV, MTVV, peak (Wk for seated z, Wd for x/y).
    pub weighting: Weighting,
    /// Metrics start, s after the first sample (default 0): earlier samples only settle the
    /// filters, so the simulation's start transient is discarded.
    pub start_s: f64,
}

/// The f64 design shared by every channel with the same configuration.
#[derive(Clone, Debug)]
pub struct EvaluatorDesign {
    config: EvaluatorConfig,
    decim_w: u32,
    decim_b: u32,
    start_index: u64,
    sections: Vec<Biquad>,
    svf: Vec<Svf>,
    run_coeff: f64,
}

/// Sample counts that entered the accumulators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct AccumulatedCounts {
    /// Input samples (for the unweighted rms).
    pub input: u64,
    /// Weighting instants (a_w, VDV).
    pub weighted: u64,
    /// Instants of each level of the band pyramid (level k: the bands of octave k; level
    /// [`WF_LEVEL`]: MSDV).
    pub levels: [u64; NUM_LEVELS],
}

impl AccumulatedCounts {
    /// Instants that entered band `i`'s sum.
    pub fn band(&self, i: usize) -> u64 {
        self.levels[band_level(i)]
    }
}

/// Number of indices m in [start, n_total) with m % d == d − 1.
fn instants(n_total: u64, start: u64, d: u64) -> u64 {
    (n_total / d).saturating_sub(start / d)
}

impl EvaluatorDesign {
    /// Designs every section. Errors if fs is below [`MIN_SAMPLE_RATE_HZ`] or not finite, or if
    /// start_s is negative or not finite.
    pub fn new(config: EvaluatorConfig) -> Result<Self> {
        let fs = config.fs_hz;
        if !(fs.is_finite() && fs >= MIN_SAMPLE_RATE_HZ) {
            return Err(Error::param(
                "iso2631.fs_hz",
                format!("sampling rate {fs} Hz: need at least {MIN_SAMPLE_RATE_HZ} Hz"),
            ));
        }
        if !(config.start_s.is_finite() && config.start_s >= 0.0) {
            return Err(Error::param(
                "iso2631.start_s",
                format!("start {} s must be ≥ 0", config.start_s),
            ));
        }
        let decim = |rate: f64| ((fs / rate).floor() as u32).max(1);
        let (decim_w, decim_b) = (decim(WEIGHTING_RATE_HZ), decim(BAND_RATE_HZ));
        let (fw, fb) = (fs / decim_w as f64, fs / decim_b as f64);
        let mut sections = Vec::with_capacity(NUM_SECTIONS);
        if decim_b > 1 {
            sections.extend(butterworth_lowpass6(AA_CUTOFF_HZ, fs));
        } else {
            sections.extend([Biquad::IDENTITY; AA_SECTIONS]);
        }
        sections.extend(config.weighting.design(fw));
        let level_rate = |k: usize| fb / (1u64 << k) as f64;
        sections.extend(Weighting::Wf.design(level_rate(WF_LEVEL)));
        for i in 0..NUM_BANDS {
            sections.extend(design_band(i, level_rate(band_level(i))));
        }
        for k in 0..NUM_DECIMATORS {
            sections.extend(decimator(level_rate(k)));
        }
        debug_assert_eq!(sections.len(), NUM_SECTIONS);
        let svf = sections.iter().map(Svf::from_biquad).collect();
        Ok(EvaluatorDesign {
            config,
            decim_w,
            decim_b,
            // The tolerance keeps start_s = k/fs from rounding up to k + 1.
            start_index: (config.start_s * fs - 1e-6).ceil().max(0.0) as u64,
            sections,
            svf,
            run_coeff: -(-1.0 / (RUNNING_RMS_TAU_S * fw)).exp_m1(),
        })
    }

    /// The configuration it was designed for.
    pub fn config(&self) -> &EvaluatorConfig {
        &self.config
    }

    /// Weighting-path decimation factor D_w.
    pub fn weighting_decimation(&self) -> u32 {
        self.decim_w
    }

    /// Band-path decimation factor D_b.
    pub fn band_decimation(&self) -> u32 {
        self.decim_b
    }

    /// Weighting-path rate fs/D_w, Hz.
    pub fn weighting_rate_hz(&self) -> f64 {
        self.config.fs_hz / self.decim_w as f64
    }

    /// Band-path rate fs/D_b (level 0 of the pyramid), Hz.
    pub fn band_rate_hz(&self) -> f64 {
        self.config.fs_hz / self.decim_b as f64
    }

    /// Rate of pyramid level k, fs/(D_b·2^k), Hz.
    pub fn level_rate_hz(&self, k: usize) -> f64 {
        self.config.fs_hz / level_period(self.decim_b, k) as f64
    }

    /// The state indices each phase of the GPU's update holds (module docs): the front
    /// (steps 1–3 and level 0 of step 4), then levels 1 … 6. Every index of the state array
    /// is in exactly one of them.
    pub fn invocation_states(&self) -> Vec<Vec<usize>> {
        let sec = |s: usize| [SVF_STATES * s, SVF_STATES * s + 1];
        let mut front: Vec<usize> = (0..SEC_WF).flat_map(sec).collect();
        front.extend([ST_MS, ST_SUM_X2, ST_SUM_W2, ST_SUM_W4, ST_MAX_MS, ST_PEAK]);
        let mut out = vec![front];
        for k in 0..NUM_LEVELS {
            // Level 0 runs in the front.
            let target = if k == 0 { 0 } else { out.len() };
            let mut v = Vec::new();
            for i in level_bands(k) {
                v.extend((0..BAND_SECTIONS).flat_map(|j| sec(SEC_BANDS + BAND_SECTIONS * i + j)));
                v.push(ST_BANDS + i);
            }
            if k == WF_LEVEL {
                v.extend((SEC_WF..SEC_BANDS).flat_map(sec));
                v.push(ST_SUM_WF2);
            }
            if k < NUM_DECIMATORS {
                let first = SEC_DECIMATORS + DECIMATOR_SECTIONS * k;
                v.extend((first..first + DECIMATOR_SECTIONS).flat_map(sec));
            }
            if target == 0 {
                out[0].extend(v);
            } else {
                out.push(v);
            }
        }
        out
    }

    /// Index of the first sample that enters the accumulators: ⌈start_s·fs⌉.
    pub fn start_index(&self) -> u64 {
        self.start_index
    }

    /// The designed biquads in layout order (anti-alias, weighting, Wf, bands).
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Flat coefficient table for the shader: section s at `6s .. 6s+6` as
    /// `[g, g+k, h, m0, m1, m2]`, then c_run = 1 − e^{−1/(τ fw)} at [`COEFF_RUN`]. Length
    /// [`COEFF_LEN`].
    pub fn coefficient_table(&self) -> Vec<f32> {
        self.coefficient_table_f64()
            .into_iter()
            .map(|v| v as f32)
            .collect()
    }

    /// The same table in f64.
    pub fn coefficient_table_f64(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self.svf.iter().flat_map(|s| s.coeffs).collect();
        t.push(self.run_coeff);
        t
    }

    /// Sample counts that entered the accumulators after `n_total` input samples.
    pub fn accumulated_counts(&self, n_total: u64) -> AccumulatedCounts {
        let s = self.start_index;
        AccumulatedCounts {
            input: n_total.saturating_sub(s),
            weighted: instants(n_total, s, self.decim_w as u64),
            levels: std::array::from_fn(|k| instants(n_total, s, level_period(self.decim_b, k))),
        }
    }

    /// Response of the designed chain anti-alias × weighting at `f_hz` (< fw/2), for checking
    /// against the analog definition.
    pub fn weighting_response(&self, f_hz: f64) -> Complex64 {
        let fw = self.weighting_rate_hz();
        self.aa_response(f_hz) * self.cascade(SEC_WEIGHTING, WEIGHTING_SECTIONS, f_hz, fw)
    }

    /// Response of anti-alias × decimators × Wf at `f_hz` (below its level's Nyquist
    /// frequency).
    pub fn wf_response(&self, f_hz: f64) -> Complex64 {
        let r = self.level_rate_hz(WF_LEVEL);
        self.path_response(WF_LEVEL, f_hz) * self.cascade(SEC_WF, WEIGHTING_SECTIONS, f_hz, r)
    }

    /// Response of anti-alias × decimators × band `i` at `f_hz` (below its level's Nyquist
    /// frequency).
    pub fn band_response(&self, i: usize, f_hz: f64) -> Complex64 {
        let first = SEC_BANDS + BAND_SECTIONS * i;
        let k = band_level(i);
        self.path_response(k, f_hz)
            * self.cascade(first, BAND_SECTIONS, f_hz, self.level_rate_hz(k))
    }

    /// Response from the input to the samples of level `k`: anti-alias × decimators 0 … k−1.
    pub fn path_response(&self, k: usize, f_hz: f64) -> Complex64 {
        (0..k).fold(self.aa_response(f_hz), |h, j| {
            let first = SEC_DECIMATORS + DECIMATOR_SECTIONS * j;
            h * self.cascade(first, DECIMATOR_SECTIONS, f_hz, self.level_rate_hz(j))
        })
    }

    fn aa_response(&self, f_hz: f64) -> Complex64 {
        cascade_response(&self.sections[..AA_SECTIONS], f_hz, self.config.fs_hz)
    }

    fn cascade(&self, first: usize, len: usize, f_hz: f64, rate: f64) -> Complex64 {
        cascade_response(&self.sections[first..first + len], f_hz, rate)
    }
}

/// The per-channel streaming evaluator, generic over f32/f64 (the f32 instance is the shader's
/// arithmetic). Holds the coefficients cast to `T` and a [`STATE_LEN`] state array.
#[derive(Clone, Debug)]
pub struct Evaluator<T: Float> {
    design: EvaluatorDesign,
    coeffs: Vec<[T; SVF_COEFFS]>,
    run_coeff: T,
    state: [T; STATE_LEN],
    n: u64,
}

impl<T: Float> Evaluator<T> {
    /// A fresh evaluator (all states zero) for `design`.
    pub fn new(design: &EvaluatorDesign) -> Self {
        Evaluator {
            design: design.clone(),
            coeffs: design.svf.iter().map(Svf::cast::<T>).collect(),
            run_coeff: T::from(design.run_coeff).unwrap_or_else(T::zero),
            state: [T::zero(); STATE_LEN],
            n: 0,
        }
    }

    /// Feeds one sample (m/s²); see the module docs for the exact update.
    #[inline]
    pub fn push(&mut self, x: T) {
        let n = self.n;
        self.n += 1;
        let on = n >= self.design.start_index;
        let (dw, db) = (self.design.decim_w as u64, self.design.decim_b as u64);
        let st = &mut self.state;
        let c = &self.coeffs;
        if on {
            st[ST_SUM_X2] = st[ST_SUM_X2] + x * x;
        }
        let mut u = x;
        for s in 0..AA_SECTIONS {
            u = Svf::tick(&c[s], &mut st[2 * s..2 * s + 2], u);
        }
        if n % dw == dw - 1 {
            let mut w = u;
            for s in SEC_WEIGHTING..SEC_WEIGHTING + WEIGHTING_SECTIONS {
                w = Svf::tick(&c[s], &mut st[2 * s..2 * s + 2], w);
            }
            let w2 = w * w;
            st[ST_MS] = st[ST_MS] + self.run_coeff * (w2 - st[ST_MS]);
            if on {
                st[ST_SUM_W2] = st[ST_SUM_W2] + w2;
                st[ST_SUM_W4] = st[ST_SUM_W4] + w2 * w2;
                st[ST_MAX_MS] = st[ST_MAX_MS].max(st[ST_MS]);
                st[ST_PEAK] = st[ST_PEAK].max(w.abs());
            }
        }
        // The octave pyramid: level k's instants are every 2^k-th band instant.
        let mut y = u;
        for k in 0..NUM_LEVELS {
            let p = db << k;
            if n % p != p - 1 {
                break;
            }
            for i in level_bands(k) {
                let mut b = y;
                for j in 0..BAND_SECTIONS {
                    let s = SEC_BANDS + BAND_SECTIONS * i + j;
                    b = Svf::tick(&c[s], &mut st[2 * s..2 * s + 2], b);
                }
                if on {
                    st[ST_BANDS + i] = st[ST_BANDS + i] + b * b;
                }
            }
            if k == WF_LEVEL {
                let mut f = y;
                for s in SEC_WF..SEC_WF + WEIGHTING_SECTIONS {
                    f = Svf::tick(&c[s], &mut st[2 * s..2 * s + 2], f);
                }
                if on {
                    st[ST_SUM_WF2] = st[ST_SUM_WF2] + f * f;
                }
            }
            if k < NUM_DECIMATORS {
                for j in 0..DECIMATOR_SECTIONS {
                    let s = SEC_DECIMATORS + DECIMATOR_SECTIONS * k + j;
                    y = Svf::tick(&c[s], &mut st[2 * s..2 * s + 2], y);
                }
            }
        }
    }

    /// Feeds a slice of samples.
    pub fn push_all(&mut self, xs: &[T]) {
        for &x in xs {
            self.push(x);
        }
    }

    /// Number of samples fed so far.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// The flat state (layout in the module docs and the `ST_*` constants).
    pub fn state(&self) -> &[T] {
        &self.state
    }

    /// The accumulators as they stand.
    pub fn accumulators(&self) -> ChannelAccumulators {
        ChannelAccumulators::from_state(&self.state, self.n, &self.design)
    }

    /// The metrics so far (the evaluator can go on afterwards).
    pub fn finish(&self) -> ChannelMetrics {
        ChannelMetrics::from_accumulators(&self.accumulators(), &self.design)
    }
}

/// What the kernel returns per channel, as f64: sample counts and the accumulators.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelAccumulators {
    /// Samples that entered the sums.
    pub counts: AccumulatedCounts,
    /// Σ x² of the raw input (input rate), m²/s⁴.
    pub sum_x2: f64,
    /// Σ a_w² (weighting rate), m²/s⁴.
    pub sum_w2: f64,
    /// Σ a_w⁴ (weighting rate), m⁴/s⁸.
    pub sum_w4: f64,
    /// Σ a_wf² with Wf (level [`WF_LEVEL`]), m²/s⁴.
    pub sum_wf2: f64,
    /// Largest running mean square (τ = 1 s), m²/s⁴.
    pub max_ms: f64,
    /// Largest |a_w| (weighting rate), m/s².
    pub peak: f64,
    /// Σ b² per one-third-octave band of the unweighted signal (its level's rate), m²/s⁴.
    pub band_sum2: [f64; NUM_BANDS],
}

impl ChannelAccumulators {
    /// Reads a channel's flat state (as returned by the kernel, any float type, laid out as
    /// in the module docs) after `n_total` input samples of `design`.
    pub fn from_state<T: Float>(state: &[T], n_total: u64, design: &EvaluatorDesign) -> Self {
        let g = |i: usize| state.get(i).and_then(|v| v.to_f64()).unwrap_or(0.0);
        ChannelAccumulators {
            counts: design.accumulated_counts(n_total),
            sum_x2: g(ST_SUM_X2),
            sum_w2: g(ST_SUM_W2),
            sum_w4: g(ST_SUM_W4),
            sum_wf2: g(ST_SUM_WF2),
            max_ms: g(ST_MAX_MS),
            peak: g(ST_PEAK),
            band_sum2: std::array::from_fn(|i| g(ST_BANDS + i)),
        }
    }
}

/// ISO 2631-1 quantities of one channel over the accumulated part of the record.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelMetrics {
    /// Duration over which the metrics were accumulated, s (weighting instants × D_w/fs).
    pub duration_s: f64,
    /// Unweighted rms of the raw input, m/s².
    pub rms: f64,
    /// Weighted rms a_w, m/s².
    pub a_w: f64,
    /// Vibration dose value [∫ a_w⁴ dt]^¼, m/s^1.75.
    pub vdv: f64,
    /// Maximum transient vibration value: largest running rms (τ = 1 s, exponential), m/s².
    pub mtvv: f64,
    /// Motion sickness dose value [∫ a_wf² dt]^½ with Wf, m/s^1.5.
    pub msdv: f64,
    /// Peak |a_w| of the weighted signal at the weighting rate (≥ 1 kHz), m/s².
    pub peak: f64,
    /// peak / a_w (0 when a_w = 0).
    pub crest_factor: f64,
    /// One-third-octave band rms of the unweighted signal, m/s², bands 1…80 Hz.
    pub band_rms: [f64; NUM_BANDS],
}

impl ChannelMetrics {
    /// The first of rms, a_w, VDV, MTVV, MSDV and peak that is not finite (its name and
    /// value): what a measured record's evaluation refuses (values too large to square).
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        [
            ("rms", self.rms),
            ("a_w", self.a_w),
            ("VDV", self.vdv),
            ("MTVV", self.mtvv),
            ("MSDV", self.msdv),
            ("peak", self.peak),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
    }

    /// The host finishing step, shared by the CPU and GPU paths.
    pub fn from_accumulators(acc: &ChannelAccumulators, design: &EvaluatorDesign) -> Self {
        let mean = |sum: f64, n: u64| if n == 0 { 0.0 } else { sum / n as f64 };
        let dt_w = 1.0 / design.weighting_rate_hz();
        let dt_wf = 1.0 / design.level_rate_hz(WF_LEVEL);
        let c = acc.counts;
        let a_w = mean(acc.sum_w2, c.weighted).sqrt();
        ChannelMetrics {
            duration_s: c.weighted as f64 * dt_w,
            rms: mean(acc.sum_x2, c.input).sqrt(),
            a_w,
            vdv: (acc.sum_w4 * dt_w).powf(0.25),
            mtvv: acc.max_ms.sqrt(),
            msdv: (acc.sum_wf2 * dt_wf).sqrt(),
            peak: acc.peak,
            crest_factor: if a_w > 0.0 { acc.peak / a_w } else { 0.0 },
            band_rms: std::array::from_fn(|i| mean(acc.band_sum2[i], c.band(i)).sqrt()),
        }
    }
}
