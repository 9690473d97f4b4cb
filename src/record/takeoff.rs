//! A take-off's figures: lift-off (the instant the last tyre leaves the runway: its time,
//! the distance rolled from the start and the ground speed), the screen (the CG risen
//! `screen_height` above its height standing: time, distance, speed) and the least tail
//! clearance on the way, for a tail point `tail_arm` = (Δx, Δz) from the CG in body axes
//! (z down): clearance = −z_cg + Δx·sin θ − Δz·cos θ above a flat runway, θ the pitch.
//!
//! Tip-up, at the release (the first row, the aircraft on its gear at its start thrust):
//! the foremost leg's share of the gear's vertical load — zero when an aft CG, or the
//! thrust's moment, lifts the nose — and the tip-back angle atan((x_cg − x_a)/h_cg)
//! between the vertical through the aftmost axle x_a and the line to the CG (h_cg its
//! height above a flat runway): the pitch at which the aircraft would tip onto its tail,
//! negative once the CG is behind the main gear.

use super::Recorder;
use crate::system::Channel;

/// The take-off recorder.
#[derive(Debug, Clone)]
pub struct TakeOffMetrics {
    legs: Vec<String>,
    screen_height: f64,
    tail_arm: Option<[f64; 2]>,
    /// Row indices of x, u, z, pitch (deg) and each leg's vertical load.
    idx: [usize; 4],
    loads: Vec<usize>,
    /// Row indices of each leg's axle x.
    axles: Vec<usize>,
    /// At the release: the foremost leg's share of the gear's load, and the tip-back angle.
    tip: Option<(f64, f64)>,
    start: Option<(f64, f64)>,
    on_ground: bool,
    liftoff: Option<[f64; 3]>,
    screen: Option<[f64; 3]>,
    min_tail: f64,
}

impl TakeOffMetrics {
    pub fn new(legs: &[String], screen_height: f64, tail_arm: Option<[f64; 2]>) -> Self {
        Self {
            legs: legs.to_vec(),
            screen_height,
            tail_arm,
            idx: [0; 4],
            loads: Vec::new(),
            axles: Vec::new(),
            tip: None,
            start: None,
            on_ground: false,
            liftoff: None,
            screen: None,
            min_tail: f64::INFINITY,
        }
    }

    pub fn required_channels(&self) -> Vec<String> {
        let mut v: Vec<String> = ["aircraft.x", "aircraft.u", "aircraft.z", "aircraft.pitch"].map(String::from).to_vec();
        v.extend(self.legs.iter().map(|l| format!("gear.{l}.vertical_load")));
        v.extend(self.legs.iter().map(|l| format!("gear.{l}.axle.x")));
        v
    }

    /// (metric name, unit, value): NaN for what the run did not reach.
    pub fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let n = f64::NAN;
        let (l, s) = (self.liftoff.unwrap_or([n; 3]), self.screen.unwrap_or([n; 3]));
        let mut v = vec![
            ("liftoff_time".to_string(), "s", l[0]),
            ("liftoff_distance".to_string(), "m", l[1]),
            ("liftoff_speed".to_string(), "m/s", l[2]),
            ("screen_time".to_string(), "s", s[0]),
            ("screen_distance".to_string(), "m", s[1]),
            ("screen_speed".to_string(), "m/s", s[2]),
            ("release_nose_load_fraction".to_string(), "-", self.tip.map_or(n, |t| t.0)),
            ("tip_back_angle".to_string(), "deg", self.tip.map_or(n, |t| t.1)),
        ];
        if self.tail_arm.is_some() {
            v.push(("min_tail_clearance".to_string(), "m", if self.min_tail.is_finite() { self.min_tail } else { n }));
        }
        v
    }
}

impl Recorder for TakeOffMetrics {
    fn begin(&mut self, c: &[Channel]) {
        let find = |n: &str| c.iter().position(|ch| ch.name == n).unwrap_or_else(|| panic!("TakeOffMetrics needs channel {n} in the row"));
        self.idx = [find("aircraft.x"), find("aircraft.u"), find("aircraft.z"), find("aircraft.pitch")];
        self.loads = self.legs.iter().map(|l| find(&format!("gear.{l}.vertical_load"))).collect();
        self.axles = self.legs.iter().map(|l| find(&format!("gear.{l}.axle.x"))).collect();
    }

    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        let (x, u, z, pitch) = (row[self.idx[0]], row[self.idx[1]], row[self.idx[2]], row[self.idx[3]].to_radians());
        let (x0, z0) = *self.start.get_or_insert((x, z));
        if self.tip.is_none() && !self.axles.is_empty() {
            // At the release, on the gear: the foremost leg's share of the load, and the
            // angle at the aftmost axle between the vertical and the line to the CG.
            let ax: Vec<f64> = self.axles.iter().map(|&i| row[i]).collect();
            let fore = (0..ax.len()).fold(0, |b, k| if ax[k] > ax[b] { k } else { b });
            let aft = ax.iter().copied().fold(f64::INFINITY, f64::min);
            let total: f64 = self.loads.iter().map(|&i| row[i]).sum();
            let share = if self.axles.len() > 1 && total > 0.0 { row[self.loads[fore]] / total } else { f64::NAN };
            self.tip = Some((share, ((x - aft) / -z).atan().to_degrees()));
        }
        let loaded = self.loads.iter().any(|&i| row[i] > 0.0);
        if loaded {
            self.on_ground = true;
        } else if self.on_ground && self.liftoff.is_none() {
            self.liftoff = Some([t, x - x0, u]);
        }
        if self.screen.is_none() {
            if let Some(arm) = self.tail_arm {
                self.min_tail = self.min_tail.min(tail_clearance(z, pitch, arm));
            }
            if z0 - z >= self.screen_height {
                self.screen = Some([t, x - x0, u]);
            }
        }
    }
}

/// The clearance (m) above a flat runway of the tail point `arm` = [Δx, Δz] (from the CG in
/// body axes, z down) with the CG at height −z and the pitch θ (rad, nose up):
/// −z + Δx·sin θ − Δz·cos θ.
#[inline]
pub fn tail_clearance(z: f64, pitch: f64, [dx, dz]: [f64; 2]) -> f64 {
    -z + dx * pitch.sin() - dz * pitch.cos()
}

/// CS 25.149(e)'s limit on the lateral deviation after an engine failure on the ground:
/// 30 ft (m).
pub const VMCG_DEVIATION_LIMIT: f64 = 9.144;

/// The lateral deviation after an engine failure (VMCG): from the first row with the
/// failure input up, the largest |y − y_f| from the line y_f the aircraft held at the
/// failure, when it came (s after the failure), and its margin to 30 ft.
#[derive(Debug, Clone, Default)]
pub struct VmcgMetrics {
    /// Row indices of y and of the failure input.
    idx: [usize; 2],
    failed: Option<(f64, f64)>,
    max: f64,
    when: f64,
}

impl VmcgMetrics {
    pub fn required_channels(&self) -> Vec<String> {
        vec!["aircraft.y".to_string(), "input.failed_engine".to_string()]
    }
    /// (metric name, unit, value): NaN when the engine never failed.
    pub fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let (m, w) = if self.failed.is_some() { (self.max, self.when) } else { (f64::NAN, f64::NAN) };
        vec![
            ("max_lateral_deviation".to_string(), "m", m),
            ("time_of_max_lateral_deviation".to_string(), "s", w),
            ("lateral_deviation_margin".to_string(), "m", VMCG_DEVIATION_LIMIT - m),
        ]
    }
}

impl Recorder for VmcgMetrics {
    fn begin(&mut self, c: &[Channel]) {
        let find = |n: &str| c.iter().position(|ch| ch.name == n).unwrap_or_else(|| panic!("VmcgMetrics needs channel {n} in the row"));
        self.idx = [find("aircraft.y"), find("input.failed_engine")];
    }
    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        let y = row[self.idx[0]];
        if self.failed.is_none() && row[self.idx[1]] > 0.5 {
            self.failed = Some((t, y));
        }
        if let Some((t0, y0)) = self.failed {
            let d = (y - y0).abs();
            if d > self.max {
                (self.max, self.when) = (d, t - t0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The engine fails at 2 s with the aircraft 0.3 m right of the line; it drifts to
    /// 0.3 − 4 sin(π(t − 2)/6) and back: the largest deviation is 4 m, 3 s after the
    /// failure, a margin of 5.144 m.
    #[test]
    fn deviation_from_the_failure_on() {
        let mut m = VmcgMetrics { idx: [0, 1], ..Default::default() };
        for k in 0..=1000 {
            let t = k as f64 * 0.01;
            let y = if t < 2.0 { 0.3 } else { 0.3 - 4.0 * (std::f64::consts::PI * (t - 2.0) / 6.0).sin() };
            m.record(t, &[y, if t >= 2.0 { 1.0 } else { 0.0 }]);
        }
        let f = m.fields();
        assert!((f[0].2 - 4.0).abs() < 1e-9 && (f[1].2 - 3.0).abs() < 1e-9 && (f[2].2 - 5.144).abs() < 1e-9, "{f:?}");
    }

    /// A scripted climb: on the ground (z = −3 m, loaded) to t = 10 s, then airborne and
    /// climbing at 2 m/s, pitched 10°: lift-off at 10 s and the distance rolled, the screen
    /// (10.7 m) 5.35 s later; the tail point 20 m aft and 1 m below the CG clears
    /// 3 − 20·sin 10° − cos 10° = −1.458 m at the rotation: a strike.
    #[test]
    fn scripted_climb() {
        let mut m = TakeOffMetrics::new(&["main".to_string()], 10.7, Some([-20.0, 1.0]));
        m.idx = [0, 1, 2, 3];
        m.loads = vec![4];
        for k in 0..=3000 {
            let t = k as f64 * 0.01;
            let (z, load, pitch) =
                if t <= 10.0 { (-3.0, 1e5, if t > 9.0 { 10.0 } else { 0.0 }) } else { (-3.0 - 2.0 * (t - 10.0), 0.0, 10.0) };
            m.record(t, &[50.0 * t, 50.0, z, pitch, load]);
        }
        let f = m.fields();
        let get = |n: &str| f.iter().find(|x| x.0 == n).unwrap().2;
        assert!((get("liftoff_time") - 10.01).abs() < 1e-9 && (get("liftoff_distance") - 500.5).abs() < 1e-9);
        assert!((get("screen_time") - 15.36).abs() < 0.011, "{}", get("screen_time"));
        let c = 3.0 - 20.0 * 10f64.to_radians().sin() - 10f64.to_radians().cos();
        assert!((get("min_tail_clearance") - c).abs() < 1e-9, "{}", get("min_tail_clearance"));
    }
}
