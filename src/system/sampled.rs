//! Sampled (discrete-time) controllers: anti-skid logic, digital steering, user control
//! laws. Each runs at its own period between integration steps, reads the state and the
//! last evaluation's record at its sample instant, and sets the inputs it drives; those
//! hold their values until its next sample (zero-order hold).
//!
//! The driver ([`crate::scenario::driver`]) schedules them: with the adaptive integrator
//! each sample instant is located in time (a step ends exactly there); with fixed-step RK4
//! a sample runs at the first step boundary at or past its instant.

use super::{Inputs, Scratch};

/// A discrete-time controller.
pub trait SampledController: Send {
    /// Sample period (s).
    fn period(&self) -> f64;
    /// One sample at time `t`: reads the state `x` and the evaluation record at (t, x),
    /// and sets the inputs it drives ([`Inputs::hold`]).
    fn update(&mut self, t: f64, x: &[f64], scratch: &Scratch, inputs: &mut Inputs);
}

/// The controllers of a case and their next sample instants.
///
/// Controller k samples at t₀ + n·T_k, each instant computed from its index n rather than
/// by adding T_k to the last one: a sum of ten thousand 10 ms periods drifts by ~1e-13 s
/// and leaves the last sample a hair before the run's end, and the integrator with a
/// 1e-14 s interval to cover.
#[derive(Default)]
pub struct Schedule {
    controllers: Vec<Box<dyn SampledController>>,
    next: Vec<f64>,
    origin: Vec<f64>,
    count: Vec<u64>,
}

impl std::fmt::Debug for Schedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Schedule {{ {} controllers, next {:?} }}", self.controllers.len(), self.next)
    }
}

impl Schedule {
    /// Adds a controller whose first sample is at `t0`.
    pub fn add(&mut self, c: Box<dyn SampledController>, t0: f64) {
        self.controllers.push(c);
        self.next.push(t0);
        self.origin.push(t0);
        self.count.push(0);
    }

    pub fn is_empty(&self) -> bool {
        self.controllers.is_empty()
    }

    /// Back to the first samples at `t0`.
    pub fn restart(&mut self, t0: f64) {
        for ((n, o), k) in self.next.iter_mut().zip(&mut self.origin).zip(&mut self.count) {
            (*n, *o, *k) = (t0, t0, 0);
        }
    }

    /// The next sample instants, one per controller.
    pub fn next_instants(&self) -> &[f64] {
        &self.next
    }

    /// Runs every controller due at time t (within `tolerance`); how many ran.
    pub fn run_due(&mut self, t: f64, tolerance: f64, x: &[f64], scratch: &Scratch, inputs: &mut Inputs) -> usize {
        let mut n = 0;
        for (((c, next), origin), count) in
            self.controllers.iter_mut().zip(self.next.iter_mut()).zip(&self.origin).zip(self.count.iter_mut())
        {
            if t >= *next - tolerance {
                c.update(t, x, scratch, inputs);
                // The grid of instants, not the instant it ran at: no drift with RK4.
                let p = c.period();
                while *next <= t + tolerance {
                    *count += 1;
                    *next = origin + *count as f64 * p;
                }
                n += 1;
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Count(f64, usize);
    impl SampledController for Count {
        fn period(&self) -> f64 {
            self.0
        }
        fn update(&mut self, _: f64, _: &[f64], _: &Scratch, _: &mut Inputs) {
            self.1 += 1;
        }
    }

    /// A 10 ms controller run over 20 s of samples, each at the instant the schedule gave:
    /// every instant is t₀ + n·T to the bit (a running sum of 0.01 is 7.99999999999998 by
    /// its 800th sample, the end of an 8 s run, which left the integrator a 2e-14 s
    /// interval it refused as a step too small), and every sample ran once.
    #[test]
    fn sample_instants_do_not_drift() {
        let mut s = Schedule::default();
        let (t0, p) = (0.25, 0.01);
        s.add(Box::new(Count(p, 0)), t0);
        let (scratch, mut inputs) = (Scratch::default(), Inputs::new(&[]));
        let mut summed = t0;
        for n in 1..=2000u32 {
            let t = s.next_instants()[0];
            assert_eq!(s.run_due(t, 1e-9, &[], &scratch, &mut inputs), 1);
            assert_eq!(s.next_instants()[0].to_bits(), (t0 + f64::from(n) * p).to_bits(), "sample {n}");
            summed += p;
        }
        assert!((summed - (t0 + 20.0)).abs() > 1e-13, "the running sum drifts: {summed}");
        s.restart(0.0);
        assert_eq!(s.next_instants(), &[0.0]);
    }
}
