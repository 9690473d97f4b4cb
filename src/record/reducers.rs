//! Generic reducers over any output channel (max, min, max |x|, time of max/min, final,
//! time mean, RMS, integral), reduced online while the case runs.

use serde::{Deserialize, Serialize};

use crate::record::peak::may_pass;
use crate::record::Recorder;
use crate::system::Channel;

/// A generic reduction of one channel over the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reduce {
    Max,
    Min,
    MaxAbs,
    TimeOfMax,
    TimeOfMin,
    Final,
    /// Time average (trapezoidal).
    Mean,
    /// Root mean square over time (trapezoidal).
    Rms,
    /// ∫ value dt (trapezoidal).
    Integral,
}

impl Reduce {
    /// The unit of the result given the channel's unit.
    pub fn unit(self, channel_unit: &str) -> String {
        match self {
            Reduce::TimeOfMax | Reduce::TimeOfMin => "s".into(),
            Reduce::Integral => format!("{channel_unit}·s"),
            _ => channel_unit.into(),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Acc {
    max: f64,
    t_max: f64,
    min: f64,
    t_min: f64,
    max_abs: f64,
    last: f64,
    integral: f64,
    integral_sq: f64,
    t0: f64,
    t_last: f64,
    n: usize,
}

impl Default for Acc {
    fn default() -> Self {
        Self {
            max: f64::NEG_INFINITY,
            t_max: 0.0,
            min: f64::INFINITY,
            t_min: 0.0,
            max_abs: 0.0,
            last: f64::NAN,
            integral: 0.0,
            integral_sq: 0.0,
            t0: 0.0,
            t_last: 0.0,
            n: 0,
        }
    }
}

/// Reduces channels named at construction; a [`Recorder`].
#[derive(Debug, Clone)]
pub struct ChannelReducers {
    channels: Vec<String>,
    reduce: Vec<Reduce>,
    index: Vec<usize>,
    acc: Vec<Acc>,
}

impl ChannelReducers {
    pub fn new(specs: &[(String, Reduce)]) -> Self {
        Self {
            channels: specs.iter().map(|s| s.0.clone()).collect(),
            reduce: specs.iter().map(|s| s.1).collect(),
            index: Vec::new(),
            acc: vec![Acc::default(); specs.len()],
        }
    }

    pub fn values(&self) -> Vec<f64> {
        self.acc
            .iter()
            .zip(&self.reduce)
            .map(|(a, r)| {
                let span = a.t_last - a.t0;
                match r {
                    Reduce::Max => a.max,
                    Reduce::Min => a.min,
                    Reduce::MaxAbs => a.max_abs,
                    Reduce::TimeOfMax => a.t_max,
                    Reduce::TimeOfMin => a.t_min,
                    Reduce::Final => a.last,
                    Reduce::Mean => {
                        if span > 0.0 {
                            a.integral / span
                        } else {
                            a.last
                        }
                    }
                    Reduce::Rms => {
                        if span > 0.0 {
                            (a.integral_sq / span).sqrt()
                        } else {
                            a.last.abs()
                        }
                    }
                    Reduce::Integral => a.integral,
                }
            })
            .collect()
    }
}

impl Recorder for ChannelReducers {
    fn begin(&mut self, channels: &[Channel]) {
        self.index =
            self.channels.iter().map(|n| channels.iter().position(|c| &c.name == n).expect("reducer channel in the row")).collect();
        self.acc = vec![Acc::default(); self.channels.len()];
    }

    fn record(&mut self, t: f64, row: &[f64]) {
        for (a, &i) in self.acc.iter_mut().zip(&self.index) {
            let v = row[i];
            if a.n == 0 {
                a.t0 = t;
            } else {
                let dt = t - a.t_last;
                a.integral += 0.5 * (v + a.last) * dt;
                a.integral_sq += 0.5 * (v * v + a.last * a.last) * dt;
            }
            if v > a.max {
                a.max = v;
                a.t_max = t;
            }
            if v < a.min {
                a.min = v;
                a.t_min = t;
            }
            a.max_abs = a.max_abs.max(v.abs());
            a.last = v;
            a.t_last = t;
            a.n += 1;
        }
    }

    /// Where an extreme (max, min, max |x| and their times) could be passed between the
    /// step's ends ([`may_pass`]); the integrals and the final value take the rows they get.
    fn needs_between(&self, _t0: f64, start: &[f64], _t1: f64, end: &[f64]) -> bool {
        self.acc.iter().zip(&self.index).zip(&self.reduce).any(|((a, &i), r)| {
            let (y0, y1) = (start[i], end[i]);
            match r {
                Reduce::Max | Reduce::TimeOfMax => may_pass(y0, y1, a.max),
                Reduce::Min | Reduce::TimeOfMin => may_pass(-y0, -y1, -a.min),
                Reduce::MaxAbs => may_pass(y0.abs(), y1.abs(), a.max_abs),
                Reduce::Final | Reduce::Mean | Reduce::Rms | Reduce::Integral => false,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::Source;

    /// Reducers on a sampled sine, x = sin t over [0, π]: max 1 at π/2, integral 2,
    /// mean 2/π, RMS 1/√2, final 0.
    #[test]
    fn reducers_on_a_sine() {
        let specs: Vec<(String, Reduce)> =
            [Reduce::Max, Reduce::TimeOfMax, Reduce::Integral, Reduce::Mean, Reduce::Rms, Reduce::Final, Reduce::Min, Reduce::MaxAbs]
                .iter()
                .map(|r| ("x".to_string(), *r))
                .collect();
        let mut r = ChannelReducers::new(&specs);
        r.begin(&[Channel { name: "x".into(), unit: "m", source: Source::Time }]);
        let n = 10_000;
        for i in 0..=n {
            let t = std::f64::consts::PI * i as f64 / n as f64;
            r.record(t, &[t.sin()]);
        }
        let v = r.values();
        let pi = std::f64::consts::PI;
        assert!((v[0] - 1.0).abs() < 1e-9 && (v[1] - pi / 2.0).abs() < 1e-3);
        assert!((v[2] - 2.0).abs() < 1e-6);
        assert!((v[3] - 2.0 / pi).abs() < 1e-6);
        assert!((v[4] - 0.5f64.sqrt()).abs() < 1e-6);
        assert!(v[5].abs() < 1e-12 && v[6].abs() < 1e-12 && (v[7] - 1.0).abs() < 1e-9);
    }
}
