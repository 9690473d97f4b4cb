//! Configuration files: loading, includes, overrides by dotted path, and validation.
//!
//! A configuration file links component files into a system and names the scenario:
//!
//! ```toml
//! name = "main_gear_drop_3p05"
//! aircraft = "../components/aircraft/single_aisle_main_drop.toml"
//! runway = "../components/runway/drop_platform.toml"     # optional: flat and dry
//! [gear.main]
//! attachment = [0.0, 0.0, 0.0]                            # strut top, body axes (m)
//! oleo = "../components/oleo/single_aisle_main.toml"
//! structure = "../components/leg/single_aisle_main.toml"  # length, rake, cant, ...
//! tyre = "../components/tyre/46x17R20.toml"             # on every wheel position...
//! wheel = "../components/wheel/single_aisle_main.toml"
//! wheel_count = 2
//! [gear.main.tyre_at]                                     # ...except these
//! "1" = "../components/tyre/46x17R20_deflated.toml"
//! # [gear.right]                                        # another leg, mirrored:
//! # mirror_of = "main"                                  # attachment y and cant negated
//! [scenario]
//! kind = "drop_test"
//! sink_rate = 3.05
//! [solver]
//! method = "dopri5"                           # the default; "auto" (Dormand–Prince, handing
//!                                             # over to Rosenbrock where stiff, as LSODA;
//!                                             # stiff_atol 1e-4); "rosenbrock" (stiff: long
//!                                             # ground rolls; atol 1e-4); or "rk4", step = 4e-4
//! rtol = 1e-5
//! max_steps = 10000000                        # a run needing more is refused at load
//! [output]
//! channels = ["gear.main.vertical_load", "gear.main.oleo.stroke"]
//! [strut_friction]                            # optional: every leg's oleo friction law,
//! law = "stick"                               # ideal stick (or "regularised", the oleo
//!                                             # files' default); stick_time = 3e-3 s
//! [[events]]                                  # inputs changed during the run
//! input = "lift_factor"                       # or "friction_scale"
//! when = { time = 0.3 }                       # or distance = m, speed_below / speed_above = m/s
//! ramp_to = 0.0                               # or set = value, or
//! ramp_time = 0.5                             # sine = { amplitude, frequency }
//! ```
//!
//! Component references are paths relative to the file that names them; a component may
//! also be written inline as a table. Loading resolves every reference into one document,
//! applies `--set path=value` overrides to it (`gear.main.oleo.discharge_coefficient=0.72`;
//! a path starting with a leg component name — `oleo.`, `structure.`, `tyre.`, `wheel.` —
//! applies to every leg), then deserialises each component with unknown fields refused and
//! checks every physical rule. Every error names the file, the field path, the value and
//! the rule; all problems are reported at once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use toml::Value;

use crate::model::aircraft::SingleLegMass;
use crate::model::airframe::{AirframeParams, KINDS};
use crate::model::antiskid::autobrake::AutobrakeParams;
use crate::model::antiskid::AntiSkidParams;
use crate::model::bogie::BogieParams;
use crate::model::brake::BrakeParams;
use crate::model::hydraulics::HydraulicsParams;
use crate::model::leg::LegParams;
use crate::model::longitudinal::Longitudinal;
use crate::model::oleo::OleoParams;
use crate::model::rigid_body::RigidBody;
use crate::model::runway::RunwayParams;
use crate::model::steering::SteeringParams;
use crate::model::tyre::TyreParams;
use crate::model::wheel::WheelParams;
use crate::model::Checks;
use crate::scenario::Solver;
use crate::system::{Action, LegSpec, SystemSpec, Trigger};

/// A configuration problem. Display gives a complete, one-line-per-problem message.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: cannot read: {message}")]
    Io { file: PathBuf, message: String },
    #[error("{file}: not valid TOML: {message}")]
    Syntax { file: PathBuf, message: String },
    #[error("{file}: field `{field}`: {message}")]
    Field { file: PathBuf, field: String, message: String },
    #[error("{file}: field `{field}` = {value}: {rule}")]
    Invalid { file: PathBuf, field: String, value: String, rule: String },
    #[error("--set {spec}: {message}")]
    Override { spec: String, message: String },
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<ConfigError>),
}

impl ConfigError {
    /// The individual problems.
    pub fn problems(&self) -> Vec<&ConfigError> {
        match self {
            ConfigError::Many(v) => v.iter().collect(),
            e => vec![e],
        }
    }
}

pub use crate::scenario::ScenarioSpec as Scenario;

/// Output section.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Channels written to the time history; empty means the scenario's default set.
    #[serde(default)]
    pub channels: Vec<String>,
    /// Keep every n-th step in the time history (metrics use every step).
    #[serde(default = "one_usize")]
    pub every: usize,
    /// Write PNG and SVG plots.
    #[serde(default = "yes")]
    pub plots: bool,
}

fn one_usize() -> usize {
    1
}
fn yes() -> bool {
    true
}

impl Default for OutputSettings {
    fn default() -> Self {
        Self { channels: Vec::new(), every: 1, plots: true }
    }
}

/// An event as written in a configuration's `[[events]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// The input it acts on: one the aircraft or the runway declares (`lift_factor`,
    /// `friction_scale`; on a whole aircraft also `elevator`, `throttle`, `spoiler`, `reverse`).
    pub input: String,
    pub when: When,
    /// Set the input to this value at once.
    #[serde(default)]
    pub set: Option<f64>,
    /// Or ramp it from its present value to this one...
    #[serde(default)]
    pub ramp_to: Option<f64>,
    /// Or ramp it by this change from its present value (a trimmed elevator, say)...
    #[serde(default)]
    pub ramp_by: Option<f64>,
    /// ...over this time (s).
    #[serde(default)]
    pub ramp_time: Option<f64>,
    /// Or oscillate it about its present value (a shaker's excitation): `{ amplitude,
    /// frequency }` in Hz, with `to_frequency` and `sweep_time` a linear sweep.
    #[serde(default)]
    pub sine: Option<SineSpec>,
}

/// A sine or a linear frequency sweep of an input.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    pub amplitude: f64,
    /// Frequency (Hz), or the sweep's start.
    pub frequency: f64,
    /// The sweep's end frequency (Hz); the sine stays at `frequency` without it.
    #[serde(default)]
    pub to_frequency: Option<f64>,
    /// The sweep's duration (s).
    #[serde(default)]
    pub sweep_time: Option<f64>,
}

/// An event trigger: exactly one of its fields.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct When {
    /// Simulation time (s).
    pub time: Option<f64>,
    /// Distance travelled since the start (m).
    pub distance: Option<f64>,
    /// Forward speed at or below (m/s).
    pub speed_below: Option<f64>,
    /// Forward speed at or above (m/s).
    pub speed_above: Option<f64>,
    /// First tyre contact of the named leg.
    pub touchdown: Option<String>,
    /// The named leg's strut closing past its squat-switch stroke (0.05 m).
    pub weight_on_wheels: Option<String>,
}

impl EventSpec {
    /// The event as (input name, trigger, action), given the names of the inputs the
    /// system declares, or the field and rule it breaks.
    pub fn to_event(&self, inputs: &[&str], legs: &[&str]) -> Result<(String, Trigger, Action), (String, String, String)> {
        if !inputs.contains(&self.input.as_str()) {
            return Err(("input".to_string(), format!("\"{}\"", self.input), format!("must be one of this system's inputs {inputs:?}")));
        }
        let w = &self.when;
        let leg = |field: &str, name: &Option<String>| -> Result<Option<usize>, (String, String, String)> {
            match name {
                None => Ok(None),
                Some(n) => legs
                    .iter()
                    .position(|l| l == n)
                    .map(Some)
                    .ok_or_else(|| (format!("when.{field}"), format!("\"{n}\""), format!("must name a leg of this system {legs:?}"))),
            }
        };
        let touchdown = leg("touchdown", &w.touchdown)?.map(Trigger::Touchdown);
        let wow = leg("weight_on_wheels", &w.weight_on_wheels)?.map(Trigger::WeightOnWheels);
        let triggers: Vec<Trigger> = [
            w.time.map(Trigger::Time),
            w.distance.map(Trigger::Distance),
            w.speed_below.map(Trigger::SpeedBelow),
            w.speed_above.map(Trigger::SpeedAbove),
            touchdown,
            wow,
        ]
        .into_iter()
        .flatten()
        .collect();
        let [trigger] = triggers[..] else {
            return Err((
                "when".into(),
                format!("{} triggers", triggers.len()),
                "give exactly one of time, distance, speed_below, speed_above, touchdown, weight_on_wheels".into(),
            ));
        };
        if let Some(sn) = &self.sine {
            if self.set.is_some() || self.ramp_to.is_some() || self.ramp_by.is_some() || self.ramp_time.is_some() {
                return Err(("sine".into(), "a sine with a set or a ramp".into(), "give one action: `set`, a ramp or `sine`".into()));
            }
            if !(sn.amplitude.is_finite()) {
                return Err(("sine.amplitude".into(), sn.amplitude.to_string(), "must be a finite number".into()));
            }
            if !(sn.frequency > 0.0 && sn.frequency <= 1000.0) {
                return Err(("sine.frequency".into(), sn.frequency.to_string(), "must lie in (0, 1000] Hz".into()));
            }
            let action = match (sn.to_frequency, sn.sweep_time) {
                (None, None) => {
                    Action::Sine { amplitude: sn.amplitude, frequency: sn.frequency, to_frequency: sn.frequency, sweep_time: 0.0 }
                }
                (Some(f1), Some(t)) if f1 > 0.0 && f1 <= 1000.0 && t > 0.0 && t.is_finite() => {
                    Action::Sine { amplitude: sn.amplitude, frequency: sn.frequency, to_frequency: f1, sweep_time: t }
                }
                _ => {
                    return Err((
                        "sine.to_frequency".into(),
                        format!("{:?} over {:?} s", sn.to_frequency, sn.sweep_time),
                        "a sweep gives both `to_frequency` in (0, 1000] Hz and `sweep_time` > 0 s".into(),
                    ))
                }
            };
            return Ok((self.input.clone(), trigger, action));
        }
        let action = match (self.set, self.ramp_to, self.ramp_by, self.ramp_time) {
            (Some(v), None, None, None) => Action::Set(v),
            (None, Some(to), None, Some(d)) if d > 0.0 => Action::Ramp { to, duration: d },
            (None, None, Some(by), Some(d)) if d > 0.0 => Action::RampBy { by, duration: d },
            _ => {
                return Err((
                    "set".into(),
                    "-".into(),
                    "give either `set`, or `ramp_to` or `ramp_by` with a `ramp_time` > 0, or `sine`".into(),
                ))
            }
        };
        Ok((self.input.clone(), trigger, action))
    }
}

/// A loaded, validated configuration.
#[derive(Debug, Clone)]
pub struct Config {
    pub name: String,
    pub description: String,
    pub path: PathBuf,
    pub system: SystemSpec,
    pub scenario: Scenario,
    pub solver: Solver,
    pub output: OutputSettings,
    /// Scheduled events: (input name, trigger, action).
    pub events: Vec<(String, Trigger, Action)>,
    /// The resolved document after overrides, as simulated (for a study case patched on
    /// the fast path, [`Config::patched`], the base configuration's).
    pub resolved: std::sync::Arc<Value>,
    /// Every file read, with its text as read (shared by the cases of a study).
    pub files: std::sync::Arc<Vec<(PathBuf, String)>>,
    pub overrides: Vec<String>,
}

/// Leg components a leg may go without.
const OPTIONAL_LEG_COMPONENTS: [&str; 4] = ["brake", "brake_hydraulics", "steering", "bogie"];

/// Component keys of a leg that may name a file.
const LEG_COMPONENTS: [&str; 8] = ["oleo", "structure", "tyre", "wheel", "brake", "brake_hydraulics", "steering", "bogie"];

#[derive(Debug, Clone)]
struct Loader {
    files: Vec<(PathBuf, String)>,
    /// `files`, shared, once reading is done.
    shared: std::sync::Arc<Vec<(PathBuf, String)>>,
    /// Which file each component (by dotted path in the resolved document) came from.
    origin: BTreeMap<String, PathBuf>,
    /// Random runway profiles built by the configurations of this document, shared by its
    /// clones (a study's cases).
    profiles: std::sync::Arc<crate::system::ProfileMemo>,
}

impl Loader {
    fn read(&mut self, path: &Path) -> Result<Value, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io { file: path.to_path_buf(), message: e.to_string() })?;
        let v: Value = toml::from_str(&text)
            .map_err(|e| ConfigError::Syntax { file: path.to_path_buf(), message: e.message().to_string() + &location(&text, e.span()) })?;
        self.files.push((path.to_path_buf(), text));
        Ok(v)
    }

    /// Replaces a string reference at `key` of `table` by the component file's table.
    fn include(&mut self, table: &mut toml::Table, key: &str, base: &Path, here: &Path, dotted: &str, errors: &mut Vec<ConfigError>) {
        let Some(v) = table.get(key) else { return };
        match v {
            Value::String(rel) => {
                let p = normalise(&base.join(rel));
                match self.read(&p) {
                    Ok(Value::Table(t)) => {
                        table.insert(key.to_string(), Value::Table(t));
                        self.origin.insert(dotted.to_string(), p);
                    }
                    Ok(_) => unreachable!("a TOML document is a table"),
                    Err(ConfigError::Io { file, message }) => errors.push(ConfigError::Invalid {
                        file: here.to_path_buf(),
                        field: dotted.to_string(),
                        value: format!("\"{rel}\""),
                        rule: format!("names a file that cannot be read ({}: {message})", file.display()),
                    }),
                    Err(e) => errors.push(e),
                }
            }
            Value::Table(_) => {
                self.origin.insert(dotted.to_string(), here.to_path_buf());
            }
            other => errors.push(ConfigError::Invalid {
                file: here.to_path_buf(),
                field: dotted.to_string(),
                value: other.to_string(),
                rule: "must be a file path (string) or an inline table".into(),
            }),
        }
    }

    fn file_of(&self, dotted: &str, default: &Path) -> PathBuf {
        // The longest recorded prefix of the path names its file.
        let mut best: Option<&PathBuf> = None;
        let mut best_len = 0;
        for (k, p) in &self.origin {
            let under = dotted.strip_prefix(k.as_str()).is_some_and(|rest| rest.is_empty() || rest.starts_with('.'));
            if under && k.len() >= best_len {
                best = Some(p);
                best_len = k.len();
            }
        }
        best.cloned().unwrap_or_else(|| default.to_path_buf())
    }
}

/// Removes `.` and `name/..` components lexically, so messages show plain paths.
fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir if matches!(out.components().next_back(), Some(std::path::Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span {
        Some(s) => {
            let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
            format!(" (line {line})")
        }
        None => String::new(),
    }
}

/// Parses `path=value`: the value as a TOML value (number, boolean, array, quoted string),
/// or as a bare string if it is none of those.
///
/// ```
/// use gearsim::config::parse_override;
/// let (path, v) = parse_override("gear.main.oleo.discharge_coefficient=0.72").unwrap();
/// assert_eq!(path, "gear.main.oleo.discharge_coefficient");
/// assert_eq!(v.as_float(), Some(0.72));
/// assert_eq!(parse_override("output.channels=[\"all\"]").unwrap().1.as_array().unwrap().len(), 1);
/// assert!(parse_override("no_equals_sign").is_err());
/// ```
pub fn parse_override(spec: &str) -> Result<(String, Value), ConfigError> {
    let (path, raw) =
        spec.split_once('=').ok_or_else(|| ConfigError::Override { spec: spec.into(), message: "expected PATH=VALUE".into() })?;
    let path = path.trim();
    if path.is_empty() || path.split('.').any(|s| s.is_empty()) {
        return Err(ConfigError::Override {
            spec: spec.into(),
            message: "the path must be dotted names like gear.main.oleo.discharge_coefficient".into(),
        });
    }
    let raw = raw.trim();
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").expect("parsed key"),
        Err(_) => Value::String(raw.to_string()),
    };
    Ok((path.to_string(), value))
}

/// Why a dotted path does not name a place in the configuration document.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    #[error("`{part}` holds {old} but the new value is {new}")]
    TypeMismatch { part: String, old: &'static str, new: &'static str },
    #[error("no `{part}` here (known: {known:?})")]
    NoKey { part: String, known: Vec<String> },
    #[error("`{part}` is not an index into this array of {len}")]
    NotAnIndex { part: String, len: usize },
    #[error("`{part}` is inside a {kind}, not a table")]
    NotATable { part: String, kind: &'static str },
    #[error("the configuration has no [gear] legs")]
    NoLegs,
}

/// Sets `value` at dotted `path` in the document. The parent must exist; the last key may
/// be new (an optional field), and is then checked by deserialisation like any other.
fn set_path(doc: &mut Value, path: &str, value: Value) -> Result<(), PathError> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut cur = doc;
    for (k, part) in parts.iter().enumerate() {
        let last = k + 1 == parts.len();
        cur = match cur {
            Value::Table(t) => {
                if last {
                    if let Some(old) = t.get(*part) {
                        if std::mem::discriminant(old) != std::mem::discriminant(&value)
                            && !(matches!(old, Value::Float(_) | Value::Integer(_)) && matches!(value, Value::Float(_) | Value::Integer(_)))
                        {
                            return Err(PathError::TypeMismatch { part: part.to_string(), old: old.type_str(), new: value.type_str() });
                        }
                    }
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                if !t.contains_key(*part) {
                    return Err(PathError::NoKey { part: part.to_string(), known: t.keys().cloned().collect() });
                }
                t.get_mut(*part).expect("checked")
            }
            Value::Array(a) => {
                let n = a.len();
                let slot = part
                    .parse::<usize>()
                    .ok()
                    .and_then(|i| a.get_mut(i))
                    .ok_or_else(|| PathError::NotAnIndex { part: part.to_string(), len: n })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            other => return Err(PathError::NotATable { part: part.to_string(), kind: other.type_str() }),
        };
    }
    Ok(())
}

/// The full paths a dotted path names: itself, or — for the leg-component shorthand
/// (`oleo.…`, `tyre.…`, `wheel_count`, … when no such root key exists) — the same path
/// under every leg, `gear.<leg>.oleo.…`, in leg order; an optional component (`brake.…`,
/// `brake_hydraulics.…`) under every leg that has one.
fn expand_path(doc: &Value, path: &str) -> Result<Vec<String>, PathError> {
    let first = path.split('.').next().unwrap_or("");
    let is_root = doc.as_table().is_some_and(|t| t.contains_key(first));
    if is_root || !(LEG_COMPONENTS.contains(&first) || first == "wheel_count") {
        return Ok(vec![path.to_string()]);
    }
    let optional = OPTIONAL_LEG_COMPONENTS.contains(&first);
    let legs: Vec<String> = doc
        .get("gear")
        .and_then(|g| g.as_table())
        .map(|g| g.iter().filter(|(_, l)| !optional || l.get(first).is_some()).map(|(l, _)| format!("gear.{l}.{path}")).collect())
        .unwrap_or_default();
    if legs.is_empty() {
        return Err(PathError::NoLegs);
    }
    Ok(legs)
}

/// Fields that give one quantity two ways, which a configuration file may not both give
/// (its checks refuse that): an override of one takes the other out, so a study can sweep
/// the approach speed as a multiple of the stall speed on a configuration that gives it in
/// m/s, or the other way round.
const ALTERNATIVES: &[(&str, &str)] = &[("scenario.forward_speed", "scenario.speed_over_stall")];

/// Applies one override, expanding the leg-component shorthand.
fn apply_override(doc: &mut Value, path: &str, value: Value) -> Result<(), PathError> {
    for full in expand_path(doc, path)? {
        set_path(doc, &full, value.clone())?;
        for &(a, b) in ALTERNATIVES {
            if full == a {
                remove_path(doc, b);
            } else if full == b {
                remove_path(doc, a);
            }
        }
    }
    Ok(())
}

/// Takes the key at dotted `path` out of the document, if it is there.
fn remove_path(doc: &mut Value, path: &str) {
    let (parent, key) = path.rsplit_once('.').unwrap_or(("", path));
    let table = parent.split('.').filter(|p| !p.is_empty()).try_fold(doc, |cur, part| cur.get_mut(part));
    if let Some(t) = table.and_then(Value::as_table_mut) {
        t.remove(key);
    }
}

/// A copy of a table with the entries under `opaque` replaced by a placeholder and the
/// sub-table `keys_only` reduced to its keys (each with a placeholder), for reading the
/// fields of a table whose big entries are read separately.
fn shallow(v: &Value, opaque: &[&str], keys_only: Option<&str>) -> Value {
    let Value::Table(t) = v else { return v.clone() };
    let mut out = toml::Table::new();
    for (k, x) in t {
        let y = if opaque.contains(&k.as_str()) {
            Value::Integer(0)
        } else if Some(k.as_str()) == keys_only {
            match x {
                Value::Table(sub) => Value::Table(sub.keys().map(|n| (n.clone(), Value::Integer(0))).collect()),
                other => other.clone(),
            }
        } else {
            x.clone()
        };
        out.insert(k.clone(), y);
    }
    Value::Table(out)
}

/// A non-table value (an array of events, say) is deserialised inside this wrapper, since
/// a TOML document must be a table.
#[derive(Deserialize)]
struct Wrapped<T> {
    value: T,
}

/// The aircraft file, read as the airframe its `kind` names (`drop_mass` when absent).
fn airframe(mut v: Value, file: &Path, errors: &mut Vec<ConfigError>) -> Option<AirframeParams> {
    let kind = match v.as_table_mut().and_then(|t| t.remove("kind")) {
        None => "drop_mass".to_string(),
        Some(Value::String(k)) => k,
        Some(other) => other.to_string(),
    };
    match kind.as_str() {
        "drop_mass" => typed::<SingleLegMass>(v, file, "", errors).map(AirframeParams::DropMass),
        "longitudinal" => typed::<Longitudinal>(v, file, "", errors).map(AirframeParams::Longitudinal),
        "rigid_body" => typed::<RigidBody>(v, file, "", errors).map(AirframeParams::RigidBody),
        "five_dof" => typed::<RigidBody>(v, file, "", errors).map(AirframeParams::FiveDof),
        _ => {
            errors.push(ConfigError::Invalid {
                file: file.to_path_buf(),
                field: "kind".into(),
                value: kind,
                rule: format!("must be one of {}", KINDS.join(", ")),
            });
            None
        }
    }
}

fn typed<T: DeserializeOwned>(v: Value, file: &Path, prefix: &str, errors: &mut Vec<ConfigError>) -> Option<T> {
    let wrapped = !v.is_table();
    let result = if wrapped {
        let mut t = toml::Table::new();
        t.insert("value".into(), v);
        serde_path_to_error::deserialize::<_, Wrapped<T>>(Value::Table(t)).map(|w| w.value)
    } else {
        serde_path_to_error::deserialize::<_, T>(v)
    };
    match result {
        Ok(t) => Some(t),
        Err(e) => {
            let mut inner = e.path().to_string();
            if wrapped {
                inner = inner.strip_prefix("value").unwrap_or(&inner).trim_start_matches('.').to_string();
                if inner.is_empty() {
                    inner = ".".into();
                }
            }
            let field = match (prefix.is_empty(), inner.as_str()) {
                (true, ".") => "(top level)".to_string(),
                (true, _) => inner,
                (false, ".") => prefix.to_string(),
                (false, i) if i.starts_with('[') => format!("{prefix}{i}"),
                (false, _) => format!("{prefix}.{inner}"),
            };
            let message = e.into_inner().message().to_string();
            // serde names an unknown field in its message; make it the field path.
            let field = match message.strip_prefix("unknown field `").and_then(|r| r.split('`').next()) {
                Some(name) if field == "(top level)" => name.to_string(),
                Some(name) if field == prefix && !prefix.is_empty() => format!("{prefix}.{name}"),
                Some(name) if !field.ends_with(name) => format!("{field}.{name}"),
                _ => field,
            };
            errors.push(ConfigError::Field { file: file.to_path_buf(), field, message });
            None
        }
    }
}

fn push_checks(c: Checks, file: &Path, prefix: &str, errors: &mut Vec<ConfigError>) {
    for e in c.errors {
        let field = if prefix.is_empty() { e.field } else { format!("{prefix}.{}", e.field) };
        errors.push(ConfigError::Invalid { file: file.to_path_buf(), field, value: e.value, rule: e.rule });
    }
}

/// Loads and checks a configuration file with overrides (`path=value` strings).
pub fn load(path: &Path, overrides: &[String]) -> Result<Config, ConfigError> {
    let resolved = resolve(path)?;
    let mut parsed = Vec::with_capacity(overrides.len());
    for spec in overrides {
        let (p, v) = parse_override(spec)?;
        parsed.push((spec.clone(), p, v));
    }
    resolved.build(&parsed)
}

/// A configuration with every component file read and included and the default sections
/// filled in, before overrides and checks: what a study patches once per case.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub path: PathBuf,
    pub doc: Value,
    loader: Loader,
}

impl Resolved {
    /// Applies overrides — (label for messages, dotted path, value) — and checks the result.
    pub fn build(&self, overrides: &[(String, String, Value)]) -> Result<Config, ConfigError> {
        let mut doc = self.doc.clone();
        for (label, p, v) in overrides {
            apply_override(&mut doc, p, v.clone()).map_err(|e| ConfigError::Override { spec: label.clone(), message: e.to_string() })?;
        }
        build(&self.path, doc, &self.loader, overrides.iter().map(|o| o.0.clone()).collect())
    }

    /// The value at a dotted path after `overrides` (the leg-component shorthand `oleo.…`
    /// reads the first leg's), or why there is none.
    pub fn value_at(&self, overrides: &[(String, String, Value)], path: &str) -> Result<Value, PathError> {
        let mut doc = self.doc.clone();
        for (_, p, v) in overrides {
            apply_override(&mut doc, p, v.clone())?;
        }
        let full = expand_path(&doc, path)?.swap_remove(0);
        let mut cur = &doc;
        for part in full.split('.') {
            cur = match cur {
                Value::Table(t) => {
                    t.get(part).ok_or_else(|| PathError::NoKey { part: part.to_string(), known: t.keys().cloned().collect() })?
                }
                Value::Array(a) => part
                    .parse::<usize>()
                    .ok()
                    .and_then(|i| a.get(i))
                    .ok_or_else(|| PathError::NotAnIndex { part: part.to_string(), len: a.len() })?,
                other => return Err(PathError::NotATable { part: part.to_string(), kind: other.type_str() }),
            };
        }
        Ok(cur.clone())
    }

    /// [`mirror_notes`] on this configuration's legs.
    pub fn mirror_notes(&self, paths: &[&str]) -> Vec<String> {
        mirror_notes(&self.doc, paths)
    }

    /// [`mirror_notes`] for what sets values together — a study parameter's or a design
    /// variable's path with its `also`, named `label` — and for `base` overrides, which
    /// apply together to every case; each note headed by its label, or `overrides`.
    pub fn grouped_mirror_notes<'a>(
        &self,
        groups: impl IntoIterator<Item = (String, &'a str, &'a [String])>,
        base: &[(String, String, Value)],
    ) -> Vec<String> {
        let mut notes = Vec::new();
        for (label, path, also) in groups {
            let paths: Vec<&str> = std::iter::once(path).chain(also.iter().map(String::as_str)).collect();
            notes.extend(self.mirror_notes(&paths).into_iter().map(|n| format!("{label}: {n}")));
        }
        let base: Vec<&str> = base.iter().map(|o| o.1.as_str()).collect();
        notes.extend(self.mirror_notes(&base).into_iter().map(|n| format!("overrides: {n}")));
        notes
    }

    /// Every file read, with its text as read.
    pub fn files(&self) -> &[(PathBuf, String)] {
        &self.loader.files
    }

    /// Reads a component file as a value to set at a path (a study's file parameter).
    pub fn read_component(path: &Path) -> Result<Value, ConfigError> {
        let mut l = Loader { files: Vec::new(), shared: Default::default(), origin: BTreeMap::new(), profiles: Default::default() };
        l.read(path)
    }
}

/// Notes on `paths` (dotted override or study-parameter paths) that set one leg of a
/// mirrored pair and not the other. A leg written `mirror_of` another takes its own copy of
/// that leg's tables when the file is read, so `gear.left_main.oleo.…` changes the left leg
/// only. That may be meant (one tyre under-inflated), but on a symmetric study it silently
/// makes the aircraft asymmetric; the note names the path to set too (a study parameter's
/// `also`). No note where `paths` set both.
pub fn mirror_notes(doc: &Value, paths: &[&str]) -> Vec<String> {
    let Some(gear) = doc.get("gear").and_then(|g| g.as_table()) else { return Vec::new() };
    let mirror_of = |leg: &str| gear.get(leg).and_then(|t| t.get("mirror_of")).and_then(|v| v.as_str());
    let mut notes = Vec::new();
    for p in paths {
        let Some((leg, field)) = p.strip_prefix("gear.").and_then(|r| r.split_once('.')) else { continue };
        if field == "mirror_of" {
            continue;
        }
        // The legs mirroring this one, and the one it mirrors.
        let partners = gear
            .keys()
            .filter(|m| mirror_of(m) == Some(leg))
            .map(String::as_str)
            .chain(mirror_of(leg).filter(|src| gear.contains_key(*src)));
        for m in partners {
            let twin = format!("gear.{m}.{field}");
            if !paths.contains(&twin.as_str()) {
                let (src, mir) = if mirror_of(m) == Some(leg) { (leg, m) } else { (m, leg) };
                notes.push(format!("`{p}` sets leg `{leg}` only: `{mir}` mirrors `{src}` but took its own copy of it when the file was read; also set `{twin}` for a symmetric change"));
            }
        }
    }
    notes
}

/// Resolves `mirror_of = "<leg>"`: the leg becomes a full copy of the named leg's tables
/// (components, wheel count, tyres by position) for every key it does not give itself,
/// with the attachment point mirrored in y and the strut's cant negated, so port and
/// starboard legs share their data files. The resolved document then holds each mirrored
/// leg in full, and overrides address it like any other.
fn mirror_legs(gear: &mut toml::Table, here: &Path, loader: &mut Loader, errors: &mut Vec<ConfigError>) {
    let names: Vec<String> = gear.keys().cloned().collect();
    for n in names {
        let Some(src) = gear.get(&n).and_then(|v| v.get("mirror_of")).map(|v| v.as_str().map(String::from).ok_or_else(|| v.to_string()))
        else {
            continue;
        };
        let field = format!("gear.{n}.mirror_of");
        let bad =
            |value: String, rule: &str| ConfigError::Invalid { file: here.to_path_buf(), field: field.clone(), value, rule: rule.into() };
        let src = match src {
            Ok(s) => s,
            Err(v) => {
                errors.push(bad(v, "must be the name of another leg (a string)"));
                continue;
            }
        };
        let orig = match gear.get(&src) {
            Some(Value::Table(t)) if src != n && !t.contains_key("mirror_of") => t.clone(),
            _ => {
                errors.push(bad(format!("\"{src}\""), "must name another leg of this configuration that is not itself a mirror"));
                continue;
            }
        };
        let Some(Value::Table(lt)) = gear.get_mut(&n) else { continue };
        for (k, v) in orig {
            if lt.contains_key(&k) {
                continue;
            }
            let mut v = v;
            match (k.as_str(), &mut v) {
                ("attachment", Value::Array(a)) if a.len() == 3 => negate(&mut a[1]),
                ("structure", Value::Table(st)) => {
                    let cant = st.get("cant").and_then(|c| c.as_float().or_else(|| c.as_integer().map(|i| i as f64))).unwrap_or(0.0);
                    st.insert("cant".into(), Value::Float(-cant));
                    // A beam leg's stays end on the airframe mirrored too.
                    if let Some(Value::Array(stays)) = st.get_mut("beam").and_then(|b| b.get_mut("stays")) {
                        for to in stays.iter_mut().filter_map(|s| s.get_mut("to")).filter_map(Value::as_array_mut) {
                            if let Some(y) = to.get_mut(1) {
                                negate(y);
                            }
                        }
                    }
                }
                _ => {}
            }
            if let Some(origin) = loader.origin.get(&format!("gear.{src}.{k}")).cloned() {
                loader.origin.insert(format!("gear.{n}.{k}"), origin);
            }
            lt.insert(k, v);
        }
    }
}

/// A number's sign turned (a mirrored y); anything else left for the checks to name.
fn negate(v: &mut Value) {
    match v {
        Value::Float(y) => *y = -*y,
        Value::Integer(y) => *y = -*y,
        _ => {}
    }
}

/// The path of the runway's measured-profile CSV (relative to the runway file) and the
/// name as written, if the runway has one.
fn measured_csv(loader: &Loader, doc: &Value, path: &Path) -> Option<(PathBuf, String)> {
    let rel = doc.get("runway")?.get("measured")?.get("file")?.as_str()?;
    let runway_file = loader.file_of("runway", path);
    Some((normalise(&runway_file.parent().unwrap_or(Path::new(".")).join(rel)), rel.to_string()))
}

/// Reads a configuration and every file it names, and fills in default sections.
pub fn resolve(path: &Path) -> Result<Resolved, ConfigError> {
    let mut loader = Loader { files: Vec::new(), shared: Default::default(), origin: BTreeMap::new(), profiles: Default::default() };
    let mut doc = loader.read(path)?;
    let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut errors = Vec::new();
    {
        let t = doc.as_table_mut().expect("document is a table");
        loader.include(t, "aircraft", &base, path, "aircraft", &mut errors);
        loader.include(t, "runway", &base, path, "runway", &mut errors);
        loader.include(t, "antiskid", &base, path, "antiskid", &mut errors);
        loader.include(t, "autobrake", &base, path, "autobrake", &mut errors);
        if let Some(Value::Table(gear)) = t.get_mut("gear") {
            for (leg, lv) in gear.iter_mut() {
                if let Value::Table(lt) = lv {
                    for key in LEG_COMPONENTS {
                        loader.include(lt, key, &base, path, &format!("gear.{leg}.{key}"), &mut errors);
                    }
                    if let Some(Value::Table(at)) = lt.get_mut("tyre_at") {
                        let keys: Vec<String> = at.keys().cloned().collect();
                        for k in keys {
                            loader.include(at, &k, &base, path, &format!("gear.{leg}.tyre_at.{k}"), &mut errors);
                        }
                    }
                }
            }
            mirror_legs(gear, path, &mut loader, &mut errors);
        }
    }
    if !errors.is_empty() {
        return Err(ConfigError::Many(errors));
    }
    // Sections left out take their defaults, written into the document so overrides such
    // as `solver.step=1e-4` work on every configuration and the manifest shows what ran.
    {
        let t = doc.as_table_mut().expect("document is a table");
        let defaults = [
            ("solver", Value::try_from(Solver::default())),
            ("output", Value::try_from(OutputSettings::default())),
            ("runway", Value::try_from(RunwayParams { friction_scale: 1.0, ..Default::default() })),
        ];
        for (k, v) in defaults {
            if !t.contains_key(k) {
                t.insert(k.to_string(), v.expect("defaults serialise"));
            }
        }
    }
    // A measured runway profile's CSV is an input too: read once here, kept with the files
    // read (the manifest lists it), and parsed when the runway is typed.
    if let Some((p, rel)) = measured_csv(&loader, &doc, path) {
        match std::fs::read_to_string(&p) {
            Ok(text) => loader.files.push((p, text)),
            Err(e) => {
                let rule = format!("names a file that cannot be read ({}: {e})", p.display());
                return Err(ConfigError::Invalid {
                    file: loader.file_of("runway", path),
                    field: "measured.file".into(),
                    value: format!("\"{rel}\""),
                    rule,
                });
            }
        }
    }
    loader.shared = std::sync::Arc::new(loader.files.clone());
    Ok(Resolved { path: path.to_path_buf(), doc, loader })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Top {
    name: String,
    #[serde(default)]
    description: String,
    #[allow(dead_code)]
    aircraft: Value,
    #[serde(default)]
    #[allow(dead_code)]
    runway: Option<Value>,
    #[allow(dead_code)]
    gear: BTreeMap<String, Value>,
    #[allow(dead_code)]
    scenario: Value,
    #[serde(default)]
    #[allow(dead_code)]
    solver: Option<Value>,
    #[serde(default)]
    #[allow(dead_code)]
    output: Option<Value>,
    #[serde(default)]
    #[allow(dead_code)]
    events: Option<Value>,
    /// The anti-skid law of every braked leg.
    #[serde(default)]
    #[allow(dead_code)]
    antiskid: Option<Value>,
    /// The autobrake.
    #[serde(default)]
    #[allow(dead_code)]
    autobrake: Option<Value>,
    /// The strut friction law of every leg's oleo.
    #[serde(default)]
    #[allow(dead_code)]
    strut_friction: Option<Value>,
}

/// `[strut_friction]`: the friction law of every leg's (physical) oleo, over what the oleo
/// files say — the same strut sticks on a rough runway as in a drop, but a drop does not
/// need the stick law and a ride does.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StrutFrictionTop {
    law: crate::model::oleo::FrictionLaw,
    #[serde(default)]
    stick_time: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LegTop {
    #[allow(dead_code)]
    oleo: Value,
    #[allow(dead_code)]
    structure: Value,
    #[allow(dead_code)]
    tyre: Value,
    #[allow(dead_code)]
    wheel: Value,
    /// The brake on every wheel of the leg, if braked.
    #[serde(default)]
    #[allow(dead_code)]
    brake: Option<Value>,
    /// The brake line (servo valve) feeding those brakes; without it the brake pressure is
    /// the command.
    #[serde(default)]
    #[allow(dead_code)]
    brake_hydraulics: Option<Value>,
    /// The wheel group's swivel and its steering, if the leg turns.
    #[serde(default)]
    #[allow(dead_code)]
    steering: Option<Value>,
    /// The bogie the wheels ride on, if the wheel group is a bogie.
    #[serde(default)]
    #[allow(dead_code)]
    bogie: Option<Value>,
    #[serde(default = "one_usize")]
    wheel_count: usize,
    #[serde(default)]
    tyre_at: BTreeMap<String, Value>,
    /// Attachment point of the strut on the airframe, body axes (m).
    #[serde(default)]
    attachment: [f64; 3],
    /// The leg this one mirrors (resolved into a full copy when the file is read).
    #[serde(default)]
    #[allow(dead_code)]
    mirror_of: Option<String>,
}

/// Most wheels one axle may carry.
pub const MAX_WHEELS: usize = 8;

fn build(path: &Path, doc: Value, loader: &Loader, overrides: Vec<String>) -> Result<Config, ConfigError> {
    let mut errors = Vec::new();
    // The top level and each leg are read from shallow copies: their component tables are
    // read once each, below, not cloned again here.
    let top: Option<Top> = typed(
        shallow(
            &doc,
            &["aircraft", "runway", "scenario", "solver", "output", "events", "antiskid", "autobrake", "strut_friction"],
            Some("gear"),
        ),
        path,
        "",
        &mut errors,
    );
    let Some(top) = top else { return Err(ConfigError::Many(errors)) };
    let file = |p: &str| loader.file_of(p, path);
    let get = |k: &str| doc.get(k).cloned().unwrap_or(Value::Table(Default::default()));

    let aircraft = airframe(get("aircraft"), &file("aircraft"), &mut errors);
    if let Some(a) = &aircraft {
        let mut c = Checks::default();
        a.check(&mut c);
        push_checks(c, &file("aircraft"), "", &mut errors);
    }
    let runway: Option<RunwayParams> = typed(get("runway"), &file("runway"), "", &mut errors);
    let antiskid: Option<Option<AntiSkidParams>> = match doc.get("antiskid") {
        None => Some(None),
        Some(v) => typed(v.clone(), &file("antiskid"), "", &mut errors).map(Some),
    };
    if let Some(Some(a)) = &antiskid {
        let mut c = Checks::default();
        a.check(&mut c);
        push_checks(c, &file("antiskid"), "", &mut errors);
    }
    let autobrake: Option<Option<AutobrakeParams>> = match doc.get("autobrake") {
        None => Some(None),
        Some(v) => typed(v.clone(), &file("autobrake"), "", &mut errors).map(Some),
    };
    let mut strut_friction: Option<StrutFrictionTop> =
        doc.get("strut_friction").and_then(|v| typed(v.clone(), path, "strut_friction", &mut errors));
    if let Some(t) = strut_friction.as_mut().and_then(|sf| sf.stick_time.take_if(|t| !(*t >= 1e-6 && *t <= 0.1))) {
        errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "strut_friction.stick_time".into(),
            value: t.to_string(),
            rule: "must lie in [1e-6, 0.1] s".into(),
        });
    }
    if let Some(Some(a)) = &autobrake {
        let mut c = Checks::default();
        a.check(&mut c);
        push_checks(c, &file("autobrake"), "", &mut errors);
    }
    let mut runway = runway;
    if let Some(r) = &mut runway {
        let mut c = Checks::default();
        r.check(&mut c);
        let ok = c.errors.is_empty();
        push_checks(c, &file("runway"), "", &mut errors);
        // The measured and random profiles, tabulated once: the CSV from its text as read
        // with the configuration, or — a runway a study's file parameter swapped in — read
        // now.
        if ok {
            let csv = measured_csv(loader, &doc, path).map(|(p, rel)| match loader.files.iter().find(|(f, _)| *f == p) {
                Some((_, t)) => Ok((p, t.clone())),
                None => std::fs::read_to_string(&p)
                    .map(|t| (p.clone(), t))
                    .map_err(|e| (rel, format!("names a file that cannot be read ({}: {e})", p.display()))),
            });
            let result = match &csv {
                Some(Err((rel, rule))) => Err(("measured.file".to_string(), format!("\"{rel}\""), rule.clone())),
                Some(Ok((p, t))) => r.prepare_with(Some((p.as_path(), t.as_str())), |q| loader.profiles.random(q)),
                None => r.prepare_with(None, |q| loader.profiles.random(q)),
            };
            if let Err((field, value, rule)) = result {
                errors.push(ConfigError::Invalid { file: file("runway"), field, value, rule });
            }
        }
    }
    let mut legs = Vec::new();
    if top.gear.is_empty() {
        errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "gear".into(),
            value: "{}".into(),
            rule: "at least one leg is needed".into(),
        });
    }
    for (name, lv) in &doc["gear"].as_table().cloned().unwrap_or_default() {
        let prefix = format!("gear.{name}");
        if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: prefix.clone(),
                value: format!("\"{name}\""),
                rule: "leg names may hold only letters, digits and _ (they become channel and column names)".into(),
            });
        }
        let Some(lt) = typed::<LegTop>(shallow(lv, &LEG_COMPONENTS, Some("tyre_at")), path, &prefix, &mut errors) else { continue };
        let comp = |k: &str| lv.get(k).cloned().unwrap_or(Value::Table(Default::default()));
        let mut oleo: Option<OleoParams> = typed(comp("oleo"), &file(&format!("{prefix}.oleo")), "", &mut errors);
        if let (Some(OleoParams::Physical(o)), Some(sf)) = (&mut oleo, &strut_friction) {
            o.friction.law = sf.law;
            if let Some(t) = sf.stick_time {
                o.friction.stick_time = t;
            }
        }
        let structure: Option<LegParams> = typed(comp("structure"), &file(&format!("{prefix}.structure")), "", &mut errors);
        let tyre: Option<TyreParams> = typed(comp("tyre"), &file(&format!("{prefix}.tyre")), "", &mut errors);
        let wheel: Option<WheelParams> = typed(comp("wheel"), &file(&format!("{prefix}.wheel")), "", &mut errors);
        let brake: Option<Option<BrakeParams>> = match lv.get("brake") {
            None => Some(None),
            Some(v) => typed(v.clone(), &file(&format!("{prefix}.brake")), "", &mut errors).map(Some),
        };
        let hydraulics: Option<Option<HydraulicsParams>> = match lv.get("brake_hydraulics") {
            None => Some(None),
            Some(v) => typed(v.clone(), &file(&format!("{prefix}.brake_hydraulics")), "", &mut errors).map(Some),
        };
        let steering: Option<Option<SteeringParams>> = match lv.get("steering") {
            None => Some(None),
            Some(v) => typed(v.clone(), &file(&format!("{prefix}.steering")), "", &mut errors).map(Some),
        };
        let bogie: Option<Option<BogieParams>> = match lv.get("bogie") {
            None => Some(None),
            Some(v) => typed(v.clone(), &file(&format!("{prefix}.bogie")), "", &mut errors).map(Some),
        };
        let mut c = Checks::default();
        if let Some(Some(b)) = &bogie {
            b.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.bogie")), "", &mut errors);
        if let Some(Some(b)) = &bogie {
            if b.wheels_per_axle(lt.wheel_count).is_none() {
                errors.push(ConfigError::Invalid {
                    file: path.to_path_buf(),
                    field: format!("{prefix}.wheel_count"),
                    value: lt.wheel_count.to_string(),
                    rule: format!("the bogie's {} axles must share the wheels evenly", b.axles.len()),
                });
            }
            if lv.get("steering").is_some() {
                errors.push(ConfigError::Invalid {
                    file: path.to_path_buf(),
                    field: format!("{prefix}.steering"),
                    value: "a steering".into(),
                    rule: "a bogie leg does not steer in gearsim: give the steering to a single-axle leg".into(),
                });
            }
        }
        if let Some(Some(st)) = &steering {
            st.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.steering")), "", &mut errors);
        if let Some(Some(b)) = &brake {
            b.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.brake")), "", &mut errors);
        if let Some(Some(h)) = &hydraulics {
            h.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.brake_hydraulics")), "", &mut errors);
        if matches!((&brake, &hydraulics), (Some(None), Some(Some(_)))) {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: format!("{prefix}.brake_hydraulics"),
                value: "a brake line".into(),
                rule: "feeds brakes: give the leg a brake too".into(),
            });
        }
        if let Some(o) = &oleo {
            o.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.oleo")), "", &mut errors);
        if let Some(s) = &structure {
            s.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.structure")), "", &mut errors);
        if let Some(t) = &tyre {
            t.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.tyre")), "", &mut errors);
        if let Some(w) = &wheel {
            w.check(&mut c);
        }
        push_checks(std::mem::take(&mut c), &file(&format!("{prefix}.wheel")), "", &mut errors);
        // The range check comes before anything is allocated from the value.
        if lt.wheel_count == 0 || lt.wheel_count > MAX_WHEELS {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: format!("{prefix}.wheel_count"),
                value: lt.wheel_count.to_string(),
                rule: format!("must lie in 1..={MAX_WHEELS}"),
            });
            continue;
        }
        for (k, a) in lt.attachment.iter().enumerate() {
            if !a.is_finite() {
                errors.push(ConfigError::Invalid {
                    file: path.to_path_buf(),
                    field: format!("{prefix}.attachment[{k}]"),
                    value: a.to_string(),
                    rule: "must be a finite number (m)".into(),
                });
            }
        }
        let mut tyres: Vec<Option<TyreParams>> = vec![tyre.clone(); lt.wheel_count];
        for k in lt.tyre_at.keys() {
            let field = format!("{prefix}.tyre_at.{k}");
            match k.parse::<usize>() {
                Ok(i) if i < lt.wheel_count => {
                    let f = file(&field);
                    // The leg was read from a shallow copy: the tyre's table is the document's.
                    let tv = lv.get("tyre_at").and_then(|a| a.get(k)).cloned().unwrap_or(Value::Table(Default::default()));
                    let t: Option<TyreParams> = typed(tv, &f, "", &mut errors);
                    if let Some(t) = &t {
                        let mut c = Checks::default();
                        t.check(&mut c);
                        push_checks(c, &f, "", &mut errors);
                    }
                    tyres[i] = t;
                }
                _ => errors.push(ConfigError::Invalid {
                    file: path.to_path_buf(),
                    field,
                    value: format!("\"{k}\""),
                    rule: format!("must be a wheel position 0..{} (wheel_count = {})", lt.wheel_count, lt.wheel_count),
                }),
            }
        }
        if let (Some(o), Some(s)) = (&oleo, &structure) {
            if s.length <= o.stroke() {
                errors.push(ConfigError::Invalid {
                    file: file(&format!("{prefix}.structure")),
                    field: "length".into(),
                    value: s.length.to_string(),
                    rule: format!("the attachment-to-axle length must exceed the oleo stroke ({} m)", o.stroke()),
                });
            }
        }
        if let (Some(o), Some(s), Some(w), Some(brake), Some(hydraulics), Some(steering), Some(bogie), true) =
            (oleo, structure, wheel, brake, hydraulics, steering, bogie, tyres.iter().all(|t| t.is_some()))
        {
            legs.push(LegSpec {
                name: name.clone(),
                attachment: lt.attachment,
                structure: s,
                oleo: o,
                wheels: tyres.into_iter().map(|t| (t.expect("checked"), w.clone())).collect(),
                brake,
                hydraulics,
                steering,
                bogie,
            });
        }
    }
    let scenario: Option<Scenario> = typed(get("scenario"), path, "scenario", &mut errors);
    if let Some(sc) = &scenario {
        let mut c = Checks::default();
        sc.check(top.gear.len(), &mut c);
        push_checks(c, path, "scenario", &mut errors);
    }
    let solver: Option<Solver> = match doc.get("solver") {
        Some(v) => typed(v.clone(), path, "solver", &mut errors),
        None => Some(Solver::default()),
    };
    match &solver {
        Some(Solver::Rk4 { step, .. }) if !(*step > 0.0 && *step <= 0.01) => errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "solver.step".into(),
            value: step.to_string(),
            rule: "must lie in (0, 0.01] s".into(),
        }),
        Some(
            Solver::Dopri5 { rtol, atol, max_step, .. }
            | Solver::Auto { rtol, atol, max_step, .. }
            | Solver::Rosenbrock { rtol, atol, max_step, .. },
        ) if !(*rtol > 0.0 && *atol > 0.0 && *max_step > 0.0) => errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "solver".into(),
            value: format!("rtol {rtol}, atol {atol}, max_step {max_step}"),
            rule: "tolerances and the step limit must be greater than 0".into(),
        }),
        Some(Solver::Dopri5 { rows_per_step, .. }) if !(1..=crate::scenario::MAX_ROWS_PER_STEP).contains(rows_per_step) => {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "solver.rows_per_step".into(),
                value: rows_per_step.to_string(),
                rule: format!("must lie in 1..={}", crate::scenario::MAX_ROWS_PER_STEP),
            })
        }
        Some(Solver::Auto { stiff_atol, .. }) if !(*stiff_atol > 0.0) => errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "solver.stiff_atol".into(),
            value: stiff_atol.to_string(),
            rule: "must be greater than 0".into(),
        }),
        _ => {}
    }
    let output: Option<OutputSettings> = match doc.get("output") {
        Some(v) => typed(v.clone(), path, "output", &mut errors),
        None => Some(OutputSettings::default()),
    };
    if let Some(o) = &output {
        if o.every == 0 {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "output.every".into(),
                value: "0".into(),
                rule: "must be at least 1".into(),
            });
        }
    }
    let mut events = Vec::new();
    let decls = aircraft.as_ref().map(|a| crate::system::input_decls(a, &legs)).unwrap_or_default();
    let input_names: Vec<&str> = decls.iter().map(|d| d.0.as_str()).collect();
    let leg_names: Vec<&str> = legs.iter().map(|l: &LegSpec| l.name.as_str()).collect();
    if let Some(v) = doc.get("events") {
        if let Some(list) = typed::<Vec<EventSpec>>(v.clone(), path, "events", &mut errors) {
            for (i, e) in list.iter().enumerate() {
                match e.to_event(&input_names, &leg_names) {
                    Ok(ev) => events.push(ev),
                    // Inputs are the aircraft's: with no aircraft read there is nothing to say.
                    Err(_) if aircraft.is_none() => {}
                    Err((field, value, rule)) => {
                        errors.push(ConfigError::Invalid { file: path.to_path_buf(), field: format!("events[{i}].{field}"), value, rule })
                    }
                }
            }
        }
    }
    if (matches!(antiskid, Some(Some(_))) || matches!(autobrake, Some(Some(_))))
        && !legs.iter().any(|l| l.brake.is_some())
        && errors.is_empty()
    {
        let what = if matches!(antiskid, Some(Some(_))) { "antiskid" } else { "autobrake" };
        errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: what.into(),
            value: "given".into(),
            rule: "controls brakes: give at least one leg a brake".into(),
        });
    }
    // Nor can it roll: a measured profile that differs either side of the centreline would
    // load its left and right legs unequally with nothing to roll it.
    if let (Some(a), Some(m)) = (&aircraft, runway.as_ref().and_then(|r| r.measured.as_ref())) {
        if a.kind() == "longitudinal" && !m.is_symmetric() {
            let tracks: Vec<String> = m.tracks.iter().map(|t| format!("{} at y = {} m", t.column, t.y)).collect();
            errors.push(ConfigError::Invalid {
                file: file("runway"),
                field: "measured.tracks".into(),
                value: format!("[{}]", tracks.join(", ")),
                rule: "differ either side of the centreline, which rolls the aircraft, and a 3-DOF aircraft (kind = \"longitudinal\") has no roll freedom: give every gear line one track, or each track its mirror at −y, or use kind = \"five_dof\" or \"rigid_body\"".into(),
            });
        }
    }
    if let (Some(a), Some(sc), Some(so)) = (&aircraft, &scenario, &solver) {
        let components_ok = errors.is_empty();
        cross_checks(&legs, a, sc, so, components_ok, path, &file, &mut errors);
    }
    if !errors.is_empty() {
        return Err(ConfigError::Many(errors));
    }
    let system = SystemSpec {
        aircraft: aircraft.expect("checked"),
        runway: runway.unwrap_or_else(|| RunwayParams { friction_scale: 1.0, ..Default::default() }),
        legs,
        antiskid: antiskid.expect("checked"),
        autobrake: autobrake.expect("checked"),
    };
    Ok(Config {
        name: top.name,
        description: top.description,
        path: path.to_path_buf(),
        system,
        scenario: scenario.expect("checked"),
        solver: solver.expect("checked"),
        output: output.expect("checked"),
        events,
        resolved: std::sync::Arc::new(doc),
        files: loader.shared.clone(),
        overrides,
    })
}

/// The rules across components: the strut carries the static weight within its stroke
/// (judged only when every component passed its own checks), a fixed step count within its
/// bound, and a fixed step that resolves each tyre's small-slip relaxation.
#[allow(clippy::too_many_arguments)]
fn cross_checks(
    legs: &[LegSpec],
    aircraft: &AirframeParams,
    scenario: &Scenario,
    solver: &Solver,
    components_ok: bool,
    path: &Path,
    file: &dyn Fn(&str) -> PathBuf,
    errors: &mut Vec<ConfigError>,
) {
    let modes = aircraft.modes();
    if modes.len() > crate::system::MAX_MODES {
        errors.push(ConfigError::Invalid {
            file: file("aircraft"),
            field: "modes".into(),
            value: format!("{} modes", modes.len()),
            rule: format!("at most {} airframe modes", crate::system::MAX_MODES),
        });
    }
    for (i, m) in modes.iter().enumerate() {
        if m.name.is_empty()
            || !m.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || modes[..i].iter().any(|o| o.name == m.name)
        {
            errors.push(ConfigError::Invalid {
                file: file("aircraft"),
                field: format!("modes[{i}].name"),
                value: format!("\"{}\"", m.name),
                rule: "must be unique and hold only letters, digits and _ (it names channels)".into(),
            });
        }
        for leg in m.shape.keys() {
            if !legs.iter().any(|l| &l.name == leg) {
                let known: Vec<&str> = legs.iter().map(|l| l.name.as_str()).collect();
                errors.push(ConfigError::Invalid {
                    file: file("aircraft"),
                    field: format!("modes[{i}].shape.{leg}"),
                    value: format!("\"{leg}\""),
                    rule: format!("must name a leg of the configuration {known:?}"),
                });
            }
        }
    }
    if !scenario.airframes().contains(&aircraft.kind()) {
        errors.push(ConfigError::Invalid {
            file: file("aircraft"),
            field: "kind".into(),
            value: format!("\"{}\"", aircraft.kind()),
            rule: format!(
                "the scenario runs on an aircraft of kind {}",
                scenario.airframes().iter().map(|k| format!("\"{k}\"")).collect::<Vec<_>>().join(" or ")
            ),
        });
    }
    // A 3-DOF airframe has no lateral freedom: its taxi is a straight roll (a rough
    // runway's), never a turn or a shimmy kick.
    if let crate::scenario::ScenarioSpec::Taxi(t) = scenario {
        if aircraft.kind() == "longitudinal" {
            for (field, value) in [("steering", t.steering), ("kick_torque", t.kick_torque)] {
                if value != 0.0 {
                    errors.push(ConfigError::Invalid {
                        file: path.to_path_buf(),
                        field: format!("scenario.{field}"),
                        value: value.to_string(),
                        rule: "must be 0 on a 3-DOF aircraft (kind = \"longitudinal\"), which rolls straight: a turn or a yaw kick needs lateral freedom (kind = \"five_dof\" or \"rigid_body\")".into(),
                    });
                }
            }
        }
    }
    // Nor does its nose wheel swivel: a steering there would add states that never move.
    if aircraft.kind() == "longitudinal" {
        for leg in legs.iter().filter(|l| l.steering.is_some()) {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: format!("gear.{}.steering", leg.name),
                value: "a steering".into(),
                rule: "a 3-DOF aircraft (kind = \"longitudinal\") has no lateral freedom, so nothing turns its swivel: leave the steering out, or use kind = \"five_dof\" or \"rigid_body\"".into(),
            });
        }
    }
    // The stick law reads the airframe's acceleration at the attachment from its rigid
    // freedoms; a flexible airframe's modes move the attachment too.
    if !aircraft.modes().is_empty() {
        for leg in
            legs.iter().filter(|l| matches!(&l.oleo, OleoParams::Physical(o) if o.friction.law == crate::model::oleo::FrictionLaw::Stick))
        {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: format!("gear.{}.oleo.friction.law", leg.name),
                value: "\"stick\"".into(),
                rule: "the stick law does not yet hold a strut on a flexible airframe (aircraft modes): use law = \"regularised\", or drop the modes".into(),
            });
        }
    }
    if let crate::scenario::ScenarioSpec::Braking(b) = scenario {
        if b.brake_pressure > 0.0 && !legs.iter().any(|l| l.brake.is_some()) {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "scenario.brake_pressure".into(),
                value: b.brake_pressure.to_string(),
                rule: "brakes nothing: give the leg a brake (brake = \"…\" in its [gear.<leg>] table)".into(),
            });
        }
    }
    if let (crate::scenario::ScenarioSpec::SteeringRig(_), [leg]) = (scenario, legs) {
        if leg.steering.is_none() {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: format!("gear.{}.steering", leg.name),
                value: "none".into(),
                rule: "the steering rig turns the leg's swivel: give the leg a steering (steering = \"…\" in its [gear.<leg>] table)"
                    .into(),
            });
        }
    }
    if let crate::scenario::ScenarioSpec::Taxi(t) = scenario {
        if t.steering != 0.0 && !legs.iter().any(|l| l.steering.is_some()) {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "scenario.steering".into(),
                value: t.steering.to_string(),
                rule: "steers nothing: give the nose leg a steering (steering = \"…\" in its [gear.<leg>] table)".into(),
            });
        }
    }
    if let crate::scenario::ScenarioSpec::Touchdown(t) | crate::scenario::ScenarioSpec::Rollout(t) = scenario {
        // The trim's own test: a stall speed from the aero data (any weight gives one or none).
        let stalls = aircraft.aero().and_then(|a| a.stall_speed(aircraft.mass() * crate::model::G)).is_some();
        if let (Some(k), false) = (t.speed_over_stall, stalls) {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "scenario.speed_over_stall".into(),
                value: k.to_string(),
                rule: format!("needs the aircraft's 1-g stall speed, from a lift table with a peak (aero.cl_table), which {} does not give: give scenario.forward_speed instead", file("aircraft").display()),
            });
        }
    }
    if let Some((roll, side)) = scenario.lateral_release() {
        let kind = aircraft.kind();
        if roll != 0.0 && kind != "rigid_body" {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "scenario.roll".into(),
                value: roll.to_string(),
                rule: format!(
                    "a release roll angle needs the 6-DOF aircraft (kind = \"rigid_body\"); the \"{kind}\" airframe does not roll"
                ),
            });
        }
        if side != 0.0 && kind == "longitudinal" {
            errors.push(ConfigError::Invalid {
                file: path.to_path_buf(),
                field: "scenario.side_velocity".into(),
                value: side.to_string(),
                rule: "a side velocity needs lateral freedom (kind = \"five_dof\" or \"rigid_body\"); the 3-DOF airframe has none".into(),
            });
        }
    }
    if let (true, [leg]) = (components_ok, legs) {
        let w = aircraft.mass() * crate::model::G;
        let full = leg.oleo.full_stroke_spring_force();
        if full < w {
            errors.push(ConfigError::Invalid {
                file: file(&format!("gear.{}.oleo", leg.name)),
                field: "gas".into(),
                value: format!("{full:.0} N at full stroke"),
                rule: format!("the strut cannot carry the static weight above it ({w:.0} N) within its stroke"),
            });
        }
    }
    let Solver::Rk4 { step, max_steps } = solver else { return };
    let steps = scenario.duration() / step;
    if *step > 0.0 && steps > *max_steps as f64 {
        errors.push(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "solver.step".into(),
            value: format!("{step:e} s"),
            rule: format!(
                "gives {steps:.3e} steps over the scenario's {} s, more than solver.max_steps = {max_steps}: use a coarser step, or raise solver.max_steps to run it on purpose",
                scenario.duration()
            ),
        });
    }
    // The relaxation at small slip, σ/(V + v₀), must span two steps at the case's ground
    // speed: that transient sets the spin-up drag.
    let v = scenario.ground_speed() + crate::model::tyre::RELAX_FLOOR_SPEED;
    for leg in legs {
        for (i, (t, _)) in leg.wheels.iter().enumerate() {
            let sigma = t.longitudinal.relaxation_length;
            if sigma > 0.0 && sigma / v < 2.0 * step {
                errors.push(ConfigError::Invalid {
                    file: file(&format!("gear.{}.tyre", leg.name)),
                    field: format!("longitudinal.relaxation_length (gear.{}.wheel[{i}])", leg.name),
                    value: sigma.to_string(),
                    rule: format!(
                        "at the ground speed {:.1} m/s the tyre relaxes in σ/V = {:.3} ms, less than two steps of solver.step = {} ms: the spin-up drag cannot be resolved; use solver.step ≤ {:.3e} s or method = \"dopri5\"",
                        v - crate::model::tyre::RELAX_FLOOR_SPEED,
                        sigma / v * 1e3,
                        step * 1e3,
                        sigma / v / 2.0
                    ),
                });
                break;
            }
        }
    }
}

impl Config {
    /// The fast path of a study case: this checked configuration with numeric overrides
    /// set straight into its typed components, and every component's checks and the rules
    /// across components run again. `None` when an override is not a plain number at a
    /// field the components declare ([`crate::model::NumberFields`]: arrays, files, the
    /// solver, a leg with per-position tyres) or when a check fails — the caller then
    /// builds the case from the document, which gives the same configuration and the
    /// canonical messages. The resolved document stays the base's.
    pub fn patched(&self, overrides: &[(String, String, Value)]) -> Option<Config> {
        use crate::model::NumberFields;
        let mut c = self.clone();
        for (_, path, v) in overrides {
            let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64))?;
            let (root, rest) = path.split_once('.')?;
            let slot: &mut f64 = match root {
                "aircraft" => c.system.aircraft.number_mut(rest)?,
                "runway" => c.system.runway.number_mut(rest)?,
                "antiskid" => c.system.antiskid.as_mut()?.number_mut(rest)?,
                "autobrake" => c.system.autobrake.as_mut()?.number_mut(rest)?,
                "scenario" => c.scenario.number_mut(rest)?,
                "gear" => {
                    let (leg, rest) = rest.split_once('.')?;
                    let tyre_at = self.resolved.get("gear").and_then(|g| g.get(leg)).is_some_and(|l| l.get("tyre_at").is_some());
                    let l = c.system.legs.iter_mut().find(|l| l.name == leg)?;
                    patch_leg(l, rest, x, tyre_at)?;
                    continue;
                }
                comp if LEG_COMPONENTS.contains(&comp) && self.resolved.get(comp).is_none() => {
                    for l in c.system.legs.iter_mut().filter(|l| l.has(comp)) {
                        let tyre_at = self.resolved.get("gear").and_then(|g| g.get(&l.name)).is_some_and(|g| g.get("tyre_at").is_some());
                        patch_leg(l, path, x, tyre_at)?;
                    }
                    continue;
                }
                _ => return None,
            };
            *slot = x;
        }
        if !checks_pass(&c) {
            return None;
        }
        c.overrides = self.overrides.iter().cloned().chain(overrides.iter().map(|o| o.0.clone())).collect();
        Some(c)
    }
}

/// Sets a leg component's number (`oleo.…`, `structure.…`, `tyre.…` on every wheel,
/// `wheel.…` on every wheel).
fn patch_leg(l: &mut LegSpec, path: &str, x: f64, tyre_at: bool) -> Option<()> {
    use crate::model::NumberFields;
    let (comp, field) = path.split_once('.')?;
    match comp {
        "oleo" => *l.oleo.number_mut(field)? = x,
        "structure" => *l.structure.number_mut(field)? = x,
        "tyre" if !tyre_at => {
            for (t, _) in &mut l.wheels {
                *t.number_mut(field)? = x;
            }
        }
        "wheel" => {
            for (_, w) in &mut l.wheels {
                *w.number_mut(field)? = x;
            }
        }
        "brake" => *l.brake.as_mut()?.number_mut(field)? = x,
        "brake_hydraulics" => *l.hydraulics.as_mut()?.number_mut(field)? = x,
        "steering" => *l.steering.as_mut()?.number_mut(field)? = x,
        "bogie" => *l.bogie.as_mut()?.number_mut(field)? = x,
        _ => return None,
    }
    Some(())
}

/// Whether a typed configuration passes every component's checks and the rules across
/// components (the fast path's test; the document path gives the messages).
fn checks_pass(c: &Config) -> bool {
    let mut k = Checks::default();
    c.system.aircraft.check(&mut k);
    c.system.runway.check(&mut k);
    for l in &c.system.legs {
        l.oleo.check(&mut k);
        l.structure.check(&mut k);
        for (t, w) in &l.wheels {
            t.check(&mut k);
            w.check(&mut k);
        }
        if let Some(b) = &l.brake {
            b.check(&mut k);
        }
        if let Some(h) = &l.hydraulics {
            h.check(&mut k);
        }
        if let Some(st) = &l.steering {
            st.check(&mut k);
        }
        if let Some(b) = &l.bogie {
            b.check(&mut k);
            if b.wheels_per_axle(l.wheels.len()).is_none() {
                return false;
            }
        }
        if l.structure.length <= l.oleo.stroke() {
            return false;
        }
    }
    c.scenario.check(c.system.legs.len(), &mut k);
    if !k.errors.is_empty() {
        return false;
    }
    let mut errors = Vec::new();
    cross_checks(&c.system.legs, &c.system.aircraft, &c.scenario, &c.solver, true, &c.path, &|_| PathBuf::new(), &mut errors);
    errors.is_empty()
}
