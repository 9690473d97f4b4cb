//! Brake servo valve: a pressure-control valve that meters supply pressure to its outlet
//! (or vents it to return) to follow the command, with a first- or second-order response
//! and a slew-rate limit.
//!
//! The command is clipped to [p_return, p_supply] — the valve cannot make more than its
//! supply nor less than its return. First order: ṗ = clamp((p_c − p)/τ, −R, R), so a step
//! reaches 1 − e⁻¹ = 63.2 % at t = τ while the rate limit R does not bind. Second order:
//! p̈ = ω_n²·(p_c − p) − 2ζω_n·ṗ, with ṗ held within ±R (the rate state stops at the
//! limit: its derivative is cut while it pushes outward).

use serde::{Deserialize, Serialize};

use crate::model::{Checks, StateDecl, Subsystem};

/// The valve's data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveParams {
    /// Supply pressure (Pa, gauge): the most the valve can deliver.
    pub supply_pressure: f64,
    /// Return pressure (Pa, gauge): the least.
    #[serde(default)]
    pub return_pressure: f64,
    /// First-order time constant τ (s). Give it, or `natural_frequency` and
    /// `damping_ratio` for the second-order form.
    #[serde(default)]
    pub time_constant: Option<f64>,
    /// Second-order natural frequency ω_n (rad/s).
    #[serde(default)]
    pub natural_frequency: Option<f64>,
    /// Second-order damping ratio ζ (–).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Largest rate of pressure change R (Pa/s); none for no limit.
    #[serde(default)]
    pub rate_limit: Option<f64>,
}

impl ValveParams {
    pub fn check(&self, c: &mut Checks) {
        c.positive("valve.supply_pressure", self.supply_pressure);
        c.rule(
            self.return_pressure >= 0.0 && self.return_pressure < self.supply_pressure,
            "valve.return_pressure",
            self.return_pressure,
            "must lie in [0, supply_pressure)",
        );
        match (self.time_constant, self.natural_frequency, self.damping_ratio) {
            (Some(t), None, None) => c.positive("valve.time_constant", t),
            (None, Some(w), Some(z)) => {
                c.positive("valve.natural_frequency", w);
                c.positive("valve.damping_ratio", z);
            }
            _ => c.rule(
                false,
                "valve",
                format!(
                    "time_constant = {:?}, natural_frequency = {:?}, damping_ratio = {:?}",
                    self.time_constant, self.natural_frequency, self.damping_ratio
                ),
                "give time_constant (first order) or natural_frequency and damping_ratio (second order)",
            ),
        }
        if let Some(r) = self.rate_limit {
            c.positive("valve.rate_limit", r);
        }
    }
}

impl crate::model::NumberFields for ValveParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        match path {
            "supply_pressure" => Some(&mut self.supply_pressure),
            "return_pressure" => Some(&mut self.return_pressure),
            "time_constant" => self.time_constant.as_mut(),
            "natural_frequency" => self.natural_frequency.as_mut(),
            "damping_ratio" => self.damping_ratio.as_mut(),
            "rate_limit" => self.rate_limit.as_mut(),
            _ => None,
        }
    }
}

/// The built valve.
#[derive(Debug, Clone, Copy)]
pub struct ValveModel {
    lo: f64,
    hi: f64,
    /// 1/τ of the first order, or ω_n² and 2ζω_n of the second (`second` true).
    a: f64,
    b: f64,
    second: bool,
    rate: f64,
}

impl ValveModel {
    pub fn build(p: &ValveParams) -> Self {
        let rate = p.rate_limit.unwrap_or(f64::INFINITY);
        match (p.time_constant, p.natural_frequency, p.damping_ratio) {
            (Some(t), _, _) => Self { lo: p.return_pressure, hi: p.supply_pressure, a: 1.0 / t, b: 0.0, second: false, rate },
            (None, Some(w), Some(z)) => Self { lo: p.return_pressure, hi: p.supply_pressure, a: w * w, b: 2.0 * z * w, second: true, rate },
            _ => unreachable!("checked"),
        }
    }

    /// Outlet pressure (Pa) of the valve's states [p, ṗ].
    #[inline]
    pub fn pressure(x: &[f64]) -> f64 {
        x[0]
    }

    /// Writes the derivatives of [p, ṗ] for the command `command` (Pa).
    #[inline]
    pub fn derivatives(&self, command: f64, x: &[f64], d: &mut [f64]) {
        let pc = command.clamp(self.lo, self.hi);
        if self.second {
            let acc = self.a * (pc - x[0]) - self.b * x[1];
            d[0] = x[1];
            d[1] = if (x[1] >= self.rate && acc > 0.0) || (x[1] <= -self.rate && acc < 0.0) { 0.0 } else { acc };
        } else {
            d[0] = (self.a * (pc - x[0])).clamp(-self.rate, self.rate);
            d[1] = 0.0;
        }
    }
}

impl Subsystem for ValveModel {
    type Eval = ();
    const STATES: &'static [StateDecl] = &[StateDecl { name: "pressure", unit: "Pa" }, StateDecl { name: "pressure_rate", unit: "Pa/s" }];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{AdaptiveOptions, Dopri5, NoEvents, OdeSystem, StepOutcome};

    struct Step(ValveModel, f64);
    impl OdeSystem for Step {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, x: &[f64], d: &mut [f64]) {
            self.0.derivatives(self.1, x, d);
        }
    }

    fn response(p: &ValveParams, command: f64, t_end: f64) -> Vec<f64> {
        let v = ValveModel::build(p);
        let mut s = Step(v, command);
        let mut dp = Dopri5::new(2, AdaptiveOptions { rtol: 1e-10, atol: 1e-6, ..Default::default() });
        dp.init(&mut s, &mut NoEvents, 0.0, &[0.0, 0.0], t_end);
        while dp.step(&mut s, &mut NoEvents).unwrap() != StepOutcome::Finished {}
        dp.state().to_vec()
    }

    fn first(rate: Option<f64>) -> ValveParams {
        ValveParams {
            supply_pressure: 20.7e6,
            return_pressure: 0.0,
            time_constant: Some(0.04),
            natural_frequency: None,
            damping_ratio: None,
            rate_limit: rate,
        }
    }

    /// The first-order valve's step response reaches 1 − e⁻¹ = 63.2 % of the step at
    /// t = τ (to 1e-8 relative), and the command is clipped at the supply pressure.
    #[test]
    fn first_order_step_reaches_63_percent_at_tau() {
        let x = response(&first(None), 10e6, 0.04);
        assert!((x[0] / 10e6 - (1.0 - (-1.0f64).exp())).abs() < 1e-8, "{}", x[0] / 10e6);
        let x = response(&first(None), 50e6, 1.0);
        assert!((x[0] - 20.7e6).abs() < 1.0, "clipped at the supply: {}", x[0]);
    }

    /// With a rate limit that binds, the pressure ramps at exactly that rate: 50 MPa/s for
    /// 0.1 s gives 5 MPa (the unlimited rate starts at 10 MPa / 0.04 s = 250 MPa/s).
    #[test]
    fn rate_limit_binds() {
        let x = response(&first(Some(50e6)), 10e6, 0.1);
        assert!((x[0] - 5e6).abs() < 1e-3, "{}", x[0]);
    }

    /// The second-order valve at ζ = 0.5 overshoots its step by exp(−πζ/√(1 − ζ²)) = 16.3 %
    /// at the peak time π/(ω_n·√(1 − ζ²)) (the closed form of a damped oscillator).
    #[test]
    fn second_order_overshoot() {
        let (w, z) = (200.0, 0.5);
        let p = ValveParams {
            supply_pressure: 20.7e6,
            return_pressure: 0.0,
            time_constant: None,
            natural_frequency: Some(w),
            damping_ratio: Some(z),
            rate_limit: None,
        };
        let wd = w * (1.0f64 - z * z).sqrt();
        let x = response(&p, 10e6, std::f64::consts::PI / wd);
        let over = (-std::f64::consts::PI * z / (1.0f64 - z * z).sqrt()).exp();
        assert!((x[0] / 10e6 - 1.0 - over).abs() < 1e-7, "{} vs {}", x[0] / 10e6 - 1.0, over);
        assert!(x[1].abs() < 1e-3 * 10e6, "peak: rate {}", x[1]);
    }
}
