//! Fixed-step classical Runge–Kutta (RK4) over any [`OdeModel`].

/// A right-hand side dx/dt = f(t, x) of fixed dimension.
pub trait OdeModel {
    /// State dimension.
    fn dim(&self) -> usize;
    /// Writes f(t, x) into `dx` (both of length `dim()`).
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);
}

/// Scratch space of one RK4 integrator, allocated once.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Scratch for a model of dimension `n`.
    pub fn new(n: usize) -> Self {
        Rk4 {
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }

    /// The derivative at the start of the last step (k1), e.g. the accelerations at t_n.
    pub fn k1(&self) -> &[f64] {
        &self.k1
    }

    /// Advances x from t to t + h.
    pub fn step<M: OdeModel + ?Sized>(&mut self, m: &M, t: f64, h: f64, x: &mut [f64]) {
        let n = x.len();
        m.rhs(t, x, &mut self.k1);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * h * self.k1[i];
        }
        m.rhs(t + 0.5 * h, &self.tmp, &mut self.k2);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * h * self.k2[i];
        }
        m.rhs(t + 0.5 * h, &self.tmp, &mut self.k3);
        for i in 0..n {
            self.tmp[i] = x[i] + h * self.k3[i];
        }
        m.rhs(t + h, &self.tmp, &mut self.k4);
        for i in 0..n {
            x[i] += h / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
    }

    /// Integrates `steps` steps of size h from t0; time is derived from the step counter
    /// (t = t0 + n·h), never accumulated, so it does not drift.
    pub fn integrate<M: OdeModel + ?Sized>(
        &mut self,
        m: &M,
        t0: f64,
        h: f64,
        steps: u64,
        x: &mut [f64],
    ) {
        for n in 0..steps {
            self.step(m, t0 + n as f64 * h, h, x);
        }
    }
}
