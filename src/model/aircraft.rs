//! Aircraft as a single-leg mass: the share of the aircraft mass carried by one leg, with
//! horizontal and vertical freedoms, for drop, dynamometer and single-leg braking cases.
//!
//! Frame: earth axes, x forward, z down. States `[x, z, u, w]` (m, m, m/s, m/s); `w` is the
//! sink rate (positive down). Equations: m·u̇ = F_x (zero when the carriage is guided,
//! `horizontal_free = false`), m·ẇ = m·g + F_z − L(t), where F_x, F_z are the forces the
//! leg applies to the mass and L(t) = λ(t)·W_drop is the external vertical (lift) force,
//! λ the programmable lift factor and W_drop the weight of the whole dropped assembly
//! (this mass plus the leg's unsprung mass), so λ = 1 is CS/FAR 25.473's "lift equal to
//! weight".

use serde::{Deserialize, Serialize};

use super::Checks;

/// Parameters of the single-leg mass.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleLegMass {
    /// Sprung mass above the oleo attached to the leg (kg): the share of aircraft mass on
    /// this leg, or the drop-rig carriage mass. Turning it up raises the energy to absorb.
    pub mass: f64,
    /// Whether the mass may move fore and aft (true for a free aircraft share; false for a
    /// guided drop-rig carriage, whose horizontal motion is then fixed).
    #[serde(default = "yes")]
    pub horizontal_free: bool,
    /// Free text: where the figures come from.
    #[serde(default)]
    pub source: String,
}

fn yes() -> bool {
    true
}

/// Offsets of the single-leg mass states.
pub mod state {
    pub const X: usize = 0;
    pub const Z: usize = 1;
    pub const U: usize = 2;
    pub const W: usize = 3;
    pub const LEN: usize = 4;
    pub const NAMES: [&str; LEN] = ["x", "z", "u", "w"];
    pub const UNITS: [&str; LEN] = ["m", "m", "m/s", "m/s"];
}

impl SingleLegMass {
    pub fn check(&self, c: &mut Checks) {
        c.positive("mass", self.mass);
    }

    /// Derivatives of `[x, z, u, w]` given the forces from the leg (earth axes, N) and the
    /// lift force (N, positive up).
    #[inline]
    pub fn derivatives(&self, x: &[f64], fx: f64, fz: f64, lift: f64, d: &mut [f64]) {
        d[state::X] = x[state::U];
        d[state::Z] = x[state::W];
        d[state::U] = if self.horizontal_free { fx / self.mass } else { 0.0 };
        d[state::W] = super::G + (fz - lift) / self.mass;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With lift equal to the mass's weight and no gear force the mass keeps its sink rate;
    /// with no lift it falls at g.
    #[test]
    fn free_fall_and_balanced_lift() {
        let m = SingleLegMass { mass: 1000.0, horizontal_free: true, source: String::new() };
        let mut d = [0.0; 4];
        m.derivatives(&[0.0, -1.0, 5.0, 3.0], 0.0, 0.0, 1000.0 * super::super::G, &mut d);
        assert_eq!(d, [5.0, 3.0, 0.0, 0.0]);
        m.derivatives(&[0.0, -1.0, 5.0, 3.0], -2000.0, 0.0, 0.0, &mut d);
        assert_eq!(d[3], super::super::G);
        assert_eq!(d[2], -2.0);
    }
}
