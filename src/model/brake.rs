//! Wheel brake: torque from pressure, friction against pressure, speed and temperature,
//! stiction of a stopped wheel, and a two-node thermal model (heat sink and friction
//! surface).
//!
//! Torque capacity. A multi-disc brake with N friction faces, total piston area A and
//! effective friction radius r clamps its stack with the pressure above the retraction
//! springs' p_r:
//!
//! T_cap = μ_b · N · A · max(p − p_r, 0) · r,  μ_b = μ₀ · f_p(p) · f_v(v_s) · f_θ(θ_s)
//!
//! with f_p, f_v, f_θ optional factor tables against pressure, the rubbing speed at the
//! effective radius v_s = |ω|·r and the friction-surface temperature θ_s (each 1 where not
//! given) — or a measured torque-gain table T_cap(p) (a dynamometer's torque–pressure
//! curve), still scaled by f_v and f_θ.
//!
//! Stiction. A brake slips at its capacity, T_b = T_cap·sign(ω), while the wheel turns
//! faster than the stick speed ω_s. Below it the brake holds: its torque is what keeps the
//! wheel still, the tyre's torque D·R_l − M_rr about the axle plus I·ω/τ_s, within
//! ±T_cap (Karnopp's stick–slip model with a restoring term: what speed remains decays with
//! the time constant τ_s, so a held wheel comes to rest and does not creep). When the
//! tyre's torque exceeds the capacity the clamp lets the wheel turn again, continuously.
//!
//! Heat. The brake power P = T_b·ω enters the friction surface, a node of a fraction φ of
//! the heat-sink mass m; it conducts into the rest of the sink with the time constant τ_θ
//! of the surface node, and the sink loses heat to the air through a conductance h:
//!
//! φ·m·c·θ̇_s = P − G·(θ_s − θ_h),  (1 − φ)·m·c·θ̇_h = G·(θ_s − θ_h) − h·(θ_h − θ_a),
//! G = φ·m·c/τ_θ
//!
//! so the surface runs hotter than the bulk while it brakes (the thermal lag) and the two
//! meet afterwards. Energy: P is dissipated mechanical energy (the ledger's `brake_heat`);
//! the thermal states only tell where it went.
//!
//! Stator mode (optional `[stator]`). The stator stack and housing, of inertia I_s, sit on
//! the axle through the torque tube's torsional stiffness k_s and damping c_s, so the
//! brake torque reaches the axle through a spring: I_s·θ̈_s = T_b − k_s·θ_s − c_s·θ̇_s, and
//! the friction acts on the rotors' speed relative to the stators, ω − θ̇_s. With the
//! wheel on its tyre this is the brake's torsional mode whose self-excitation under
//! falling friction with speed is brake chatter, and whose reaction through the leg is
//! gear walk. Held, rotor and stator move together and the brake carries
//! (I_s·τ_tyre + I_w·τ_s)/(I_w + I_s), τ_s = k_s·θ_s + c_s·θ̇_s. The torque tube stores
//! ½k_s·θ_s², the stack ½I_s·θ̇_s², and its damping is the ledger's `stator_damping`.

use serde::{Deserialize, Serialize};

use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, InputDecl, StateDecl, Subsystem};
use crate::table::Table1;

/// A factor against one variable, as two arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FactorTable {
    /// The abscissa: pressure (Pa), rubbing speed (m/s) or temperature (°C).
    pub x: Vec<f64>,
    /// The factor on the nominal friction (–).
    pub factor: Vec<f64>,
}

/// A measured torque against pressure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueTable {
    /// Brake pressure (Pa, gauge).
    pub pressure: Vec<f64>,
    /// Torque capacity (N·m) at the nominal friction.
    pub torque: Vec<f64>,
}

/// The heat sink.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThermalParams {
    /// Heat-sink mass m (kg): rotors and stators.
    pub heat_sink_mass: f64,
    /// Specific heat c (J/(kg·K)).
    pub specific_heat: f64,
    /// Fraction φ of the mass in the friction-surface node (–).
    #[serde(default = "surface_fraction")]
    pub surface_fraction: f64,
    /// Time constant τ_θ of the surface node's conduction into the sink (s).
    #[serde(default = "surface_time_constant")]
    pub surface_time_constant: f64,
    /// Heat-sink and ambient temperature at the start (°C).
    #[serde(default = "ambient")]
    pub initial_temperature: f64,
    /// Conductance h from the heat sink to the air (W/K); 0 holds the heat for the stop.
    #[serde(default)]
    pub cooling: f64,
}

fn surface_fraction() -> f64 {
    0.1
}
fn surface_time_constant() -> f64 {
    2.0
}
fn ambient() -> f64 {
    15.0
}
fn stiction_time() -> f64 {
    0.005
}
fn stick_speed() -> f64 {
    0.05
}

/// Brake data file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeParams {
    /// Number of friction faces N (a stack of n rotors has 2n).
    #[serde(default)]
    pub faces: f64,
    /// Total piston area A (m²).
    #[serde(default)]
    pub piston_area: f64,
    /// Effective friction radius r (m).
    #[serde(default)]
    pub effective_radius: f64,
    /// Retraction pressure p_r (Pa): below it the stack is not clamped.
    #[serde(default)]
    pub retract_pressure: f64,
    /// Nominal friction coefficient μ₀ of the stack (–).
    #[serde(default)]
    pub friction: f64,
    /// Instead of faces, area, radius and friction: the torque against pressure.
    #[serde(default)]
    pub torque_table: Option<TorqueTable>,
    /// Friction factor against pressure (Pa).
    #[serde(default)]
    pub friction_vs_pressure: Option<FactorTable>,
    /// Friction factor against rubbing speed at the effective radius (m/s).
    #[serde(default)]
    pub friction_vs_speed: Option<FactorTable>,
    /// Friction factor against friction-surface temperature (°C).
    #[serde(default)]
    pub friction_vs_temperature: Option<FactorTable>,
    /// Wheel speed below which the brake holds the wheel (rad/s).
    #[serde(default = "stick_speed")]
    pub stick_speed: f64,
    /// Time constant τ_s in which a held wheel's remaining speed decays (s).
    #[serde(default = "stiction_time")]
    pub stiction_time: f64,
    pub thermal: ThermalParams,
    /// The stator stack's torsional mode on the axle; none for a rigid housing.
    #[serde(default)]
    pub stator: Option<StatorParams>,
    #[serde(default)]
    pub source: String,
}

/// The stator stack and housing on the torque tube.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatorParams {
    /// Torsional inertia of the stators and housing about the axle (kg·m²).
    pub inertia: f64,
    /// Torsional stiffness k_s (N·m/rad) and damping c_s (N·m·s/rad) of the torque tube.
    pub stiffness: f64,
    #[serde(default)]
    pub damping: f64,
}

impl StatorParams {
    /// Torque-tube torque τ_s = k_s·θ_s + c_s·θ̇_s (N·m) at states [θ_s, θ̇_s].
    #[inline]
    pub fn torque(&self, x: &[f64]) -> f64 {
        self.stiffness * x[0] + self.damping * x[1]
    }

    /// Stored energy of the torque tube and the stack's motion (J).
    pub fn energy(&self, x: &[f64]) -> f64 {
        0.5 * self.stiffness * x[0] * x[0] + 0.5 * self.inertia * x[1] * x[1]
    }
}

/// The stator's states, declared beside the brake's where it has one.
pub struct Stator;

impl Subsystem for Stator {
    type Eval = ();
    const STATES: &'static [StateDecl] =
        &[StateDecl { name: "stator_twist", unit: "rad" }, StateDecl { name: "stator_rate", unit: "rad/s" }];
}

impl BrakeParams {
    pub fn check(&self, c: &mut Checks) {
        match &self.torque_table {
            Some(t) => {
                if let Some(tab) = c.table("torque_table", "pressure", &t.pressure, "torque", &t.torque) {
                    c.rule(
                        t.torque.iter().all(|v| *v >= 0.0) && tab.is_non_decreasing(),
                        "torque_table.torque",
                        format!("{:?}", t.torque),
                        "must be ≥ 0 and not fall with pressure",
                    );
                }
                for (n, v) in [
                    ("faces", self.faces),
                    ("piston_area", self.piston_area),
                    ("effective_radius", self.effective_radius),
                    ("friction", self.friction),
                ] {
                    c.rule(v == 0.0, n, v, "give either torque_table or faces, piston_area, effective_radius and friction, not both");
                }
            }
            None => {
                c.positive("faces", self.faces);
                c.positive("piston_area", self.piston_area);
                c.positive("effective_radius", self.effective_radius);
                c.in_range("friction", self.friction, 0.0, 2.0);
                c.rule(self.friction > 0.0, "friction", self.friction, "must be greater than 0 (or give torque_table)");
            }
        }
        c.non_negative("retract_pressure", self.retract_pressure);
        for (n, t) in [
            ("friction_vs_pressure", &self.friction_vs_pressure),
            ("friction_vs_speed", &self.friction_vs_speed),
            ("friction_vs_temperature", &self.friction_vs_temperature),
        ] {
            if let Some(t) = t {
                c.table(n, "x", &t.x, "factor", &t.factor);
                c.rule(
                    t.factor.iter().all(|v| *v >= 0.0 && v.is_finite()),
                    &format!("{n}.factor"),
                    format!("{:?}", t.factor),
                    "factors must be ≥ 0",
                );
            }
        }
        c.positive("stick_speed", self.stick_speed);
        c.positive("stiction_time", self.stiction_time);
        let th = &self.thermal;
        c.positive("thermal.heat_sink_mass", th.heat_sink_mass);
        c.positive("thermal.specific_heat", th.specific_heat);
        c.rule(
            th.surface_fraction > 0.0 && th.surface_fraction < 1.0,
            "thermal.surface_fraction",
            th.surface_fraction,
            "must lie in (0, 1)",
        );
        c.positive("thermal.surface_time_constant", th.surface_time_constant);
        c.in_range("thermal.initial_temperature", th.initial_temperature, -60.0, 1500.0);
        c.non_negative("thermal.cooling", th.cooling);
        if let Some(s) = &self.stator {
            c.positive("stator.inertia", s.inertia);
            c.positive("stator.stiffness", s.stiffness);
            c.non_negative("stator.damping", s.damping);
        }
    }
}

impl super::NumberFields for BrakeParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "faces" => &mut self.faces,
            "piston_area" => &mut self.piston_area,
            "effective_radius" => &mut self.effective_radius,
            "retract_pressure" => &mut self.retract_pressure,
            "friction" => &mut self.friction,
            "stick_speed" => &mut self.stick_speed,
            "stiction_time" => &mut self.stiction_time,
            "thermal.heat_sink_mass" => &mut self.thermal.heat_sink_mass,
            "thermal.specific_heat" => &mut self.thermal.specific_heat,
            "thermal.surface_fraction" => &mut self.thermal.surface_fraction,
            "thermal.surface_time_constant" => &mut self.thermal.surface_time_constant,
            "thermal.initial_temperature" => &mut self.thermal.initial_temperature,
            "thermal.cooling" => &mut self.thermal.cooling,
            "stator.inertia" => &mut self.stator.as_mut()?.inertia,
            "stator.stiffness" => &mut self.stator.as_mut()?.stiffness,
            "stator.damping" => &mut self.stator.as_mut()?.damping,
            _ => return None,
        })
    }
}

/// The built brake.
#[derive(Debug, Clone)]
pub struct BrakeModel {
    /// T_cap(p) = μ·N·A·r·max(p − p_r, 0) with μ = μ₀·factors, or the table.
    mu0: f64,
    nar: f64,
    retract: f64,
    torque: Option<Table1>,
    f_p: Option<Table1>,
    f_v: Option<Table1>,
    f_t: Option<Table1>,
    radius: f64,
    stick_speed: f64,
    inv_stiction_time: f64,
    /// Heat capacities of the surface and the bulk nodes (J/K), their conductance and the
    /// cooling (W/K), the ambient temperature (°C).
    c_surface: f64,
    c_bulk: f64,
    conductance: f64,
    cooling: f64,
    pub initial_temperature: f64,
}

/// What one evaluation of a brake found.
#[derive(Debug, Clone, Copy, Default)]
pub struct BrakeEval {
    /// Pressure at the brake (Pa).
    pub pressure: f64,
    /// Torque capacity at this pressure, speed and temperature (N·m).
    pub capacity: f64,
    /// Torque on the wheel, opposing its rotation (N·m).
    pub torque: f64,
    /// Friction coefficient of the stack in force (–; for a torque table, its factor).
    pub friction: f64,
    /// Wheel speed (rad/s) and brake power T·ω (W).
    pub omega: f64,
    pub power: f64,
    /// Whether the brake holds the wheel (stick).
    pub held: bool,
    pub surface_temperature: f64,
    pub heat_sink_temperature: f64,
    /// The torque the brake puts on the axle (N·m): its own, or the torque tube's with a
    /// stator mode.
    pub reaction: f64,
    /// Power into the torque tube's damping (W).
    pub stator_damping_power: f64,
}

impl BrakeModel {
    pub fn build(p: &BrakeParams) -> Self {
        let table = |t: &Option<FactorTable>| t.as_ref().map(|t| Table1::new(t.x.clone(), t.factor.clone()).expect("checked"));
        let th = &p.thermal;
        let c_total = th.heat_sink_mass * th.specific_heat;
        let c_surface = th.surface_fraction * c_total;
        Self {
            mu0: p.friction,
            nar: p.faces * p.piston_area * p.effective_radius,
            retract: p.retract_pressure,
            torque: p.torque_table.as_ref().map(|t| Table1::new(t.pressure.clone(), t.torque.clone()).expect("checked")),
            f_p: table(&p.friction_vs_pressure),
            f_v: table(&p.friction_vs_speed),
            f_t: table(&p.friction_vs_temperature),
            radius: if p.torque_table.is_some() { 0.0 } else { p.effective_radius },
            stick_speed: p.stick_speed,
            inv_stiction_time: 1.0 / p.stiction_time,
            c_surface,
            c_bulk: c_total - c_surface,
            conductance: c_surface / th.surface_time_constant,
            cooling: th.cooling,
            initial_temperature: th.initial_temperature,
        }
    }

    /// Torque capacity (N·m) and friction coefficient (the table form's factor) at pressure
    /// p, wheel speed ω and surface temperature θ_s.
    #[inline]
    pub fn capacity(&self, p: f64, omega: f64, surface_temperature: f64) -> (f64, f64) {
        let mut factor = 1.0;
        if let Some(t) = &self.f_p {
            factor *= t.eval(p);
        }
        if let Some(t) = &self.f_v {
            factor *= t.eval(omega.abs() * self.radius);
        }
        if let Some(t) = &self.f_t {
            factor *= t.eval(surface_temperature);
        }
        match &self.torque {
            Some(t) => (factor * t.eval(p), factor),
            None => {
                let mu = self.mu0 * factor;
                (mu * self.nar * (p - self.retract).max(0.0), mu)
            }
        }
    }

    /// The brake at pressure p with its rotors turning at ω relative to its stators; held, it
    /// carries `hold_torque` (what keeps rotor and stator together: the tyre's torque
    /// about the axle, D·R_l − M_rr, for a rigid housing) plus the restoring I·ω/τ_s of
    /// inertia `inertia` (the wheel's, or the wheel's and stator's reduced). Its
    /// temperatures are `x` = [θ_s, θ_h]; writes their derivatives. `locked`: the brake
    /// holds at any speed and torque (the stuck brake of CS/FAR 25.503's pivoting), its
    /// restoring term stopping a turning wheel in the stiction time.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(&self, p: f64, locked: bool, omega: f64, hold_torque: f64, inertia: f64, x: &[f64], d: &mut [f64]) -> BrakeEval {
        let (theta_s, theta_h) = (x[0], x[1]);
        let (cap, friction) = self.capacity(p, omega, theta_s);
        let held = locked || omega.abs() < self.stick_speed;
        let hold = hold_torque + inertia * omega * self.inv_stiction_time;
        let torque = if locked {
            hold
        } else if held {
            hold.clamp(-cap, cap)
        } else {
            cap.copysign(omega)
        };
        let power = torque * omega;
        let q = self.conductance * (theta_s - theta_h);
        d[0] = (power - q) / self.c_surface;
        d[1] = (q - self.cooling * (theta_h - self.initial_temperature)) / self.c_bulk;
        BrakeEval {
            pressure: p,
            capacity: cap,
            torque,
            friction,
            omega,
            power,
            held,
            surface_temperature: theta_s,
            heat_sink_temperature: theta_h,
            reaction: torque,
            stator_damping_power: 0.0,
        }
    }

    /// Initial thermal states [θ_s, θ_h] (°C).
    pub fn initial_state(&self) -> [f64; 2] {
        [self.initial_temperature; 2]
    }

    /// Heat (J) the brake holds above the start temperature at temperatures [θ_s, θ_h].
    pub fn heat(&self, x: &[f64]) -> f64 {
        self.c_surface * (x[0] - self.initial_temperature) + self.c_bulk * (x[1] - self.initial_temperature)
    }
}

impl Subsystem for BrakeModel {
    type Eval = BrakeEval;
    /// The metered brake pressure (Pa) every brake is commanded with: the pilot's pedals
    /// or the autobrake. Each wheel's `brake_limit` input caps it (the anti-skid's output).
    const INPUTS: &'static [InputDecl] = &[InputDecl { name: "brake_command", unit: "Pa", default: 0.0 }];
    const STATES: &'static [StateDecl] =
        &[StateDecl { name: "surface_temperature", unit: "degC" }, StateDecl { name: "heat_sink_temperature", unit: "degC" }];
    const CHANNELS: &'static [ChannelDecl<BrakeEval>] = &[
        ChannelDecl { name: "brake.pressure", unit: "Pa", get: |e| e.pressure },
        ChannelDecl { name: "brake.capacity", unit: "N*m", get: |e| e.capacity },
        ChannelDecl { name: "brake.torque", unit: "N*m", get: |e| e.torque },
        ChannelDecl { name: "brake.friction", unit: "-", get: |e| e.friction },
        ChannelDecl { name: "brake.power", unit: "W", get: |e| e.power },
        ChannelDecl { name: "brake.held", unit: "-", get: |e| e.held as u8 as f64 },
        ChannelDecl { name: "brake.reaction_torque", unit: "N*m", get: |e| e.reaction },
    ];
    const ENERGY: &'static [EnergyDecl] = &[
        EnergyDecl { name: "brake_heat", what: "dissipated by the brakes (into their heat sinks)", kind: EnergyKind::Dissipated },
        EnergyDecl { name: "stator_damping", what: "dissipated by the brakes' torque-tube damping", kind: EnergyKind::Dissipated },
    ];
    #[inline]
    fn power(e: &BrakeEval, out: &mut [f64]) {
        out[0] = e.power;
        out[1] = e.stator_damping_power;
    }
}
