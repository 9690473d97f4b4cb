//! Bogie: the wheel group of a wide-body main gear — a beam that pitches about its pivot at
//! the foot of the sliding tube and carries two (or three) axles, restrained in pitch by a
//! pitch damper or a pressurised pitch trimmer through its linkage, and by pitch stops.
//!
//! Geometry, in the body's x–z plane (x forward, z down) about the pivot: the beam's pitch
//! β is its angle to the body's x axis, positive with the front axle up (nose up, the sense
//! of the aircraft's pitch), measured from the strut (the sliding tube does not pitch
//! relative to the airframe: the torque links hold it). Axle k sits at x_k along the beam
//! (positive forward) and `axle_drop` d below it:
//!
//!   r_k(β) = x_k·(cos β, 0, −sin β) + d·(sin β, 0, cos β),
//!   ∂r_k/∂β = −x_k·(sin β, 0, cos β) + d·(cos β, 0, −sin β).
//!
//! Dynamics: the bogie's translating mass is lumped at the pivot (it is part of the leg's
//! unsprung mass); its pitch inertia I_b is about the pivot. With q the airframe's pitch
//! rate, the beam turns at q + β̇ in space and
//!
//!   I_b·(q̇ + β̈) = Σ_k F_k·∂r_k/∂β + M_restraint(β, β̇) + M_stops(β, β̇) − Σ T_reaction,
//!
//! where F_k is the ground's force on axle k's wheels (their vertical load, drag and side
//! force, moved to the axle centre: the drag's couple about the axle is the wheel's spin
//! equation's), and T_reaction the brakes' reaction torque, which the beam takes unless
//! brake rods carry it to the strut. The restraint reacts on the airframe.
//!
//! Restraint:
//! - **Pitch damper**: a hydraulic cylinder between a point A on the sliding tube and a point
//!   B on the beam. Its length L(β) = |B(β) − A| is nonlinear in β; a force F (positive
//!   pushing the ends apart) gives the beam the moment F·dL/dβ. Its force is orifice
//!   damping, F = −c_q·L̇·|L̇| − c·L̇ (c_q = ρA_p³/(2C_d²a_o²) for a piston of area A_p and an
//!   orifice of area a_o, discharge coefficient C_d).
//! - **Pitch trimmer**: a gas-charged actuator on the same kind of linkage. Pre-charged at
//!   p₀ in a volume V₀ at full extension, it holds the beam at its extended attitude
//!   (`extended_pitch`, the touchdown attitude) until the ground's moment overcomes its
//!   pre-load; compressed by x = L_ext − L it pushes with p₀A·(V₀/(V₀ − A·x))ⁿ, and damps
//!   through its orifice as the damper does. Past full extension its internal stop
//!   (stiffness k_e) holds it.
//!   Its extension stop damps while engaged (ramped in over 0.5 mm).
//! - **Pitch stops**: past the limits of β a stiff spring (and damper) on the beam.
//!
//! Energy: the gas spring and the stops store; the orifices and the stops' dampers
//! dissipate (ledger entry `bogie_damping`); the beam's rotation is kinetic energy.
//!
//! Wheels are numbered front axle first, across each axle from left to right: wheel i of
//! N on n axles rides axle i / (N/n).

use serde::{Deserialize, Serialize};

use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, StateDecl, Subsystem};

/// Most axles a bogie may carry (a six-wheel bogie has three).
pub const MAX_AXLES: usize = 3;

/// A pitch damper between the sliding tube and the beam.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchDamper {
    /// Attachment A on the sliding tube, (x forward, z down) from the pivot in body axes (m).
    pub strut_point: [f64; 2],
    /// Attachment B on the beam, (x along the beam, z down across it) from the pivot (m).
    pub beam_point: [f64; 2],
    /// Orifice coefficient c_q (N·s²/m²): the damper force is c_q·L̇² against the motion.
    pub orifice_coefficient: f64,
    /// Linear damping (N·s/m), added to the orifice's.
    #[serde(default)]
    pub linear_damping: f64,
}

/// A pressurised pitch-trimmer actuator between the sliding tube and the beam.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchTrimmer {
    /// Attachment A on the sliding tube, (x forward, z down) from the pivot in body axes (m).
    pub strut_point: [f64; 2],
    /// Attachment B on the beam, (x along the beam, z down across it) from the pivot (m).
    pub beam_point: [f64; 2],
    /// The beam's pitch at the actuator's full extension (rad): the touchdown attitude.
    pub extended_pitch: f64,
    /// Piston area A (m²).
    pub piston_area: f64,
    /// Gas pre-charge pressure p₀ at full extension (Pa, absolute).
    pub precharge_pressure: f64,
    /// Gas volume V₀ at full extension (m³).
    pub gas_volume: f64,
    /// Polytropic index n of the gas (1: isothermal, 1.4: adiabatic nitrogen).
    #[serde(default = "one")]
    pub polytropic_index: f64,
    /// Orifice coefficient c_q (N·s²/m²).
    #[serde(default)]
    pub orifice_coefficient: f64,
    /// Linear damping (N·s/m).
    #[serde(default)]
    pub linear_damping: f64,
    /// Stiffness of the actuator's internal extension stop (N/m).
    #[serde(default = "default_end_stop")]
    pub end_stop_stiffness: f64,
    /// Damping of the extension stop while engaged (N·s/m), ramped in over its first
    /// 0.5 mm so the force stays continuous: without it the beam chatters on the stop
    /// in the air.
    #[serde(default = "default_end_stop_damping")]
    pub end_stop_damping: f64,
}

fn one() -> f64 {
    1.0
}
fn default_end_stop() -> f64 {
    5.0e8
}
fn default_end_stop_damping() -> f64 {
    1.0e6
}
fn default_stop_stiffness() -> f64 {
    5.0e7
}

/// Bogie data file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BogieParams {
    /// Axle positions along the beam from the pivot (m), positive forward, front first.
    pub axles: Vec<f64>,
    /// Distance of the axle line below the pivot, across the beam (m).
    #[serde(default)]
    pub axle_drop: f64,
    /// Pitch moment of inertia of beam, axles, brakes and wheels about the pivot (kg·m²).
    pub pitch_inertia: f64,
    /// Pitch stops [nose down, nose up] relative to the strut (rad).
    pub pitch_limits: [f64; 2],
    /// Stiffness of the pitch stops (N·m/rad).
    #[serde(default = "default_stop_stiffness")]
    pub stop_stiffness: f64,
    /// Damping of the pitch stops while engaged (N·m·s/rad).
    #[serde(default)]
    pub stop_damping: f64,
    /// Whether brake rods carry the brakes' reaction torque to the strut (otherwise the beam
    /// takes it, and braking pitches the bogie).
    #[serde(default)]
    pub brake_rods: bool,
    /// The beam's pitch before touchdown where no trimmer sets it (rad).
    #[serde(default)]
    pub initial_pitch: f64,
    #[serde(default)]
    pub pitch_damper: Option<PitchDamper>,
    #[serde(default)]
    pub pitch_trimmer: Option<PitchTrimmer>,
    #[serde(default)]
    pub source: String,
}

/// A linkage's length and its rate of change with the pitch at β (m, m/rad).
#[inline]
pub fn linkage(strut_point: [f64; 2], beam_point: [f64; 2], beta: f64) -> (f64, f64) {
    let (s, c) = beta.sin_cos();
    let [bx, bz] = beam_point;
    let (x, z) = (bx * c + bz * s, -bx * s + bz * c);
    let (dx, dz) = (x - strut_point[0], z - strut_point[1]);
    let l = dx.hypot(dz);
    // dB/dβ = (B_z, −B_x).
    (l, (dx * z - dz * x) / l)
}

impl BogieParams {
    pub fn check(&self, c: &mut Checks) {
        c.rule(
            (2..=MAX_AXLES).contains(&self.axles.len()),
            "axles",
            format!("{} axles", self.axles.len()),
            &format!("a bogie carries 2..={MAX_AXLES} axles"),
        );
        for (k, x) in self.axles.iter().enumerate() {
            c.finite(&format!("axles[{k}]"), *x);
            if k > 0 && !(self.axles[k - 1] > *x) {
                c.rule(false, &format!("axles[{k}]"), x, "axles are listed front first: each must lie aft of (less than) the one before");
            }
        }
        c.in_range("axle_drop", self.axle_drop, -1.0, 1.0);
        c.positive("pitch_inertia", self.pitch_inertia);
        let [lo, hi] = self.pitch_limits;
        c.rule(
            lo < hi && lo >= -1.2 && hi <= 1.2,
            "pitch_limits",
            format!("[{lo}, {hi}]"),
            "must be [nose down, nose up] with nose down < nose up, within ±1.2 rad",
        );
        c.positive("stop_stiffness", self.stop_stiffness);
        c.non_negative("stop_damping", self.stop_damping);
        c.in_range("initial_pitch", self.initial_pitch, lo, hi);
        c.rule(
            !(self.pitch_damper.is_some() && self.pitch_trimmer.is_some()),
            "pitch_trimmer",
            "a trimmer and a damper",
            "give a pitch damper or a pitch trimmer, not both",
        );
        let linkage_ok = |c: &mut Checks, field: &str, a: [f64; 2], b: [f64; 2]| {
            for (k, v) in a.iter().chain(&b).enumerate() {
                c.finite(&format!("{field}.{}[{}]", if k < 2 { "strut_point" } else { "beam_point" }, k % 2), *v);
            }
            // The linkage must not pass through a dead centre over the travel.
            for i in 0..=20 {
                let beta = lo + (hi - lo) * i as f64 / 20.0;
                let (l, _) = linkage(a, b, beta);
                if !(l > 1e-3) {
                    c.rule(false, &format!("{field}.beam_point"), format!("{b:?}"), "the linkage's ends meet within the pitch limits");
                    return;
                }
            }
        };
        if let Some(d) = &self.pitch_damper {
            linkage_ok(c, "pitch_damper", d.strut_point, d.beam_point);
            c.non_negative("pitch_damper.orifice_coefficient", d.orifice_coefficient);
            c.non_negative("pitch_damper.linear_damping", d.linear_damping);
        }
        if let Some(t) = &self.pitch_trimmer {
            linkage_ok(c, "pitch_trimmer", t.strut_point, t.beam_point);
            c.in_range("pitch_trimmer.extended_pitch", t.extended_pitch, lo, hi);
            c.positive("pitch_trimmer.piston_area", t.piston_area);
            c.positive("pitch_trimmer.precharge_pressure", t.precharge_pressure);
            c.positive("pitch_trimmer.gas_volume", t.gas_volume);
            c.in_range("pitch_trimmer.polytropic_index", t.polytropic_index, 1.0, 1.4);
            c.non_negative("pitch_trimmer.orifice_coefficient", t.orifice_coefficient);
            c.non_negative("pitch_trimmer.linear_damping", t.linear_damping);
            c.positive("pitch_trimmer.end_stop_stiffness", t.end_stop_stiffness);
            c.non_negative("pitch_trimmer.end_stop_damping", t.end_stop_damping);
            // The gas must not bottom anywhere within the pitch limits.
            let (l_ext, _) = linkage(t.strut_point, t.beam_point, t.extended_pitch);
            let squeeze =
                (0..=20).map(|i| l_ext - linkage(t.strut_point, t.beam_point, lo + (hi - lo) * i as f64 / 20.0).0).fold(0.0, f64::max);
            c.rule(t.piston_area * squeeze < 0.95 * t.gas_volume, "pitch_trimmer.gas_volume", t.gas_volume, &format!("the pitch travel compresses the actuator by {squeeze:.4} m, which would squeeze the gas to under 5 % of its volume: give a larger gas volume or smaller piston"));
        }
    }

    /// The wheels per axle for a leg of `wheels` wheels, if they share the axles evenly.
    pub fn wheels_per_axle(&self, wheels: usize) -> Option<usize> {
        (!self.axles.is_empty() && wheels % self.axles.len() == 0).then(|| wheels / self.axles.len())
    }

    /// Axle k's position from the pivot in body axes (x, z) at pitch β and its rate of
    /// change with β (m, m/rad).
    #[inline]
    pub fn axle_position(&self, k: usize, beta: f64) -> ([f64; 2], [f64; 2]) {
        let (s, c) = beta.sin_cos();
        let (x, d) = (self.axles[k], self.axle_drop);
        ([x * c + d * s, -x * s + d * c], [-x * s + d * c, -x * c - d * s])
    }

    /// The beam's attitude at rest before touchdown (rad): the trimmer's extended attitude,
    /// or the given initial pitch.
    pub fn rest_pitch(&self) -> f64 {
        match &self.pitch_trimmer {
            Some(t) => t.extended_pitch,
            None => self.initial_pitch,
        }
    }

    /// The restraint's and stops' moments on the beam at pitch β and rate β̇, with the
    /// dissipated power.
    #[inline]
    pub fn evaluate(&self, beta: f64, rate: f64) -> BogieEval {
        let mut e = BogieEval { pitch: beta, pitch_rate: rate, ..Default::default() };
        let damp = |cq: f64, c: f64, ldot: f64| -(cq * ldot * ldot.abs() + c * ldot);
        if let Some(d) = &self.pitch_damper {
            let (l, dl) = linkage(d.strut_point, d.beam_point, beta);
            let ldot = dl * rate;
            let f = damp(d.orifice_coefficient, d.linear_damping, ldot);
            e.actuator_length = l;
            e.actuator_force = f;
            e.restraint_moment = f * dl;
            e.damping_power = -f * ldot;
        }
        if let Some(t) = &self.pitch_trimmer {
            let (l, dl) = linkage(t.strut_point, t.beam_point, beta);
            let ldot = dl * rate;
            let (l_ext, _) = linkage(t.strut_point, t.beam_point, t.extended_pitch);
            let stop = t.end_stop_damping * super::contact_ramp(l - l_ext, 5e-4);
            let fd = damp(t.orifice_coefficient, t.linear_damping + stop, ldot);
            let f = self.trimmer_spring(t, l) + fd;
            e.actuator_length = l;
            e.actuator_force = f;
            e.restraint_moment = f * dl;
            e.damping_power = -fd * ldot;
        }
        let over = self.stop_overshoot(beta);
        if over != 0.0 {
            let damping = self.stop_damping * rate;
            e.stop_moment = -self.stop_stiffness * over - damping;
            e.damping_power += damping * rate;
        }
        e
    }

    /// How far pitch β is past the pitch stops (rad, signed; zero between them).
    #[inline]
    fn stop_overshoot(&self, beta: f64) -> f64 {
        let [lo, hi] = self.pitch_limits;
        if beta > hi {
            beta - hi
        } else if beta < lo {
            beta - lo
        } else {
            0.0
        }
    }

    /// The trimmer's spring force (N, pushing its ends apart) at length l.
    #[inline]
    fn trimmer_spring(&self, t: &PitchTrimmer, l: f64) -> f64 {
        let (l_ext, _) = linkage(t.strut_point, t.beam_point, t.extended_pitch);
        let x = l_ext - l;
        let f0 = t.precharge_pressure * t.piston_area;
        if x >= 0.0 {
            f0 * (t.gas_volume / (t.gas_volume - t.piston_area * x)).powf(t.polytropic_index)
        } else {
            f0 + t.end_stop_stiffness * x
        }
    }

    /// Energy stored in the trimmer's gas and extension stop and in the pitch stops at
    /// pitch β (J), zero at the trimmer's full extension.
    pub fn stored_energy(&self, beta: f64) -> f64 {
        let mut e = 0.0;
        if let Some(t) = &self.pitch_trimmer {
            let (l_ext, _) = linkage(t.strut_point, t.beam_point, t.extended_pitch);
            let (l, _) = linkage(t.strut_point, t.beam_point, beta);
            let x = l_ext - l;
            let (p0, v0, a, n) = (t.precharge_pressure, t.gas_volume, t.piston_area, t.polytropic_index);
            e += if x >= 0.0 {
                let ratio = v0 / (v0 - a * x);
                if (n - 1.0).abs() < 1e-12 {
                    p0 * v0 * ratio.ln()
                } else {
                    p0 * v0 / (n - 1.0) * (ratio.powf(n - 1.0) - 1.0)
                }
            } else {
                p0 * a * x + 0.5 * t.end_stop_stiffness * x * x
            };
        }
        let over = self.stop_overshoot(beta);
        e + 0.5 * self.stop_stiffness * over * over
    }
}

/// What one evaluation of the bogie found.
#[derive(Debug, Clone, Copy, Default)]
pub struct BogieEval {
    /// Pitch β relative to the strut (rad) and its rate (rad/s).
    pub pitch: f64,
    pub pitch_rate: f64,
    /// The pitch damper's or trimmer's length (m) and force (N, positive pushing apart).
    pub actuator_length: f64,
    pub actuator_force: f64,
    /// Its moment on the beam (N·m, positive nose up).
    pub restraint_moment: f64,
    /// The pitch stops' moment on the beam (N·m).
    pub stop_moment: f64,
    /// Power dissipated by the orifices and the stops' damping (W).
    pub damping_power: f64,
    /// The ground's moment on the beam about the pivot (N·m, positive nose up).
    pub ground_moment: f64,
    /// Each axle's vertical load (N), front first.
    pub axle_load: [f64; MAX_AXLES],
}

impl Subsystem for BogieParams {
    type Eval = BogieEval;
    const STATES: &'static [StateDecl] = &[StateDecl { name: "pitch", unit: "rad" }, StateDecl { name: "pitch_rate", unit: "rad/s" }];
    const CHANNELS: &'static [ChannelDecl<BogieEval>] = &[
        ChannelDecl { name: "actuator_length", unit: "m", get: |e| e.actuator_length },
        ChannelDecl { name: "actuator_force", unit: "N", get: |e| e.actuator_force },
        ChannelDecl { name: "restraint_moment", unit: "N·m", get: |e| e.restraint_moment },
        ChannelDecl { name: "stop_moment", unit: "N·m", get: |e| e.stop_moment },
        ChannelDecl { name: "ground_moment", unit: "N·m", get: |e| e.ground_moment },
    ];
    const ENERGY: &'static [EnergyDecl] = &[EnergyDecl {
        name: "bogie_damping",
        what: "dissipated by the bogie's pitch damper or trimmer orifice and its pitch stops",
        kind: EnergyKind::Dissipated,
    }];
    #[inline]
    fn power(e: &BogieEval, out: &mut [f64]) {
        out[0] = e.damping_power;
    }
}

impl super::NumberFields for BogieParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "axle_drop" => &mut self.axle_drop,
            "pitch_inertia" => &mut self.pitch_inertia,
            "stop_stiffness" => &mut self.stop_stiffness,
            "stop_damping" => &mut self.stop_damping,
            "initial_pitch" => &mut self.initial_pitch,
            "pitch_damper.orifice_coefficient" => &mut self.pitch_damper.as_mut()?.orifice_coefficient,
            "pitch_damper.linear_damping" => &mut self.pitch_damper.as_mut()?.linear_damping,
            "pitch_trimmer.extended_pitch" => &mut self.pitch_trimmer.as_mut()?.extended_pitch,
            "pitch_trimmer.piston_area" => &mut self.pitch_trimmer.as_mut()?.piston_area,
            "pitch_trimmer.precharge_pressure" => &mut self.pitch_trimmer.as_mut()?.precharge_pressure,
            "pitch_trimmer.gas_volume" => &mut self.pitch_trimmer.as_mut()?.gas_volume,
            "pitch_trimmer.orifice_coefficient" => &mut self.pitch_trimmer.as_mut()?.orifice_coefficient,
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bogie() -> BogieParams {
        BogieParams {
            axles: vec![0.8, -0.8],
            axle_drop: 0.05,
            pitch_inertia: 500.0,
            pitch_limits: [-0.3, 0.3],
            stop_stiffness: 5e7,
            stop_damping: 1e4,
            brake_rods: false,
            initial_pitch: 0.0,
            pitch_damper: None,
            pitch_trimmer: Some(PitchTrimmer {
                strut_point: [0.3, -0.6],
                beam_point: [0.6, -0.1],
                extended_pitch: 0.15,
                piston_area: 3e-3,
                precharge_pressure: 2e6,
                gas_volume: 1e-3,
                polytropic_index: 1.3,
                orifice_coefficient: 1e5,
                linear_damping: 0.0,
                end_stop_stiffness: 5e8,
                end_stop_damping: 1e6,
            }),
            source: String::new(),
        }
    }

    /// The linkage's dL/dβ and each axle's ∂r/∂β match central differences of the
    /// lengths and positions they come from, and the stored energy's derivative is minus the
    /// spring and stop moments (so the moments are conservative and the ledger closes).
    #[test]
    fn derivatives_match_differences() {
        let b = bogie();
        let mut c = Checks::default();
        b.check(&mut c);
        assert!(c.errors.is_empty(), "{:?}", c.errors);
        let h = 1e-6;
        for beta in [-0.35, -0.2, 0.0, 0.1, 0.149, 0.151, 0.25, 0.32] {
            let t = b.pitch_trimmer.as_ref().unwrap();
            let (_, dl) = linkage(t.strut_point, t.beam_point, beta);
            let fd = (linkage(t.strut_point, t.beam_point, beta + h).0 - linkage(t.strut_point, t.beam_point, beta - h).0) / (2.0 * h);
            assert!((dl - fd).abs() < 1e-8, "dL/dβ at {beta}: {dl} vs {fd}");
            for k in 0..2 {
                let (_, dr) = b.axle_position(k, beta);
                let (p, m) = (b.axle_position(k, beta + h).0, b.axle_position(k, beta - h).0);
                for j in 0..2 {
                    assert!((dr[j] - (p[j] - m[j]) / (2.0 * h)).abs() < 1e-8);
                }
            }
            let e = b.evaluate(beta, 0.0);
            let de = (b.stored_energy(beta + h) - b.stored_energy(beta - h)) / (2.0 * h);
            let m = e.restraint_moment + e.stop_moment;
            assert!((de + m).abs() < 1e-5 * m.abs().max(1.0), "dE/dβ {de} vs moment {m} at {beta}");
        }
        // At the extended attitude the trimmer pushes with its pre-load, p₀·A.
        let t = b.pitch_trimmer.as_ref().unwrap();
        let e = b.evaluate(t.extended_pitch, 0.0);
        assert!((e.actuator_force - 2e6 * 3e-3).abs() < 1e-6);
        // The orifice damps: its power is never negative.
        for rate in [-2.0, -0.1, 0.1, 2.0] {
            assert!(b.evaluate(0.0, rate).damping_power > 0.0);
        }
    }

    /// A trimmer whose travel would squeeze its gas away, two restraints at once, and axles
    /// out of order are refused by field.
    #[test]
    fn bad_bogies_are_refused() {
        let mut b = bogie();
        b.pitch_trimmer.as_mut().unwrap().gas_volume = 1e-5;
        b.axles = vec![-0.8, 0.8];
        b.pitch_damper =
            Some(PitchDamper { strut_point: [0.3, -0.6], beam_point: [0.6, 0.0], orifice_coefficient: 1e5, linear_damping: 0.0 });
        let mut c = Checks::default();
        b.check(&mut c);
        let fields: Vec<&str> = c.errors.iter().map(|e| e.field.as_str()).collect();
        for f in ["axles[1]", "pitch_trimmer", "pitch_trimmer.gas_volume"] {
            assert!(fields.contains(&f), "{f} not in {fields:?}");
        }
    }
}
