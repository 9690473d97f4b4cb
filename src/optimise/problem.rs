//! The design-problem file (`studies/*.toml`, run with `gearsim optimize`) and its
//! validation into a [`DesignProblem`] that the SQP driver minimises.
//!
//! ```toml
//! name = "oleo_tune"
//! config = "configs/main_gear_drop_3p05_vertical.toml"   # relative to this file
//!
//! [[variables]]               # any numeric value reachable by a dotted path
//! name = "pin"
//! path = "oleo.orifice.net_area"   # an array: a vector variable, one entry per station
//! # also = ["gear.right_main.oleo.orifice.net_area"]   # more paths set to the same value
//! #                           # (the other leg of a mirrored pair)
//! lower = 1.0e-4              # a number for every entry, or one per entry
//! upper = 8.0e-4
//! monotonic = "decreasing"    # optional, for vector variables: a linear constraint
//! # initial = [...]           # defaults to the configuration's value
//! # scale = ...               # defaults to |initial| (the trust region is measured in it)
//!
//! [[load_cases]]              # each a set of overrides on the configuration
//! name = "dlw_305"
//! set = ["aircraft.mass=33370", "scenario.sink_rate=3.05"]
//!
//! [[load_case_grids]]         # or a small grid: cases grid_0, grid_1, … (paths in
//! name = "grid"               # alphabetical order, the last fastest); `cases` below
//! set = { "aircraft.mass" = [33370.0, 38470.0], "scenario.sink_rate" = [1.83, 3.05] }
//!                             # may name the grid for all of its cases
//!
//! [objective]
//! metric = "main_peak_load_factor"
//! combine = "max"             # max (minimax over the cases) | weighted_sum
//! cases = ["dlw_305", "dtow_183"]   # default: every load case
//! # weights = [1.0, 1.0]      # for weighted_sum
//!
//! [[constraints]]
//! metric = "main_stroke_margin"
//! ge = 0.02                   # or le = …
//! cases = ["reserve_366"]
//!
//! [settings]                  # all optional
//! max_iterations = 30
//! gradient = "central"        # central | forward
//! fd_step = 1e-3              # relative finite-difference step
//! initial_radius = 0.25       # trust radius in scaled variables (0.25 = ±25 %)
//! ```
//!
//! Metrics are the study engine's: every leg's drop metrics (`<leg>_peak_vertical_load`,
//! `<leg>_stroke_margin`, …), generic reducers declared under `[[metrics]]` and modal
//! metrics under `[[modal_metrics]]` (a linearised mode's damping, as in a study).

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use toml::Value;

use super::sqp::{self, Point, Sense};
use crate::config::Resolved;
use crate::record::Reduce;
use crate::scenario::RunStatus;
use crate::study::spec::{is_identifier, parse_overrides, read_file, MetricSpec, StudyError};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Base configuration, relative to the problem file.
    pub config: String,
    /// Overrides applied to the configuration for every case (`path=value`).
    #[serde(default)]
    pub overrides: Vec<String>,
    pub variables: Vec<VariableSpec>,
    #[serde(default)]
    pub load_cases: Vec<LoadCaseSpec>,
    /// Small grids of load cases, expanded after the listed ones.
    #[serde(default)]
    pub load_case_grids: Vec<LoadCaseGridSpec>,
    pub objective: ObjectiveSpec,
    #[serde(default)]
    pub constraints: Vec<ConstraintSpec>,
    #[serde(default)]
    pub metrics: Vec<MetricSpec>,
    /// Metrics from each case's linearisation, as in a study (`[[modal_metrics]]`: the
    /// least damping ratio of the modes in a band — shimmy damping, say).
    #[serde(default)]
    pub modal_metrics: Vec<crate::study::spec::ModalMetricSpec>,
    #[serde(default)]
    pub settings: SettingsSpec,
}

/// One number for every entry, or one per entry.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Numbers {
    One(f64),
    Many(Vec<f64>),
}

impl Numbers {
    fn expand(&self, n: usize) -> Option<Vec<f64>> {
        match self {
            Numbers::One(v) => Some(vec![*v; n]),
            Numbers::Many(v) if v.len() == n => Some(v.clone()),
            Numbers::Many(_) => None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Monotonic {
    Increasing,
    Decreasing,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    pub name: String,
    pub path: String,
    /// Further paths set to the same value (the other leg of a mirrored pair).
    #[serde(default)]
    pub also: Vec<String>,
    pub lower: Numbers,
    pub upper: Numbers,
    #[serde(default)]
    pub initial: Option<Numbers>,
    #[serde(default)]
    pub scale: Option<Numbers>,
    #[serde(default)]
    pub monotonic: Option<Monotonic>,
    #[serde(default)]
    pub unit: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCaseSpec {
    pub name: String,
    #[serde(default)]
    pub set: Vec<String>,
}

/// A full-factorial grid of load cases: `<name>_0`, `<name>_1`, … over the paths in
/// alphabetical order, the last varying fastest. Objective and constraint `cases` may
/// name the grid to mean all of its cases.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCaseGridSpec {
    pub name: String,
    pub set: std::collections::BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    #[default]
    Max,
    WeightedSum,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    pub metric: String,
    #[serde(default)]
    pub combine: Combine,
    #[serde(default)]
    pub cases: Vec<String>,
    #[serde(default)]
    pub weights: Vec<f64>,
    /// Divides the objective; defaults to the baseline's value.
    #[serde(default)]
    pub scale: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    pub metric: String,
    #[serde(default)]
    pub cases: Vec<String>,
    #[serde(default)]
    pub le: Option<f64>,
    #[serde(default)]
    pub ge: Option<f64>,
    /// Divides the constraint; defaults to |bound| (or 1 for a zero bound).
    #[serde(default)]
    pub scale: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsSpec {
    #[serde(default = "d_iters")]
    pub max_iterations: usize,
    #[serde(default = "d_gradient")]
    pub gradient: String,
    #[serde(default = "d_fd")]
    pub fd_step: f64,
    #[serde(default = "d_radius")]
    pub initial_radius: f64,
    #[serde(default = "d_xtol")]
    pub xtol: f64,
    #[serde(default = "d_ftol")]
    pub ftol: f64,
    #[serde(default = "d_ctol")]
    pub ctol: f64,
}

fn d_iters() -> usize {
    30
}
fn d_gradient() -> String {
    "central".into()
}
fn d_fd() -> f64 {
    1e-3
}
fn d_radius() -> f64 {
    0.25
}
fn d_xtol() -> f64 {
    1e-4
}
fn d_ftol() -> f64 {
    1e-7
}
fn d_ctol() -> f64 {
    1e-6
}

impl Default for SettingsSpec {
    fn default() -> Self {
        toml::from_str("").expect("every setting has a default")
    }
}

/// A design variable: one entry of x, or a run of entries for an array value.
#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub path: String,
    /// Further paths that take the same value.
    pub also: Vec<String>,
    pub unit: String,
    pub offset: usize,
    pub len: usize,
    /// Whether the configuration holds an array here (a vector variable).
    pub vector: bool,
}

#[derive(Debug, Clone)]
pub struct LoadCase {
    pub name: String,
    pub overrides: Vec<(String, String, Value)>,
}

/// A constraint over one metric and a set of load cases: (metric − bound)/scale ≤ 0 for
/// `le`, (bound − metric)/scale ≤ 0 for `ge`.
#[derive(Debug, Clone)]
pub struct Constraint {
    pub metric: usize,
    pub cases: Vec<usize>,
    pub upper: bool,
    pub bound: f64,
    pub scale: f64,
}

/// A checked problem, ready to evaluate.
#[derive(Debug, Clone)]
pub struct DesignProblem {
    pub path: PathBuf,
    pub text: String,
    pub file: ProblemFile,
    pub base: Resolved,
    pub base_overrides: Vec<(String, String, Value)>,
    pub variables: Vec<Variable>,
    pub x0: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub scale: Vec<f64>,
    pub linear: Vec<(Vec<f64>, f64)>,
    pub cases: Vec<LoadCase>,
    /// Metric names and units, in the order evaluation returns them.
    pub metrics: Vec<(String, String)>,
    pub reducers: Vec<(String, Reduce)>,
    /// Built components shared by the evaluations (most load cases share the tyre).
    pub cache: std::sync::Arc<crate::system::ComponentCache>,
    pub objective_metric: usize,
    pub objective_cases: Vec<usize>,
    pub weights: Vec<f64>,
    /// Divides the objective (set from the baseline unless the file gives it).
    pub objective_scale: f64,
    pub constraints: Vec<Constraint>,
}

fn numbers_of(v: &Value) -> Option<Vec<f64>> {
    match v {
        Value::Float(x) => Some(vec![*x]),
        Value::Integer(i) => Some(vec![*i as f64]),
        Value::Array(a) => a.iter().map(|e| e.as_float().or_else(|| e.as_integer().map(|i| i as f64))).collect(),
        _ => None,
    }
}

impl DesignProblem {
    /// Reads and checks a problem file; every problem is reported at once.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let (text, file): (String, ProblemFile) = read_file(path)?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut errs = Vec::new();
        let inv = |field: String, value: String, rule: String| StudyError::Invalid { file: path.to_path_buf(), field, value, rule };
        let base = crate::config::resolve(&dir.join(&file.config))?;
        if !is_identifier(&file.name) {
            errs.push(inv(
                "name".into(),
                format!("\"{}\"", file.name),
                "must be letters, digits and _ (it names the results folder)".into(),
            ));
        }
        let base_overrides = parse_overrides(path, "overrides", &file.overrides, &mut errs);
        // Variables.
        let (mut variables, mut x0, mut lower, mut upper, mut scale, mut linear) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        if file.variables.is_empty() {
            errs.push(inv("variables".into(), "[]".into(), "must list at least one design variable".into()));
        }
        for (i, v) in file.variables.iter().enumerate() {
            let f = |k: &str| format!("variables[{i}].{k}");
            if !is_identifier(&v.name) || file.variables[..i].iter().any(|w| w.name == v.name) {
                errs.push(inv(f("name"), format!("\"{}\"", v.name), "must be letters, digits and _, and unique".into()));
            }
            let current = match base.value_at(&base_overrides, &v.path) {
                Ok(val) => val,
                Err(e) => {
                    errs.push(inv(f("path"), format!("\"{}\"", v.path), format!("names no value in the configuration: {e}")));
                    continue;
                }
            };
            let Some(cur) = numbers_of(&current) else {
                errs.push(inv(
                    f("path"),
                    format!("\"{}\"", v.path),
                    format!("holds {}, not a number or an array of numbers", current.type_str()),
                ));
                continue;
            };
            let vector = matches!(current, Value::Array(_));
            // An explicit initial array may give new stations (with the stations set by
            // `overrides`); otherwise the configuration's array fixes the length.
            let n = match &v.initial {
                Some(Numbers::Many(a)) if vector => a.len(),
                _ => cur.len(),
            };
            let expand = |what: &str, x: &Numbers, errs: &mut Vec<StudyError>| {
                x.expand(n).or_else(|| {
                    errs.push(inv(f(what), format!("{x:?}"), format!("must be one number or {n} numbers (one per entry of `{}`)", v.path)));
                    None
                })
            };
            let init = match &v.initial {
                Some(x) => expand("initial", x, &mut errs),
                None => Some(cur.clone()),
            };
            let (Some(lo), Some(hi), Some(init)) = (expand("lower", &v.lower, &mut errs), expand("upper", &v.upper, &mut errs), init)
            else {
                continue;
            };
            let sc = match &v.scale {
                Some(x) => expand("scale", x, &mut errs),
                None => Some(
                    init.iter()
                        .zip(lo.iter().zip(&hi))
                        .map(|(x, (l, h))| if x.abs() > 0.0 { x.abs() } else { (h - l).abs().max(1e-12) })
                        .collect(),
                ),
            };
            let Some(sc) = sc else { continue };
            for k in 0..n {
                let at = if vector { format!("[{k}]") } else { String::new() };
                if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] < hi[k]) {
                    errs.push(inv(f("lower"), format!("{}{at}", lo[k]), format!("must be finite and below upper ({})", hi[k])));
                } else if !(lo[k] <= init[k] && init[k] <= hi[k]) {
                    errs.push(inv(f("initial"), format!("{}{at}", init[k]), format!("must lie within the bounds [{}, {}]", lo[k], hi[k])));
                }
                if !(sc[k].is_finite() && sc[k] > 0.0) {
                    errs.push(inv(f("scale"), format!("{}{at}", sc[k]), "must be positive".into()));
                }
            }
            let offset = x0.len();
            if let Some(m) = v.monotonic {
                if !vector {
                    errs.push(inv(f("monotonic"), format!("{m:?}"), "applies to array (vector) variables only".into()));
                }
                for k in 0..n.saturating_sub(1) {
                    // decreasing: x[k+1] − x[k] ≤ 0; increasing: x[k] − x[k+1] ≤ 0
                    let mut g = vec![0.0; offset + n];
                    let s = if m == Monotonic::Decreasing { 1.0 } else { -1.0 };
                    g[offset + k + 1] = s;
                    g[offset + k] = -s;
                    if s * (init[k + 1] - init[k]) > 0.0 {
                        errs.push(inv(
                            f("initial"),
                            format!("{:?}", init),
                            format!("is not {m:?} (entry {} to {})", k, k + 1).to_lowercase(),
                        ));
                    }
                    linear.push((g, 0.0));
                }
            }
            for (k, a) in v.also.iter().enumerate() {
                match base.value_at(&base_overrides, a) {
                    Ok(val) if numbers_of(&val).is_some_and(|x| x.len() == cur.len()) => {}
                    Ok(val) => errs.push(inv(
                        format!("variables[{i}].also[{k}]"),
                        format!("\"{a}\""),
                        format!("holds {val}, not {} number{} as `{}` does", cur.len(), if cur.len() == 1 { "" } else { "s" }, v.path),
                    )),
                    Err(e) => errs.push(inv(
                        format!("variables[{i}].also[{k}]"),
                        format!("\"{a}\""),
                        format!("names no value in the configuration: {e}"),
                    )),
                }
            }
            variables.push(Variable {
                name: v.name.clone(),
                path: v.path.clone(),
                also: v.also.clone(),
                unit: v.unit.clone().unwrap_or_default(),
                offset,
                len: n,
                vector,
            });
            x0.extend(init);
            lower.extend(lo);
            upper.extend(hi);
            scale.extend(sc);
        }
        let nx = x0.len();
        for (g, _) in &mut linear {
            g.resize(nx, 0.0);
        }
        // Load cases.
        let mut cases = Vec::new();
        for (i, c) in file.load_cases.iter().enumerate() {
            if !is_identifier(&c.name) || file.load_cases[..i].iter().any(|d| d.name == c.name) {
                errs.push(inv(
                    format!("load_cases[{i}].name"),
                    format!("\"{}\"", c.name),
                    "must be letters, digits and _, and unique".into(),
                ));
            }
            let o = parse_overrides(path, &format!("load_cases[{i}].set"), &c.set, &mut errs);
            cases.push(LoadCase { name: c.name.clone(), overrides: o });
        }
        let mut grids: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, g) in file.load_case_grids.iter().enumerate() {
            let f = |k: &str| format!("load_case_grids[{i}].{k}");
            if !is_identifier(&g.name)
                || file.load_case_grids[..i].iter().any(|h| h.name == g.name)
                || file.load_cases.iter().any(|c| c.name == g.name)
            {
                errs.push(inv(
                    f("name"),
                    format!("\"{}\"", g.name),
                    "must be letters, digits and _, and unique among load cases and grids".into(),
                ));
            }
            if g.set.is_empty() || g.set.values().any(|v| v.is_empty()) {
                errs.push(inv(f("set"), format!("{:?}", g.set), "must give at least one path, each with at least one value".into()));
                continue;
            }
            let levels: Vec<(&String, &Vec<f64>)> = g.set.iter().collect();
            let total: usize = levels.iter().map(|(_, v)| v.len()).product();
            let mut members = Vec::new();
            for k in 0..total {
                let mut rem = k;
                let mut o = Vec::new();
                for (path, vals) in levels.iter().rev() {
                    let v = vals[rem % vals.len()];
                    rem /= vals.len();
                    o.push((format!("load case grid {} ({path}={v})", g.name), (*path).clone(), Value::Float(v)));
                }
                o.reverse();
                members.push(cases.len());
                cases.push(LoadCase { name: format!("{}_{k}", g.name), overrides: o });
            }
            grids.push((g.name.clone(), members));
        }
        if cases.is_empty() {
            errs.push(inv("load_cases".into(), "[]".into(), "must list at least one load case (or a load_case_grids entry)".into()));
        }
        let case_index = |names: &[String], field: &str, errs: &mut Vec<StudyError>| -> Vec<usize> {
            if names.is_empty() {
                return (0..cases.len()).collect();
            }
            let mut out = Vec::new();
            for (k, n) in names.iter().enumerate() {
                if let Some(j) = cases.iter().position(|c| &c.name == n) {
                    out.push(j);
                } else if let Some((_, members)) = grids.iter().find(|g| &g.0 == n) {
                    out.extend(members.iter().copied());
                } else {
                    errs.push(inv(
                        format!("{field}.cases[{k}]"),
                        format!("\"{n}\""),
                        format!("is not a load case or grid (known: {:?})", cases.iter().map(|c| &c.name).collect::<Vec<_>>()),
                    ));
                }
            }
            out
        };
        let objective_cases = case_index(&file.objective.cases, "objective", &mut errs);
        let ccases: Vec<Vec<usize>> =
            file.constraints.iter().enumerate().map(|(j, c)| case_index(&c.cases, &format!("constraints[{j}]"), &mut errs)).collect();
        if !errs.is_empty() {
            return Err(StudyError::Many(errs));
        }
        // Every load case must build with the initial design: this catches unknown
        // override paths and values the configuration check refuses.
        let mut problem = DesignProblem {
            path: path.to_path_buf(),
            text,
            file: file.clone(),
            base,
            base_overrides,
            variables,
            x0,
            lower,
            upper,
            scale,
            linear,
            cases,
            metrics: Vec::new(),
            reducers: file.metrics.iter().map(|m| (m.channel.clone(), m.reduce)).collect(),
            cache: Default::default(),
            objective_metric: 0,
            objective_cases,
            weights: Vec::new(),
            objective_scale: file.objective.scale.unwrap_or(f64::NAN),
            constraints: Vec::new(),
        };
        let mut cfg0 = None;
        for (j, c) in problem.cases.iter().enumerate() {
            match problem.base.build(&problem.overrides(&problem.x0, j)) {
                Ok(cfg) => {
                    cfg0.get_or_insert(cfg);
                }
                Err(e) => errs.push(inv(
                    format!("load_cases[{j}]"),
                    format!("\"{}\"", c.name),
                    format!("does not give a valid configuration with the initial design: {e}"),
                )),
            }
        }
        let Some(cfg0) = cfg0 else { return Err(StudyError::Many(errs)) };
        let cols = crate::study::runner::metric_columns(&cfg0, &file.metrics, path)?;
        problem.metrics = cols.iter().map(|c| (c.name.clone(), c.unit.clone())).collect();
        problem.metrics.extend(file.modal_metrics.iter().map(|m| (m.name.clone(), "-".to_string())));
        let metric_index = |m: &str, field: &str, errs: &mut Vec<StudyError>| {
            let i = problem.metrics.iter().position(|c| c.0 == m);
            if i.is_none() {
                errs.push(inv(
                    field.into(),
                    format!("\"{m}\""),
                    format!("is not a metric (known: {})", problem.metrics.iter().map(|c| c.0.as_str()).collect::<Vec<_>>().join(", ")),
                ));
            }
            i.unwrap_or(0)
        };
        problem.objective_metric = metric_index(&file.objective.metric, "objective.metric", &mut errs);
        problem.weights = match file.objective.combine {
            Combine::Max => {
                if !file.objective.weights.is_empty() {
                    errs.push(inv(
                        "objective.weights".into(),
                        format!("{:?}", file.objective.weights),
                        "apply to combine = \"weighted_sum\" only".into(),
                    ));
                }
                Vec::new()
            }
            Combine::WeightedSum if file.objective.weights.is_empty() => vec![1.0; problem.objective_cases.len()],
            Combine::WeightedSum => {
                if file.objective.weights.len() != problem.objective_cases.len() {
                    errs.push(inv(
                        "objective.weights".into(),
                        format!("{:?}", file.objective.weights),
                        format!("must give one weight per objective case ({})", problem.objective_cases.len()),
                    ));
                }
                file.objective.weights.clone()
            }
        };
        if let Some(s) = file.objective.scale {
            if !(s.is_finite() && s > 0.0) {
                errs.push(inv("objective.scale".into(), s.to_string(), "must be positive".into()));
            }
        }
        for (j, c) in file.constraints.iter().enumerate() {
            let metric = metric_index(&c.metric, &format!("constraints[{j}].metric"), &mut errs);
            let (upper, bound) = match (c.le, c.ge) {
                (Some(b), None) => (true, b),
                (None, Some(b)) => (false, b),
                _ => {
                    errs.push(inv(
                        format!("constraints[{j}]"),
                        format!("le = {:?}, ge = {:?}", c.le, c.ge),
                        "give exactly one of `le` and `ge`".into(),
                    ));
                    continue;
                }
            };
            let scale = c.scale.unwrap_or(if bound != 0.0 { bound.abs() } else { 1.0 });
            if !(scale.is_finite() && scale > 0.0) {
                errs.push(inv(format!("constraints[{j}].scale"), scale.to_string(), "must be positive".into()));
            }
            problem.constraints.push(Constraint { metric, cases: ccases[j].clone(), upper, bound, scale });
        }
        let s = &file.settings;
        if s.gradient != "central" && s.gradient != "forward" {
            errs.push(inv("settings.gradient".into(), format!("\"{}\"", s.gradient), "must be \"central\" or \"forward\"".into()));
        }
        for (name, v) in
            [("fd_step", s.fd_step), ("initial_radius", s.initial_radius), ("xtol", s.xtol), ("ftol", s.ftol), ("ctol", s.ctol)]
        {
            if !(v.is_finite() && v > 0.0) {
                errs.push(inv(format!("settings.{name}"), v.to_string(), "must be positive".into()));
            }
        }
        if s.max_iterations == 0 {
            errs.push(inv("settings.max_iterations".into(), "0".into(), "must be at least 1".into()));
        }
        if errs.is_empty() {
            Ok(problem)
        } else {
            Err(StudyError::Many(errs))
        }
    }

    /// The overrides that make load case `case`'s configuration with design `x`.
    pub fn overrides(&self, x: &[f64], case: usize) -> Vec<(String, String, Value)> {
        let mut o = self.base_overrides.clone();
        o.extend(self.cases[case].overrides.iter().cloned());
        o.extend(self.design_overrides(x));
        o
    }

    /// The design variables as overrides.
    pub fn design_overrides(&self, x: &[f64]) -> Vec<(String, String, Value)> {
        self.variables
            .iter()
            .flat_map(|v| {
                let vals = &x[v.offset..v.offset + v.len];
                let value = if v.vector { Value::Array(vals.iter().map(|&a| Value::Float(a)).collect()) } else { Value::Float(vals[0]) };
                std::iter::once(&v.path)
                    .chain(&v.also)
                    .map(move |p| (format!("design variable {} ({p})", v.name), p.clone(), value.clone()))
            })
            .collect()
    }

    /// [`crate::config::mirror_notes`] for each design variable (its path with its `also`)
    /// and the problem's base overrides: where it tunes one leg of a mirrored pair alone.
    pub fn mirror_notes(&self) -> Vec<String> {
        self.base.grouped_mirror_notes(
            self.variables.iter().map(|v| (format!("variable `{}`", v.name), v.path.as_str(), v.also.as_slice())),
            &self.base_overrides,
        )
    }

    /// Simulates every (design, load case) pair in parallel: the metric vectors per design,
    /// in load-case order, or why a design could not be evaluated.
    pub fn simulate(&self, xs: &[Vec<f64>]) -> Vec<Result<Vec<Vec<f64>>, DesignError>> {
        let nc = self.cases.len();
        let runs: Vec<Result<Vec<f64>, DesignError>> = (0..xs.len() * nc)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k / nc, k % nc);
                let case = self.cases[j].name.clone();
                let cfg = self.base.build(&self.overrides(&xs[i], j)).map_err(|e| DesignError::Invalid {
                    case: case.clone(),
                    problems: e.problems().iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; "),
                })?;
                match crate::study::runner::evaluate(&cfg, &self.reducers, &self.cache) {
                    Ok((RunStatus::Completed, mut m)) => {
                        m.extend(
                            crate::study::runner::modal_values(&cfg, &self.file.modal_metrics)
                                .map_err(|message| DesignError::Run { case: case.clone(), message })?,
                        );
                        Ok(m)
                    }
                    Ok((RunStatus::Diverged { time, reason }, _)) => Err(DesignError::Diverged { case, time, reason }),
                    Ok((RunStatus::Cancelled { time }, _)) => Err(DesignError::Cancelled { case, time }),
                    Err(e) => Err(DesignError::Run { case, message: e.to_string() }),
                }
            })
            .collect();
        let mut it = runs.into_iter();
        (0..xs.len()).map(|_| (0..nc).map(|_| it.next().unwrap()).collect::<Result<Vec<_>, _>>()).collect()
    }

    /// The objective components and constraint values of one design from its metrics.
    pub fn point(&self, m: &[Vec<f64>]) -> Point {
        let om = self.objective_metric;
        let scale = if self.objective_scale.is_finite() { self.objective_scale } else { 1.0 };
        let f = if self.weights.is_empty() {
            self.objective_cases.iter().map(|&j| m[j][om] / scale).collect()
        } else {
            vec![self.objective_cases.iter().zip(&self.weights).map(|(&j, w)| w * m[j][om]).sum::<f64>() / scale]
        };
        let mut c = Vec::new();
        for k in &self.constraints {
            for &j in &k.cases {
                let v = m[j][k.metric];
                c.push(if k.upper { (v - k.bound) / k.scale } else { (k.bound - v) / k.scale });
            }
        }
        Point { f, c }
    }

    /// Labels of the constraint values: `<metric>@<case>`.
    pub fn constraint_labels(&self) -> Vec<String> {
        self.constraints
            .iter()
            .flat_map(|k| k.cases.iter().map(move |&j| format!("{}@{}", self.metrics[k.metric].0, self.cases[j].name)))
            .collect()
    }

    /// The driver's options from the file's settings.
    pub fn options(&self) -> sqp::Options {
        let s = &self.file.settings;
        let mut o = sqp::Options::new(self.x0.clone(), self.lower.clone(), self.upper.clone());
        o.scale = self.scale.clone();
        o.linear = self.linear.clone();
        o.gradient = if s.gradient == "forward" { sqp::Gradient::Forward } else { sqp::Gradient::Central };
        o.fd_step = s.fd_step;
        o.radius = s.initial_radius;
        o.max_iterations = s.max_iterations;
        o.xtol = s.xtol;
        o.ftol = s.ftol;
        o.ctol = s.ctol;
        o
    }
}

/// Why a design could not be evaluated on a load case.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error("load case {case}: invalid design: {problems}")]
    Invalid { case: String, problems: String },
    #[error("load case {case}: diverged at t = {time:.4} s: {reason}")]
    Diverged { case: String, time: f64, reason: String },
    #[error("load case {case}: cancelled at t = {time:.4} s")]
    Cancelled { case: String, time: f64 },
    #[error("load case {case}: {message}")]
    Run { case: String, message: String },
    #[error("metric {metric} is {value} on load case {case}")]
    NotFinite { metric: String, value: f64, case: String },
}

impl From<DesignError> for super::sqp::EvaluationError {
    fn from(e: DesignError) -> Self {
        Self { reason: e.to_string() }
    }
}

impl sqp::Problem for DesignProblem {
    fn senses(&self) -> Vec<Sense> {
        vec![Sense::Le; self.constraints.iter().map(|k| k.cases.len()).sum()]
    }

    fn evaluate(&self, xs: &[Vec<f64>]) -> Vec<Result<Point, super::sqp::EvaluationError>> {
        self.simulate(xs)
            .into_iter()
            .map(|r| {
                let m = r.map_err(super::sqp::EvaluationError::from)?;
                let used = std::iter::once((self.objective_metric, &self.objective_cases))
                    .chain(self.constraints.iter().map(|k| (k.metric, &k.cases)));
                for (metric, cases) in used {
                    if let Some(&j) = cases.iter().find(|&&j| !m[j][metric].is_finite()) {
                        return Err(DesignError::NotFinite {
                            metric: self.metrics[metric].0.clone(),
                            value: m[j][metric],
                            case: self.cases[j].name.clone(),
                        }
                        .into());
                    }
                }
                Ok(self.point(&m))
            })
            .collect()
    }
}
