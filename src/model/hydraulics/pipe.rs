//! The brake pipe by the method of characteristics, the gallery orifice at its end and
//! the oil volume behind the brake pistons.
//!
//! Pipe (Wylie & Streeter, *Fluid Transients in Systems*, 1993, ch. 3). Along the
//! characteristics dx/dt = ±a the momentum and continuity equations become
//!
//! C⁺: p_P = C_P − B·Q_P,  C_P = p_{i−1} + B·Q_{i−1} − F(Q_{i−1})
//! C⁻: p_P = C_M + B·Q_P,  C_M = p_{i+1} − B·Q_{i+1} + F(Q_{i+1})
//!
//! with B = ρa/A the line's characteristic impedance and F(Q) = R_t·Q·|Q| + R_l·Q its
//! friction over a reach: turbulent (Darcy, R_t = f·ρ·Δx/(2·D·A²)) and laminar
//! (Hagen–Poiseuille, R_l = 32·μ·Δx/(D²·A), which damps the small oscillations a brake
//! line rings with), on a grid Δx = a·Δt (Courant number 1, where the scheme
//! propagates waves exactly). The wave speed follows Korteweg for a thin elastic wall:
//! a = √(K/ρ) / √(1 + K·D/(E·e)), K the oil's bulk modulus, D the bore, E and e the wall's
//! modulus and thickness.
//!
//! Boundaries. Upstream the servo valve holds the line's pressure (a pressure source):
//! p₀ = p_valve, Q₀ = (p₀ − C_M)/B. Downstream the gallery orifice feeds the brake volume:
//! Q_N = C_d·A_o·√(2|Δp|/ρ)·sign(Δp), Δp = p_N − p_b, with p_N = C_P − B·Q_N from the
//! last C⁺ line, and the brake volume's pressure p_b rising as C_b·ṗ_b = Q_N, C_b = V/K +
//! the pistons' and stack's compliance. The three are solved together each time step,
//! p_b by backward Euler (one closed-form square root: stable for any compliance).
//!
//! Coupling. The line is a sampled subsystem ([`BrakeLine`]): every sample period T_s it
//! marches k = T_s/Δt steps with the valve pressure of the sample, then holds the brake
//! pressure for the wheel until the next sample. The grid is fitted to the sample: the
//! number of reaches N is given, and the wave speed is adjusted to a' = L·k/(N·T_s) with
//! k the nearest whole number of steps (the usual way of fitting a MOC grid; the
//! configuration is refused if that moves the wave speed by more than 10 %).

use serde::{Deserialize, Serialize};

use crate::model::Checks;
use crate::system::{Inputs, SampledController, Scratch};

/// The brake pipe's data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeParams {
    /// Length L (m).
    pub length: f64,
    /// Bore D (m).
    pub bore: f64,
    /// Wall thickness e (m) and modulus E (Pa).
    pub wall_thickness: f64,
    pub wall_modulus: f64,
    /// Oil bulk modulus K (Pa) and density ρ (kg/m³).
    pub bulk_modulus: f64,
    pub oil_density: f64,
    /// Darcy friction factor f (–) of turbulent flow; 0 for none.
    #[serde(default)]
    pub friction_factor: f64,
    /// Oil dynamic viscosity μ (Pa·s) for the laminar friction; 0 for none.
    #[serde(default)]
    pub viscosity: f64,
    /// Reaches N of the grid.
    #[serde(default = "reaches")]
    pub reaches: usize,
    /// The sample period T_s (s) the line exchanges pressures with the rest at.
    #[serde(default = "sample_period")]
    pub sample_period: f64,
}

fn reaches() -> usize {
    20
}
fn sample_period() -> f64 {
    0.001
}

/// The gallery orifice and the brake's oil volume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GalleryParams {
    /// Orifice area A_o (m²) and discharge coefficient C_d (–).
    pub orifice_area: f64,
    pub discharge_coefficient: f64,
    /// Oil volume behind the pistons V (m³).
    pub volume: f64,
    /// The pistons' travel and the stack's give per pascal (m³/Pa), added to V/K.
    #[serde(default)]
    pub compliance: f64,
}

impl PipeParams {
    /// Korteweg's wave speed (m/s).
    pub fn wave_speed(&self) -> f64 {
        (self.bulk_modulus / self.oil_density).sqrt()
            / (1.0 + self.bulk_modulus * self.bore / (self.wall_modulus * self.wall_thickness)).sqrt()
    }

    /// Steps per sample k and the wave speed fitted to the grid (m/s).
    pub fn grid(&self) -> (usize, f64) {
        let dt = self.length / (self.reaches as f64 * self.wave_speed());
        let k = (self.sample_period / dt).round().max(1.0) as usize;
        (k, self.length * k as f64 / (self.reaches as f64 * self.sample_period))
    }

    pub fn check(&self, c: &mut Checks) {
        for (n, v) in [
            ("pipe.length", self.length),
            ("pipe.bore", self.bore),
            ("pipe.wall_thickness", self.wall_thickness),
            ("pipe.wall_modulus", self.wall_modulus),
            ("pipe.bulk_modulus", self.bulk_modulus),
            ("pipe.oil_density", self.oil_density),
            ("pipe.sample_period", self.sample_period),
        ] {
            c.positive(n, v);
        }
        c.non_negative("pipe.friction_factor", self.friction_factor);
        c.non_negative("pipe.viscosity", self.viscosity);
        c.rule((2..=2000).contains(&self.reaches), "pipe.reaches", self.reaches, "must lie in 2..=2000");
        if c.errors.is_empty() {
            let (k, a) = self.grid();
            let a0 = self.wave_speed();
            c.rule((a / a0 - 1.0).abs() <= 0.1, "pipe.reaches", self.reaches, &format!("fits the grid Δx = a·Δt to the {} s sample with {k} steps only by moving the wave speed from {a0:.0} to {a:.0} m/s (more than 10 %): choose reaches near a multiple of L/(a·T_s) = {:.2}", self.sample_period, self.length / (a0 * self.sample_period)));
        }
    }
}

impl crate::model::NumberFields for PipeParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "length" => &mut self.length,
            "bore" => &mut self.bore,
            "wall_thickness" => &mut self.wall_thickness,
            "wall_modulus" => &mut self.wall_modulus,
            "bulk_modulus" => &mut self.bulk_modulus,
            "oil_density" => &mut self.oil_density,
            "friction_factor" => &mut self.friction_factor,
            "viscosity" => &mut self.viscosity,
            "sample_period" => &mut self.sample_period,
            _ => return None,
        })
    }
}

impl crate::model::NumberFields for GalleryParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "orifice_area" => &mut self.orifice_area,
            "discharge_coefficient" => &mut self.discharge_coefficient,
            "volume" => &mut self.volume,
            "compliance" => &mut self.compliance,
            _ => return None,
        })
    }
}

impl GalleryParams {
    pub fn check(&self, c: &mut Checks) {
        c.positive("gallery.orifice_area", self.orifice_area);
        c.positive("gallery.discharge_coefficient", self.discharge_coefficient);
        c.positive("gallery.volume", self.volume);
        c.non_negative("gallery.compliance", self.compliance);
    }
}

/// The line's grid and state: node pressures and flows, the brake volume's pressure.
#[derive(Debug, Clone)]
pub struct Pipe {
    /// Characteristic impedance B (Pa·s/m³), turbulent friction R_t (Pa·s²/m⁶) and
    /// laminar friction R_l (Pa·s/m³) per reach.
    b: f64,
    r: f64,
    rl: f64,
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    cp: Vec<f64>,
    cm: Vec<f64>,
    /// Time step (s) and steps per sample.
    pub dt: f64,
    pub steps: usize,
    /// The downstream end: orifice k = C_d·A_o·√(2/ρ), brake capacitance C_b (m³/Pa), and
    /// pressure p_b; none for a closed end (the test cases).
    end: Option<(f64, f64)>,
    pub brake_pressure: f64,
    /// Wave speed in use (m/s).
    pub wave_speed: f64,
}

impl Pipe {
    /// A line at rest at pressure `p0` (Pa).
    pub fn new(p: &PipeParams, gallery: Option<&GalleryParams>, p0: f64) -> Self {
        let (steps, a) = p.grid();
        let area = std::f64::consts::PI * 0.25 * p.bore * p.bore;
        let n = p.reaches + 1;
        let dx = p.length / p.reaches as f64;
        let end = gallery
            .map(|g| (g.discharge_coefficient * g.orifice_area * (2.0 / p.oil_density).sqrt(), g.volume / p.bulk_modulus + g.compliance));
        Self {
            b: p.oil_density * a / area,
            r: p.friction_factor * p.oil_density * dx / (2.0 * p.bore * area * area),
            rl: 32.0 * p.viscosity * dx / (p.bore * p.bore * area),
            p: vec![p0; n],
            q: vec![0.0; n],
            cp: vec![0.0; n],
            cm: vec![0.0; n],
            dt: dx / a,
            steps,
            end,
            brake_pressure: p0,
            wave_speed: a,
        }
    }

    /// The characteristic impedance B = ρa/A.
    pub fn impedance(&self) -> f64 {
        self.b
    }

    /// One time step with the upstream pressure `p_up`; `q_end` prescribes the flow at the
    /// downstream end when the line has no gallery (a valve: 0 is closed).
    pub fn step(&mut self, p_up: f64, q_end: f64) {
        let n = self.p.len();
        let (b, r, rl) = (self.b, self.r, self.rl);
        for i in 0..n {
            let (p, q) = (self.p[i], self.q[i]);
            let f = r * q * q.abs() + rl * q;
            self.cp[i] = p + b * q - f;
            self.cm[i] = p - b * q + f;
        }
        for i in 1..n - 1 {
            let (c_p, c_m) = (self.cp[i - 1], self.cm[i + 1]);
            self.p[i] = 0.5 * (c_p + c_m);
            self.q[i] = (c_p - c_m) / (2.0 * b);
        }
        self.p[0] = p_up;
        self.q[0] = (p_up - self.cm[1]) / b;
        let c_p = self.cp[n - 2];
        match self.end {
            None => {
                self.q[n - 1] = q_end;
                self.p[n - 1] = c_p - b * q_end;
            }
            Some((k, cap)) => {
                // Q = k·sgn(y)·√|y|, y = c − β·Q: β·k·s + s² = |c| in s = √|y|.
                let beta = b + self.dt / cap;
                let c = c_p - self.brake_pressure;
                let s = 0.5 * (-(beta * k) + ((beta * k).powi(2) + 4.0 * c.abs()).sqrt());
                let q = (k * s).copysign(c);
                self.q[n - 1] = q;
                self.p[n - 1] = c_p - b * q;
                self.brake_pressure += self.dt * q / cap;
            }
        }
    }
}

/// A braked wheel's line as a sampled controller: marches the pipe over each sample with
/// the valve's outlet pressure and holds the brake pressure on the wheel's
/// `brake_line_pressure` input.
pub struct BrakeLine {
    pub pipe: Pipe,
    period: f64,
    /// State index of the valve's outlet pressure, input index of the held brake pressure.
    valve_state: usize,
    input: usize,
    started: bool,
}

impl BrakeLine {
    pub fn new(p: &PipeParams, g: &GalleryParams, valve_state: usize, input: usize) -> Self {
        let pipe = Pipe::new(p, Some(g), 0.0);
        let period = pipe.dt * pipe.steps as f64;
        Self { pipe, period, valve_state, input, started: false }
    }
}

impl SampledController for BrakeLine {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, x: &[f64], _scratch: &Scratch, inputs: &mut Inputs) {
        let p_valve = x[self.valve_state];
        if !self.started {
            // At rest at the valve's pressure when the run starts.
            self.started = true;
            self.pipe.p.fill(p_valve);
            self.pipe.q.fill(0.0);
            self.pipe.brake_pressure = p_valve;
        } else {
            for _ in 0..self.pipe.steps {
                self.pipe.step(p_valve, 0.0);
            }
        }
        inputs.hold(self.input, self.pipe.brake_pressure);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 20 m steel line of 10 mm bore with oil: a = 1328/√(1 + K·D/(E·e)).
    fn line(friction: f64) -> PipeParams {
        PipeParams {
            length: 20.0,
            bore: 0.01,
            wall_thickness: 0.001,
            wall_modulus: 2.0e11,
            bulk_modulus: 1.5e9,
            oil_density: 850.0,
            friction_factor: friction,
            viscosity: 0.0,
            reaches: 20,
            sample_period: 0.0008,
        }
    }

    /// A line flowing steadily at Q₀ from a reservoir at p₀ into a valve that closes at
    /// once: the march from the steady state.
    fn closed_valve(friction: f64) -> (Pipe, f64, f64) {
        let p = line(friction);
        let mut pipe = Pipe::new(&p, None, 10e6);
        let q0 = 2.0e-4;
        pipe.q.fill(q0);
        // Friction's steady gradient: p falls F(Q₀) a reach.
        for i in 0..pipe.p.len() {
            pipe.p[i] = 10e6 - (pipe.r * q0 * q0 + pipe.rl * q0) * i as f64;
        }
        (pipe, q0, 10e6)
    }

    /// Joukowsky: closing the valve instantly on a frictionless line raises its pressure
    /// by Δp = ρ·a·Δv (Δv the flow speed stopped), within 1 % (MOC gives it exactly), and
    /// the wave speed is Korteweg's to the grid fit.
    #[test]
    fn instant_closure_gives_the_joukowsky_surge() {
        let (mut pipe, q0, p0) = closed_valve(0.0);
        let area = std::f64::consts::PI * 0.25 * 0.01f64.powi(2);
        let dv = q0 / area;
        pipe.step(p0, 0.0);
        let surge = pipe.p[pipe.p.len() - 1] - p0;
        let expected = 850.0 * pipe.wave_speed * dv;
        assert!((surge / expected - 1.0).abs() < 1e-2, "Δp {surge} vs ρaΔv {expected}");
        let a0 = line(0.0).wave_speed();
        assert!((a0 - (1.5e9f64 / 850.0).sqrt() / (1.0f64 + 1.5e9 * 0.01 / (2.0e11 * 0.001)).sqrt()).abs() < 1e-9);
        assert!((pipe.wave_speed / a0 - 1.0).abs() < 0.1);
    }

    /// The surge at the valve alternates with period 4L/a: +Δp for 2L/a, −Δp for the next
    /// 2L/a, and at t = 2L/a the whole line is back at its initial pressure (the reflected
    /// wave has cancelled the surge everywhere), flowing backwards — frictionless, exactly.
    #[test]
    fn wave_period_and_return_to_initial_pressure() {
        let (mut pipe, q0, p0) = closed_valve(0.0);
        let n = pipe.p.len() - 1; // reaches: L/a = n steps
        let dp = pipe.impedance() * q0;
        let mut valve = Vec::new();
        for _ in 0..8 * n {
            pipe.step(p0, 0.0);
            valve.push(pipe.p[n] - p0);
        }
        // Steps 1..2n: +Δp; 2n+1..4n: −Δp; 4n+1..6n: +Δp again (period 4L/a = 4n steps).
        for (k, v) in valve.iter().enumerate() {
            let step = k + 1;
            let phase = ((step - 1) / (2 * n)) % 2;
            let want = if phase == 0 { dp } else { -dp };
            if step % (2 * n) != 0 {
                assert!((v - want).abs() < 1e-6 * dp, "step {step}: {v} vs {want}");
            }
        }
        let (mut pipe, _, _) = closed_valve(0.0);
        for _ in 0..2 * n {
            pipe.step(p0, 0.0);
        }
        assert!(pipe.p[..n].iter().all(|p| (p - p0).abs() < 1e-6 * dp), "after 2L/a the line is at p₀: {:?}", pipe.p);
        assert!(pipe.q[..n].iter().all(|q| (q + q0).abs() < 1e-9 * q0), "and flows back at −Q₀");
    }

    /// At Courant number 1 the scheme transports a wave exactly: a right-going pulse
    /// (p − p₀ = B·Q) set on the first half of a frictionless line arrives k reaches on
    /// with its shape unchanged to rounding.
    #[test]
    fn exact_propagation_at_courant_one() {
        let p = line(0.0);
        let mut pipe = Pipe::new(&p, None, 5e6);
        let b = pipe.impedance();
        let shape = |i: usize| if (2..8).contains(&i) { 1e5 * ((i - 2) as f64 * 0.5).sin() } else { 0.0 };
        for i in 0..pipe.p.len() {
            pipe.p[i] = 5e6 + shape(i);
            pipe.q[i] = shape(i) / b;
        }
        for _ in 0..6 {
            // The right-going wave never meets the valve within 6 steps; the upstream holds.
            pipe.step(5e6, pipe.q[pipe.q.len() - 1]);
        }
        for i in 8..pipe.p.len() - 1 {
            let want = 5e6 + shape(i - 6);
            assert!((pipe.p[i] - want).abs() < 1e-6, "node {i}: {} vs {want}", pipe.p[i]);
        }
    }

    /// With friction the surge decays from cycle to cycle, and (with the oil's laminar
    /// friction, μ = 0.017 Pa·s) the brake volume behind a
    /// gallery orifice fills to the upstream pressure and settles there (the oil column's
    /// inertia may overshoot it on the way; backward Euler keeps the volume stable at any
    /// capacitance).
    #[test]
    fn friction_damps_and_the_brake_volume_fills() {
        let (mut pipe, _, p0) = closed_valve(0.3);
        let n = pipe.p.len() - 1;
        let mut peaks = [0.0f64; 2];
        for k in 0..8 * n {
            pipe.step(p0, 0.0);
            let c = k / (4 * n);
            peaks[c.min(1)] = peaks[c.min(1)].max(pipe.p[n] - p0);
        }
        assert!(peaks[1] < peaks[0] && peaks[1] > 0.0, "{peaks:?}");
        let g = GalleryParams { orifice_area: 1e-5, discharge_coefficient: 0.6, volume: 1e-4, compliance: 1e-12 };
        let mut brake = Pipe::new(&PipeParams { viscosity: 0.017, ..line(0.03) }, Some(&g), 0.0);
        let mut top = 0.0f64;
        for _ in 0..20_000 {
            brake.step(10e6, 0.0);
            top = top.max(brake.brake_pressure);
        }
        assert!((brake.brake_pressure / 10e6 - 1.0).abs() < 1e-3, "{}", brake.brake_pressure);
        assert!(top < 10e6 * 1.5, "{top}");
    }
}
