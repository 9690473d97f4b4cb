//! The study file (`studies/*.toml`) and its validation into a [`Study`].
//!
//! ```toml
//! name = "main_gear_drop_envelope"
//! config = "configs/main_gear_drop_3p05_spinup.toml"   # relative to this file
//! seed = 20261213
//! batch_size = 256            # cases per Parquet part (the unit of resume)
//!
//! [[parameters]]
//! name = "mass"               # the column name: letters, digits, _
//! path = "aircraft.mass"      # dotted path into the configuration
//! values = [33370.0, 37900.0] # levels, for grid and list designs
//! unit = "kg"
//!
//! [[parameters]]
//! name = "cd"
//! path = "oleo.discharge_coefficient"
//! distribution = { kind = "normal", mean = 0.69, sd = 0.03 }   # for sampled designs
//!
//! [[parameters]]
//! name = "tyre"
//! path = "tyre"               # a component file as a parameter (burst, low pressure…)
//! files = ["components/tyre/46x17R20.toml", "components/tyre/46x17R20_low.toml"]
//!
//! [[parameters]]
//! name = "main_tyre_pressure"
//! path = "gear.left_main.tyre.inflation_pressure"
//! also = ["gear.right_main.tyre.inflation_pressure"]  # more paths set to the same value
//! values = [1.45e6, 1.53e6]   #   (a leg and its mirror_of twin, say)
//!
//! [[design]]                  # blocks are crossed, the last varying fastest
//! kind = "grid"               # grid | list | monte_carlo | latin_hypercube | sobol | saltelli
//! parameters = ["mass", "tyre"]
//! [[design]]
//! kind = "monte_carlo"
//! parameters = ["cd"]
//! samples = 20
//! common_random_numbers = false  # true: the same draws in every cell of the blocks above
//!
//! [[correlations]]            # Gaussian copula between sampled parameters of one block
//! parameters = ["cd", "seal"]
//! coefficient = 0.5
//!
//! [[metrics]]                 # generic reducers over any output channel
//! name = "max_gas_pressure"
//! channel = "gear.main.oleo.gas_pressure"
//! reduce = "max"              # max | min | max_abs | time_of_max | time_of_min | final | mean | rms | integral
//!
//! [[modal_metrics]]           # from each case's linearisation (gearsim linearise)
//! name = "shimmy_damping"
//! band = [10.0, 30.0]         # Hz: the least damping ratio of the modes in it
//! # state = "steering"        # only modes in which a state so named takes a half share
//! # at = 2.0                  # linearised at this time instead of the trimmed start
//!
//! [[envelopes]]               # grouped envelopes
//! name = "by_mass_and_sink"
//! by = ["mass", "sink"]
//! # metrics = ["main_peak_vertical_load"]          # all metrics when absent
//! # per_leg = true            # a row per group and leg; metrics then without the leg prefix
//! # minimum = ["aircraft_min_tail_clearance"]      # enveloped by their least value
//!
//! [[plots]]                   # a metric against a parameter, a line per level of another
//! name = "distance_vs_speed"
//! x = "speed"
//! y = "stopping_distance"     # its maximum over the other parameters at each point
//! series = "runway"           # optional
//! # only = { freeplay = 0.0 }  # optional: the cases with these parameter values
//! # kind = "boundary"         # instead: where metric `y` crosses zero, as parameter
//! # across = "damper"         #   `across` against `x` (a stability boundary), worst case
//!                             #   (least y) over the other parameters, per series level
//!
//! [time_histories]
//! cases = "critical"          # none | critical | all
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Value;

use super::design::{Block, BlockKind, Design, Sample};
use super::distribution::Distribution;
use crate::config::{ConfigError, Resolved};
use crate::record::Reduce;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Base configuration, relative to the study file.
    pub config: String,
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "default_batch")]
    pub batch_size: usize,
    /// Overrides applied to the base configuration for every case (`path=value`).
    #[serde(default)]
    pub overrides: Vec<String>,
    pub parameters: Vec<ParameterSpec>,
    pub design: Vec<BlockSpec>,
    #[serde(default)]
    pub correlations: Vec<CorrelationSpec>,
    #[serde(default)]
    pub metrics: Vec<MetricSpec>,
    /// Metrics from each case's linearisation: the least damping ratio of its modes in a
    /// frequency band (shimmy damping, say).
    #[serde(default)]
    pub modal_metrics: Vec<ModalMetricSpec>,
    #[serde(default)]
    pub envelopes: Vec<EnvelopeSpec>,
    /// Plots of a metric against a parameter.
    #[serde(default)]
    pub plots: Vec<PlotSpec>,
    #[serde(default)]
    pub time_histories: HistoriesSpec,
}

/// A study plot: the maximum of metric `y` over the cases at each value of parameter `x`,
/// one line per level of parameter `series` (if given), written as `plot_<name>.png/.svg`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    pub name: String,
    pub x: String,
    pub y: String,
    #[serde(default)]
    pub series: Option<String>,
    #[serde(default)]
    pub kind: PlotKind,
    /// For a boundary plot: the parameter whose value at y = 0 is plotted against x.
    #[serde(default)]
    pub across: Option<String>,
    /// Only the cases with these numeric parameters at these values (`{ freeplay = 0.0 }`).
    #[serde(default)]
    pub only: std::collections::BTreeMap<String, f64>,
}

/// What a study plot shows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlotKind {
    /// The metric's maximum against x, a line per series level.
    #[default]
    Lines,
    /// The zero of the metric (a damping ratio, a margin) as parameter `across` against
    /// x: the stability boundary, from the least metric over the other parameters at each
    /// (x, across) point, interpolated linearly between the grid points either side.
    Boundary,
}

fn default_batch() -> usize {
    256
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    pub name: String,
    pub path: String,
    /// Further paths set to the same value in every case (both legs of a mirrored pair).
    #[serde(default)]
    pub also: Vec<String>,
    #[serde(default)]
    pub values: Vec<f64>,
    #[serde(default)]
    pub files: Vec<String>,
    #[serde(default)]
    pub distribution: Option<Distribution>,
    #[serde(default)]
    pub unit: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSpec {
    pub kind: String,
    pub parameters: Vec<String>,
    #[serde(default)]
    pub samples: Option<usize>,
    #[serde(default)]
    pub base_samples: Option<usize>,
    #[serde(default)]
    pub maximin: bool,
    /// Monte Carlo only: key the draws by block row, not by case id, so every cell of the
    /// blocks this one is crossed with sees the same samples (common random numbers).
    #[serde(default)]
    pub common_random_numbers: bool,
    /// Rows of a list design, one value per parameter (a number, or a file index).
    #[serde(default)]
    pub rows: Option<Vec<Vec<f64>>>,
    /// Or a CSV file of rows with the parameter names as header, relative to the study.
    #[serde(default)]
    pub csv: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSpec {
    pub parameters: [String; 2],
    pub coefficient: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalMetricSpec {
    pub name: String,
    /// The band of natural frequencies (Hz), low and high.
    pub band: [f64; 2],
    /// Where the case is linearised: its trimmed start (none), or the state at this time (s).
    #[serde(default)]
    pub at: Option<f64>,
    /// Only the modes in which a state whose name holds this text takes part with at least
    /// half the largest share (`steering`: the swivel's modes, whatever else lies in the
    /// band).
    #[serde(default)]
    pub state: Option<String>,
}

impl ModalMetricSpec {
    /// The least damping ratio of the oscillatory modes in the band (led by the state
    /// asked for); NaN if none.
    pub fn value(&self, modes: &[crate::scenario::linearise::LinearMode]) -> f64 {
        let led = |m: &crate::scenario::linearise::LinearMode| {
            self.state.as_ref().is_none_or(|s| m.participation.iter().any(|p| p.0.contains(s.as_str()) && p.1 >= 0.5))
        };
        modes
            .iter()
            .filter(|m| m.imag > 0.0 && m.natural_frequency >= self.band[0] && m.natural_frequency <= self.band[1] && led(m))
            .map(|m| m.damping_ratio)
            .fold(f64::NAN, f64::min)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSpec {
    pub name: String,
    pub channel: String,
    pub reduce: Reduce,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    pub name: String,
    pub by: Vec<String>,
    /// Metrics to envelope (all when empty).
    #[serde(default)]
    pub metrics: Vec<String>,
    /// One row per group and leg, with a `leg` column: `metrics` then names the per-leg
    /// metrics without their leg prefix (`peak_vertical_load` for `nose_peak_vertical_load`,
    /// `left_main_peak_vertical_load`, …).
    #[serde(default)]
    pub per_leg: bool,
    /// Metrics (of `metrics`, per-leg ones without the prefix) whose envelope is their
    /// least value — margins and clearances: column `min_<metric>` instead of `max_…`.
    #[serde(default)]
    pub minimum: Vec<String>,
}

/// Which cases also write a time history.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HistoryCases {
    #[default]
    None,
    Critical,
    All,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistoriesSpec {
    #[serde(default)]
    pub cases: HistoryCases,
}

/// What a parameter sets.
#[derive(Debug, Clone)]
pub enum ParamKind {
    /// A number: levels and/or a distribution.
    Number { values: Vec<f64>, distribution: Option<Distribution> },
    /// A component file, chosen by level (or by a uniform across the files).
    File { names: Vec<String>, tables: Vec<Value> },
}

/// A validated parameter.
#[derive(Debug, Clone)]
pub struct Param {
    pub name: String,
    pub path: String,
    /// Further paths that take the same value.
    pub also: Vec<String>,
    pub unit: String,
    pub kind: ParamKind,
    /// How its overrides are named in messages: "study parameter <name> (<path>)".
    pub label: String,
}

/// A parameter's value in one case.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Number(f64),
    /// Index into the parameter's files.
    File(usize),
}

/// Gaussian-copula correlation within one block: the Cholesky factor over the block's
/// parameters.
#[derive(Debug, Clone)]
pub struct Copula {
    pub block: usize,
    pub chol: nalgebra::DMatrix<f64>,
}

/// A validated study, ready to plan and run.
#[derive(Debug, Clone)]
pub struct Study {
    pub file: StudyFile,
    pub path: PathBuf,
    pub text: String,
    pub params: Vec<Param>,
    pub design: Design,
    pub copulas: Vec<Copula>,
    pub base: Resolved,
    /// The base configuration's overrides, parsed.
    pub base_overrides: Vec<(String, String, Value)>,
    /// The base configuration built once, which the cases patch ([`Study::case_config`]).
    pub base_config: Option<crate::config::Config>,
}

/// A study problem: file, field, value, rule.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{file}: field `{field}` = {value}: {rule}")]
    Invalid { file: PathBuf, field: String, value: String, rule: String },
    #[error("{file}: cannot read: {message}")]
    Io { file: PathBuf, message: String },
    #[error("{file}: field `{field}`: {message}")]
    Field { file: PathBuf, field: String, message: String },
    #[error("{0}")]
    Config(#[from] ConfigError),
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<StudyError>),
}

impl StudyError {
    pub fn problems(&self) -> Vec<String> {
        match self {
            StudyError::Many(v) => v.iter().flat_map(|e| e.problems()).collect(),
            StudyError::Config(c) => c.problems().iter().map(|p| p.to_string()).collect(),
            e => vec![e.to_string()],
        }
    }
}

/// True for names usable unquoted in SQL and polars.
pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_') && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// Reads a TOML file of gearsim's (a study or a design problem) into its typed form; a
/// syntax error or a wrong field names the file and the field path.
pub fn read_file<T: serde::de::DeserializeOwned>(path: &Path) -> Result<(String, T), StudyError> {
    let text = std::fs::read_to_string(path).map_err(|e| StudyError::Io { file: path.to_path_buf(), message: e.to_string() })?;
    let file = match toml::from_str::<Value>(&text) {
        Err(e) => return Err(StudyError::Field { file: path.to_path_buf(), field: "(syntax)".into(), message: e.to_string() }),
        Ok(v) => serde_path_to_error::deserialize(v).map_err(|e| {
            let field = e.path().to_string();
            StudyError::Field { file: path.to_path_buf(), field, message: e.into_inner().message().to_string() }
        })?,
    };
    Ok((text, file))
}

/// Parses `path=value` overrides listed at `field` of `file` into (the text as written, path,
/// value); a bad one is pushed to `errs`, naming `field[i]`.
pub fn parse_overrides(file: &Path, field: &str, specs: &[String], errs: &mut Vec<StudyError>) -> Vec<(String, String, Value)> {
    let mut out = Vec::new();
    for (i, o) in specs.iter().enumerate() {
        match crate::config::parse_override(o) {
            Ok((p, v)) => out.push((o.clone(), p, v)),
            Err(e) => errs.push(StudyError::Invalid {
                file: file.to_path_buf(),
                field: format!("{field}[{i}]"),
                value: format!("\"{o}\""),
                rule: e.to_string(),
            }),
        }
    }
    out
}

impl Study {
    /// [`crate::config::mirror_notes`] for each parameter (its path with its `also`) and for
    /// the study's base overrides: where a study varies one leg of a mirrored pair alone.
    pub fn mirror_notes(&self) -> Vec<String> {
        self.base.grouped_mirror_notes(
            self.params.iter().map(|p| (format!("parameter `{}`", p.name), p.path.as_str(), p.also.as_slice())),
            &self.base_overrides,
        )
    }

    /// Reads and checks a study file: every problem is reported at once, and a sample of
    /// cases (the first, the last and the ones at the extremes of each level) is built
    /// through the configuration checks so bad paths or values show before any run.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let (text, file): (String, StudyFile) = read_file(path)?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut errs = Vec::new();
        let inv = |field: String, value: String, rule: String| StudyError::Invalid { file: path.to_path_buf(), field, value, rule };
        let base = crate::config::resolve(&dir.join(&file.config))?;
        let base_overrides = parse_overrides(path, "overrides", &file.overrides, &mut errs);
        if !is_identifier(&file.name) {
            errs.push(inv(
                "name".into(),
                format!("\"{}\"", file.name),
                "must be letters, digits and _ (it names the results folder and tables)".into(),
            ));
        }
        if file.batch_size == 0 {
            errs.push(inv("batch_size".into(), "0".into(), "must be at least 1".into()));
        }
        // Parameters.
        let mut params = Vec::new();
        let reserved = ["case_id", "status", "message", "wall_time_s", "shard"];
        for (i, p) in file.parameters.iter().enumerate() {
            let f = |k: &str| format!("parameters[{i}].{k}");
            if !is_identifier(&p.name) || reserved.contains(&p.name.as_str()) {
                errs.push(inv(
                    f("name"),
                    format!("\"{}\"", p.name),
                    format!("must be letters, digits and _, start with a letter, and not be one of {reserved:?}"),
                ));
            }
            if file.parameters[..i].iter().any(|q| q.name == p.name) {
                errs.push(inv(f("name"), format!("\"{}\"", p.name), "is given twice".into()));
            }
            let kind = if !p.files.is_empty() {
                if !p.values.is_empty() {
                    errs.push(inv(f("values"), format!("{:?}", p.values), "give either values or files, not both".into()));
                }
                let mut tables = Vec::new();
                for (k, rel) in p.files.iter().enumerate() {
                    match Resolved::read_component(&dir.join(rel)) {
                        Ok(v) => tables.push(v),
                        Err(e) => errs.push(inv(
                            format!("parameters[{i}].files[{k}]"),
                            format!("\"{rel}\""),
                            format!("names a file that cannot be used: {e}"),
                        )),
                    }
                }
                ParamKind::File { names: p.files.clone(), tables }
            } else {
                if let Some(d) = &p.distribution {
                    if let Err(rule) = d.check() {
                        errs.push(inv(f("distribution"), format!("{d:?}"), rule.to_string()));
                    }
                }
                if p.values.iter().any(|v| !v.is_finite()) {
                    errs.push(inv(f("values"), format!("{:?}", p.values), "every value must be a finite number".into()));
                }
                ParamKind::Number { values: p.values.clone(), distribution: p.distribution.clone() }
            };
            for (k, a) in p.also.iter().enumerate() {
                if *a == p.path || p.also[..k].contains(a) {
                    errs.push(inv(
                        format!("parameters[{i}].also[{k}]"),
                        format!("\"{a}\""),
                        "names a path this parameter already sets".into(),
                    ));
                }
            }
            params.push(Param {
                name: p.name.clone(),
                path: p.path.clone(),
                also: p.also.clone(),
                unit: p.unit.clone().unwrap_or_default(),
                kind,
                label: format!("study parameter {} ({})", p.name, p.path),
            });
        }
        // Design blocks.
        let mut blocks = Vec::new();
        let mut used = vec![false; params.len()];
        for (b, bs) in file.design.iter().enumerate() {
            let f = |k: &str| format!("design[{b}].{k}");
            let mut idx = Vec::new();
            for n in &bs.parameters {
                match params.iter().position(|p| &p.name == n) {
                    Some(i) if used[i] => errs.push(inv(f("parameters"), format!("\"{n}\""), "is already set by an earlier block".into())),
                    Some(i) => {
                        used[i] = true;
                        idx.push(i);
                    }
                    None => errs.push(inv(f("parameters"), format!("\"{n}\""), "is not a declared parameter".into())),
                }
            }
            if idx.is_empty() {
                errs.push(inv(f("parameters"), "[]".into(), "a block needs at least one parameter".into()));
                continue;
            }
            let sampled = |errs: &mut Vec<StudyError>| {
                for &i in &idx {
                    let ok = match &params[i].kind {
                        ParamKind::Number { distribution, .. } => distribution.is_some(),
                        ParamKind::File { .. } => true,
                    };
                    if !ok {
                        errs.push(inv(
                            f("parameters"),
                            format!("\"{}\"", params[i].name),
                            format!("a {} block needs a distribution on each parameter", bs.kind),
                        ));
                    }
                }
            };
            let count = |errs: &mut Vec<StudyError>, key: &str, v: Option<usize>| -> usize {
                match v {
                    Some(n) if n > 0 => n,
                    _ => {
                        errs.push(inv(f(key), format!("{v:?}"), format!("a {} block needs {key} ≥ 1", bs.kind)));
                        1
                    }
                }
            };
            let kind = match bs.kind.as_str() {
                "grid" => {
                    let mut levels = Vec::new();
                    for &i in &idx {
                        let n = match &params[i].kind {
                            ParamKind::Number { values, .. } => values.len(),
                            ParamKind::File { names, .. } => names.len(),
                        };
                        if n == 0 {
                            errs.push(inv(
                                f("parameters"),
                                format!("\"{}\"", params[i].name),
                                "a grid needs `values` (or `files`) on each parameter".into(),
                            ));
                        }
                        levels.push(n.max(1));
                    }
                    BlockKind::Grid { levels }
                }
                "list" => {
                    let rows = match (&bs.rows, &bs.csv) {
                        (Some(r), None) => r.clone(),
                        (None, Some(csv)) => match read_csv(&dir.join(csv), &bs.parameters) {
                            Ok(r) => r,
                            Err(e) => {
                                errs.push(inv(f("csv"), format!("\"{csv}\""), e.to_string()));
                                Vec::new()
                            }
                        },
                        _ => {
                            errs.push(inv(f("rows"), "-".into(), "a list block needs either `rows` or `csv`".into()));
                            Vec::new()
                        }
                    };
                    let mut out = Vec::new();
                    for (r, row) in rows.iter().enumerate() {
                        if row.len() != idx.len() {
                            errs.push(inv(
                                format!("design[{b}].rows[{r}]"),
                                format!("{row:?}"),
                                format!("needs {} values, one per parameter", idx.len()),
                            ));
                            continue;
                        }
                        let mut s = Vec::new();
                        for (k, &v) in row.iter().enumerate() {
                            match &params[idx[k]].kind {
                                ParamKind::File { names, .. } => {
                                    if v < 0.0 || v.fract() != 0.0 || v as usize >= names.len() {
                                        errs.push(inv(
                                            format!("design[{b}].rows[{r}][{k}]"),
                                            v.to_string(),
                                            format!("a file parameter takes a file index 0..{}", names.len()),
                                        ));
                                    }
                                    s.push(Sample::Level(v as usize));
                                }
                                ParamKind::Number { .. } => s.push(Sample::Value(v)),
                            }
                        }
                        out.push(s);
                    }
                    if out.is_empty() {
                        errs.push(inv(f("rows"), "[]".into(), "a list block needs at least one row".into()));
                    }
                    BlockKind::List { rows: out }
                }
                "monte_carlo" => {
                    sampled(&mut errs);
                    BlockKind::MonteCarlo { samples: count(&mut errs, "samples", bs.samples), common: bs.common_random_numbers }
                }
                "latin_hypercube" => {
                    sampled(&mut errs);
                    BlockKind::LatinHypercube { samples: count(&mut errs, "samples", bs.samples), maximin: bs.maximin }
                }
                "sobol" => {
                    sampled(&mut errs);
                    BlockKind::Sobol { samples: count(&mut errs, "samples", bs.samples) }
                }
                "saltelli" => {
                    sampled(&mut errs);
                    if file.design.len() != 1 {
                        errs.push(inv(f("kind"), "\"saltelli\"".into(), "a saltelli block must be the study's only design block".into()));
                    }
                    BlockKind::Saltelli { base_samples: count(&mut errs, "base_samples", bs.base_samples) }
                }
                other => {
                    errs.push(inv(
                        f("kind"),
                        format!("\"{other}\""),
                        "must be one of grid, list, monte_carlo, latin_hypercube, sobol, saltelli".into(),
                    ));
                    continue;
                }
            };
            blocks.push(Block::new(kind, idx, file.seed, b));
        }
        for (i, u) in used.iter().enumerate() {
            if !u {
                errs.push(inv(format!("parameters[{i}]"), format!("\"{}\"", params[i].name), "is in no design block".into()));
            }
        }
        if file.design.is_empty() {
            errs.push(inv("design".into(), "[]".into(), "at least one design block is needed".into()));
        }
        // Correlations: per block, a Cholesky factor of the correlation matrix.
        let mut copulas: Vec<Copula> = Vec::new();
        for (c, cs) in file.correlations.iter().enumerate() {
            let f = format!("correlations[{c}]");
            let pos: Vec<Option<(usize, usize)>> = cs
                .parameters
                .iter()
                .map(|n| {
                    blocks.iter().enumerate().find_map(|(bi, b)| b.params.iter().position(|&pi| params[pi].name == *n).map(|k| (bi, k)))
                })
                .collect();
            let (Some((b0, k0)), Some((b1, k1))) = (pos[0], pos[1]) else {
                errs.push(inv(
                    format!("{f}.parameters"),
                    format!("{:?}", cs.parameters),
                    "both must be parameters of a design block".into(),
                ));
                continue;
            };
            let sampled_block =
                matches!(blocks[b0].kind, BlockKind::MonteCarlo { .. } | BlockKind::LatinHypercube { .. } | BlockKind::Sobol { .. });
            if b0 != b1 || k0 == k1 || !sampled_block {
                errs.push(inv(
                    format!("{f}.parameters"),
                    format!("{:?}", cs.parameters),
                    "must be two different parameters of one monte_carlo, latin_hypercube or sobol block".into(),
                ));
                continue;
            }
            if !(cs.coefficient > -1.0 && cs.coefficient < 1.0) {
                errs.push(inv(format!("{f}.coefficient"), cs.coefficient.to_string(), "must lie in (−1, 1)".into()));
                continue;
            }
            let d = blocks[b0].params.len();
            let entry = match copulas.iter().position(|q| q.block == b0) {
                Some(i) => i,
                None => {
                    copulas.push(Copula { block: b0, chol: nalgebra::DMatrix::identity(d, d) });
                    copulas.len() - 1
                }
            };
            // Store the correlation matrix for now; factor below.
            copulas[entry].chol[(k0, k1)] = cs.coefficient;
            copulas[entry].chol[(k1, k0)] = cs.coefficient;
        }
        for q in &mut copulas {
            match q.chol.clone().cholesky() {
                Some(ch) => q.chol = ch.l(),
                None => {
                    errs.push(inv("correlations".into(), format!("{}", q.chol), "the correlation matrix is not positive definite".into()))
                }
            }
        }
        for (m, ms) in file.metrics.iter().enumerate() {
            if !is_identifier(&ms.name) {
                errs.push(inv(format!("metrics[{m}].name"), format!("\"{}\"", ms.name), "must be letters, digits and _".into()));
            }
        }
        for (k, mm) in file.modal_metrics.iter().enumerate() {
            if !is_identifier(&mm.name) {
                errs.push(inv(format!("modal_metrics[{k}].name"), format!("\"{}\"", mm.name), "must be letters, digits and _".into()));
            }
            if !(mm.band[0] >= 0.0 && mm.band[1] > mm.band[0] && mm.band[1].is_finite()) {
                errs.push(inv(
                    format!("modal_metrics[{k}].band"),
                    format!("{:?}", mm.band),
                    "must be [low, high] Hz with 0 ≤ low < high".into(),
                ));
            }
        }
        for (e, es) in file.envelopes.iter().enumerate() {
            if es.per_leg && es.metrics.is_empty() {
                errs.push(inv(
                    format!("envelopes[{e}].metrics"),
                    "[]".into(),
                    "a per-leg envelope names its metrics without the leg prefix, e.g. [\"peak_vertical_load\"]".into(),
                ));
            }
            for n in &es.by {
                if !params.iter().any(|p| &p.name == n) {
                    errs.push(inv(format!("envelopes[{e}].by"), format!("\"{n}\""), "is not a declared parameter".into()));
                }
            }
            for n in &es.minimum {
                if !es.metrics.is_empty() && !es.metrics.contains(n) {
                    errs.push(inv(format!("envelopes[{e}].minimum"), format!("\"{n}\""), "must be one of the envelope's metrics".into()));
                }
            }
        }
        for (k, ps) in file.plots.iter().enumerate() {
            if !is_identifier(&ps.name) {
                errs.push(inv(
                    format!("plots[{k}].name"),
                    format!("\"{}\"", ps.name),
                    "must be letters, digits and _ (it names the file)".into(),
                ));
            }
            if ps.kind == PlotKind::Boundary && ps.across.is_none() {
                errs.push(inv(
                    format!("plots[{k}].across"),
                    "none".into(),
                    "a boundary plot needs the parameter it finds the boundary across".into(),
                ));
            }
            for n in ps.only.keys() {
                if !params.iter().any(|p| &p.name == n) {
                    errs.push(inv(format!("plots[{k}].only.{n}"), format!("\"{n}\""), "is not a declared parameter".into()));
                }
            }
            for (field, n) in [("x", Some(&ps.x)), ("series", ps.series.as_ref()), ("across", ps.across.as_ref())] {
                if let Some(n) = n {
                    if !params.iter().any(|p| &p.name == n) {
                        errs.push(inv(format!("plots[{k}].{field}"), format!("\"{n}\""), "is not a declared parameter".into()));
                    }
                }
            }
        }
        if !errs.is_empty() {
            return Err(StudyError::Many(errs));
        }
        let base_config = base.build(&base_overrides).ok();
        let study =
            Study { file, path: path.to_path_buf(), text, params, design: Design { blocks }, copulas, base, base_overrides, base_config };
        // Build a few cases through the configuration checks: a path that does not exist or
        // a value of the wrong type shows now. A sampled value that breaks a physical rule
        // does not stop the study: that case becomes a row with status `invalid`.
        let n = study.cases();
        let mut probe: Vec<u64> = vec![0, n.saturating_sub(1)];
        probe.extend((1..8).map(|k| k * n / 8));
        probe.sort();
        probe.dedup();
        let mut errs = Vec::new();
        for c in probe {
            if let Err(e) = study.case_config(c) {
                if e.problems().iter().all(|p| matches!(p, ConfigError::Invalid { .. })) {
                    continue;
                }
                errs.push(StudyError::Invalid {
                    file: path.to_path_buf(),
                    field: format!("case {c}"),
                    value: study.describe_case(c),
                    rule: format!(
                        "does not make a valid configuration: {}",
                        e.problems().iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; ")
                    ),
                });
                break;
            }
        }
        if !errs.is_empty() {
            return Err(StudyError::Many(errs));
        }
        Ok(study)
    }

    pub fn cases(&self) -> u64 {
        self.design.cases()
    }

    /// The value of every parameter in case `case`.
    pub fn case_values(&self, case: u64) -> Vec<ParamValue> {
        let mut out = vec![ParamValue::Number(0.0); self.params.len()];
        let rows = self.design.rows_of(case);
        for (bi, (b, &row)) in self.design.blocks.iter().zip(&rows).enumerate() {
            let mut samples: Vec<Sample> = (0..b.params.len()).map(|k| b.sample(row, k, case, self.file.seed)).collect();
            if let Some(q) = self.copulas.iter().find(|q| q.block == bi) {
                use super::distribution::{normal_cdf, normal_quantile};
                let z: Vec<f64> = samples.iter().map(|s| if let Sample::Unit(u) = s { normal_quantile(*u) } else { 0.0 }).collect();
                for (k, s) in samples.iter_mut().enumerate() {
                    if let Sample::Unit(u) = s {
                        let zk: f64 = (0..z.len()).map(|j| q.chol[(k, j)] * z[j]).sum();
                        *u = normal_cdf(zk).clamp(1e-300, 1.0 - 1e-16);
                    }
                }
            }
            for (k, s) in samples.into_iter().enumerate() {
                let p = &self.params[b.params[k]];
                out[b.params[k]] = match (&p.kind, s) {
                    (ParamKind::Number { values, .. }, Sample::Level(l)) => ParamValue::Number(values[l]),
                    (ParamKind::Number { distribution, .. }, Sample::Unit(u)) => {
                        ParamValue::Number(distribution.as_ref().expect("checked").quantile(u))
                    }
                    (_, Sample::Value(v)) => ParamValue::Number(v),
                    (ParamKind::File { .. }, Sample::Level(l)) => ParamValue::File(l),
                    (ParamKind::File { names, .. }, Sample::Unit(u)) => {
                        ParamValue::File(((u * names.len() as f64) as usize).min(names.len() - 1))
                    }
                };
            }
        }
        out
    }

    /// The overrides that make case `case`'s configuration.
    pub fn case_overrides(&self, case: u64) -> Vec<(String, String, Value)> {
        let mut o = self.base_overrides.clone();
        for (p, v) in self.params.iter().zip(self.case_values(case)) {
            let value = match (&p.kind, v) {
                (_, ParamValue::Number(x)) => Value::Float(x),
                (ParamKind::File { tables, .. }, ParamValue::File(i)) => tables[i].clone(),
                (ParamKind::Number { .. }, ParamValue::File(_)) => unreachable!("numbers have no files"),
            };
            for a in &p.also {
                o.push((format!("study parameter {} ({a})", p.name), a.clone(), value.clone()));
            }
            o.push((p.label.clone(), p.path.clone(), value));
        }
        o
    }

    /// The checked configuration of case `case`: the base configuration with the case's
    /// numbers set into its typed components when they can be ([`crate::config::Config::patched`]),
    /// else built from the document.
    pub fn case_config(&self, case: u64) -> Result<crate::config::Config, ConfigError> {
        if let Some(base) = &self.base_config {
            let own = self.case_overrides(case).split_off(self.base_overrides.len());
            if let Some(c) = base.patched(&own) {
                return Ok(c);
            }
        }
        self.case_config_from_document(case)
    }

    /// The checked configuration of case `case` built from the document with every
    /// override applied: what [`Study::case_config`] must equal, and the resolved document
    /// a results folder's manifest records.
    pub fn case_config_from_document(&self, case: u64) -> Result<crate::config::Config, ConfigError> {
        self.base.build(&self.case_overrides(case))
    }

    /// "mass = 33370, sink = 3.05, tyre = 46x17R20.toml".
    pub fn describe_case(&self, case: u64) -> String {
        self.params
            .iter()
            .zip(self.case_values(case))
            .map(|(p, v)| match (&p.kind, v) {
                (_, ParamValue::Number(x)) => format!("{} = {x}", p.name),
                (ParamKind::File { names, .. }, ParamValue::File(i)) => format!("{} = {}", p.name, names[i]),
                _ => unreachable!(),
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Why a design's CSV cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CsvError {
    #[error("cannot read: {0}")]
    Read(String),
    #[error("is empty")]
    Empty,
    #[error("has no column `{name}` (header: {header:?})")]
    NoColumn { name: String, header: Vec<String> },
    #[error("row {row} has too few columns")]
    TooFewColumns { row: usize },
    #[error("row {row}: `{cell}` is not a number")]
    NotANumber { row: usize, cell: String },
}

/// Reads a CSV of numbers with a header naming the parameters (any order).
fn read_csv(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>, CsvError> {
    let text = std::fs::read_to_string(path).map_err(|e| CsvError::Read(e.to_string()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header: Vec<&str> = lines.next().ok_or(CsvError::Empty)?.split(',').map(str::trim).collect();
    let cols: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h == n)
                .ok_or_else(|| CsvError::NoColumn { name: n.clone(), header: header.iter().map(|h| h.to_string()).collect() })
        })
        .collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (i, l) in lines.enumerate() {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let mut row = Vec::new();
        for &c in &cols {
            let cell = cells.get(c).ok_or(CsvError::TooFewColumns { row: i + 1 })?;
            row.push(cell.parse::<f64>().map_err(|_| CsvError::NotANumber { row: i + 1, cell: cell.to_string() })?);
        }
        rows.push(row);
    }
    Ok(rows)
}
