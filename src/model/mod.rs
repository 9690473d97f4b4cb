//! Sub-system models: parameters (plain serde structs in SI units) and pure functions from
//! state and inputs to forces and derivatives. No file I/O, printing or global state here.
//!
//! Each model file declares everything about itself through [`Subsystem`]: its states
//! (names, units), its named inputs, its output channels (read from its own evaluation
//! record), its energy-ledger entries and the power it puts into each. The assembly in
//! `system/` collects these declarations into the state layout, the channel catalogue,
//! the input set and the energy ledger, so a new kind of model is one file here and one
//! place in the tree, never an entry in a central enum, name table and match.
//!
//! Frames: earth axes x forward (direction of travel), y right, z down, origin on the
//! runway or drop platform surface; each model's module doc states its own frame and signs.

pub mod aero;
pub mod aircraft;
pub mod airframe;
pub mod antiskid;
pub mod autothrottle;
pub mod axle;
pub mod beam;
pub mod bogie;
pub mod brake;
pub mod engine;
pub mod five_dof;
pub mod flexible;
pub mod hydraulics;
pub mod leg;
pub mod longitudinal;
pub mod oleo;
pub mod pilot;
pub mod rigid_body;
pub mod runway;
pub mod shaker;
pub mod steering;
pub mod tyre;
pub mod wheel;

/// A state a sub-system owns in the state vector: its name within the sub-system's tree
/// node and its unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateDecl {
    pub name: &'static str,
    pub unit: &'static str,
}

/// An output channel a sub-system declares, read from its evaluation record `E`. The name
/// is relative to the sub-system's tree node (`oleo.stroke` under `gear.main`).
pub struct ChannelDecl<E> {
    pub name: &'static str,
    pub unit: &'static str,
    pub get: fn(&E) -> f64,
}

/// A named input a sub-system reads (a lift factor, a brake-pressure command): its name,
/// unit and value when nothing drives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputDecl {
    pub name: &'static str,
    pub unit: &'static str,
    pub default: f64,
}

/// An entry of the energy ledger a sub-system feeds: a dissipation, or external work done
/// on the system. Entries of the same name from several instances (every tyre's slip)
/// sum into one ledger state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnergyDecl {
    pub name: &'static str,
    pub what: &'static str,
    pub kind: EnergyKind,
}

/// Which side of the energy balance an entry is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnergyKind {
    /// Energy taken out of the mechanical system (J, non-decreasing).
    Dissipated,
    /// Work done on the system from outside (lift, a guide, a moving surface) (J).
    External,
}

/// What a sub-system declares about itself. Implemented by the built (step-loop) form of
/// each model; `system/` reads only these declarations and the model's pure functions.
pub trait Subsystem {
    /// The record one evaluation produces (forces, kinematics), read by the channels and
    /// the energy ledger.
    type Eval: Copy + Default + Send + Sync + 'static;
    /// States it owns, in slice order.
    const STATES: &'static [StateDecl] = &[];
    /// Inputs it reads.
    const INPUTS: &'static [InputDecl] = &[];
    /// Output channels computed from its evaluation record.
    const CHANNELS: &'static [ChannelDecl<Self::Eval>] = &[];
    /// Energy-ledger entries, in the order of [`Subsystem::power`].
    const ENERGY: &'static [EnergyDecl] = &[];
    /// The power (W) into each of [`Subsystem::ENERGY`]'s entries at this evaluation.
    fn power(_e: &Self::Eval, _out: &mut [f64]) {}
}

/// Standard gravity (m/s²).
pub const G: f64 = 9.80665;
/// Standard sea-level atmospheric pressure (Pa).
pub const P_ATM: f64 = 101_325.0;

/// A validation failure inside one model's parameters: the field path relative to the
/// component, the offending value and the rule it breaks. `config/` adds the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    pub field: String,
    pub value: String,
    pub rule: String,
}

impl ParamError {
    pub fn new(field: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> Self {
        Self { field: field.into(), value: value.to_string(), rule: rule.into() }
    }
}

/// Collects parameter checks so one pass reports every problem, not just the first.
#[derive(Default)]
pub struct Checks {
    pub errors: Vec<ParamError>,
}

impl Checks {
    pub fn positive(&mut self, field: &str, v: f64) {
        if !(v > 0.0 && v.is_finite()) {
            self.errors.push(ParamError::new(field, v, "must be a finite number greater than 0"));
        }
    }
    pub fn non_negative(&mut self, field: &str, v: f64) {
        if !(v >= 0.0 && v.is_finite()) {
            self.errors.push(ParamError::new(field, v, "must be a finite number ≥ 0"));
        }
    }
    pub fn in_range(&mut self, field: &str, v: f64, lo: f64, hi: f64) {
        if !(v >= lo && v <= hi) {
            self.errors.push(ParamError::new(field, v, format!("must lie in [{lo}, {hi}]")));
        }
    }
    pub fn finite(&mut self, field: &str, v: f64) {
        if !v.is_finite() {
            self.errors.push(ParamError::new(field, v, "must be a finite number"));
        }
    }
    pub fn rule(&mut self, ok: bool, field: &str, value: impl std::fmt::Display, rule: &str) {
        if !ok {
            self.errors.push(ParamError::new(field, value, rule));
        }
    }
    /// A table given as two arrays: same length, ≥ 2 points, strictly increasing abscissa.
    pub fn table(&mut self, field: &str, xname: &str, x: &[f64], yname: &str, y: &[f64]) -> Option<crate::table::Table1> {
        match crate::table::Table1::new(x.to_vec(), y.to_vec()) {
            Ok(t) => Some(t),
            Err(e) => {
                let (f, v) = match &e {
                    crate::table::TableError::NotIncreasing { index, value } => (format!("{field}.{xname}[{index}]"), value.to_string()),
                    crate::table::TableError::NotFinite { index, value } => (format!("{field}[{index}]"), value.to_string()),
                    crate::table::TableError::LengthMismatch(a, b) => (format!("{field}.{yname}"), format!("{b} values for {a} points")),
                    crate::table::TableError::TooShort(n) => (format!("{field}.{xname}"), format!("{n} points")),
                };
                self.errors.push(ParamError::new(f, v, format!("table {e}")));
                None
            }
        }
    }
}

/// The numeric fields of a parameter set by their dotted path in its file, for patching a
/// checked configuration case by case without reading it again (a study's fast path).
/// Paths it does not know — arrays, optional and text fields — return `None`, and the
/// caller patches the file instead.
pub trait NumberFields {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64>;
}

/// The damping ramp of a contact (Hunt–Crossley's idea: damping that grows with
/// penetration, so the force is continuous at first contact): the fraction of the full
/// damping at penetration p over the ramp depth d, r = p/d, as the C¹ smoothstep r²(3 − 2r),
/// and 1 past d.
#[inline]
pub fn contact_ramp(penetration: f64, depth: f64) -> f64 {
    if penetration >= depth {
        1.0
    } else if penetration <= 0.0 {
        0.0
    } else {
        let r = penetration / depth;
        r * r * (3.0 - 2.0 * r)
    }
}

/// Smooth sign: tanh(v / v_reg). Keeps Coulomb-type laws continuous through zero speed so
/// fixed-step integration needs no switching logic.
#[inline]
pub fn smooth_sign(v: f64, v_reg: f64) -> f64 {
    tanh(v / v_reg)
}

/// The hyperbolic tangent, as Moshier's Cephes library computes it: below |x| = 0.625 the
/// rational form x + x³·P(x²)/Q(x²), above it 1 − 2/(e^{2|x|} + 1), and ±1 past |x| = 22,
/// where tanh rounds to 1. Within 2 units in the last place of the C library's, at a
/// third of its cost (the C library takes `expm1` on every argument); the friction and
/// side-force laws call it several times a derivative.
#[inline]
pub fn tanh(x: f64) -> f64 {
    const P: [f64; 3] = [-9.643_991_794_250_522_386_28e-1, -9.928_772_310_019_185_865_64e1, -1.614_687_684_417_084_479_52e3];
    const Q: [f64; 3] = [1.128_116_784_916_329_314_02e2, 2.235_488_390_601_004_485_83e3, 4.844_063_053_251_254_860_48e3];
    let z = x.abs();
    if z > 22.0 {
        1.0f64.copysign(x)
    } else if z >= 0.625 {
        (1.0 - 2.0 / ((2.0 * z).exp() + 1.0)).copysign(x)
    } else if x == 0.0 {
        x
    } else {
        let s = x * x;
        let r = ((P[0] * s + P[1]) * s + P[2]) / (((s + Q[0]) * s + Q[1]) * s + Q[2]);
        x + x * s * r
    }
}

#[cfg(test)]
mod tests {
    use super::tanh;

    /// Units in the last place between two doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// [`tanh`] against the C library's on 400 001 arguments over ±25 and on tiny ones:
    /// within 2 ulp everywhere, odd (the same bits at −x), signed zero kept, ±1 past the
    /// cut, NaN through, and non-decreasing across the switch of form at 0.625.
    #[test]
    fn tanh_matches_the_c_library() {
        let mut worst = 0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1.25e-4;
            for x in [x, x * 1e-3, x * 1e-9] {
                let (a, b) = (tanh(x), x.tanh());
                worst = worst.max(ulps(a, b));
                assert_eq!(tanh(-x).to_bits(), (-a).to_bits(), "odd at {x}");
            }
        }
        assert!(worst <= 2, "{worst} ulp");
        assert!(tanh(0.0) == 0.0 && tanh(-0.0).is_sign_negative());
        assert_eq!((tanh(22.5), tanh(-1e300), tanh(f64::INFINITY)), (1.0, -1.0, 1.0));
        assert!(tanh(f64::NAN).is_nan());
        let mut last = tanh(0.62);
        for i in 1..=20_000 {
            let t = tanh(0.62 + i as f64 * 5e-7);
            assert!(t >= last, "decreases at {}", 0.62 + i as f64 * 5e-7);
            last = t;
        }
    }
}
