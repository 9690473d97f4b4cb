//! The optimiser: tunes any numeric configuration values (orifice areas, a metering-pin
//! profile, gas pre-charge, damper coefficients) over a set of load cases, with the study
//! engine's case evaluation inside a trust-region SQP loop ([`sqp`]) whose QP subproblems
//! clarabel solves ([`qp`], the only file that knows clarabel).
//!
//! `gearsim optimize FILE` writes to `results/<problem>/`:
//! - `history.parquet` — one row per iteration: the variables, the objective, every metric
//!   that enters a constraint per load case, the worst violation, merit, trust radius,
//!   step, acceptance and the simulations used so far;
//! - `<component>_optimised.toml` (and `<component>_baseline.toml`) — each component the
//!   variables live in, written whole, ready to name in a configuration;
//! - `recheck.toml` and `recheck/` — a study that re-runs baseline and optimum over the
//!   load cases through the study engine, from the written component files; its rows
//!   confirm the optimum and its constraints independently of the optimiser's own values;
//! - `before_after.png`/`.svg` — vertical load against stroke per load case, baseline
//!   against optimum; `manifest.json` — inputs, settings, outcome.

pub mod problem;
pub mod qp;
pub mod sqp;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use toml::Value;

use crate::output::manifest::{utc_now, write_atomic};
use crate::study::dataset::{schema, write_part, Cell, Column, ColumnKind};
use crate::study::spec::StudyError;
pub use problem::DesignProblem;

/// How to run a problem.
#[derive(Debug, Clone)]
pub struct OptimiseOptions {
    pub out: PathBuf,
    pub threads: Option<usize>,
    /// Receives one line per iteration (the CLI prints it).
    pub progress: Option<fn(&str)>,
}

/// A load case's metric values at the baseline and the optimum.
#[derive(Debug, Clone, Serialize)]
pub struct CaseComparison {
    pub case: String,
    pub metric: String,
    pub unit: String,
    pub baseline: f64,
    pub optimum: f64,
    /// The same metric from the study-engine re-run of the written optimum.
    pub recheck: f64,
    /// For constraint metrics: "≤ b" or "≥ b" and whether the optimum holds it.
    pub bound: Option<String>,
    pub holds: Option<bool>,
}

/// What a run produced.
#[derive(Debug, Clone, Serialize)]
pub struct OptimiseReport {
    pub termination: String,
    pub iterations: usize,
    pub simulations: usize,
    pub wall_time_s: f64,
    pub baseline_objective: f64,
    pub optimum_objective: f64,
    pub objective_unit: String,
    pub feasible: bool,
    pub variables: Vec<(String, f64, f64)>,
    pub comparisons: Vec<CaseComparison>,
    pub files: Vec<PathBuf>,
}

fn io(file: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io { file: file.to_path_buf(), message: e.to_string() }
}

/// The names of x's entries: a scalar variable's name, or `<name>_<k>` for vector entries.
pub fn variable_columns(p: &DesignProblem) -> Vec<(String, String)> {
    let mut v = Vec::new();
    for var in &p.variables {
        for k in 0..var.len {
            v.push((if var.vector { format!("{}_{k}", var.name) } else { var.name.clone() }, var.unit.clone()));
        }
    }
    v
}

/// Runs the problem: baseline, SQP, written outputs and the study-engine re-check.
pub fn run(problem: &DesignProblem, opts: &OptimiseOptions) -> Result<OptimiseReport, StudyError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(opts.threads.unwrap_or(0)).build().map_err(|e| io(&opts.out, e))?;
    pool.install(|| run_in_pool(problem, opts))
}

fn run_in_pool(problem: &DesignProblem, opts: &OptimiseOptions) -> Result<OptimiseReport, StudyError> {
    let t0 = Instant::now();
    let started = utc_now();
    let mut p = problem.clone();
    let nc = p.cases.len();
    let (obj_name, obj_unit) = p.metrics[p.objective_metric].clone();
    // The baseline, which also fixes the objective's scale (so it starts near 1).
    let base_m = p
        .simulate(std::slice::from_ref(&p.x0))
        .pop()
        .unwrap()
        .map_err(|e| io(&p.path, format!("the baseline design cannot be evaluated: {e}")))?;
    if !p.objective_scale.is_finite() {
        p.objective_scale = 1.0;
        let f0 = p.point(&base_m).f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        p.objective_scale = if f0.abs() > 0.0 && f0.is_finite() { f0.abs() } else { 1.0 };
    }
    let labels = p.constraint_labels();
    let bounds: Vec<(bool, f64, f64)> =
        p.constraints.iter().flat_map(|k| k.cases.iter().map(move |_| (k.upper, k.bound, k.scale))).collect();
    let progress = opts.progress;
    let scale = p.objective_scale;
    let mut on_iter = |it: &sqp::Iteration| {
        if let Some(say) = progress {
            let worst = it.point.c.iter().enumerate().fold(None::<(usize, f64)>, |w, (i, &v)| match w {
                Some((_, b)) if b >= v => w,
                _ => Some((i, v)),
            });
            let w = worst
                .map(|(i, v)| {
                    let (upper, bound, scale) = bounds[i];
                    let value = if upper { v * scale + bound } else { bound - v * scale };
                    format!(
                        "worst constraint {} = {value:.5} ({} {bound}{})",
                        labels[i],
                        if upper { "≤" } else { "≥" },
                        if v > 0.0 { ", violated" } else { "" }
                    )
                })
                .unwrap_or_else(|| "no constraints".into());
            say(&format!(
                "iter {:>3}  objective {:.6} {obj_unit}  {w}  radius {:.3e}  {}  {} simulations",
                it.iteration,
                it.objective * scale,
                it.radius,
                it.status(),
                it.evaluations * nc
            ));
        }
    };
    let outcome = sqp::minimise(&p, &p.options(), &mut on_iter).map_err(|e| io(&p.path, e))?;
    let opt_m = p
        .simulate(std::slice::from_ref(&outcome.x))
        .pop()
        .unwrap()
        .map_err(|e| io(&p.path, format!("the optimum cannot be re-evaluated: {e}")))?;
    std::fs::create_dir_all(&opts.out).map_err(|e| io(&opts.out, e))?;
    let mut files = Vec::new();

    // Iteration history.
    let xcols = variable_columns(&p);
    let mut cols = vec![
        Column { name: "iteration".into(), unit: String::new(), kind: ColumnKind::Id },
        Column { name: "status".into(), unit: String::new(), kind: ColumnKind::Text },
    ];
    cols.extend(xcols.iter().map(|(n, u)| Column { name: n.clone(), unit: u.clone(), kind: ColumnKind::Float }));
    let obj_col = if p.weights.is_empty() { format!("max_{obj_name}") } else { format!("weighted_{obj_name}") };
    cols.push(Column { name: obj_col, unit: obj_unit.clone(), kind: ColumnKind::Float });
    if p.weights.is_empty() {
        for &j in &p.objective_cases {
            cols.push(Column { name: format!("{obj_name}__{}", p.cases[j].name), unit: obj_unit.clone(), kind: ColumnKind::Float });
        }
    }
    for k in &p.constraints {
        for &j in &k.cases {
            let (m, u) = &p.metrics[k.metric];
            cols.push(Column { name: format!("{m}__{}", p.cases[j].name), unit: u.clone(), kind: ColumnKind::Float });
        }
    }
    for (n, u) in [("max_violation", "-"), ("merit", "-"), ("radius", "-"), ("step", "-"), ("ratio", "-"), ("penalty", "-")] {
        cols.push(Column { name: n.into(), unit: u.into(), kind: ColumnKind::Float });
    }
    cols.push(Column { name: "simulations".into(), unit: String::new(), kind: ColumnKind::Id });
    let rows: Vec<Vec<Cell>> = outcome
        .history
        .iter()
        .map(|it| {
            let mut r = vec![Cell::Id(it.iteration as u64), Cell::Text(it.status().into())];
            r.extend(it.x.iter().map(|&v| Cell::Float(v)));
            r.push(Cell::Float(it.objective * scale));
            if p.weights.is_empty() {
                r.extend(it.point.f.iter().map(|&v| Cell::Float(v * scale)));
            }
            let mut c = it.point.c.iter();
            for k in &p.constraints {
                for _ in &k.cases {
                    let v = *c.next().unwrap();
                    r.push(Cell::Float(if k.upper { v * k.scale + k.bound } else { k.bound - v * k.scale }));
                }
            }
            for v in [it.max_violation, it.merit, it.radius, it.step, it.ratio, it.penalty] {
                r.push(Cell::Float(v));
            }
            r.push(Cell::Id((it.evaluations * nc) as u64));
            r
        })
        .collect();
    let hist = opts.out.join("history.parquet");
    write_part(&hist, &schema(&cols, &format!("gearsim {}", crate::version())), &cols, &rows).map_err(|e| io(&hist, e))?;
    files.push(hist);

    // Components: baseline and optimum, whole (a variable's `also` paths' too: the other
    // leg of a mirrored pair gets its own file).
    let mut components: Vec<String> = Vec::new();
    for path in p.variables.iter().flat_map(|v| std::iter::once(&v.path).chain(&v.also)) {
        let c = component_of(path);
        if !components.contains(&c) {
            components.push(c);
        }
    }
    // The baseline is the initial design, which may differ from the configuration's own
    // values (a pin resampled at new stations, say).
    let mut base_over = p.base_overrides.clone();
    base_over.extend(p.design_overrides(&p.x0));
    let mut opt_over = p.base_overrides.clone();
    opt_over.extend(p.design_overrides(&outcome.x));
    for c in &components {
        for (tag, over) in [("baseline", &base_over), ("optimised", &opt_over)] {
            let v = p.base.value_at(over, c).map_err(|e| io(&p.path, e))?;
            let body = toml::to_string(&v).map_err(|e| io(&p.path, e))?;
            let header = format!(
                "# {c} component, {tag} by gearsim {} ({}) from {}\n# {}\n",
                crate::version(),
                started,
                p.path.display(),
                if tag == "optimised" {
                    format!("objective {}: {}", p.file.objective.metric, outcome.termination.describe())
                } else {
                    "the initial design".into()
                }
            );
            let f = opts.out.join(format!("{}_{tag}.toml", file_stem(c)));
            write_atomic(&f, format!("{header}{body}").as_bytes()).map_err(|e| io(&f, e))?;
            files.push(f);
        }
    }

    // Re-check through the study engine, from the written files.
    let (recheck_file, recheck_m) = recheck(&p, &components, &opts.out)?;
    files.push(recheck_file);

    // Before/after plot.
    let plot = opts.out.join("before_after");
    before_after(&p, &outcome.x, &plot)?;
    files.push(plot.with_extension("png"));
    files.push(plot.with_extension("svg"));

    // Comparisons: the objective metric on its cases, each constraint on its cases.
    let mut comparisons = Vec::new();
    let om = p.objective_metric;
    for &j in &p.objective_cases {
        comparisons.push(CaseComparison {
            case: p.cases[j].name.clone(),
            metric: obj_name.clone(),
            unit: obj_unit.clone(),
            baseline: base_m[j][om],
            optimum: opt_m[j][om],
            recheck: recheck_m[j][om],
            bound: None,
            holds: None,
        });
    }
    for k in &p.constraints {
        for &j in &k.cases {
            let (m, u) = &p.metrics[k.metric];
            let v = recheck_m[j][k.metric];
            let tol = p.file.settings.ctol * k.scale;
            comparisons.push(CaseComparison {
                case: p.cases[j].name.clone(),
                metric: m.clone(),
                unit: u.clone(),
                baseline: base_m[j][k.metric],
                optimum: opt_m[j][k.metric],
                recheck: v,
                bound: Some(format!("{} {}", if k.upper { "≤" } else { "≥" }, k.bound)),
                holds: Some(if k.upper { v <= k.bound + tol } else { v >= k.bound - tol }),
            });
        }
    }
    let combine = |m: &[Vec<f64>]| p.point(m).f.iter().copied().fold(f64::NEG_INFINITY, f64::max) * scale;
    let report = OptimiseReport {
        termination: outcome.termination.describe().into(),
        iterations: outcome.history.len() - 1,
        simulations: outcome.evaluations * nc,
        wall_time_s: t0.elapsed().as_secs_f64(),
        baseline_objective: combine(&base_m),
        optimum_objective: combine(&opt_m),
        objective_unit: obj_unit,
        feasible: outcome.feasible,
        variables: xcols.iter().enumerate().map(|(i, (n, _))| (n.clone(), p.x0[i], outcome.x[i])).collect(),
        comparisons,
        files,
    };
    #[derive(Serialize)]
    struct Manifest<'a> {
        gearsim_version: &'static str,
        problem: String,
        problem_text: &'a str,
        configuration_files: Vec<(String, String)>,
        started_utc: String,
        finished_utc: String,
        objective_scale: f64,
        report: &'a OptimiseReport,
    }
    let man = Manifest {
        gearsim_version: crate::version(),
        problem: p.path.display().to_string(),
        problem_text: &p.text,
        configuration_files: p.base.files().iter().map(|(f, t)| (f.display().to_string(), t.clone())).collect(),
        started_utc: started,
        finished_utc: utc_now(),
        objective_scale: scale,
        report: &report,
    };
    let mf = opts.out.join("manifest.json");
    write_atomic(&mf, serde_json::to_string_pretty(&man).map_err(|e| io(&mf, e))?.as_bytes()).map_err(|e| io(&mf, e))?;
    Ok(report)
}

/// The component a design variable's path lies in: a leg's component for
/// `gear.<leg>.<component>.…` (its steering, say), otherwise the first part (`oleo`, the
/// shorthand for every leg's, or `aircraft`).
fn component_of(path: &str) -> String {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.len() >= 4 && parts[0] == "gear" {
        parts[..3].join(".")
    } else {
        parts[0].to_string()
    }
}

/// A component's file stem (`gear.nose.steering` → `nose_steering`).
fn file_stem(component: &str) -> String {
    component.strip_prefix("gear.").unwrap_or(component).replace('.', "_")
}

/// Writes `recheck.toml` — baseline and optimum components crossed with the load cases as
/// a study — runs it into `recheck/` and returns the optimum's metrics per load case, read
/// back from the dataset.
fn recheck(p: &DesignProblem, components: &[String], out: &Path) -> Result<(PathBuf, Vec<Vec<f64>>), StudyError> {
    let nc = p.cases.len();
    // Every path any load case sets becomes a list parameter; a case that leaves it alone
    // takes the configuration's value.
    let mut paths: Vec<String> = Vec::new();
    for c in &p.cases {
        for (_, path, _) in &c.overrides {
            if !paths.contains(path) {
                paths.push(path.clone());
            }
        }
    }
    let mut table = toml::Table::new();
    table.insert("name".into(), Value::String(format!("{}_recheck", p.file.name)));
    table.insert(
        "description".into(),
        Value::String(format!("Baseline (design index 0) and optimum (1) of {} over its load cases", p.path.display())),
    );
    let config = std::fs::canonicalize(&p.base.path).unwrap_or(p.base.path.clone());
    table.insert("config".into(), Value::String(config.display().to_string()));
    // Overrides inside a design component are already in its written file.
    let kept = p.base_overrides.iter().filter(|(_, path, _)| !components.iter().any(|c| path == c || path.starts_with(&format!("{c}."))));
    table.insert("overrides".into(), Value::Array(kept.map(|o| Value::String(o.0.clone())).collect()));
    let mut params = Vec::new();
    let mut names = Vec::new();
    for c in components {
        let mut t = toml::Table::new();
        let stem = file_stem(c);
        t.insert("name".into(), Value::String(format!("design_{stem}")));
        t.insert("path".into(), Value::String(c.clone()));
        t.insert(
            "files".into(),
            Value::Array(vec![Value::String(format!("{stem}_baseline.toml")), Value::String(format!("{stem}_optimised.toml"))]),
        );
        params.push(Value::Table(t));
        names.push(format!("design_{}", file_stem(c)));
    }
    let mut case_values = vec![Vec::new(); nc];
    for (k, path) in paths.iter().enumerate() {
        let mut t = toml::Table::new();
        let name = format!("case_{k}_{}", path.replace(|ch: char| !ch.is_ascii_alphanumeric(), "_"));
        t.insert("name".into(), Value::String(name.clone()));
        t.insert("path".into(), Value::String(path.clone()));
        params.push(Value::Table(t));
        names.push(name);
        for (j, c) in p.cases.iter().enumerate() {
            let v = match c.overrides.iter().rev().find(|o| &o.1 == path) {
                Some(o) => o.2.clone(),
                None => p.base.value_at(&p.base_overrides, path).map_err(|e| io(&p.path, e))?,
            };
            let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).ok_or_else(|| {
                io(&p.path, format!("load case {} sets `{path}` to a non-number; the re-check study needs numbers", c.name))
            })?;
            case_values[j].push(Value::Float(x));
        }
    }
    table.insert("parameters".into(), Value::Array(params));
    let mut rows = Vec::new();
    for design in 0..2 {
        for cv in &case_values {
            let mut r: Vec<Value> = components.iter().map(|_| Value::Float(design as f64)).collect();
            r.extend(cv.iter().cloned());
            rows.push(Value::Array(r));
        }
    }
    let mut block = toml::Table::new();
    block.insert("kind".into(), Value::String("list".into()));
    block.insert("parameters".into(), Value::Array(names.into_iter().map(Value::String).collect()));
    block.insert("rows".into(), Value::Array(rows));
    table.insert("design".into(), Value::Array(vec![Value::Table(block)]));
    if !p.file.metrics.is_empty() {
        table.insert("metrics".into(), Value::try_from(&p.file.metrics).map_err(|e| io(out, e))?);
    }
    if !p.file.modal_metrics.is_empty() {
        table.insert("modal_metrics".into(), Value::try_from(&p.file.modal_metrics).map_err(|e| io(out, e))?);
    }
    let file = out.join("recheck.toml");
    let text = format!(
        "# Re-check of {} by gearsim {}: cases 0..{nc} are the baseline, {nc}..{} the optimum,\n# each in load-case order ({}). Run it again with `gearsim study run {}`.\n{}",
        p.path.display(),
        crate::version(),
        2 * nc,
        p.cases.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
        file.display(),
        toml::to_string(&table).map_err(|e| io(&file, e))?
    );
    write_atomic(&file, text.as_bytes()).map_err(|e| io(&file, e))?;
    let study = crate::study::Study::load(&file)?;
    let dir = out.join("recheck");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| io(&dir, e))?;
    }
    let ro = crate::study::RunOptions::new(dir.clone());
    crate::study::runner::run(&study, &ro, &crate::study::Unobserved)?;
    // Each metric column read once (NaN where a case failed), then the optimum's rows.
    let columns: Vec<Vec<f64>> = p
        .metrics
        .iter()
        .map(|(name, _)| crate::study::envelope::metric_by_case(&dir, name))
        .collect::<Result<_, _>>()
        .map_err(|e| io(&dir, e))?;
    let m = (0..nc).map(|j| columns.iter().map(|c| c[nc + j]).collect()).collect();
    Ok((file, m))
}

/// Vertical load against stroke per load case, baseline against optimum.
fn before_after(p: &DesignProblem, x: &[f64], stem: &Path) -> Result<(), StudyError> {
    let mut curves = Vec::new();
    for j in 0..p.cases.len() {
        let mut pair = Vec::new();
        for xx in [&p.x0, &x.to_vec()] {
            let cfg = p.base.build(&p.overrides(xx, j)).map_err(|e| io(stem, e))?;
            let mut h = crate::record::History::new(1);
            let r = crate::scenario::run_case(&cfg, Some(&mut h), &mut crate::scenario::driver::Quiet).map_err(|e| io(stem, e))?;
            // Every leg's vertical ground load against its stroke.
            let mut legs = Vec::new();
            for leg in &r.model.legs {
                let s = h.column(&format!("gear.{}.oleo.stroke", leg.name)).ok_or_else(|| io(stem, "no stroke channel"))?.to_vec();
                let f: Vec<f64> = h
                    .column(&format!("gear.{}.vertical_load", leg.name))
                    .ok_or_else(|| io(stem, "no vertical load channel"))?
                    .iter()
                    .map(|v| v / 1e3)
                    .collect();
                legs.push((s, f));
            }
            pair.push(legs);
        }
        curves.push(pair);
    }
    let panels: Vec<crate::output::plot::Panel> = curves
        .iter()
        .zip(&p.cases)
        .map(|(pair, c)| {
            let mut series = Vec::new();
            let many = pair[0].len() > 1;
            for (k, (b, o)) in pair[0].iter().zip(&pair[1]).enumerate() {
                let leg = if many { format!(" leg {k}") } else { String::new() };
                series.push((format!("baseline{leg}"), b.0.as_slice(), b.1.clone()));
                series.push((format!("optimum{leg}"), o.0.as_slice(), o.1.clone()));
            }
            crate::output::plot::Panel { y_label: format!("{}: vertical load (kN)", c.name), series }
        })
        .collect();
    let h = 260 * p.cases.len() as u32 + 60;
    crate::output::plot::panels(
        stem,
        &format!("{}: vertical load against stroke, baseline and optimum", p.file.name),
        "stroke (m)",
        &panels,
        (900, h),
    )
    .map_err(|e| io(stem, e))
}
