//! A validated configuration compiled into the objects the integrators use, and the
//! per-instance parameters that a sweep varies.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::config::{Config, ControllerKind};
use crate::error::{Error, Result};
use crate::integrate::rk4_step_limit;
use crate::model::{linearise, ControlParams, ModelDescription, PassiveScales};
use crate::road::spectrum::c_of_class;
use crate::road::{MeasuredProfile, RoadModel};

/// The parameters one instance of a sweep varies; everything else comes from the config.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceParams {
    /// Road seed (rs-hash32 seed of the road's phases).
    pub road_seed: u32,
    /// Unevenness index C, m³.
    pub c: f64,
    /// Forward speed, m/s.
    pub speed: f64,
    /// Controller setting.
    #[serde(with = "control_serde")]
    pub control: ControlParams,
    /// Factors on the passive suspension and the seat (`[sweep.params]` `*_scale`; all 1:
    /// the file's own model).
    #[serde(default)]
    pub passive: PassiveScales,
}

mod control_serde {
    use super::ControlParams;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Flat {
        active: bool,
        gamma: [f64; 3],
        alpha: [f64; 3],
        tau: f64,
        x_ref: [f64; 3],
        v_ref: [f64; 3],
        force_limit: Option<f64>,
    }

    pub fn serialize<S: Serializer>(c: &ControlParams, s: S) -> Result<S::Ok, S::Error> {
        Flat {
            active: c.active,
            gamma: c.gamma,
            alpha: c.alpha,
            tau: c.tau,
            x_ref: c.x_ref,
            v_ref: c.v_ref,
            force_limit: c.force_limit.is_finite().then_some(c.force_limit),
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ControlParams, D::Error> {
        let f = Flat::deserialize(d)?;
        Ok(ControlParams {
            active: f.active,
            gamma: f.gamma,
            alpha: f.alpha,
            tau: f.tau,
            x_ref: f.x_ref,
            v_ref: f.v_ref,
            force_limit: f.force_limit.unwrap_or(f64::INFINITY),
        })
    }
}

/// Most samples one synthetic road grid may hold: 2²⁶ (512 MiB of f64), a 60 s drive at
/// 30 m/s on the paper's grid holds 1.8e5.
pub const MAX_ROAD_SAMPLES: u64 = 1 << 26;

/// Fewest RK4 steps in which the road's shortest wavelength may pass before a run warns.
pub const MIN_STEPS_PER_WAVELENGTH: f64 = 4.0;

/// A configuration compiled for integration.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The config it came from (kept for manifests).
    pub config: Config,
    /// The model as data.
    pub model: ModelDescription,
    /// The road family.
    pub road: RoadModel,
    /// Fixed step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: u64,
    /// Ramp-in duration, s.
    pub ramp_s: f64,
    /// Explicit metrics start, s (None: ramp end + axle delay of each instance's speed).
    pub metrics_start_s: Option<f64>,
    /// The measured profile of `road.profile`, when the config names one (it replaces
    /// the synthetic road).
    pub measured: Option<std::sync::Arc<MeasuredProfile>>,
    /// The factors `model` holds applied (all 1 for the config's own model; see
    /// [`Scenario::scaled_for`]).
    pub scales: PassiveScales,
    /// Static wheel loads of `model`, N ([`Scenario::tyre_static_loads`]).
    pub static_tyre: [f64; 4],
}

impl Scenario {
    /// Compiles a validated config (see [`crate::config::validate`]).
    pub fn new(config: Config) -> Result<Self> {
        crate::config::validate(&config)?;
        let model = ModelDescription::from_config(&config.model);
        let road = RoadModel::from_config(&config.road)?;
        let s = &config.simulation;
        let steps = (s.duration_s / s.dt_s).round() as u64;
        let measured = match &config.road.profile {
            Some(path) => Some(std::sync::Arc::new(MeasuredProfile::load(path)?)),
            None => None,
        };
        let scn = Scenario {
            model,
            road,
            dt: s.dt_s,
            steps,
            ramp_s: s.ramp_s,
            metrics_start_s: s.metrics_start_s,
            measured,
            scales: PassiveScales::UNIT,
            static_tyre: [f64::NAN; 4],
            config,
        };
        let scn = Scenario {
            static_tyre: static_tyre_of(&scn.model),
            ..scn
        };
        scn.check_stands()?;
        let base_speed = scn.config.simulation.speed_mps;
        scn.check_road(base_speed)?;
        Ok(scn)
    }

    /// Refuses unilateral tyres on a car that does not stand on four wheels: a static wheel
    /// load ≤ 0 (a lever arm or seat position far off) would be a tyre that never touches.
    fn check_stands(&self) -> Result<()> {
        if self.model.contact.tyres != crate::model::TyreContact::Unilateral {
            return Ok(());
        }
        for (c, &f) in self.static_tyre.iter().enumerate() {
            if !(f > 0.0) {
                return Err(Error::param(
                    "model.tyre_contact",
                    format!(
                        "unilateral tyres need a car that stands on four wheels, but the static \
                         wheel load at corner {} is {f:.1} N (see `ridesweep modes`: check the \
                         lever arms a, b, c, d and the seat position s_y, s_a)",
                        c + 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Refuses a speed whose drive a measured profile cannot hold, or whose synthetic road
    /// grid would be larger than [`MAX_ROAD_SAMPLES`] — checked here, before any grid is
    /// allocated (a speed of 1e8 m/s or l_min = 1e-9 m would ask for terabytes).
    pub fn check_road(&self, speed: f64) -> Result<()> {
        if let Some(m) = &self.measured {
            return m.check_length(self.road_length(speed), speed);
        }
        let samples = self.road_length(speed) / self.road.dx;
        if !(samples <= MAX_ROAD_SAMPLES as f64) {
            let r = &self.config.road;
            return Err(Error::param(
                "simulation.speed_mps",
                format!(
                    "a drive of {} s at {speed} m/s on a road grid of {:.3e} m (road.l_min {} m / \
                     road.samples_per_min_wavelength {}) needs {samples:.3e} road samples, more \
                     than the {MAX_ROAD_SAMPLES} ({} MiB of f64) one road may hold: lower the \
                     speed or the duration, or raise road.l_min",
                    self.config.simulation.duration_s,
                    self.road.dx,
                    r.l_min,
                    r.samples_per_min_wavelength,
                    MAX_ROAD_SAMPLES * 8 >> 20
                ),
            ));
        }
        Ok(())
    }

    /// A warning when the road's shortest wavelength passes in fewer than
    /// [`MIN_STEPS_PER_WAVELENGTH`] steps at speed V: RK4 then samples the road's input
    /// too coarsely and the result has not converged in dt (the step-limit check only
    /// looks at the model's own eigenvalues, not at the road's frequencies).
    pub fn road_resolution_warning(&self, speed: f64) -> Option<String> {
        let l_min = self.config.road.l_min;
        let steps = l_min / (speed * self.dt);
        (steps < MIN_STEPS_PER_WAVELENGTH).then(|| {
            format!(
                "WARNING: at {speed} m/s the road's shortest wavelength road.l_min = {l_min} m \
                 passes in {steps:.2} steps of {} s (fewer than {MIN_STEPS_PER_WAVELENGTH}): the \
                 road input is not resolved and the result has not converged; lower \
                 simulation.dt_s below {:.3e} s or the speed",
                self.dt,
                l_min / (speed * MIN_STEPS_PER_WAVELENGTH)
            )
        })
    }

    /// The model of the config with factors `s` applied (always from the config's own
    /// `[model]`, so that a scenario scaled once is never scaled twice).
    pub fn model_for(&self, s: &PassiveScales) -> ModelDescription {
        if *s == self.scales {
            return self.model.clone();
        }
        ModelDescription::from_config(&self.config.model).scaled(s)
    }

    /// The static wheel loads (N) of the car scaled by `s`: the unilateral tyres' preloads
    /// and what every backend judges lift-off against (`sim::regime`), in either tyre mode.
    /// NaN where the car has no static equilibrium (`modes`' sanity report says why).
    pub fn tyre_static_loads(&self, s: &PassiveScales) -> [f64; 4] {
        if *s == self.scales {
            return self.static_tyre;
        }
        static_tyre_of(&self.model_for(s))
    }

    /// This scenario with its model scaled by `s` (itself, borrowed, when it holds those
    /// factors already): what the lane groups and the stability checks of instances with
    /// factors `s` run on.
    pub fn scaled_for(&self, s: &PassiveScales) -> std::borrow::Cow<'_, Scenario> {
        if *s == self.scales {
            return std::borrow::Cow::Borrowed(self);
        }
        let mut scn = self.clone();
        scn.model = self.model_for(s);
        scn.scales = *s;
        scn.static_tyre = static_tyre_of(&scn.model);
        std::borrow::Cow::Owned(scn)
    }

    /// The config's unevenness C (given directly or from the class), m³.
    pub fn base_c(&self) -> Result<f64> {
        match (&self.config.road.c, &self.config.road.class) {
            (Some(c), _) => Ok(*c),
            (None, Some(class)) => c_of_class(class, self.config.road.w),
            (None, None) => Err(Error::param("road.c", "missing")),
        }
    }

    /// The config's controller as instance parameters.
    pub fn base_control(&self) -> ControlParams {
        let c = &self.config.controller;
        ControlParams {
            active: c.kind == ControllerKind::SlidingMode,
            gamma: c.gamma,
            alpha: c.alpha,
            tau: c.tau,
            x_ref: c.x_ref,
            v_ref: c.v_ref,
            force_limit: c.force_limit.unwrap_or(f64::INFINITY),
        }
    }

    /// The instance the config itself describes, with road seed `seed`.
    pub fn base_instance(&self, seed: u32) -> Result<InstanceParams> {
        Ok(InstanceParams {
            road_seed: seed,
            c: self.base_c()?,
            speed: self.config.simulation.speed_mps,
            control: self.base_control(),
            passive: PassiveScales::UNIT,
        })
    }

    /// Start of the metrics window for speed V, s.
    pub fn metrics_start(&self, speed: f64) -> f64 {
        self.metrics_start_s
            .unwrap_or(self.ramp_s + self.model.wheelbase / speed)
            .min(self.config.simulation.duration_s)
    }

    /// Length of the evaluation window at speed V, s: from the metrics start to the end
    /// of the drive (negative when the drive ends before the metrics would start).
    pub fn window_s(&self, speed: f64) -> f64 {
        let start = self
            .metrics_start_s
            .unwrap_or(self.ramp_s + self.model.wheelbase / speed);
        self.steps as f64 * self.dt - start
    }

    /// Refuses an evaluation window without samples at speed V (a drive that ends before
    /// the metrics start): its metrics would be zeros that look like results.
    pub fn check_window(&self, speed: f64) -> Result<()> {
        let window = self.window_s(speed);
        if window < self.dt {
            let start = self.config.simulation.duration_s - window;
            let why = match self.metrics_start_s {
                Some(_) => "simulation.metrics_start_s".to_string(),
                None => format!(
                    "ramp_s {} s + wheelbase {:.3} m / speed {speed} m/s",
                    self.ramp_s, self.model.wheelbase
                ),
            };
            return Err(Error::param(
                "simulation.duration_s",
                format!(
                    "the drive of {} s ends before the metrics start at {start:.3} s ({why}): \
                     the evaluation window holds no samples; make duration_s longer than \
                     {start:.3} s (at least 1 s more for MTVV and the 1 Hz band)",
                    self.config.simulation.duration_s
                ),
            ));
        }
        Ok(())
    }

    /// A warning for an evaluation window shorter than 1 s at speed V: MTVV's 1 s running
    /// window and the lowest (1 Hz) band need at least that.
    pub fn short_window_warning(&self, speed: f64) -> Option<String> {
        let window = self.window_s(speed);
        (window < 1.0).then(|| {
            format!(
                "WARNING: the evaluation window is only {window:.3} s at {speed} m/s: MTVV's 1 s \
                 running window and the 1 Hz band are not resolved (lengthen simulation.duration_s)"
            )
        })
    }

    /// Road length an instance at speed V needs, m (front wheel's travel plus margin).
    pub fn road_length(&self, speed: f64) -> f64 {
        speed * (self.steps as f64 + 1.0) * self.dt + 4.0 * self.road.dx
    }

    /// Eigenvalues of the linearised model with controller `ctrl` (an error, never a hang,
    /// for a controller without a time constant or a matrix the solver cannot resolve).
    pub fn eigenvalues(&self, ctrl: &ControlParams) -> Result<Vec<Complex64>> {
        ctrl.check()?;
        crate::model::eigen::eigenvalues(&linearise(&self.model, ctrl).a)
    }

    /// The RK4 step limit (s) for controller `ctrl`, from the linearised model's eigenvalues.
    pub fn step_limit(&self, ctrl: &ControlParams) -> Result<f64> {
        Ok(rk4_step_limit(&self.eigenvalues(ctrl)?))
    }

    /// Refuses a step beyond the RK4 stability limit of the linearised model, stating it.
    pub fn check_step(&self, ctrl: &ControlParams) -> Result<()> {
        let eigenvalues = self.eigenvalues(ctrl)?;
        let limit = rk4_step_limit(&eigenvalues);
        if self.dt > limit {
            let which = if ctrl.active {
                "sliding-mode"
            } else {
                "passive"
            };
            return Err(Error::param(
                "simulation.dt_s",
                format!(
                    "{} s exceeds the RK4 stability limit {:.4e} s of the linearised {which} model \
                     (fastest eigenvalue {:.4e} 1/s); choose dt_s below the limit, e.g. {:.3e} s \
                     (10 % margin)",
                    self.dt,
                    limit,
                    eigenvalues
                        .iter()
                        .map(|l| l.norm())
                        .fold(0.0, f64::max),
                    0.9 * limit
                ),
            ));
        }
        Ok(())
    }
}

/// The static wheel loads of `model` (its unilateral tyres' preloads where it has them),
/// NaN without a static equilibrium.
fn static_tyre_of(model: &ModelDescription) -> [f64; 4] {
    model
        .tyre_preloads()
        .unwrap_or_else(|| crate::model::static_loads(model).map_or([f64::NAN; 4], |l| l.tyre))
}
