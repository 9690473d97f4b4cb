//! Envelope metrics of a drop or touchdown, reduced online while the case runs.
//!
//! - Peak vertical ground load on the gear and its time; peak load factor at the mass.
//! - Peak ground drag (the spin-up drag peak), the peak side load of a leg with lateral
//!   freedom, and the fore–aft leg load extremes: the
//!   spin-up peak (largest aft load, the axle wound back) and the spring-back peak
//!   (largest forward load as the leg springs forward once the wheel is up to speed),
//!   CS/FAR 25.473(d)'s "spin-up and spring-back".
//! - Maximum stroke and the margin to the compression stop; maximum tyre deflection and
//!   the margin to rim bottoming.
//! - Energy absorbed in compression and the absorption efficiency
//!   η = ∫F ds / (F_max · s_max) over the compression stroke, for the strut (strut force
//!   against stroke) and for the whole gear (vertical ground load against total closure,
//!   stroke plus tyre deflection): 1 is the ideal rectangle, Currey's metered struts
//!   reach 0.75–0.9.

use serde::Serialize;

use super::peak::may_pass;
use super::{Peak, Recorder};
use crate::system::Channel;

/// The metrics of one leg.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct DropSummary {
    pub leg: String,
    pub peak_vertical_load: f64,
    pub time_of_peak_vertical_load: f64,
    pub peak_load_factor: f64,
    pub peak_drag_load: f64,
    pub time_of_peak_drag_load: f64,
    /// Largest side load of the leg, |k_l·δ_l + c_l·δ̇_l| (N; zero under a planar airframe).
    pub peak_side_load: f64,
    pub time_of_peak_side_load: f64,
    pub spin_up_load: f64,
    pub time_of_spin_up_load: f64,
    pub spring_back_load: f64,
    pub time_of_spring_back_load: f64,
    pub max_stroke: f64,
    pub time_of_max_stroke: f64,
    pub stroke_margin: f64,
    pub max_tyre_deflection: f64,
    pub tyre_bottoming_margin: f64,
    pub peak_strut_force: f64,
    pub strut_energy: f64,
    pub strut_efficiency: f64,
    pub gear_energy: f64,
    pub gear_efficiency: f64,
}

impl DropSummary {
    /// The built-in drop metrics as (column suffix, unit, value).
    pub fn fields(&self) -> [(&'static str, &'static str, f64); 21] {
        [
            ("peak_vertical_load", "N", self.peak_vertical_load),
            ("time_of_peak_vertical_load", "s", self.time_of_peak_vertical_load),
            ("peak_load_factor", "g", self.peak_load_factor),
            ("peak_drag_load", "N", self.peak_drag_load),
            ("time_of_peak_drag_load", "s", self.time_of_peak_drag_load),
            ("peak_side_load", "N", self.peak_side_load),
            ("time_of_peak_side_load", "s", self.time_of_peak_side_load),
            ("spin_up_load", "N", self.spin_up_load),
            ("time_of_spin_up_load", "s", self.time_of_spin_up_load),
            ("spring_back_load", "N", self.spring_back_load),
            ("time_of_spring_back_load", "s", self.time_of_spring_back_load),
            ("max_stroke", "m", self.max_stroke),
            ("time_of_max_stroke", "s", self.time_of_max_stroke),
            ("stroke_margin", "m", self.stroke_margin),
            ("max_tyre_deflection", "m", self.max_tyre_deflection),
            ("tyre_bottoming_margin", "m", self.tyre_bottoming_margin),
            ("peak_strut_force", "N", self.peak_strut_force),
            ("strut_energy", "J", self.strut_energy),
            ("strut_efficiency", "-", self.strut_efficiency),
            ("gear_energy", "J", self.gear_energy),
            ("gear_efficiency", "-", self.gear_efficiency),
        ]
    }
}

/// Reduces one leg's channels into a [`DropSummary`].
#[derive(Debug, Clone)]
pub struct DropMetrics {
    leg: String,
    wheels: usize,
    stroke_limit: f64,
    /// Each tyre's bottoming deflection (m) and the largest deflection it reached.
    bottoming: Vec<f64>,
    tyre_max: Vec<f64>,
    idx: [usize; 8],
    tyre_idx: Vec<usize>,
    s: DropSummary,
    /// Peaks of the vertical load, ground drag, aft and forward leg load, stroke and load
    /// factor, refined between samples.
    peaks: [Peak; 7],
    prev: Option<(f64, f64, f64, f64)>,
    compressing: bool,
    strut_work: f64,
    gear_work: f64,
    peak_gear_closure: f64,
    peak_vertical_in_compression: f64,
}

impl DropMetrics {
    /// `stroke_limit` is the oleo stroke (m); `bottoming` each of the leg's tyres' bottoming
    /// deflection (m), one per wheel.
    pub fn new(leg: &str, stroke_limit: f64, bottoming: Vec<f64>) -> Self {
        Self {
            leg: leg.to_string(),
            wheels: bottoming.len(),
            stroke_limit,
            tyre_max: vec![0.0; bottoming.len()],
            bottoming,
            idx: [usize::MAX; 8],
            tyre_idx: Vec::new(),
            s: DropSummary { leg: leg.to_string(), spring_back_load: 0.0, ..Default::default() },
            peaks: [Peak::new(0.0); 7],
            prev: None,
            compressing: true,
            strut_work: 0.0,
            gear_work: 0.0,
            peak_gear_closure: 0.0,
            peak_vertical_in_compression: 0.0,
        }
    }

    /// The leg it reduces.
    pub fn leg(&self) -> &str {
        &self.leg
    }

    /// Channel names this reducer reads: eight leg channels, then each tyre's deflection.
    pub fn required_channels(&self) -> Vec<String> {
        let leg = &self.leg;
        let mut v: Vec<String> = ["vertical_load", "drag_load", "axle.bending_force", "oleo.stroke", "oleo.force"]
            .iter()
            .map(|n| format!("gear.{leg}.{n}"))
            .collect();
        v.push("aircraft.load_factor".into());
        v.push("time".into());
        v.push(format!("gear.{leg}.axle.side_force"));
        for w in 0..self.wheels {
            v.push(format!("gear.{leg}.wheel[{w}].tyre.deflection"));
        }
        v
    }

    pub fn summary(&self) -> DropSummary {
        let mut s = self.s.clone();
        let [v, d, up, back, st, nz, side] = &self.peaks;
        (s.peak_side_load, s.time_of_peak_side_load) = (side.value, side.time);
        (s.peak_vertical_load, s.time_of_peak_vertical_load) = (v.value, v.time);
        (s.peak_drag_load, s.time_of_peak_drag_load) = (d.value, d.time);
        (s.spin_up_load, s.time_of_spin_up_load) = (up.value, up.time);
        (s.spring_back_load, s.time_of_spring_back_load) = (back.value, back.time);
        (s.max_stroke, s.time_of_max_stroke) = (st.value, st.time);
        s.peak_load_factor = nz.value;
        s.stroke_margin = self.stroke_limit - s.max_stroke;
        // The least margin of any tyre to its own rim (a burst tyre's is not an intact one's).
        s.tyre_bottoming_margin = self.bottoming.iter().zip(&self.tyre_max).map(|(b, d)| b - d).fold(f64::INFINITY, f64::min);
        s.strut_energy = self.strut_work;
        s.strut_efficiency =
            if s.peak_strut_force > 0.0 && s.max_stroke > 0.0 { self.strut_work / (s.peak_strut_force * s.max_stroke) } else { 0.0 };
        s.gear_energy = self.gear_work;
        let denom = self.peak_vertical_in_compression * self.peak_gear_closure;
        s.gear_efficiency = if denom > 0.0 { self.gear_work / denom } else { 0.0 };
        s
    }
}

/// Below these a peak's signal has no crest worth the rows between a step's ends (N for
/// the loads, m for the stroke, g for the load factor): roundoff, such as a straight run's
/// side load of 10⁻⁸ N.
const PEAK_FLOORS: [f64; 7] = [1.0, 1.0, 1.0, 1.0, 1e-6, 1e-6, 1.0];

impl DropMetrics {
    /// The seven signals whose peaks are tracked, from a row: the vertical load, the
    /// ground drag, the fore–aft leg load aft and forward (minus the bending force on the
    /// axle, and it), the stroke, the load factor and |side load|.
    #[inline]
    fn peaked(&self, row: &[f64]) -> [f64; 7] {
        let [iv, id, ib, is, _, inz, _, iside] = self.idx;
        let aft = -row[ib];
        [row[iv], row[id], aft, -aft, row[is], row[inz], row[iside].abs()]
    }
}

impl Recorder for DropMetrics {
    fn begin(&mut self, channels: &[Channel]) {
        let find = |n: &String| channels.iter().position(|c| &c.name == n).unwrap_or(usize::MAX);
        let names = self.required_channels();
        for (k, n) in names[..8].iter().enumerate() {
            self.idx[k] = find(n);
        }
        self.tyre_idx = names[8..].iter().map(find).collect();
        assert!(self.idx.iter().chain(&self.tyre_idx).all(|&i| i != usize::MAX), "DropMetrics needs its channels in the row");
    }

    fn record(&mut self, t: f64, row: &[f64]) {
        let [_, _, _, is, iforce, ..] = self.idx;
        let (s, fs) = (row[is], row[iforce]);
        let peaked = self.peaked(row);
        let fv = peaked[0];
        for (p, y) in self.peaks.iter_mut().zip(peaked) {
            p.push(t, y);
        }
        let max_stroke = self.peaks[4].value;
        let s_ = &mut self.s;
        s_.peak_strut_force = s_.peak_strut_force.max(fs);
        let mut tyre = 0.0f64;
        for (&i, m) in self.tyre_idx.iter().zip(self.tyre_max.iter_mut()) {
            tyre = tyre.max(row[i]);
            *m = m.max(row[i]);
        }
        s_.max_tyre_deflection = s_.max_tyre_deflection.max(tyre);
        // Absorbed work over the first compression (until the stroke turns back).
        let closure = s.max(0.0) + tyre;
        if let Some((s0, f0, c0, v0)) = self.prev {
            if self.compressing {
                if s < s0 - 1e-9 && max_stroke > 1e-3 {
                    self.compressing = false;
                } else {
                    let ds = s.max(0.0) - s0.max(0.0);
                    self.strut_work += 0.5 * (fs + f0) * ds;
                    self.gear_work += 0.5 * (fv + v0) * (closure - c0);
                    self.peak_gear_closure = self.peak_gear_closure.max(closure);
                    self.peak_vertical_in_compression = self.peak_vertical_in_compression.max(fv);
                }
            }
        }
        self.prev = Some((s, fs, closure, fv));
    }

    /// Over the first compression every row counts (the absorbed work is integrated over
    /// the rows); after it, the rows between count where a peak could rise, or the strut
    /// force's or a tyre's deflection's largest value (unrefined) could ([`may_pass`]).
    fn needs_between(&self, _t0: f64, start: &[f64], t1: f64, end: &[f64]) -> bool {
        if self.compressing {
            return true;
        }
        if self.peaks.iter().zip(self.peaked(end)).zip(PEAK_FLOORS).any(|((p, y), floor)| p.may_rise(t1, y, floor)) {
            return true;
        }
        let passes = |i: usize, best: f64| may_pass(start[i], end[i], best);
        passes(self.idx[4], self.s.peak_strut_force) || self.tyre_idx.iter().zip(&self.tyre_max).any(|(&i, &m)| passes(i, m))
    }
}
