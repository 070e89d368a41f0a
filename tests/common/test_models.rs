//! ODE test models that come with their known solutions.

use ridesweep::integrate::OdeModel;

/// x' = λx, x(t) = x0 e^{λt}.
pub struct Decay {
    pub lambda: f64,
}

impl OdeModel for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = self.lambda * x[0];
    }
}

impl Decay {
    pub fn exact(&self, x0: f64, t: f64) -> f64 {
        x0 * (self.lambda * t).exp()
    }
}

/// Damped oscillator x'' + 2ζω x' + ω² x = 0 from x(0) = 1, x'(0) = 0 (underdamped).
pub struct Oscillator {
    pub omega: f64,
    pub zeta: f64,
}

impl OdeModel for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * self.omega * x[1] - self.omega * self.omega * x[0];
    }
}

impl Oscillator {
    pub fn exact(&self, t: f64) -> f64 {
        let wd = self.omega * (1.0 - self.zeta * self.zeta).sqrt();
        let s = self.zeta * self.omega;
        (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin())
    }
}
