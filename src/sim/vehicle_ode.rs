//! The vehicle–occupant model driven by one road, as an [`OdeModel`], and the CPU loop
//! that integrates one instance and hands every step's sample to a sink.

use crate::error::{Error, Result};
use crate::integrate::{OdeModel, Rk4};
use crate::model::{rhs, ControlParams, ModelDescription, RhsExtras, N_DOF, N_STATE};
use crate::road::{corner_inputs, RoadGrid};

use super::scenario::{InstanceParams, Scenario};

/// The model on a given road at a given speed.
pub struct VehicleOde<'a> {
    /// Model data.
    pub desc: &'a ModelDescription,
    /// Controller setting.
    pub ctrl: ControlParams,
    /// Sampled road.
    pub grid: &'a RoadGrid,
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
        let (z, zd) = corner_inputs(self.grid, self.speed, self.desc.wheelbase, t);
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

/// Synthesises the instance's road grid (CPU, f64), or resamples its stretch of the
/// measured profile (`Scenario::check_road` has refused speeds the profile cannot hold).
pub fn road_grid(scn: &Scenario, p: &InstanceParams) -> RoadGrid {
    if let Some(m) = &scn.measured {
        let length = scn.road_length(p.speed);
        return m.grid(
            scn.road.dx,
            m.offset(p.road_seed, length),
            length,
            p.speed * scn.ramp_s,
        );
    }
    let table = scn.road.phase_table(p.road_seed);
    RoadGrid::synthesize(
        &scn.road,
        &table,
        p.c,
        p.speed * scn.ramp_s,
        scn.road_length(p.speed),
    )
}

/// Integrates one instance from rest, calling `sink` with the sample at every t_n,
/// n = 0..steps. Returns the final state. A non-finite state is an error naming the step.
pub fn integrate_instance(
    scn: &Scenario,
    p: &InstanceParams,
    grid: &RoadGrid,
    instance: u64,
    mut sink: impl FnMut(&Sample),
) -> Result<[f64; N_STATE]> {
    let ode = VehicleOde {
        desc: &scn.model,
        ctrl: p.control,
        grid,
        speed: p.speed,
    };
    let mut x = [0.0; N_STATE];
    let mut dx = [0.0; N_STATE];
    let mut rk = Rk4::new(N_STATE);
    let h = scn.dt;
    for n in 0..=scn.steps {
        let t = n as f64 * h;
        let (extras, road) = ode.eval(t, &x, &mut dx);
        if !dx.iter().all(|v| v.is_finite()) || !x.iter().all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                instance,
                step: n,
                time_s: t,
                message: "non-finite state or derivative".into(),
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
