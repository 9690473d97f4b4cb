//! Sub-system models: parameters (plain serde structs in SI units) and pure functions from
//! state and inputs to forces and derivatives. No file I/O, printing or global state here.
//!
//! Frames: earth axes x forward (direction of travel), z down, origin on the runway or drop
//! platform surface; each model's module doc states its own frame and signs.

pub mod aircraft;
pub mod leg;
pub mod oleo;
pub mod runway;
pub mod tyre;
pub mod wheel;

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

/// Smooth sign: tanh(v / v_reg). Keeps Coulomb-type laws continuous through zero speed so
/// fixed-step integration needs no switching logic.
#[inline]
pub fn smooth_sign(v: f64, v_reg: f64) -> f64 {
    (v / v_reg).tanh()
}
