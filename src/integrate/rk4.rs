//! Classical fourth-order Runge–Kutta with a fixed step.
//!
//! x_{n+1} = x_n + h/6 (k1 + 2 k2 + 2 k3 + k4). The first stage k1 = f(t_n, x_n) may be
//! supplied by the caller ([`Rk4::step_with_k1`]): the simulation driver evaluates it
//! itself so the system's scratch values at (t_n, x_n) serve as the output sample at no
//! extra cost.

use super::OdeSystem;

/// Fixed-step RK4 with preallocated stage buffers.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    pub fn new(dim: usize) -> Self {
        Self { k1: vec![0.0; dim], k2: vec![0.0; dim], k3: vec![0.0; dim], k4: vec![0.0; dim], tmp: vec![0.0; dim] }
    }

    /// One step from (t, x) of size h, x updated in place.
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, x: &mut [f64], h: f64) {
        let mut k1 = std::mem::take(&mut self.k1);
        sys.rhs(t, x, &mut k1);
        self.step_with_k1(sys, t, x, h, &k1);
        self.k1 = k1;
    }

    /// One step given k1 = f(t, x) already evaluated by the caller.
    pub fn step_with_k1<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, x: &mut [f64], h: f64, k1: &[f64]) {
        let n = x.len();
        let hh = 0.5 * h;
        for i in 0..n {
            self.tmp[i] = x[i] + hh * k1[i];
        }
        sys.rhs(t + hh, &self.tmp, &mut self.k2);
        for i in 0..n {
            self.tmp[i] = x[i] + hh * self.k2[i];
        }
        sys.rhs(t + hh, &self.tmp, &mut self.k3);
        for i in 0..n {
            self.tmp[i] = x[i] + h * self.k3[i];
        }
        sys.rhs(t + h, &self.tmp, &mut self.k4);
        let h6 = h / 6.0;
        for i in 0..n {
            x[i] += h6 * (k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
    }

    /// Integrates from t0 to t1 in `n` equal steps.
    pub fn integrate<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t0: f64, x: &mut [f64], t1: f64, n: usize) {
        let h = (t1 - t0) / n as f64;
        for i in 0..n {
            self.step(sys, t0 + i as f64 * h, x, h);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Harmonic oscillator x'' = −ω²x, exact solution x = cos ωt.
    pub struct Oscillator {
        pub omega: f64,
    }
    impl OdeSystem for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
            d[0] = x[1];
            d[1] = -self.omega * self.omega * x[0];
        }
    }

    /// Non-autonomous test y' = y − t² + 1, y(0) = 0.5, exact y = (t+1)² − e^t/2
    /// (Burden & Faires' standard example).
    pub struct BurdenFaires;
    impl OdeSystem for BurdenFaires {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
            d[0] = x[0] - t * t + 1.0;
        }
    }

    /// Two event functions on x = cos t: its falling and its rising zero crossings.
    pub struct CosineZero;
    impl crate::integrate::EventFunctions for CosineZero {
        fn len(&self) -> usize {
            2
        }
        fn direction(&self, i: usize) -> crate::integrate::Direction {
            if i == 0 {
                crate::integrate::Direction::Falling
            } else {
                crate::integrate::Direction::Rising
            }
        }
        fn eval(&mut self, _t: f64, x: &[f64], g: &mut [f64]) {
            g[0] = x[0];
            g[1] = x[0];
        }
    }

    /// The crossings (time, index) a stepper locates on the unit oscillator over 5 s.
    pub fn cosine_crossings<S: crate::integrate::Stepper>(mut stepper: S) -> Vec<(f64, usize)> {
        let mut sys = Oscillator { omega: 1.0 };
        let mut ev = CosineZero;
        stepper.start(&mut sys, &mut ev, 0.0, &[1.0, 0.0], 5.0);
        let mut found = Vec::new();
        loop {
            match stepper.advance(&mut sys, &mut ev).unwrap() {
                crate::integrate::StepOutcome::Event { t, index } => found.push((t, index)),
                crate::integrate::StepOutcome::Finished => break,
                crate::integrate::StepOutcome::Step => {}
            }
        }
        found
    }

    /// The error at t = 2 of the Burden–Faires problem integrated by an adaptive stepper
    /// held to n equal steps (a tolerance so loose every step is accepted).
    pub fn burden_faires_error_held<S: crate::integrate::Stepper>(n: usize, make: impl Fn(crate::integrate::AdaptiveOptions) -> S) -> f64 {
        let h = 2.0 / n as f64;
        let mut stepper = make(crate::integrate::AdaptiveOptions { rtol: 1e10, atol: 1e10, h_max: h, h_init: h, ..Default::default() });
        let mut none = crate::integrate::NoEvents;
        stepper.start(&mut BurdenFaires, &mut none, 0.0, &[0.5], 2.0);
        while stepper.advance(&mut BurdenFaires, &mut none).unwrap() != crate::integrate::StepOutcome::Finished {}
        (stepper.state()[0] - (9.0 - 0.5 * 2f64.exp())).abs()
    }

    fn error_bf(n: usize) -> f64 {
        let mut x = [0.5];
        Rk4::new(1).integrate(&mut BurdenFaires, 0.0, &mut x, 2.0, n);
        (x[0] - (9.0 - 0.5 * 2f64.exp())).abs()
    }

    /// Burden & Faires table 5.8: RK4 with h = 0.2 gives y(2) = 5.3053630 against the exact
    /// 5.3054720.
    #[test]
    fn reproduces_textbook_value() {
        let mut x = [0.5];
        Rk4::new(1).integrate(&mut BurdenFaires, 0.0, &mut x, 2.0, 10);
        assert!((x[0] - 5.3053630).abs() < 5e-7, "{}", x[0]);
    }

    /// The observed order of convergence, log2(e(h)/e(h/2)), is 4.
    #[test]
    fn observed_order_is_four() {
        for n in [10, 20, 40] {
            let p = (error_bf(n) / error_bf(2 * n)).log2();
            assert!((p - 4.0).abs() < 0.15, "order {p} at n = {n}");
        }
        let osc_err = |n: usize| {
            let mut x = [1.0, 0.0];
            Rk4::new(2).integrate(&mut Oscillator { omega: 2.0 }, 0.0, &mut x, 3.0, n);
            (x[0] - (6.0f64).cos()).abs()
        };
        let p = (osc_err(200) / osc_err(400)).log2();
        assert!((p - 4.0).abs() < 0.15, "oscillator order {p}");
    }
}
