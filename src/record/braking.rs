//! Braking metrics, reduced online from the output stream: the stop (distance, time, mean
//! deceleration) and, for every braked leg, its brakes' torque, energy and temperatures
//! and how well the wheels used the friction there was (the anti-skid efficiency, skids,
//! the least wheel-speed ratio).
//!
//! The anti-skid efficiency is the mean friction coefficient the tyres developed over the
//! mean of the peak coefficient the surface offered under them, both averaged over the
//! time the brakes were on with the aircraft faster than [`RATIO_MIN_SPEED`] — the measure
//! CS/FAR 25.109(c)(2) classes anti-skid systems by (0.3 on-off, 0.5 quasi-modulating,
//! 0.8 fully modulating). A skid is an excursion of a wheel's speed ratio ω·R_e/V below
//! [`SKID_RATIO`] from above [`RECOVERED_RATIO`].

use serde::Serialize;

use crate::system::Channel;

use super::Recorder;

/// A wheel-speed ratio below which a wheel is skidding.
pub const SKID_RATIO: f64 = 0.8;
/// The ratio a wheel must come back above for its next dip to count as another skid.
pub const RECOVERED_RATIO: f64 = 0.9;
/// Below this ground speed (m/s) wheel-speed ratios and friction use are not judged: the
/// ratio of two small numbers says nothing, and the stop's last metres need no anti-skid.
pub const RATIO_MIN_SPEED: f64 = 5.0;

/// One braked leg's figures.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BrakeSummary {
    pub leg: String,
    /// Largest and time-mean brake torque over the time the brakes were on, of any wheel
    /// of the leg (N·m).
    pub peak_brake_torque: f64,
    pub mean_brake_torque: f64,
    /// Energy the leg's most loaded brake took in (J).
    pub brake_energy: f64,
    /// Highest friction-surface and heat-sink temperatures of its brakes (°C).
    pub peak_surface_temperature: f64,
    pub peak_heat_sink_temperature: f64,
    /// Mean developed friction over mean available peak friction (–).
    pub antiskid_efficiency: f64,
    /// Skids counted over all its wheels, and the least wheel-speed ratio.
    pub skids: f64,
    pub min_wheel_speed_ratio: f64,
}

impl BrakeSummary {
    /// (metric suffix, unit, value), in column order.
    pub fn fields(&self) -> [(&'static str, &'static str, f64); 8] {
        [
            ("peak_brake_torque", "N*m", self.peak_brake_torque),
            ("mean_brake_torque", "N*m", self.mean_brake_torque),
            ("brake_energy", "J", self.brake_energy),
            ("peak_brake_surface_temperature", "degC", self.peak_surface_temperature),
            ("peak_brake_heat_sink_temperature", "degC", self.peak_heat_sink_temperature),
            ("antiskid_efficiency", "-", self.antiskid_efficiency),
            ("skids", "-", self.skids),
            ("min_wheel_speed_ratio", "-", self.min_wheel_speed_ratio),
        ]
    }
}

/// Per-wheel channel indices and running sums.
#[derive(Debug, Clone, Default)]
struct WheelTrack {
    /// torque, power, surface and heat-sink temperature, ω, rolling radius, friction, peak
    /// friction, vertical force.
    idx: [usize; 9],
    energy: f64,
    skidding: bool,
}

/// One braked leg.
#[derive(Debug, Clone)]
pub struct BrakeMetrics {
    leg: String,
    wheels: Vec<WheelTrack>,
    s: BrakeSummary,
    torque_time: f64,
    braked_time: f64,
    mu_used: f64,
    mu_available: f64,
    /// The time of the last row, and each wheel's brake power there (for the trapezoids).
    last_t: Option<f64>,
    last_power: Vec<f64>,
}

impl BrakeMetrics {
    pub fn new(leg: &str, wheels: usize) -> Self {
        Self {
            leg: leg.to_string(),
            wheels: vec![WheelTrack::default(); wheels],
            s: BrakeSummary { leg: leg.to_string(), min_wheel_speed_ratio: f64::NAN, ..Default::default() },
            torque_time: 0.0,
            braked_time: 0.0,
            mu_used: 0.0,
            mu_available: 0.0,
            last_t: None,
            last_power: vec![0.0; wheels],
        }
    }

    pub fn leg(&self) -> &str {
        &self.leg
    }

    fn wheel_channels(&self, w: usize) -> [String; 9] {
        let p = format!("gear.{}.wheel[{w}].", self.leg);
        [
            "brake.torque",
            "brake.power",
            "brake.surface_temperature",
            "brake.heat_sink_temperature",
            "omega",
            "tyre.rolling_radius",
            "tyre.friction",
            "tyre.peak_friction",
            "tyre.vertical_force",
        ]
        .map(|n| format!("{p}{n}"))
    }

    pub fn required_channels(&self) -> Vec<String> {
        (0..self.wheels.len()).flat_map(|w| self.wheel_channels(w)).collect()
    }

    pub fn summary(&self) -> BrakeSummary {
        let mut s = self.s.clone();
        s.brake_energy = self.wheels.iter().map(|w| w.energy).fold(0.0, f64::max);
        s.mean_brake_torque = if self.braked_time > 0.0 { self.torque_time / self.braked_time } else { 0.0 };
        s.antiskid_efficiency = if self.mu_available > 0.0 { self.mu_used / self.mu_available } else { f64::NAN };
        s
    }

    /// One row with the ground speed `speed` (m/s).
    pub fn push(&mut self, t: f64, speed: f64, row: &[f64]) {
        let dt = self.last_t.map_or(0.0, |t0| t - t0);
        let mut torque_max = 0.0f64;
        let mut braked = false;
        let (mut used, mut avail) = (0.0, 0.0);
        let judged = speed > RATIO_MIN_SPEED;
        for (k, w) in self.wheels.iter_mut().enumerate() {
            let [it, ip, is, ih, io, ir, imu, ipk, iv] = w.idx;
            let torque = row[it];
            w.energy += 0.5 * (row[ip] + self.last_power[k]) * dt;
            self.last_power[k] = row[ip];
            torque_max = torque_max.max(torque.abs());
            braked |= torque.abs() > 0.0;
            self.s.peak_brake_torque = self.s.peak_brake_torque.max(torque.abs());
            self.s.peak_surface_temperature = self.s.peak_surface_temperature.max(row[is]);
            self.s.peak_heat_sink_temperature = self.s.peak_heat_sink_temperature.max(row[ih]);
            if judged && row[iv] > 0.0 {
                let ratio = row[io] * row[ir] / speed;
                self.s.min_wheel_speed_ratio =
                    if self.s.min_wheel_speed_ratio.is_nan() { ratio } else { self.s.min_wheel_speed_ratio.min(ratio) };
                if !w.skidding && ratio < SKID_RATIO {
                    w.skidding = true;
                    self.s.skids += 1.0;
                } else if w.skidding && ratio > RECOVERED_RATIO {
                    w.skidding = false;
                }
                used += row[imu].abs();
                avail += row[ipk];
            }
        }
        if braked {
            self.braked_time += dt;
            self.torque_time += torque_max * dt;
            if judged {
                self.mu_used += used * dt;
                self.mu_available += avail * dt;
            }
        }
        self.last_t = Some(t);
    }

    /// Finds its channels in the rows to come.
    pub fn begin(&mut self, channels: &[Channel]) {
        let find =
            |n: &String| channels.iter().position(|c| &c.name == n).unwrap_or_else(|| panic!("BrakeMetrics needs channel {n} in the row"));
        for w in 0..self.wheels.len() {
            let names = self.wheel_channels(w);
            for (k, n) in names.iter().enumerate() {
                self.wheels[w].idx[k] = find(n);
            }
        }
    }
}

/// The stop as a whole, with every braked leg's [`BrakeMetrics`].
#[derive(Debug, Clone)]
pub struct StopMetrics {
    pub brakes: Vec<BrakeMetrics>,
    /// time, aircraft.x, aircraft.u
    idx: [usize; 3],
    start: Option<(f64, f64, f64)>,
    end: (f64, f64, f64),
    /// The highest speed so far and its time, for a stop that decelerates from it.
    fastest: Option<(f64, f64)>,
}

/// The stop's figures.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StopSummary {
    /// Distance and time from the start of the run to its end (the stop condition), m and s.
    pub stopping_distance: f64,
    pub stopping_time: f64,
    /// (Speed at the start − at the end) / the time between (m/s²); for a rejected
    /// take-off, whose stopping distance and time count from the brake release, from its
    /// highest speed (V₁ and the engines' spool-down) instead.
    pub mean_deceleration: f64,
    /// Speed at the end (m/s).
    pub final_speed: f64,
}

impl StopSummary {
    pub fn fields(&self) -> [(&'static str, &'static str, f64); 4] {
        [
            ("stopping_distance", "m", self.stopping_distance),
            ("stopping_time", "s", self.stopping_time),
            ("mean_deceleration", "m/s^2", self.mean_deceleration),
            ("final_speed", "m/s", self.final_speed),
        ]
    }
}

impl StopMetrics {
    /// One [`BrakeMetrics`] per braked leg of the model.
    pub fn new(model: &crate::system::Model) -> Self {
        let brakes = model
            .legs
            .iter()
            .filter(|l| l.wheels.iter().any(|w| w.brake.is_some()))
            .map(|l| BrakeMetrics::new(&l.name, l.wheels.len()))
            .collect();
        Self { brakes, idx: [0; 3], start: None, end: (0.0, 0.0, 0.0), fastest: None }
    }

    /// The mean deceleration from the run's highest speed and its time, not the start's:
    /// a stop that first accelerates (a rejected take-off, from V₁).
    pub fn decelerating_from_highest_speed(mut self) -> Self {
        self.fastest = Some((0.0, f64::NEG_INFINITY));
        self
    }

    pub fn required_channels(&self) -> Vec<String> {
        let mut v: Vec<String> = ["time", "aircraft.x", "aircraft.u"].map(String::from).to_vec();
        for b in &self.brakes {
            v.extend(b.required_channels());
        }
        v
    }

    pub fn summary(&self) -> StopSummary {
        let (t0, x0, u0) = self.start.unwrap_or_default();
        let (t1, x1, u1) = self.end;
        let time = t1 - t0;
        let (tf, uf) = self.fastest.unwrap_or((t0, u0));
        StopSummary {
            stopping_distance: x1 - x0,
            stopping_time: time,
            mean_deceleration: if t1 > tf { (uf - u1) / (t1 - tf) } else { 0.0 },
            final_speed: u1,
        }
    }

    /// The summary for people, a line each.
    pub fn summary_lines(&self) -> Vec<String> {
        let s = self.summary();
        let mut out = vec![format!(
            "stopping distance      {:10.1} m in {:.2} s (mean deceleration {:.2} m/s², to {:.2} m/s)",
            s.stopping_distance, s.stopping_time, s.mean_deceleration, s.final_speed
        )];
        for b in &self.brakes {
            let b = b.summary();
            out.push(format!("gear.{} brakes:", b.leg));
            out.push(format!(
                "  brake torque peak      {:10.1} kN·m (mean {:.1} kN·m while braking)",
                b.peak_brake_torque * 1e-3,
                b.mean_brake_torque * 1e-3
            ));
            out.push(format!("  energy per brake       {:10.2} MJ", b.brake_energy * 1e-6));
            out.push(format!(
                "  peak temperature       {:10.0} °C surface, {:.0} °C heat sink",
                b.peak_surface_temperature, b.peak_heat_sink_temperature
            ));
            out.push(format!(
                "  friction used          {:10.1} % of the peak available ({} skids, least wheel-speed ratio {:.2})",
                b.antiskid_efficiency * 100.0,
                b.skids,
                b.min_wheel_speed_ratio
            ));
        }
        out
    }

    /// (metric name, unit, value) of the stop and of every braked leg.
    pub fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let mut v: Vec<(String, &'static str, f64)> = self.summary().fields().iter().map(|(n, u, x)| (n.to_string(), *u, *x)).collect();
        for b in &self.brakes {
            for (n, u, x) in b.summary().fields() {
                v.push((format!("{}_{n}", b.leg()), u, x));
            }
        }
        v
    }
}

impl Recorder for StopMetrics {
    fn begin(&mut self, channels: &[Channel]) {
        let find =
            |n: &str| channels.iter().position(|c| c.name == n).unwrap_or_else(|| panic!("StopMetrics needs channel {n} in the row"));
        self.idx = [find("time"), find("aircraft.x"), find("aircraft.u")];
        for b in &mut self.brakes {
            b.begin(channels);
        }
    }
    fn record(&mut self, t: f64, row: &[f64]) {
        let (x, u) = (row[self.idx[1]], row[self.idx[2]]);
        if self.start.is_none() {
            self.start = Some((t, x, u));
        }
        if let Some(f) = self.fastest.as_mut().filter(|f| u > f.1) {
            *f = (t, u);
        }
        self.end = (t, x, u);
        for b in &mut self.brakes {
            b.push(t, u, row);
        }
    }
}
