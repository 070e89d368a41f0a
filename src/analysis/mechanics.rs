//! The second-order form M q̈ + C q̇ + K q = (road terms) of the linearised passive model.
//!
//! The linearisation gives A = [[0, I], [−M⁻¹K, −M⁻¹C]] for the 38 passive states, so K and
//! C follow from A's lower blocks and the diagonal inertia M, with no second copy of the
//! model's equations that could drift from `model::rhs`.

use nalgebra::{DMatrix, DVector};

use crate::model::{linearise, ControlParams, ModelDescription, N_DOF};

/// Mass, damping and stiffness matrices of the passive model about rest.
#[derive(Clone, Debug)]
pub struct MechanicalMatrices {
    /// Diagonal inertia, kg (kg·m² for pitch and roll), N_DOF.
    pub m: DVector<f64>,
    /// Stiffness, N/m (N·m/rad and mixed for the rotations), N_DOF × N_DOF, symmetric.
    pub k: DMatrix<f64>,
    /// Damping, N·s/m (and mixed), N_DOF × N_DOF, symmetric.
    pub c: DMatrix<f64>,
}

/// Extracts M, C and K of the passive model from its linearisation. K and C are
/// symmetrised, which removes only finite-difference rounding: every link of the model is a
/// two-point spring–damper, so the exact matrices are symmetric.
pub fn mechanical_matrices(desc: &ModelDescription) -> MechanicalMatrices {
    let lin = linearise(desc, &ControlParams::passive());
    let n = N_DOF;
    let m = DVector::from_column_slice(&desc.inertia);
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            k[(i, j)] = -m[i] * lin.a[(n + i, j)];
            c[(i, j)] = -m[i] * lin.a[(n + i, n + j)];
        }
    }
    let k = (&k + k.transpose()) * 0.5;
    let c = (&c + c.transpose()) * 0.5;
    MechanicalMatrices { m, k, c }
}

impl MechanicalMatrices {
    /// M^−½ X M^−½: the mass-normalised form whose symmetric eigenproblem gives the modes.
    pub fn mass_normalised(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.m.len();
        DMatrix::from_fn(n, n, |i, j| x[(i, j)] / (self.m[i] * self.m[j]).sqrt())
    }
}
