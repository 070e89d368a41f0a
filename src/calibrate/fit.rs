//! The bounded least-squares fit: Levenberg–Marquardt (the `levenberg-marquardt` crate, a
//! port of MINPACK's lmder) on the natural logarithms of the scale factors.
//!
//! Bounds: the parameters are ln(scale), so every fitted stiffness and damping stays
//! positive whatever step the optimiser takes, and each ln(scale) is clamped to
//! [`LOG_BOUNDS`] (scales 10⁻³ … 10⁴) when the optimiser sets it, so a step can never leave
//! the box. The Jacobian is by central differences of the residuals (step [`FD_STEP`] in
//! ln(scale)). Deterministic: no random start; the coarse grid and the optimiser are fixed.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::groups::{apply, swap_k15_k159, Scales, OCCUPANT_GROUPS};
use super::residuals::{occupant_fit, occupant_residuals, seat_residuals};
use crate::config::ModelConfig;

/// Bounds on every ln(scale): scales from 10⁻³ to 10⁴ of the starting value.
pub const LOG_BOUNDS: (f64, f64) = (-6.907755278982137, 9.210340371976184);
/// Central-difference step of the Jacobian, in ln(scale).
pub const FD_STEP: f64 = 1e-5;
/// Evaluation budget of one optimiser run: `patience` × (parameters + 1) in the crate's terms.
pub const PATIENCE: usize = 60;

/// A least-squares problem given by a residual function of the parameter vector.
struct Problem<F: Fn(&[f64]) -> Vec<f64>> {
    x: DVector<f64>,
    f: F,
    evaluations: std::cell::Cell<usize>,
}

impl<F: Fn(&[f64]) -> Vec<f64>> Problem<F> {
    fn eval(&self, x: &[f64]) -> Vec<f64> {
        self.evaluations.set(self.evaluations.get() + 1);
        (self.f)(x)
    }
}

fn clamp(x: f64) -> f64 {
    x.clamp(LOG_BOUNDS.0, LOG_BOUNDS.1)
}

impl<F: Fn(&[f64]) -> Vec<f64>> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<F> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x = x.map(clamp);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(DVector::from_vec(self.eval(self.x.as_slice())))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.x.len();
        let mut cols = Vec::with_capacity(n);
        for j in 0..n {
            let (mut xp, mut xm) = (self.x.clone(), self.x.clone());
            xp[j] += FD_STEP;
            xm[j] -= FD_STEP;
            let (rp, rm) = (self.eval(xp.as_slice()), self.eval(xm.as_slice()));
            cols.push(DVector::from_fn(rp.len(), |i, _| {
                (rp[i] - rm[i]) / (2.0 * FD_STEP)
            }));
        }
        Some(DMatrix::from_columns(&cols))
    }
}

/// Result of one optimiser run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Fitted ln(scales).
    pub x: Vec<f64>,
    /// ½‖r‖² at the result.
    pub cost: f64,
    /// Residual evaluations used (Jacobian columns included).
    pub evaluations: usize,
    /// How the optimiser stopped.
    pub termination: String,
}

/// Minimises ½‖f(x)‖² from `x0`.
pub fn minimise(f: impl Fn(&[f64]) -> Vec<f64>, x0: &[f64]) -> RunResult {
    let problem = Problem {
        x: DVector::from_iterator(x0.len(), x0.iter().copied().map(clamp)),
        f,
        evaluations: std::cell::Cell::new(0),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(PATIENCE)
        .minimize(problem);
    let x: Vec<f64> = problem.x.iter().copied().collect();
    let r = problem.eval(&x);
    RunResult {
        cost: 0.5 * r.iter().map(|v| v * v).sum::<f64>(),
        x,
        evaluations: problem.evaluations.get(),
        termination: format!("{:?}", report.termination),
    }
}

/// How the fit starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Start {
    /// From the best points of a coarse grid of one common stiffness scale and one common
    /// damping scale for all occupant groups (and a grid of the cushion's two scales).
    Grid,
    /// From the starting config's own values (every scale 1).
    Config,
}

/// Which assignment of k15 and k159 the fit uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SwapChoice {
    /// Fit both, keep the one with the smaller residual.
    Auto,
    /// k15 and k159 as the starting config has them.
    AsGiven,
    /// k15 and k159 exchanged before fitting.
    Swapped,
}

/// Stage-1 grid: common ln(k scale) and ln(c scale) for all occupant groups.
pub fn occupant_grid() -> Vec<(f64, f64)> {
    let l10 = std::f64::consts::LN_10;
    let mut g = Vec::new();
    for i in 0..=6 {
        for j in 0..=4 {
            g.push((l10 * 0.5 * i as f64, l10 * (-0.5 + 0.5 * j as f64)));
        }
    }
    g
}

/// Stage-2 grid: ln(k scale), ln(c scale) of the cushion.
pub fn seat_grid() -> Vec<(f64, f64)> {
    let l10 = std::f64::consts::LN_10;
    let mut g = Vec::new();
    for i in 0..=8 {
        for j in 0..=6 {
            g.push((l10 * (1.0 + 0.25 * i as f64), l10 * (-0.5 + 0.5 * j as f64)));
        }
    }
    g
}

/// Scales from stage-1 ln-scales (k, c per occupant group) and stage-2 (k, c) of the cushion.
pub fn scales_of(occ: &[f64], seat: &[f64]) -> Scales {
    let mut s = Scales::default();
    for g in 0..OCCUPANT_GROUPS.len() {
        s.factors[g] = (occ[2 * g].exp(), occ[2 * g + 1].exp());
    }
    s.factors[5] = (seat[0].exp(), seat[1].exp());
    s
}

/// Stage-1 residuals of `base` scaled by ln-scales `x` (cushion untouched).
pub fn stage1(base: &ModelConfig, x: &[f64]) -> Vec<f64> {
    let m = apply(base, &scales_of(x, &[0.0, 0.0]));
    occupant_residuals(&occupant_fit(&m), x)
}

/// The outcome of a whole calibration.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The starting model (k15/k159 as given).
    pub start: ModelConfig,
    /// Whether k15 and k159 were exchanged before scaling.
    pub swapped: bool,
    /// Stage-1 cost ½‖r‖² of each assignment tried: (swapped?, cost).
    pub assignments_tried: Vec<(bool, f64)>,
    /// Final ½‖r‖² of stage 1 (occupant) and stage 2 (cushion).
    pub costs: (f64, f64),
    /// The fitted scales (relative to the start, after the swap if any).
    pub scales: Scales,
    /// The fitted model.
    pub fitted: ModelConfig,
    /// Residual evaluations over the whole calibration.
    pub evaluations: usize,
    /// Optimiser terminations, one line per run.
    pub terminations: Vec<String>,
}

fn best_of_grid(
    grid: &[(f64, f64)],
    expand: impl Fn(f64, f64) -> Vec<f64>,
    f: &impl Fn(&[f64]) -> Vec<f64>,
    keep: usize,
) -> Vec<Vec<f64>> {
    let mut scored: Vec<(f64, Vec<f64>)> = grid
        .iter()
        .map(|&(k, c)| {
            let x = expand(k, c);
            let r = f(&x);
            (r.iter().map(|v| v * v).sum::<f64>(), x)
        })
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    scored.into_iter().take(keep).map(|(_, x)| x).collect()
}

/// The optimiser's bookkeeping across both stages: residual evaluations, and how each run
/// stopped.
#[derive(Default)]
struct FitLog {
    evaluations: usize,
    terminations: Vec<String>,
}

/// Stage 1's result: the best cost, whether k15 ↔ k159 were exchanged for it, its ln(scales),
/// and the best cost of each assignment tried.
struct OccupantFit {
    cost: f64,
    swapped: bool,
    x: Vec<f64>,
    tried: Vec<(bool, f64)>,
}

/// Runs the calibration of `start`.
pub fn calibrate(start: &ModelConfig, swap: SwapChoice, from: Start) -> Calibration {
    let mut log = FitLog::default();
    let occ = fit_occupant(start, swap, from, &mut log);
    let swapped = occ.swapped;
    let base = if swapped {
        swap_k15_k159(start)
    } else {
        start.clone()
    };
    let seat_run = fit_cushion(&base, &occ.x, from, &mut log);
    let (cost2, x_seat) = (seat_run.cost, seat_run.x);
    let scales = scales_of(&occ.x, &x_seat);
    Calibration {
        start: start.clone(),
        swapped,
        assignments_tried: occ.tried,
        costs: (occ.cost, cost2),
        fitted: apply(&base, &scales),
        scales,
        evaluations: log.evaluations,
        terminations: log.terminations,
    }
}

/// Stage 1: the occupant's link groups fitted to the references, for each k15 ↔ k159
/// assignment `swap` allows, from the config's values or the best points of a grid.
fn fit_occupant(
    start: &ModelConfig,
    swap: SwapChoice,
    from: Start,
    log: &mut FitLog,
) -> OccupantFit {
    let n_occ = 2 * OCCUPANT_GROUPS.len();
    let assignments: Vec<bool> = match swap {
        SwapChoice::Auto => vec![false, true],
        SwapChoice::AsGiven => vec![false],
        SwapChoice::Swapped => vec![true],
    };
    let mut tried = Vec::new();
    let mut best: Option<(f64, bool, Vec<f64>)> = None;
    for &swapped in &assignments {
        let base = if swapped {
            swap_k15_k159(start)
        } else {
            start.clone()
        };
        let f = |x: &[f64]| stage1(&base, x);
        let starts = match from {
            Start::Config => vec![vec![0.0; n_occ]],
            Start::Grid => {
                log.evaluations += occupant_grid().len();
                best_of_grid(
                    &occupant_grid(),
                    |k, c| (0..n_occ).map(|i| if i % 2 == 0 { k } else { c }).collect(),
                    &f,
                    3,
                )
            }
        };
        for x0 in starts {
            let run = minimise(f, &x0);
            log.evaluations += run.evaluations;
            log.terminations.push(format!(
                "stage 1 ({}): cost {:.5}, {} evaluations, {}",
                if swapped {
                    "k15↔k159 swapped"
                } else {
                    "k15, k159 as given"
                },
                run.cost,
                run.evaluations,
                run.termination
            ));
            if best.as_ref().is_none_or(|b| run.cost < b.0) {
                best = Some((run.cost, swapped, run.x.clone()));
            }
            match tried.iter_mut().find(|t: &&mut (bool, f64)| t.0 == swapped) {
                Some(t) => t.1 = t.1.min(run.cost),
                None => tried.push((swapped, run.cost)),
            }
        }
    }
    let (cost, swapped, x) = best.expect("at least one assignment");
    OccupantFit {
        cost,
        swapped,
        x,
        tried,
    }
}

/// Stage 2: the seat cushion fitted to the floor-to-seat peak on `base` with the occupant's
/// ln(scales) `x_occ`; the best run.
fn fit_cushion(base: &ModelConfig, x_occ: &[f64], from: Start, log: &mut FitLog) -> RunResult {
    let g = |x: &[f64]| {
        let m = apply(base, &scales_of(x_occ, x));
        seat_residuals(&m, x)
    };
    let seat_starts = match from {
        Start::Config => vec![vec![0.0, 0.0]],
        Start::Grid => {
            log.evaluations += seat_grid().len();
            best_of_grid(&seat_grid(), |k, c| vec![k, c], &g, 2)
        }
    };
    let mut best_seat: Option<RunResult> = None;
    for x0 in seat_starts {
        let run = minimise(g, &x0);
        log.evaluations += run.evaluations;
        log.terminations.push(format!(
            "stage 2 (cushion): cost {:.5}, {} evaluations, {}",
            run.cost, run.evaluations, run.termination
        ));
        if best_seat.as_ref().is_none_or(|b| run.cost < b.cost) {
            best_seat = Some(run);
        }
    }
    best_seat.expect("one seat run")
}
