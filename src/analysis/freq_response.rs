//! Frequency response of the linearised model to the road, and the response PSDs and rms
//! values it implies for a stationary road.
//!
//! For ẋ = A x + B_z z + B_zd ż and z = Z e^{iωt}, the steady state is
//! X = (iωI − A)⁻¹ (B_z + iω B_zd) Z, and the accelerations of the position rows are −ω² X.
//! The four corners see two tracks: corners 1, 3 the left, 2, 4 the right, the rear wheels
//! delayed by (a + b)/V, so per track G_L = H_1 + H_3 e^{−iω(a+b)/V} and likewise G_R.
//! Independent left/right random parts add in power (|G_L|² + |G_R|²), identical ones in
//! amplitude (|G_L + G_R|²); the harmonic undulation is the same on both tracks, so it always
//! adds in amplitude.
//!
//! The road's random part has the spatial one-sided PSD (1 − q)² C Ω^−w on [Ω_min, Ω_max],
//! hence the temporal one-sided PSD S_t(ω) = S(ω/V)/V (per rad/s) at speed V; the harmonic
//! undulation is a discrete line of amplitude q·A_d(C) at ω1 = 2πV/l1.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::config::TrackRelation;
use crate::model::{LinearModel, DOF_NAMES, N_DOF};
use crate::road::grid::CORNER_TRACK;
use crate::road::spectrum::{Harmonic, RoadSpectrum};
use crate::sim::Scenario;

/// Number of response outputs: the 19 degrees of freedom and the seat's attachment point.
pub const N_OUT: usize = N_DOF + 1;
/// Index of the output "seat_attachment": the body point under the seat (the seat's input).
pub const OUT_SEAT_ATTACHMENT: usize = N_DOF;

/// Name of output `i` (the DOF names, then "seat_attachment").
pub fn output_name(i: usize) -> &'static str {
    if i < N_DOF {
        DOF_NAMES[i]
    } else {
        "seat_attachment"
    }
}

/// Unit of output `i`'s acceleration.
pub fn output_unit(i: usize) -> &'static str {
    if i == 1 || i == 2 {
        "rad/s^2"
    } else {
        "m/s^2"
    }
}

/// Acceleration transfer of a linear model at angular frequency ω (rad/s): the
/// `n_dof` × inputs matrix −ω² [(iωI − A)⁻¹ (B_z + iω B_zd)] of the first `n_dof` state
/// rows (the positions), in (m/s²) per m of road height. Generic in the dimension so that
/// a test can check it on a model with a known analytic answer. None if iωI − A is
/// singular (an undamped pole exactly at ω).
pub fn accel_transfer(lin: &LinearModel, n_dof: usize, omega: f64) -> Option<DMatrix<Complex64>> {
    let n = lin.a.nrows();
    let iw = Complex64::new(0.0, omega);
    let sys = DMatrix::from_fn(n, n, |i, j| {
        let d = if i == j { iw } else { Complex64::new(0.0, 0.0) };
        d - Complex64::new(lin.a[(i, j)], 0.0)
    });
    let rhs = DMatrix::from_fn(n, lin.b_z.ncols(), |i, j| {
        Complex64::new(lin.b_z[(i, j)], 0.0) + iw * lin.b_zd[(i, j)]
    });
    let x = sys.lu().solve(&rhs)?;
    let w2 = Complex64::new(-omega * omega, 0.0);
    Some(x.rows(0, n_dof).map(|v| v * w2))
}

/// The road as the frequency domain sees it, for one speed and unevenness.
#[derive(Clone, Debug)]
pub struct RoadInput {
    /// Forward speed V, m/s.
    pub speed: f64,
    /// Wheelbase a + b, m (rear wheels' delay (a+b)/V).
    pub wheelbase: f64,
    /// Left/right relation of the random parts.
    pub tracks: TrackRelation,
    /// Unevenness C, m³.
    pub c: f64,
    /// Harmonic proportion q.
    pub q: f64,
    /// Spectrum of the random part.
    pub spectrum: RoadSpectrum,
    /// The discrete harmonics the time-domain road uses (unit-C amplitudes).
    pub harmonics: Vec<Harmonic>,
    /// Amplitude q·A_d(C) of the harmonic undulation, m.
    pub line_amplitude: f64,
    /// Spatial frequency 2π/l1 of the undulation, rad/m.
    pub line_omega: f64,
}

impl RoadInput {
    /// From a scenario at speed V (m/s) and unevenness C (m³).
    pub fn new(scn: &Scenario, speed: f64, c: f64) -> Self {
        RoadInput {
            speed,
            wheelbase: scn.model.wheelbase,
            tracks: scn.road.tracks,
            c,
            q: scn.road.q,
            spectrum: scn.road.spectrum,
            harmonics: scn.road.harmonics.clone(),
            line_amplitude: scn.road.q * scn.road.harmonic_amplitude(c),
            line_omega: std::f64::consts::TAU / scn.road.l1,
        }
    }

    /// One-sided temporal PSD of the random part's height at ω (rad/s), m² per rad/s:
    /// (1 − q)² C S_unit(ω/V) / V.
    pub fn temporal_psd(&self, omega: f64) -> f64 {
        let v = self.speed;
        (1.0 - self.q).powi(2) * self.c * self.spectrum.unit_psd(omega / v) / v
    }

    /// The band [VΩ_min, VΩ_max] where the random part has power, rad/s.
    pub fn band(&self) -> (f64, f64) {
        (
            self.speed * self.spectrum.omega_min,
            self.speed * self.spectrum.omega_max,
        )
    }

    /// Temporal frequency of the undulation's line, rad/s.
    pub fn line_omega_t(&self) -> f64 {
        self.speed * self.line_omega
    }

    /// Delay of the rear wheels, s.
    pub fn delay(&self) -> f64 {
        self.wheelbase / self.speed
    }
}

/// The linearised vehicle–occupant model with its road: the frequency-domain answers.
#[derive(Clone, Debug)]
pub struct FreqModel {
    /// The linearisation (passive or with the controller).
    pub lin: LinearModel,
    /// Seat attachment lever arms (p, r), m: the body point of output "seat_attachment".
    pub seat_arm: (f64, f64),
    /// The road.
    pub road: RoadInput,
}

/// Per-track acceleration transfers of every output at one frequency.
#[derive(Clone, Debug)]
pub struct TrackGains {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Left track (corners 1, 3), (m/s²)/m, per output.
    pub left: Vec<Complex64>,
    /// Right track (corners 2, 4).
    pub right: Vec<Complex64>,
}

impl TrackGains {
    /// |G|² of output i for the random part: independent tracks in power, identical in amplitude.
    pub fn random_gain(&self, i: usize, tracks: TrackRelation) -> f64 {
        match tracks {
            TrackRelation::Independent => self.left[i].norm_sqr() + self.right[i].norm_sqr(),
            TrackRelation::Identical => (self.left[i] + self.right[i]).norm_sqr(),
        }
    }

    /// |G_L + G_R|² of output i: the gain of an input the same on both tracks.
    pub fn common_gain(&self, i: usize) -> f64 {
        (self.left[i] + self.right[i]).norm_sqr()
    }
}

impl FreqModel {
    /// The model of a scenario with controller `ctrl` at speed V and unevenness C.
    pub fn new(scn: &Scenario, ctrl: &crate::model::ControlParams, speed: f64, c: f64) -> Self {
        FreqModel {
            lin: crate::model::linearise(&scn.model, ctrl),
            seat_arm: scn.model.seat_arm,
            road: RoadInput::new(scn, speed, c),
        }
    }

    /// Corner transfers (N_OUT × 4) at ω: the DOFs and the seat attachment point
    /// (bounce + p·pitch + r·roll, linearised).
    pub fn corner_gains(&self, omega: f64) -> DMatrix<Complex64> {
        let h = accel_transfer(&self.lin, N_DOF, omega)
            .unwrap_or_else(|| DMatrix::from_element(N_DOF, 4, Complex64::new(f64::NAN, 0.0)));
        let (p, r) = self.seat_arm;
        DMatrix::from_fn(N_OUT, 4, |i, c| {
            if i < N_DOF {
                h[(i, c)]
            } else {
                h[(0, c)] + h[(1, c)] * p + h[(2, c)] * r
            }
        })
    }

    /// Per-track transfers with the rear axle's delay e^{−iω(a+b)/V}.
    pub fn track_gains(&self, omega: f64) -> TrackGains {
        let h = self.corner_gains(omega);
        let delay = Complex64::from_polar(1.0, -omega * self.road.delay());
        let mut left = vec![Complex64::new(0.0, 0.0); N_OUT];
        let mut right = left.clone();
        for c in 0..4 {
            let f = if c >= 2 {
                delay
            } else {
                Complex64::new(1.0, 0.0)
            };
            let dst = if CORNER_TRACK[c] == 0 {
                &mut left
            } else {
                &mut right
            };
            for i in 0..N_OUT {
                dst[i] += h[(i, c)] * f;
            }
        }
        TrackGains { omega, left, right }
    }

    /// One-sided acceleration PSD of every output from the random part at ω, per rad/s.
    pub fn response_psd(&self, g: &TrackGains) -> Vec<f64> {
        let s = self.road.temporal_psd(g.omega);
        (0..N_OUT)
            .map(|i| s * g.random_gain(i, self.road.tracks))
            .collect()
    }

    /// Variance of every output from the undulation's line (A²/2 |G_L + G_R|²).
    pub fn line_variance(&self) -> Vec<f64> {
        let a = self.road.line_amplitude;
        if a == 0.0 {
            return vec![0.0; N_OUT];
        }
        let g = self.track_gains(self.road.line_omega_t());
        (0..N_OUT).map(|i| 0.5 * a * a * g.common_gain(i)).collect()
    }

    /// Variance of every output from the random part over [ω_lo, ω_hi] (rad/s), clipped to
    /// the road's band: composite Simpson in ln ω (∫ S dω = ∫ S ω d ln ω) on `intervals`
    /// (made even) intervals. Log spacing resolves every resonance alike.
    pub fn random_variance(&self, lo: f64, hi: f64, intervals: usize) -> Vec<f64> {
        let (b0, b1) = self.road.band();
        let (lo, hi) = (lo.max(b0), hi.min(b1));
        let mut out = vec![0.0; N_OUT];
        if hi <= lo {
            return out;
        }
        let n = intervals.max(2).next_multiple_of(2);
        let h = (hi / lo).ln() / n as f64;
        for j in 0..=n {
            let w = lo * (h * j as f64).exp();
            let wt = if j == 0 || j == n {
                1.0
            } else if j % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let psd = self.response_psd(&self.track_gains(w));
            for (o, p) in out.iter_mut().zip(psd) {
                *o += wt * h / 3.0 * p * w;
            }
        }
        out
    }

    /// rms of every output for the continuous road PSD plus the undulation's line:
    /// the answer for an infinitely fine spectrum (`intervals` ≈ 3000 is converged).
    pub fn rms_continuous(&self, intervals: usize) -> Vec<f64> {
        let (b0, b1) = self.road.band();
        let r = self.random_variance(b0, b1, intervals);
        let l = self.line_variance();
        r.iter().zip(&l).map(|(a, b)| (a + b).sqrt()).collect()
    }

    /// Expected mean square of every output for the discrete harmonics actually simulated
    /// (random phases): Σ_k (1−q)² C A_k²/2 |G(V Ω_k)|² plus the line. A long time-domain
    /// run, averaged over road seeds, converges to this.
    pub fn mean_square_discrete(&self) -> Vec<f64> {
        let mut out = self.line_variance();
        let scale = (1.0 - self.road.q).powi(2) * self.road.c;
        for h in &self.road.harmonics {
            let g = self.track_gains(self.road.speed * h.omega);
            let a2 = scale * h.unit_amplitude * h.unit_amplitude / 2.0;
            for (i, o) in out.iter_mut().enumerate() {
                *o += a2 * g.random_gain(i, self.road.tracks);
            }
        }
        out
    }

    /// Transmissibility |a_to / a_from| at one frequency. For from = seat and to = an
    /// occupant segment (or from = seat_attachment and to = seat) it does not depend on which
    /// corner drives the car, because the occupant (the seat) is excited only through the
    /// seat (its attachment point); it is evaluated from the left track's transfers.
    pub fn transmissibility(g: &TrackGains, from: usize, to: usize) -> f64 {
        (g.left[to] / g.left[from]).norm()
    }
}

/// Frequencies (Hz) log-spaced from f_min to f_max, `points` ≥ 2 of them.
pub fn log_frequencies(f_min: f64, f_max: f64, points: usize) -> Vec<f64> {
    let n = points.max(2);
    let r = (f_max / f_min).ln() / (n - 1) as f64;
    (0..n).map(|j| f_min * (r * j as f64).exp()).collect()
}

/// Static gain check helper: the displacement transfer of every DOF for the four corners
/// driven together at ω (rad/s), i.e. accel / (−ω²). Used by tests for ω → 0, where
/// every vertical DOF must follow the road (1) and pitch and roll stay level (0).
pub fn heave_displacement_gain(lin: &LinearModel, omega: f64) -> Option<DVector<Complex64>> {
    let h = accel_transfer(lin, N_DOF, omega)?;
    let w2 = Complex64::new(-omega * omega, 0.0);
    Some(DVector::from_fn(N_DOF, |i, _| {
        (0..4).map(|c| h[(i, c)]).sum::<Complex64>() / w2
    }))
}
