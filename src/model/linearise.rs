//! The linearised model about rest: dx/dt = A x + Bz z_road + Bv ż_road.
//!
//! Obtained by central differences of the nonlinear right-hand side itself (so it can never
//! disagree with the model); the model is linear but for sin/cos of pitch and roll, whose
//! second-order terms vanish at rest, so the differences are exact to rounding.

use nalgebra::DMatrix;

use super::controller::ControlParams;
use super::description::{ModelDescription, N_STATE};
use super::rhs::rhs;

/// State-space matrices of the linearised model.
#[derive(Clone, Debug)]
pub struct LinearModel {
    /// State matrix, N_STATE × N_STATE.
    pub a: DMatrix<f64>,
    /// Input matrix of the road heights, N_STATE × 4.
    pub b_z: DMatrix<f64>,
    /// Input matrix of the road vertical velocities, N_STATE × 4.
    pub b_zd: DMatrix<f64>,
    /// Whether the controller states take part (false for the passive model).
    pub with_controller: bool,
}

/// Linearises the model at rest. For the passive model the controller states are dropped
/// (they are identically zero there), leaving the 38 mechanical states.
pub fn linearise(desc: &ModelDescription, ctrl: &ControlParams) -> LinearModel {
    let n = if ctrl.active {
        N_STATE
    } else {
        2 * super::N_DOF
    };
    let h = 1e-6;
    let eval = |x: &[f64; N_STATE], z: &[f64; 4], zd: &[f64; 4]| {
        let mut d = [0.0; N_STATE];
        rhs(desc, ctrl, x, z, zd, &mut d);
        d
    };
    let zero = [0.0; N_STATE];
    let mut a = DMatrix::zeros(n, n);
    for j in 0..n {
        let (mut xp, mut xm) = (zero, zero);
        xp[j] = h;
        xm[j] = -h;
        let (fp, fm) = (
            eval(&xp, &[0.0; 4], &[0.0; 4]),
            eval(&xm, &[0.0; 4], &[0.0; 4]),
        );
        for i in 0..n {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut b_z = DMatrix::zeros(n, 4);
    let mut b_zd = DMatrix::zeros(n, 4);
    for j in 0..4 {
        let mut zp = [0.0; 4];
        zp[j] = h;
        let mut zm = [0.0; 4];
        zm[j] = -h;
        let (fp, fm) = (eval(&zero, &zp, &[0.0; 4]), eval(&zero, &zm, &[0.0; 4]));
        let (gp, gm) = (eval(&zero, &[0.0; 4], &zp), eval(&zero, &[0.0; 4], &zm));
        for i in 0..n {
            b_z[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            b_zd[(i, j)] = (gp[i] - gm[i]) / (2.0 * h);
        }
    }
    LinearModel {
        a,
        b_z,
        b_zd,
        with_controller: ctrl.active,
    }
}
