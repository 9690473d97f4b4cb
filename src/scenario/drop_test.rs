//! The single-leg drop test (CS/FAR 25.723 energy absorption, 25.473 limit landing loads).
//!
//! The leg carries the drop mass; the assembly is trimmed to a steady descent at the sink
//! rate with the gear hanging at full extension (the strut's gas pre-load held by the
//! extension stop), the wheel a given clearance above the platform, and then released.
//! Three variants fall out of two speeds:
//! - vertical drop: no forward speed, wheel still;
//! - spin-up drop: the mass moves forward at the landing speed onto a still platform with
//!   the wheel not rotating;
//! - pre-spun drop: the mass has no forward speed and the wheel is spun up to a peripheral
//!   speed, onto a still platform (the drop-rig way of producing spin-up loads).
//! The lift factor λ (lift = λ·weight of the dropped assembly) is an input: a constant
//! (CS/FAR 25.473 allows λ = 1) or programmed against time.

use serde::{Deserialize, Serialize};

use super::trim::{trim, Target, TrimError, TrimProblem, TrimReport};
use crate::integrate::OdeSystem;
use crate::model::aircraft::state as ac;
use crate::system::{Signal, System, INPUT_LIFT_FACTOR};
use crate::table::Table1;

/// Drop-test settings in a configuration file's `[scenario]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropTest {
    /// Sink rate at release (m/s), positive down: 3.05 m/s is the CS/FAR 25.473 limit at
    /// design landing weight, 3.66 m/s the 25.723 reserve-energy drop.
    pub sink_rate: f64,
    /// Forward speed of the mass over the platform (m/s); with a still wheel, a spin-up drop.
    #[serde(default)]
    pub forward_speed: f64,
    /// Peripheral speed of the pre-spun wheel (m/s), ω·R₀ at release.
    #[serde(default)]
    pub wheel_speed: f64,
    /// Gap between the tyre and the platform at release (m); 0 is just touching.
    #[serde(default)]
    pub initial_clearance: f64,
    /// Lift factor λ: lift as a fraction of the dropped weight.
    #[serde(default = "one")]
    pub lift_factor: f64,
    /// Lift factor programmed against time (overrides `lift_factor`).
    #[serde(default)]
    pub lift_schedule: Option<LiftSchedule>,
    /// Simulated time (s).
    #[serde(default = "one")]
    pub duration: f64,
}

fn one() -> f64 {
    1.0
}

/// λ(t) as a table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftSchedule {
    pub time: Vec<f64>,
    pub lift_factor: Vec<f64>,
}

impl DropTest {
    pub fn check(&self, c: &mut crate::model::Checks) {
        c.in_range("sink_rate", self.sink_rate, 0.0, 10.0);
        c.in_range("forward_speed", self.forward_speed, 0.0, 150.0);
        c.in_range("wheel_speed", self.wheel_speed, 0.0, 150.0);
        c.in_range("initial_clearance", self.initial_clearance, 0.0, 5.0);
        c.in_range("lift_factor", self.lift_factor, 0.0, 2.0);
        c.rule(self.duration > 0.0 && self.duration <= 600.0, "duration", self.duration, "must lie in (0, 600] s");
        if let Some(s) = &self.lift_schedule {
            c.table("lift_schedule", "time", &s.time, "lift_factor", &s.lift_factor);
        }
    }

    /// The lift-factor signal.
    pub fn lift_signal(&self) -> Signal {
        match &self.lift_schedule {
            Some(s) => Signal::Table { t0: 0.0, table: Table1::new(s.time.clone(), s.lift_factor.clone()).expect("checked") },
            None => Signal::Constant(self.lift_factor),
        }
    }

    /// Sets the inputs, builds the release state and trims it. Returns the state and the
    /// trim report.
    pub fn initial_state(&self, sys: &mut System) -> Result<(Vec<f64>, TrimReport), TrimError> {
        sys.inputs.set_initial(INPUT_LIFT_FACTOR, self.lift_signal());
        sys.inputs.reset();
        let mut x = vec![0.0; sys.dim()];
        let a = sys.aircraft_offset();
        // Trim high above the platform, where no tyre touches; shift down afterwards.
        let z_high = -10.0;
        x[a + ac::Z] = z_high;
        x[a + ac::U] = self.forward_speed;
        x[a + ac::W] = self.sink_rate;
        let mut free = Vec::new();
        let mut targets = Vec::new();
        for l in 0..sys.leg_count() {
            let off = sys.leg_axle_offset(l);
            let p = sys.leg_structure(l).clone();
            let (es, _) = p.axes();
            x[off] = p.length * es[0];
            x[off + 1] = z_high + p.length * es[1];
            x[off + 2] = self.forward_speed;
            x[off + 3] = self.sink_rate;
            for (w, woff) in sys.wheel_offsets(l).into_iter().enumerate() {
                x[woff] = self.wheel_speed / sys.tyre_radius(l, w);
            }
            let name = sys.leg_name(l).to_string();
            free.push((off, format!("gear.{name}.axle.x")));
            free.push((off + 1, format!("gear.{name}.axle.z")));
            targets.push(Target { name: format!("gear.{name}.axle relative u̇"), terms: vec![(off + 2, 1.0), (a + ac::U, -1.0)] });
            targets.push(Target { name: format!("gear.{name}.axle relative ẇ"), terms: vec![(off + 3, 1.0), (a + ac::W, -1.0)] });
        }
        let problem = TrimProblem { free, targets, tolerance: 1e-8, max_iterations: 50 };
        let report = trim(sys, 0.0, &mut x, &problem)?;
        // Place the lowest tyre at the clearance above the platform (z = 0, down positive).
        let mut lowest = f64::NEG_INFINITY;
        for l in 0..sys.leg_count() {
            let off = sys.leg_axle_offset(l);
            for w in 0..sys.wheel_offsets(l).len() {
                lowest = lowest.max(x[off + 1] + sys.tyre_radius(l, w));
            }
        }
        let dz = -self.initial_clearance - lowest;
        x[a + ac::Z] += dz;
        for l in 0..sys.leg_count() {
            x[sys.leg_axle_offset(l) + 1] += dz;
        }
        sys.x_start = x[a + ac::X];
        let mut report = report;
        for (name, v) in report.free_states.iter_mut() {
            if name.ends_with(".z") {
                *v += dz;
            }
        }
        Ok((x, report))
    }
}
