//! A steady turn's figures: the lateral acceleration, radius and speed over a closing
//! window of the run, and each leg's side load against its vertical load.
//!
//! Over the window [t_w, end] the track angle χ = atan2(v, u) of the ground velocity is
//! followed sample to sample (unwrapped), so the turn rate is Δχ/Δt, the lateral
//! acceleration V̄·Δχ/Δt (positive turning right) and the radius V̄/(Δχ/Δt), with V̄ the
//! mean ground speed. Each leg's ratio ΣF_y/ΣF_z over its tyres is averaged over the window
//! in time (trapezoids): in a steady turn every tyre carries m·a_y/W of its vertical load
//! when the yaw moments balance (CS/FAR 25.495 asks for 0.5). The mean yaw moment of each
//! leg's tyres about its strut and its mean vertical load are what a pivoting gear's
//! torque is checked with (CS/FAR 25.503).

use serde::Serialize;

use super::peak::may_pass;
use super::Recorder;

/// A turn radius (m) past which the run is straight, its radius infinite: the track of a
/// straight run turns by roundoff only, a radius of 10¹⁷ m.
pub const STRAIGHT_RADIUS: f64 = 1e5;
use crate::system::Channel;

/// One leg's channels and running integrals.
#[derive(Debug, Clone)]
struct LegTurn {
    name: String,
    wheels: usize,
    /// Row indices of each wheel's side (with lateral freedom) and vertical force, and of
    /// the leg's yaw moment.
    idx: Vec<(Option<usize>, usize)>,
    yaw: usize,
    peak_yaw: f64,
    ratio_integral: f64,
    side_integral: f64,
    yaw_integral: f64,
    vertical_integral: f64,
    /// time, ratio, ΣF_y, yaw moment, ΣF_z
    last: Option<(f64, f64, f64, f64, f64)>,
}

/// The steady-turn recorder.
#[derive(Debug, Clone)]
pub struct TurnMetrics {
    window_start: f64,
    /// Row indices of u and, with lateral freedom, v.
    u: usize,
    v: Option<usize>,
    /// Whether the airframe has lateral freedom; without it (3-DOF) the run is straight and
    /// every side force zero by symmetry, and no channel holds them.
    lateral: bool,
    legs: Vec<LegTurn>,
    chi: f64,
    start: Option<(f64, f64)>,
    end: (f64, f64),
    last_chi: f64,
    speed_integral: f64,
    last_speed: Option<(f64, f64)>,
}

/// The steady turn's figures.
#[derive(Debug, Clone, Default, Serialize)]
pub struct TurnSummary {
    /// Lateral acceleration (g, positive turning right), radius (m), mean ground speed (m/s).
    pub lateral_acceleration: f64,
    pub radius: f64,
    pub speed: f64,
    /// Per leg, in [`LegTurnSummary`].
    pub legs: Vec<LegTurnSummary>,
}

/// One leg's figures in a turn.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LegTurnSummary {
    pub name: String,
    /// Mean ΣF_y/ΣF_z over the window (–) and mean ΣF_y (N).
    pub side_load_ratio: f64,
    pub mean_side_load: f64,
    /// Largest |yaw moment| of its tyres about the strut over the whole run, and its mean
    /// over the window (N·m): a pivoting gear's torque, CS/FAR 25.503.
    pub peak_yaw_moment: f64,
    pub mean_yaw_moment: f64,
    /// Mean ΣF_z over the window (N).
    pub mean_vertical_load: f64,
}

impl TurnMetrics {
    /// For legs (name, wheel count), averaging from `window_start` (s) on, on an airframe
    /// with lateral freedom (`lateral`) or without (a 3-DOF one's straight roll).
    pub fn new(legs: &[(String, usize)], window_start: f64, lateral: bool) -> Self {
        Self {
            window_start,
            u: 0,
            v: None,
            lateral,
            legs: legs
                .iter()
                .map(|(n, w)| LegTurn {
                    name: n.clone(),
                    wheels: *w,
                    idx: Vec::new(),
                    yaw: 0,
                    peak_yaw: 0.0,
                    ratio_integral: 0.0,
                    side_integral: 0.0,
                    yaw_integral: 0.0,
                    vertical_integral: 0.0,
                    last: None,
                })
                .collect(),
            chi: 0.0,
            start: None,
            end: (0.0, 0.0),
            last_chi: 0.0,
            speed_integral: 0.0,
            last_speed: None,
        }
    }

    pub fn required_channels(&self) -> Vec<String> {
        let mut v = vec!["aircraft.u".to_string()];
        if self.lateral {
            v.push("aircraft.v".to_string());
        }
        for l in &self.legs {
            for w in 0..l.wheels {
                if self.lateral {
                    v.push(format!("gear.{}.wheel[{w}].tyre.side_force", l.name));
                }
                v.push(format!("gear.{}.wheel[{w}].tyre.vertical_force", l.name));
            }
            v.push(format!("gear.{}.yaw_moment", l.name));
        }
        v
    }

    pub fn summary(&self) -> TurnSummary {
        let Some((t0, chi0)) = self.start else {
            return TurnSummary { lateral_acceleration: f64::NAN, radius: f64::NAN, speed: f64::NAN, legs: Vec::new() };
        };
        let (t1, chi1) = self.end;
        let span = t1 - t0;
        let rate = (chi1 - chi0) / span;
        let speed = self.speed_integral / span;
        let radius = speed / rate.abs();
        TurnSummary {
            lateral_acceleration: speed * rate / crate::model::G,
            radius: if radius > STRAIGHT_RADIUS { f64::INFINITY } else { radius },
            speed,
            legs: self
                .legs
                .iter()
                .map(|l| LegTurnSummary {
                    name: l.name.clone(),
                    side_load_ratio: l.ratio_integral / span,
                    mean_side_load: l.side_integral / span,
                    peak_yaw_moment: l.peak_yaw,
                    mean_yaw_moment: l.yaw_integral / span,
                    mean_vertical_load: l.vertical_integral / span,
                })
                .collect(),
        }
    }

    /// (metric name, unit, value).
    pub fn fields(&self) -> Vec<(String, &'static str, f64)> {
        let s = self.summary();
        let mut v = vec![
            ("turn_lateral_acceleration".to_string(), "g", s.lateral_acceleration),
            ("turn_radius".to_string(), "m", s.radius),
            ("turn_speed".to_string(), "m/s", s.speed),
        ];
        for l in &self.legs {
            let f = s.legs.iter().find(|x| x.name == l.name).cloned().unwrap_or(LegTurnSummary {
                side_load_ratio: f64::NAN,
                mean_side_load: f64::NAN,
                mean_yaw_moment: f64::NAN,
                mean_vertical_load: f64::NAN,
                ..Default::default()
            });
            v.push((format!("{}_side_load_ratio", l.name), "-", f.side_load_ratio));
            v.push((format!("{}_mean_side_load", l.name), "N", f.mean_side_load));
            v.push((format!("{}_peak_yaw_moment", l.name), "N·m", l.peak_yaw));
            v.push((format!("{}_mean_yaw_moment", l.name), "N·m", f.mean_yaw_moment));
            v.push((format!("{}_mean_vertical_load", l.name), "N", f.mean_vertical_load));
        }
        v
    }
}

/// Below this a yaw moment (N·m) is roundoff, not a peak to sample between rows.
const YAW_FLOOR: f64 = 1.0;

impl Recorder for TurnMetrics {
    fn begin(&mut self, c: &[Channel]) {
        let find = |n: &str| c.iter().position(|ch| ch.name == n).unwrap_or_else(|| panic!("TurnMetrics needs channel {n} in the row"));
        let lateral = self.lateral;
        (self.u, self.v) = (find("aircraft.u"), lateral.then(|| find("aircraft.v")));
        for l in &mut self.legs {
            l.idx = (0..l.wheels)
                .map(|w| {
                    (
                        lateral.then(|| find(&format!("gear.{}.wheel[{w}].tyre.side_force", l.name))),
                        find(&format!("gear.{}.wheel[{w}].tyre.vertical_force", l.name)),
                    )
                })
                .collect();
            l.yaw = find(&format!("gear.{}.yaw_moment", l.name));
        }
    }

    #[inline]
    fn record(&mut self, t: f64, row: &[f64]) {
        let (u, v) = (row[self.u], self.v.map_or(0.0, |i| row[i]));
        let chi = v.atan2(u);
        // Unwrapped: the turn may go past ±180°.
        let mut d = chi - self.last_chi;
        if d > std::f64::consts::PI {
            d -= 2.0 * std::f64::consts::PI;
        } else if d < -std::f64::consts::PI {
            d += 2.0 * std::f64::consts::PI;
        }
        self.chi += d;
        self.last_chi = chi;
        for l in &mut self.legs {
            l.peak_yaw = l.peak_yaw.max(row[l.yaw].abs());
        }
        if t < self.window_start {
            return;
        }
        if self.start.is_none() {
            self.start = Some((t, self.chi));
        }
        self.end = (t, self.chi);
        let speed = u.hypot(v);
        if let Some((t0, s0)) = self.last_speed {
            self.speed_integral += 0.5 * (speed + s0) * (t - t0);
        }
        self.last_speed = Some((t, speed));
        for l in &mut self.legs {
            let (mut fy, mut fz) = (0.0, 0.0);
            for &(i, j) in &l.idx {
                fy += i.map_or(0.0, |i| row[i]);
                fz += row[j];
            }
            let ratio = if fz > 0.0 { fy / fz } else { 0.0 };
            let yaw = row[l.yaw];
            if let Some((t0, r0, f0, y0, z0)) = l.last {
                l.ratio_integral += 0.5 * (ratio + r0) * (t - t0);
                l.side_integral += 0.5 * (fy + f0) * (t - t0);
                l.yaw_integral += 0.5 * (yaw + y0) * (t - t0);
                l.vertical_integral += 0.5 * (fz + z0) * (t - t0);
            }
            l.last = Some((t, ratio, fy, yaw, fz));
        }
    }
    /// Where a leg's largest yaw moment (unrefined) could grow; the window's means take
    /// the rows they get.
    fn needs_between(&self, _t0: f64, start: &[f64], _t1: f64, end: &[f64]) -> bool {
        self.legs.iter().any(|l| may_pass(start[l.yaw].abs(), end[l.yaw].abs(), l.peak_yaw.max(YAW_FLOOR)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ground track on a circle of radius 20 m at 10 m/s (turning right, through ±180°)
    /// gives 0.5097 g, 20 m and 10 m/s; a leg with side force 0.5 of its vertical force
    /// averages 0.5.
    #[test]
    fn circle_gives_its_acceleration_and_radius() {
        let mut m = TurnMetrics::new(&[("nose".to_string(), 1)], 1.0, true);
        (m.u, m.v) = (0, Some(1));
        m.legs[0].idx = vec![(Some(2), 3)];
        m.legs[0].yaw = 3;
        let (v, r) = (10.0, 20.0);
        for k in 0..=2000 {
            let t = k as f64 * 0.005;
            let chi = v / r * t + 2.0;
            m.record(t, &[v * chi.cos(), v * chi.sin(), 5e3, 1e4]);
        }
        let s = m.summary();
        assert!((s.lateral_acceleration - v * v / r / crate::model::G).abs() < 1e-9, "{}", s.lateral_acceleration);
        assert!((s.radius - r).abs() < 1e-9 && (s.speed - v).abs() < 1e-9);
        assert!((s.legs[0].side_load_ratio - 0.5).abs() < 1e-12);
        assert!((s.legs[0].mean_yaw_moment - 1e4).abs() < 1e-9 && (s.legs[0].mean_vertical_load - 1e4).abs() < 1e-9);
    }
}
