//! An anti-skid law of your own, written in your crate against gearsim's public trait, run
//! on the shipped dynamometer case (73 m/s, full pressure, a flooded patch at 300 m).
//!
//! The law here is a slip-threshold law with hysteresis: each wheel's brake is released
//! while its slip (against the dynamometer's measured road speed) is above 0.25, and
//! reapplied at full metered pressure once the slip is back under 0.10.
//!
//!     cargo run --release --example custom_antiskid
//!
//! It prints the stop with your law and with the configured Mark II law.

use gearsim::model::antiskid::{AntiSkidController, AntiSkidInput, AntiSkidLaw};
use gearsim::scenario::driver::Quiet;
use gearsim::scenario::{run_case, run_case_with};
use gearsim::system::Schedule;

/// Release above `high` slip, reapply below `low`.
struct SlipThreshold {
    high: f64,
    low: f64,
    released: Vec<bool>,
}

impl AntiSkidLaw for SlipThreshold {
    fn period(&self) -> f64 {
        0.002 // s: 500 Hz
    }
    fn update(&mut self, input: &AntiSkidInput, limits: &mut [f64]) {
        for (k, w) in input.wheels.iter().enumerate() {
            let v = input.ground_speed.abs();
            let slip = if v > 3.0 { 1.0 - w.speed() / v } else { 0.0 };
            if slip > self.high {
                self.released[k] = true;
            } else if slip < self.low {
                self.released[k] = false;
            }
            limits[k] = if self.released[k] { 0.0 } else { f64::INFINITY };
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/configs/dynamometer_wet_patch_pbm.toml");
    let cfg = gearsim::config::load(&path, &[])?;
    let configured = run_case::<gearsim::record::History>(&cfg, None, &mut Quiet)?;
    let mine = run_case_with::<gearsim::record::History>(&cfg, None, &mut Quiet, &mut |sim| {
        // Replace the configured controllers by the new law on every braked leg.
        let model = sim.model.clone();
        sim.ws.controllers = Schedule::default();
        for leg in 0..model.legs.len() {
            let n = model.legs[leg].wheels.len();
            let law = Box::new(SlipThreshold { high: 0.25, low: 0.10, released: vec![false; n] });
            if let Some(c) = AntiSkidController::for_leg(&model, leg, law) {
                sim.ws.controllers.add(Box::new(c), 0.0);
            }
        }
    })?;
    for (name, r) in [("Mark II (configured)", &configured), ("slip threshold (this example)", &mine)] {
        let m = |n: &str| r.metric(n).unwrap_or(f64::NAN);
        println!(
            "{name:32} stop {:7.1} m in {:5.2} s, friction used {:5.1} %, {} skids",
            m("stopping_distance"),
            m("stopping_time"),
            100.0 * m("wheel_antiskid_efficiency"),
            m("wheel_skids")
        );
    }
    Ok(())
}
