//! Leg structure: geometry of the strut and the fore–aft compliance of the axle.
//!
//! Frame: the leg frame is the earth x–z plane rotated by the rake angle θ about y. Its
//! strut axis e_s = (sin θ, cos θ) points from the attachment on the airframe down the
//! strut towards the axle; its transverse axis e_p = (cos θ, −sin θ) points forward for
//! θ = 0. The axle sits at r = (L − s)·e_s + δ·e_p from the attachment, with L the
//! attachment-to-axle length at full extension, s the stroke and δ the fore–aft (bending)
//! deflection, positive forward.
//!
//! The fore–aft compliance stands for the first fore–aft bending mode: a spring k and
//! damper c on δ, so the spin-up drag winds the leg back and the spring-back follows. (The
//! beam-element leg with modal reduction will replace it.) The unsprung mass — axle,
//! piston, brakes, wheels — moves with the axle in both directions.

use serde::{Deserialize, Serialize};

use super::Checks;

/// Leg structure data file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegParams {
    /// Attachment-to-axle length along the strut at full extension L (m).
    pub length: f64,
    /// Rake θ of the strut from the vertical (rad), positive with the axle forward.
    #[serde(default)]
    pub rake: f64,
    /// Unsprung mass below the oleo excluding wheels and tyres (kg): piston, axle, brakes.
    pub unsprung_mass: f64,
    /// Fore–aft stiffness of the axle relative to the airframe k (N/m).
    pub fore_aft_stiffness: f64,
    /// Fore–aft damping c (N·s/m); a few percent of critical is typical of a steel leg.
    pub fore_aft_damping: f64,
    #[serde(default)]
    pub source: String,
}

impl LegParams {
    pub fn check(&self, c: &mut Checks) {
        c.positive("length", self.length);
        c.in_range("rake", self.rake, -0.6, 0.6);
        c.positive("unsprung_mass", self.unsprung_mass);
        c.positive("fore_aft_stiffness", self.fore_aft_stiffness);
        c.non_negative("fore_aft_damping", self.fore_aft_damping);
    }

    /// Unit vectors (strut axis, transverse axis) in earth (x, z).
    pub fn axes(&self) -> ([f64; 2], [f64; 2]) {
        let (s, c) = self.rake.sin_cos();
        ([s, c], [c, -s])
    }

    /// Natural frequency (Hz) of the fore–aft mode on a given unsprung mass (kg).
    pub fn fore_aft_frequency(&self, mass: f64) -> f64 {
        (self.fore_aft_stiffness / mass).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

/// Projects the axle position and velocity relative to the attachment onto the leg axes:
/// returns (stroke, stroke rate, deflection, deflection rate).
#[inline]
pub fn leg_coordinates(length: f64, es: [f64; 2], ep: [f64; 2], r: [f64; 2], v: [f64; 2]) -> (f64, f64, f64, f64) {
    let along = r[0] * es[0] + r[1] * es[1];
    let along_rate = v[0] * es[0] + v[1] * es[1];
    let delta = r[0] * ep[0] + r[1] * ep[1];
    let delta_rate = v[0] * ep[0] + v[1] * ep[1];
    (length - along, -along_rate, delta, delta_rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Placing the axle at (L − s)·e_s + δ·e_p and projecting back returns s and δ, for a
    /// raked leg too.
    #[test]
    fn coordinates_round_trip() {
        let p = LegParams { length: 2.0, rake: 0.1, unsprung_mass: 300.0, fore_aft_stiffness: 1e7, fore_aft_damping: 1e4, source: String::new() };
        let (es, ep) = p.axes();
        let (s, d) = (0.3, 0.01);
        let r = [(2.0 - s) * es[0] + d * ep[0], (2.0 - s) * es[1] + d * ep[1]];
        let (s2, _, d2, _) = leg_coordinates(2.0, es, ep, r, [0.0, 0.0]);
        assert!((s2 - s).abs() < 1e-14 && (d2 - d).abs() < 1e-14);
        assert!((es[0] * ep[0] + es[1] * ep[1]).abs() < 1e-15);
        assert!((p.fore_aft_frequency(300.0) - (1e7f64 / 300.0).sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    }
}
