//! The assembled model: sub-systems placed in one state vector, evaluated in two passes.
//!
//! Each derivative evaluation runs kinematics down the tree — aircraft, leg attachment,
//! leg frame (stroke and bending deflection through the leg's axis transform), axle, tyre
//! contact — then forces back up: tyre forces on the wheels and axle, strut and bending
//! forces between axle and airframe, and the airframe's own equations. Every intermediate
//! quantity lands in a preallocated scratch record, from which output channels are read at
//! output instants only.
//!
//! An energy ledger rides along in the state vector: the running integrals of external
//! work (lift, guided-carriage constraint) and of every dissipation (orifice, strut
//! friction, end-stop damping, tyre vertical damping, tyre longitudinal slip, rolling
//! resistance, leg damping). With [`System::stored_energy`] it closes the energy balance.

pub mod inputs;
pub mod layout;

use crate::integrate::OdeSystem;
use crate::model::aircraft::{self, SingleLegMass};
use crate::model::leg::{leg_coordinates, LegParams};
use crate::model::oleo::{OleoModel, OleoParams, StrutForces};
use crate::model::runway::RunwayParams;
use crate::model::tyre::{TyreContact, TyreModel, TyreParams};
use crate::model::wheel::WheelParams;
use crate::model::G;
pub use inputs::{Action, Event, Inputs, Signal, Trigger};
pub use layout::StateLayout;

/// Index of the lift-factor input.
pub const INPUT_LIFT_FACTOR: usize = 0;
/// Index of the runway friction-scale input (multiplies the runway's own λ).
pub const INPUT_FRICTION_SCALE: usize = 1;

/// Validated sub-system data for one leg.
#[derive(Debug, Clone)]
pub struct LegSpec {
    pub name: String,
    pub structure: LegParams,
    pub oleo: OleoParams,
    pub wheels: Vec<(TyreParams, WheelParams)>,
}

/// Validated data of a whole system.
#[derive(Debug, Clone)]
pub struct SystemSpec {
    pub aircraft: SingleLegMass,
    pub runway: RunwayParams,
    pub legs: Vec<LegSpec>,
}

/// The energy-ledger entries, in state order.
pub const LEDGER: [(&str, &str); 8] = [
    ("external_work", "work done on the system by lift and guides"),
    ("orifice", "dissipated by the oleo orifices"),
    ("strut_friction", "dissipated by seal and bearing friction"),
    ("stop_damping", "dissipated by end-stop damping"),
    ("tyre_vertical", "dissipated by tyre vertical damping"),
    ("tyre_slip", "dissipated by tyre longitudinal slip"),
    ("rolling_resistance", "dissipated by rolling resistance"),
    ("leg_damping", "dissipated by leg fore-aft damping"),
];
const L_EXT: usize = 0;
const L_ORIFICE: usize = 1;
const L_FRICTION: usize = 2;
const L_STOP: usize = 3;
const L_TYRE_V: usize = 4;
const L_SLIP: usize = 5;
const L_ROLL: usize = 6;
const L_LEG: usize = 7;

/// Offsets of the axle states in a leg slice.
mod axle {
    pub const X: usize = 0;
    pub const Z: usize = 1;
    pub const U: usize = 2;
    pub const W: usize = 3;
}

#[derive(Debug, Clone)]
struct Wheel {
    tyre: TyreModel,
    params: WheelParams,
    off: usize,
}

#[derive(Debug, Clone)]
struct Leg {
    name: String,
    params: LegParams,
    oleo: OleoModel,
    es: [f64; 2],
    ep: [f64; 2],
    /// Total unsprung mass: structure plus wheels (kg).
    mass: f64,
    off: usize,
    wheels: Vec<Wheel>,
}

/// What one evaluation found for a leg.
#[derive(Debug, Clone, Default)]
pub struct LegEval {
    pub stroke: f64,
    pub stroke_rate: f64,
    pub strut: StrutForces,
    pub deflection: f64,
    pub deflection_rate: f64,
    /// Fore–aft bending force k·δ + c·δ̇ (N), positive when the axle is deflected forward.
    pub bending: f64,
    /// Sum of tyre vertical forces (N), positive up on the gear.
    pub vertical_load: f64,
    /// Sum of tyre drag (N), positive aft on the gear.
    pub drag_load: f64,
    pub tyres: Vec<TyreContact>,
}

/// Scratch record of the last evaluation.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    pub t: f64,
    pub lift: f64,
    pub lift_factor: f64,
    /// Vertical acceleration of the aircraft mass (m/s², down positive).
    pub accel_z: f64,
    /// Fore–aft acceleration of the aircraft mass (m/s²).
    pub accel_x: f64,
    pub legs: Vec<LegEval>,
}

/// Where an output channel's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    Time,
    State(usize),
    Input(usize),
    Lift,
    LoadFactor,
    Leg(usize, LegQ),
    Tyre(usize, usize, TyreQ),
}

/// Leg quantities available as channels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegQ {
    Stroke,
    StrokeRate,
    StrutForce,
    GasForce,
    OrificeForce,
    FrictionForce,
    StopForce,
    GasPressure,
    Deflection,
    BendingForce,
    VerticalLoad,
    DragLoad,
}

/// Tyre quantities available as channels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TyreQ {
    Deflection,
    VerticalForce,
    Drag,
    Slip,
    Friction,
    SlipVelocity,
    RollingRadius,
}

/// A named output channel with its unit.
#[derive(Debug, Clone)]
pub struct Channel {
    pub name: String,
    pub unit: &'static str,
    pub source: Source,
}

/// The assembled system.
#[derive(Debug, Clone)]
pub struct System {
    pub layout: StateLayout,
    pub inputs: Inputs,
    aircraft: SingleLegMass,
    ac_off: usize,
    runway: RunwayParams,
    legs: Vec<Leg>,
    ledger_off: usize,
    /// Weight of the whole dropped assembly (N), the reference of the lift factor.
    drop_weight: f64,
    /// Aircraft x at the start, for distance triggers.
    pub x_start: f64,
    scratch: Scratch,
    channels: Vec<Channel>,
}

impl System {
    /// Assembles validated data. The single-leg mass carries exactly one leg.
    pub fn assemble(spec: &SystemSpec) -> Self {
        let mut layout = StateLayout::default();
        let ac_off = layout.push(
            "aircraft",
            &aircraft::state::NAMES.iter().zip(aircraft::state::UNITS).map(|(n, u)| (*n, u)).collect::<Vec<_>>(),
        );
        let mut legs = Vec::new();
        let mut unsprung = 0.0;
        for l in &spec.legs {
            let base = format!("gear.{}", l.name);
            let off = layout.push(&format!("{base}.axle"), &[("x", "m"), ("z", "m"), ("u", "m/s"), ("w", "m/s")]);
            let mut wheels = Vec::new();
            let mut mass = l.structure.unsprung_mass;
            for (i, (t, w)) in l.wheels.iter().enumerate() {
                let woff = layout.push(&format!("{base}.wheel[{i}]"), &[("omega", "rad/s"), ("slip", "-")]);
                mass += w.mass;
                wheels.push(Wheel { tyre: TyreModel::build(t), params: w.clone(), off: woff });
            }
            unsprung += mass;
            let (es, ep) = l.structure.axes();
            legs.push(Leg { name: l.name.clone(), params: l.structure.clone(), oleo: OleoModel::build(&l.oleo), es, ep, mass, off, wheels });
        }
        let ledger_names: Vec<(&str, &'static str)> = LEDGER.iter().map(|(n, _)| (*n, "J")).collect();
        let ledger_off = layout.push("energy", &ledger_names);
        let scratch = Scratch {
            legs: legs.iter().map(|l| LegEval { tyres: vec![TyreContact::default(); l.wheels.len()], ..Default::default() }).collect(),
            ..Default::default()
        };
        let mut sys = Self {
            layout,
            inputs: Inputs::new(&[("lift_factor", "-", 1.0), ("friction_scale", "-", 1.0)]),
            drop_weight: (spec.aircraft.mass + unsprung) * G,
            aircraft: spec.aircraft.clone(),
            ac_off,
            runway: spec.runway.clone(),
            legs,
            ledger_off,
            x_start: 0.0,
            scratch,
            channels: Vec::new(),
        };
        sys.channels = sys.build_channels();
        sys
    }

    pub fn scratch(&self) -> &Scratch {
        &self.scratch
    }
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }
    /// Weight of the dropped assembly (N).
    pub fn drop_weight(&self) -> f64 {
        self.drop_weight
    }
    pub fn aircraft_offset(&self) -> usize {
        self.ac_off
    }
    pub fn leg_count(&self) -> usize {
        self.legs.len()
    }
    pub fn leg_name(&self, l: usize) -> &str {
        &self.legs[l].name
    }
    pub fn leg_axle_offset(&self, l: usize) -> usize {
        self.legs[l].off
    }
    pub fn leg_structure(&self, l: usize) -> &LegParams {
        &self.legs[l].params
    }
    pub fn leg_oleo(&self, l: usize) -> &OleoModel {
        &self.legs[l].oleo
    }
    pub fn leg_unsprung_mass(&self, l: usize) -> f64 {
        self.legs[l].mass
    }
    pub fn wheel_offsets(&self, l: usize) -> Vec<usize> {
        self.legs[l].wheels.iter().map(|w| w.off).collect()
    }
    pub fn wheel_inertia(&self, l: usize, w: usize) -> f64 {
        self.legs[l].wheels[w].params.inertia
    }
    pub fn tyre_radius(&self, l: usize, w: usize) -> f64 {
        self.legs[l].wheels[w].tyre.radius
    }
    pub fn aircraft_mass(&self) -> f64 {
        self.aircraft.mass
    }
    pub fn ledger_offset(&self) -> usize {
        self.ledger_off
    }

    fn build_channels(&self) -> Vec<Channel> {
        let mut c = vec![Channel { name: "time".into(), unit: "s", source: Source::Time }];
        for i in 0..self.ledger_off {
            let (name, unit) = self.layout.state_name(i);
            c.push(Channel { name, unit, source: Source::State(i) });
        }
        for (i, n) in self.inputs.names().iter().enumerate() {
            c.push(Channel { name: format!("input.{n}"), unit: self.inputs.unit(i), source: Source::Input(i) });
        }
        c.push(Channel { name: "aircraft.lift".into(), unit: "N", source: Source::Lift });
        c.push(Channel { name: "aircraft.load_factor".into(), unit: "g", source: Source::LoadFactor });
        let leg_q = [
            ("oleo.stroke", "m", LegQ::Stroke),
            ("oleo.stroke_rate", "m/s", LegQ::StrokeRate),
            ("oleo.force", "N", LegQ::StrutForce),
            ("oleo.gas_force", "N", LegQ::GasForce),
            ("oleo.orifice_force", "N", LegQ::OrificeForce),
            ("oleo.friction_force", "N", LegQ::FrictionForce),
            ("oleo.stop_force", "N", LegQ::StopForce),
            ("oleo.gas_pressure", "Pa", LegQ::GasPressure),
            ("axle.fore_aft_deflection", "m", LegQ::Deflection),
            ("axle.bending_force", "N", LegQ::BendingForce),
            ("vertical_load", "N", LegQ::VerticalLoad),
            ("drag_load", "N", LegQ::DragLoad),
        ];
        let tyre_q = [
            ("tyre.deflection", "m", TyreQ::Deflection),
            ("tyre.vertical_force", "N", TyreQ::VerticalForce),
            ("tyre.drag", "N", TyreQ::Drag),
            ("tyre.slip", "-", TyreQ::Slip),
            ("tyre.friction", "-", TyreQ::Friction),
            ("tyre.slip_velocity", "m/s", TyreQ::SlipVelocity),
            ("tyre.rolling_radius", "m", TyreQ::RollingRadius),
        ];
        for (l, leg) in self.legs.iter().enumerate() {
            for (n, u, q) in leg_q {
                c.push(Channel { name: format!("gear.{}.{n}", leg.name), unit: u, source: Source::Leg(l, q) });
            }
            for w in 0..leg.wheels.len() {
                for (n, u, q) in tyre_q {
                    c.push(Channel { name: format!("gear.{}.wheel[{w}].{n}", leg.name), unit: u, source: Source::Tyre(l, w, q) });
                }
            }
        }
        for i in self.ledger_off..self.layout.len() {
            let (name, unit) = self.layout.state_name(i);
            c.push(Channel { name, unit, source: Source::State(i) });
        }
        c
    }

    /// The value of a channel from the last evaluation at (t, x).
    #[inline]
    pub fn channel_value(&self, source: Source, x: &[f64]) -> f64 {
        let s = &self.scratch;
        match source {
            Source::Time => s.t,
            Source::State(i) => x[i],
            Source::Input(i) => self.inputs.value(i, s.t),
            Source::Lift => s.lift,
            Source::LoadFactor => self.load_factor(),
            Source::Leg(l, q) => {
                let e = &s.legs[l];
                match q {
                    LegQ::Stroke => e.stroke,
                    LegQ::StrokeRate => e.stroke_rate,
                    LegQ::StrutForce => e.strut.total,
                    LegQ::GasForce => e.strut.spring,
                    LegQ::OrificeForce => e.strut.damping,
                    LegQ::FrictionForce => e.strut.friction,
                    LegQ::StopForce => e.strut.stop,
                    LegQ::GasPressure => e.strut.gas_pressure,
                    LegQ::Deflection => e.deflection,
                    LegQ::BendingForce => e.bending,
                    LegQ::VerticalLoad => e.vertical_load,
                    LegQ::DragLoad => e.drag_load,
                }
            }
            Source::Tyre(l, w, q) => {
                let c = &s.legs[l].tyres[w];
                match q {
                    TyreQ::Deflection => c.deflection,
                    TyreQ::VerticalForce => c.vertical,
                    TyreQ::Drag => c.drag,
                    TyreQ::Slip => c.slip,
                    TyreQ::Friction => c.friction,
                    TyreQ::SlipVelocity => c.slip_velocity,
                    TyreQ::RollingRadius => c.rolling_radius,
                }
            }
        }
    }

    /// Load factor at the aircraft mass (g): (lift + upward gear force)/weight of the mass,
    /// i.e. 1 − ẇ/g; 1 in level flight, peaks at landing impact.
    pub fn load_factor(&self) -> f64 {
        1.0 - self.scratch.accel_z / G
    }

    /// Stored and mechanical energy at state x (J): kinetic, potential (datum z = 0),
    /// gas spring, end stops, tyre elastic and leg bending.
    pub fn stored_energy(&self, x: &[f64]) -> f64 {
        let a = &x[self.ac_off..];
        let m = self.aircraft.mass;
        let mut e = 0.5 * m * (a[aircraft::state::U].powi(2) + a[aircraft::state::W].powi(2)) - m * G * a[aircraft::state::Z];
        for leg in &self.legs {
            let s = &x[leg.off..leg.off + 4];
            e += 0.5 * leg.mass * (s[axle::U].powi(2) + s[axle::W].powi(2)) - leg.mass * G * s[axle::Z];
            let r = [s[axle::X] - a[aircraft::state::X], s[axle::Z] - a[aircraft::state::Z]];
            let (stroke, _, defl, _) = leg_coordinates(leg.params.length, leg.es, leg.ep, r, [0.0, 0.0]);
            e += leg.oleo.spring_energy(stroke) + leg.oleo.stop_energy(stroke);
            e += 0.5 * leg.params.fore_aft_stiffness * defl * defl;
            let (h, _) = self.runway.profile(s[axle::X]);
            for w in &leg.wheels {
                e += 0.5 * w.params.inertia * x[w.off].powi(2);
                e += w.tyre.elastic_energy(w.tyre.radius + s[axle::Z] + h);
            }
        }
        e
    }

    /// Energy balance residual (J): stored(x) + dissipated − external work − stored(x0).
    /// Zero for exact integration.
    pub fn energy_residual(&self, x0: &[f64], x: &[f64]) -> f64 {
        let l = &x[self.ledger_off..];
        let l0 = &x0[self.ledger_off..];
        let diss: f64 = (1..LEDGER.len()).map(|i| l[i] - l0[i]).sum();
        self.stored_energy(x) + diss - (l[L_EXT] - l0[L_EXT]) - self.stored_energy(x0)
    }

    /// Aircraft distance travelled and forward speed, for event triggers.
    pub fn distance_and_speed(&self, x: &[f64]) -> (f64, f64) {
        (x[self.ac_off + aircraft::state::X] - self.x_start, x[self.ac_off + aircraft::state::U])
    }
}

impl OdeSystem for System {
    fn dim(&self) -> usize {
        self.layout.len()
    }

    fn rhs(&mut self, t: f64, x: &[f64], d: &mut [f64]) {
        use aircraft::state as ac;
        let lift_factor = self.inputs.value(INPUT_LIFT_FACTOR, t);
        let friction_input = self.inputs.value(INPUT_FRICTION_SCALE, t);
        let a = &x[self.ac_off..self.ac_off + ac::LEN];
        let flat = self.runway.is_flat();
        let (mut fx_ac, mut fz_ac) = (0.0, 0.0);
        let mut ledger = [0.0; LEDGER.len()];
        for (li, leg) in self.legs.iter().enumerate() {
            let ev = &mut self.scratch.legs[li];
            let s = &x[leg.off..leg.off + 4];
            // Kinematics down: airframe → leg frame → axle → tyre contact.
            let r = [s[axle::X] - a[ac::X], s[axle::Z] - a[ac::Z]];
            let v = [s[axle::U] - a[ac::U], s[axle::W] - a[ac::W]];
            let (stroke, stroke_rate, defl, defl_rate) = leg_coordinates(leg.params.length, leg.es, leg.ep, r, v);
            let (h, dh) = if flat { (0.0, 0.0) } else { self.runway.profile(s[axle::X]) };
            let lambda = friction_input * self.runway.friction(s[axle::X] - self.x_start);
            let (mut fz, mut drag) = (0.0, 0.0);
            for (wi, w) in leg.wheels.iter().enumerate() {
                let delta = w.tyre.radius + s[axle::Z] + h;
                let delta_rate = s[axle::W] + dh * s[axle::U];
                let omega = x[w.off];
                let c = w.tyre.contact(delta, delta_rate, s[axle::U], omega, x[w.off + 1], lambda);
                d[w.off] = w.params.spin_acceleration(c.drag, c.rolling_radius, c.rolling_moment, 0.0);
                d[w.off + 1] = c.slip_rate;
                ledger[L_TYRE_V] += (c.vertical - c.vertical_elastic) * c.deflection_rate;
                ledger[L_EXT] += c.vertical * dh * s[axle::U];
                ledger[L_SLIP] += c.drag * c.slip_velocity;
                ledger[L_ROLL] += c.rolling_moment * omega;
                fz += c.vertical;
                drag += c.drag;
                ev.tyres[wi] = c;
            }
            // Forces up: bending and strut between axle and airframe.
            let bending = leg.params.fore_aft_stiffness * defl + leg.params.fore_aft_damping * defl_rate;
            let strut = leg.oleo.forces(stroke, stroke_rate, bending);
            let fax = -drag + strut.total * leg.es[0] - bending * leg.ep[0];
            let faz = -fz + strut.total * leg.es[1] - bending * leg.ep[1];
            d[leg.off + axle::X] = s[axle::U];
            d[leg.off + axle::Z] = s[axle::W];
            d[leg.off + axle::U] = fax / leg.mass;
            d[leg.off + axle::W] = G + faz / leg.mass;
            fx_ac += -strut.total * leg.es[0] + bending * leg.ep[0];
            fz_ac += -strut.total * leg.es[1] + bending * leg.ep[1];
            ledger[L_ORIFICE] += strut.damping * stroke_rate;
            ledger[L_FRICTION] += strut.friction * stroke_rate;
            ledger[L_STOP] += (strut.stop - strut.stop_elastic) * stroke_rate;
            ledger[L_LEG] += leg.params.fore_aft_damping * defl_rate * defl_rate;
            ev.stroke = stroke;
            ev.stroke_rate = stroke_rate;
            ev.strut = strut;
            ev.deflection = defl;
            ev.deflection_rate = defl_rate;
            ev.bending = bending;
            ev.vertical_load = fz;
            ev.drag_load = drag;
        }
        let lift = lift_factor * self.drop_weight;
        let dac = &mut d[self.ac_off..self.ac_off + ac::LEN];
        self.aircraft.derivatives(a, fx_ac, fz_ac, lift, dac);
        ledger[L_EXT] -= lift * a[ac::W];
        if !self.aircraft.horizontal_free {
            // The guide holds u constant against the gear's fore–aft force; its work counts.
            ledger[L_EXT] -= fx_ac * a[ac::U];
        }
        let sc = &mut self.scratch;
        sc.t = t;
        sc.lift = lift;
        sc.lift_factor = lift_factor;
        sc.accel_x = dac[ac::U];
        sc.accel_z = dac[ac::W];
        d[self.ledger_off..self.ledger_off + LEDGER.len()].copy_from_slice(&ledger);
    }
}
