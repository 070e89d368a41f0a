//! The vehicle–occupant model driven by one road, as an [`OdeModel`], and the CPU loop
//! that integrates one instance and hands every step's sample to a sink.

use crate::error::{Error, Result};
use crate::integrate::{OdeModel, Rk4};
use crate::model::plausibility::violation;
use crate::model::{rhs, ControlParams, ModelDescription, RhsExtras, N_DOF, N_STATE};
use crate::road::grid::{scaled_corner_inputs, RoadScale};
use crate::road::RoadGrid;

use super::scenario::{InstanceParams, Scenario};

/// The model on a given road at a given speed.
pub struct VehicleOde<'a> {
    /// Model data.
    pub desc: &'a ModelDescription,
    /// Controller setting.
    pub ctrl: ControlParams,
    /// Sampled road (a unit road shared by the instances on its seed, or an instance's own).
    pub grid: &'a RoadGrid,
    /// How this instance reads `grid`: √C and ramp-in ([`RoadScale::NONE`] for a grid that
    /// already holds the instance's road).
    pub scale: RoadScale,
    /// Forward speed, m/s.
    pub speed: f64,
}

impl VehicleOde<'_> {
    /// f(t, x) and the extras (forces, travel) of that evaluation.
    #[inline]
    pub fn eval(
        &self,
        t: f64,
        x: &[f64; N_STATE],
        dx: &mut [f64; N_STATE],
    ) -> (RhsExtras, [f64; 4]) {
        let (z, zd) =
            scaled_corner_inputs(self.grid, &self.scale, self.speed, self.desc.wheelbase, t);
        (rhs(self.desc, &self.ctrl, x, &z, &zd, dx), z)
    }
}

impl OdeModel for VehicleOde<'_> {
    fn dim(&self) -> usize {
        N_STATE
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let x: &[f64; N_STATE] = x.try_into().expect("state length");
        let dx: &mut [f64; N_STATE] = dx.try_into().expect("state length");
        self.eval(t, x, dx);
    }
}

/// What one step hands to a sink: the state at t_n and the derivative there.
pub struct Sample<'a> {
    /// Step index n (t = n·dt).
    pub step: u64,
    /// Time t_n, s.
    pub t: f64,
    /// State x_n.
    pub x: &'a [f64; N_STATE],
    /// dx/dt at t_n: its entries N_DOF..2·N_DOF are the accelerations.
    pub dx: &'a [f64; N_STATE],
    /// Forces and travels at t_n.
    pub extras: &'a RhsExtras,
    /// Road heights under the four corners at t_n, m.
    pub road: &'a [f64; 4],
}

impl Sample<'_> {
    /// Acceleration of degree of freedom `dof`, m/s² (rad/s² for pitch and roll).
    #[inline]
    pub fn accel(&self, dof: usize) -> f64 {
        self.dx[N_DOF + dof]
    }
}

/// The road grid instance `p` reads through its [`road_scale`]: the unit road (C = 1 m³, no
/// ramp-in) of its seed over its road length (CPU, f64), or, on a measured profile, its
/// stretch of the profile, unramped (`Scenario::check_road` has refused speeds the profile
/// cannot hold). Instances on the same seed of a synthetic road can share one grid of the
/// longest length any of them needs ([`unit_road`]); a measured stretch is the instance's own
/// (its offset depends on its drive length).
pub fn road_grid(scn: &Scenario, p: &InstanceParams) -> RoadGrid {
    if let Some(m) = &scn.measured {
        let length = scn.road_length(p.speed);
        return m.grid(scn.road.dx, m.offset(p.road_seed, length), length, 0.0);
    }
    unit_road(scn, p.road_seed, scn.road_length(p.speed))
}

/// The unit road of `seed` over [0, length] m.
pub fn unit_road(scn: &Scenario, seed: u32, length: f64) -> RoadGrid {
    RoadGrid::synthesize_unit(&scn.road, &scn.road.phase_table(seed), length)
}

/// How instance `p` reads its unit road: √C and the ramp-in over speed × ramp time.
pub fn road_scale(scn: &Scenario, p: &InstanceParams) -> RoadScale {
    RoadScale {
        // A measured profile is driven as measured: C does not shape it.
        sqrt_c: if scn.measured.is_some() {
            1.0
        } else {
            p.c.sqrt()
        },
        ramp_length: p.speed * scn.ramp_s,
    }
}

/// Integrates one instance from rest on the unit road `grid` of its seed (at least its
/// road length long), calling `sink` with the sample at every t_n, n = 0..steps. Returns the
/// final state. A non-finite state is an error naming the step.
pub fn integrate_instance(
    scn: &Scenario,
    p: &InstanceParams,
    grid: &RoadGrid,
    instance: u64,
    mut sink: impl FnMut(&Sample),
) -> Result<[f64; N_STATE]> {
    // The instance's own passive factors (a scenario already scaled for them is used as is).
    let scaled;
    let desc = if p.passive == scn.scales {
        &scn.model
    } else {
        scaled = scn.model_for(&p.passive);
        &scaled
    };
    let ode = VehicleOde {
        desc,
        ctrl: p.control,
        grid,
        scale: road_scale(scn, p),
        speed: p.speed,
    };
    let mut x = [0.0; N_STATE];
    let mut dx = [0.0; N_STATE];
    let mut rk = Rk4::new(N_STATE);
    let h = scn.dt;
    for n in 0..=scn.steps {
        let t = n as f64 * h;
        let (extras, road) = ode.eval(t, &x, &mut dx);
        let message = if !dx.iter().all(|v| v.is_finite()) || !x.iter().all(|v| v.is_finite()) {
            Some("non-finite state or derivative".to_string())
        } else {
            violation(desc, &x[..N_DOF], &extras.travel)
        };
        if let Some(message) = message {
            return Err(Error::Diverged {
                instance,
                step: n,
                time_s: t,
                message,
            });
        }
        sink(&Sample {
            step: n,
            t,
            x: &x,
            dx: &dx,
            extras: &extras,
            road: &road,
        });
        if n < scn.steps {
            rk.step(&ode, t, h, &mut x);
        }
    }
    Ok(x)
}
