//! Airframe flexibility by normal modes: the option of the 3-DOF and 6-DOF whole aircraft
//! (`[[modes]]` in the aircraft file), the seed's first wing and fuselage modes.
//!
//! Each mode k has a frequency ω_k, a damping ratio ζ_k, a generalised mass M_k and a mode
//! shape: the displacement along the body z axis (down positive) per unit modal coordinate
//! at each gear attachment point, by leg name, and at the CG. Its modal coordinate η_k obeys
//!
//! M_k·(η̈_k + 2ζ_k·ω_k·η̇_k + ω_k²·η_k) = Q_k,  Q_k = Σ_legs φ_k,leg · F_leg·e_z,body
//!
//! with F_leg the leg's force on the airframe: the gear forces drive the modes, and the
//! modes move the attachment points by Σ_k φ_k,leg·η_k along the body z axis, so the struts
//! see the airframe's flexing. The rigid-body motion is the mean axes' (the modes are
//! orthogonal to it). The CG's vertical acceleration adds Σ_k φ_k,cg·η̈_k.
//!
//! Energy: each mode stores ½M(η̇² + ω²η²) and dissipates 2ζωM·η̇² (ledger entry
//! `structural_damping`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{ChannelDecl, Checks, EnergyDecl, EnergyKind, StateDecl, Subsystem};

/// One mode in the aircraft file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeParams {
    pub name: String,
    /// Natural frequency (Hz).
    pub frequency: f64,
    /// Damping ratio (–); 0.01–0.03 is typical of airframe structure.
    pub damping: f64,
    /// Generalised mass (kg), for the shape as given.
    pub generalised_mass: f64,
    /// Displacement along the body z axis (down positive, m per unit η) at the gear
    /// attachment points by leg name; legs not named do not move in this mode.
    pub shape: BTreeMap<String, f64>,
    /// The same at the CG (for its vertical acceleration).
    #[serde(default)]
    pub cg_shape: f64,
}

impl ModeParams {
    pub fn check(&self, c: &mut Checks, prefix: &str) {
        c.in_range(&format!("{prefix}.frequency"), self.frequency, 0.05, 200.0);
        c.in_range(&format!("{prefix}.damping"), self.damping, 0.0, 1.0);
        c.positive(&format!("{prefix}.generalised_mass"), self.generalised_mass);
        for (leg, v) in &self.shape {
            c.finite(&format!("{prefix}.shape.{leg}"), *v);
        }
        c.finite(&format!("{prefix}.cg_shape"), self.cg_shape);
    }
}

/// A built mode.
#[derive(Debug, Clone)]
pub struct Mode {
    pub name: String,
    pub omega: f64,
    pub zeta: f64,
    pub mass: f64,
    pub cg_shape: f64,
}

/// What one evaluation of a mode found.
#[derive(Debug, Clone, Copy, Default)]
pub struct ModeEval {
    pub eta: f64,
    pub rate: f64,
    /// Generalised force Q (N per unit η).
    pub force: f64,
    /// Damping force 2ζωM·η̇.
    pub damping: f64,
    /// Modal acceleration η̈.
    pub accel: f64,
}

impl Subsystem for Mode {
    type Eval = ModeEval;
    const STATES: &'static [StateDecl] = &[StateDecl { name: "eta", unit: "-" }, StateDecl { name: "eta_rate", unit: "1/s" }];
    // η and η̇ are channels as states already.
    const CHANNELS: &'static [ChannelDecl<ModeEval>] = &[ChannelDecl { name: "generalised_force", unit: "N", get: |e| e.force }];
    const ENERGY: &'static [EnergyDecl] =
        &[EnergyDecl { name: "structural_damping", what: "dissipated by airframe structural damping", kind: EnergyKind::Dissipated }];
    #[inline]
    fn power(e: &ModeEval, out: &mut [f64]) {
        out[0] = e.damping * e.rate;
    }
}

impl Mode {
    pub fn build(p: &ModeParams) -> Self {
        Self {
            name: p.name.clone(),
            omega: 2.0 * std::f64::consts::PI * p.frequency,
            zeta: p.damping,
            mass: p.generalised_mass,
            cg_shape: p.cg_shape,
        }
    }

    /// Derivatives of (η, η̇) under generalised force Q; fills the evaluation record.
    #[inline]
    pub fn derivatives(&self, s: &[f64], force: f64, d: &mut [f64], e: &mut ModeEval) {
        let (eta, rate) = (s[0], s[1]);
        let damping = 2.0 * self.zeta * self.omega * self.mass * rate;
        let accel = (force - damping) / self.mass - self.omega * self.omega * eta;
        d[0] = rate;
        d[1] = accel;
        *e = ModeEval { eta, rate, force, damping, accel };
    }

    /// Stored energy ½M(η̇² + ω²η²) (J).
    pub fn energy(&self, s: &[f64]) -> f64 {
        0.5 * self.mass * (s[1] * s[1] + self.omega * self.omega * s[0] * s[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A free mode oscillates at its frequency with its damping: after one damped period the
    /// amplitude falls by exp(−2πζ/√(1−ζ²)), the closed form.
    #[test]
    fn free_mode_decays_at_its_damping() {
        let m = Mode { name: "wing".into(), omega: 2.0 * std::f64::consts::PI * 2.0, zeta: 0.05, mass: 1000.0, cg_shape: 0.0 };
        let wd = m.omega * (1.0 - 0.05f64 * 0.05).sqrt();
        let period = 2.0 * std::f64::consts::PI / wd;
        let n = 20000;
        let h = period / n as f64;
        let mut s = [0.0, 1.0];
        let mut e = ModeEval::default();
        let f = |s: &[f64; 2]| {
            let mut d = [0.0; 2];
            let mut e = ModeEval::default();
            m.derivatives(s, 0.0, &mut d, &mut e);
            d
        };
        // RK4 over one damped period from a velocity kick: η̇ returns to its start value × decay.
        for _ in 0..n {
            let k1 = f(&s);
            let k2 = f(&[s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]]);
            let k3 = f(&[s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]]);
            let k4 = f(&[s[0] + h * k3[0], s[1] + h * k3[1]]);
            for i in 0..2 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        m.derivatives(&s, 0.0, &mut [0.0; 2], &mut e);
        let decay = (-2.0 * std::f64::consts::PI * 0.05 / (1.0f64 - 0.0025).sqrt()).exp();
        assert!(s[0].abs() < 1e-6, "η back through zero: {}", s[0]);
        assert!((s[1] - decay).abs() < 1e-6, "{} vs {decay}", s[1]);
    }
}
