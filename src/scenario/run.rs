//! One case run, pure: assemble the model, trim, integrate with the scenario's metrics and
//! any generic reducers, and return what it produced. Nothing is written or printed here;
//! `output/` writes results folders.

use std::path::PathBuf;
use std::sync::Arc;

use super::driver::{simulate, Observer, Quiet, RunOutcome};
use super::trim::{TrimError, TrimReport};
use super::{Figure, MetricSet, Scenario};
use crate::config::Config;
use crate::record::{ChannelReducers, History, Recorder, Reduce};
use crate::system::{AssemblyError, Channel, Model, Sim};
use crate::with_scenario;

/// Why a case could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    #[error("{file}: unknown channel `{name}` (list them with `gearsim channels {file}`)")]
    UnknownChannel { file: PathBuf, name: String },
    #[error("{file}: trim failed: {source}")]
    Trim { file: PathBuf, source: TrimError },
    #[error("{file}: {source}")]
    Assembly { file: PathBuf, source: AssemblyError },
}

/// One named metric value.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub name: String,
    pub unit: &'static str,
    pub value: f64,
}

/// What a simulated case produced, before anything is written.
pub struct CaseResult {
    pub model: Arc<Model>,
    pub trim: TrimReport,
    pub outcome: RunOutcome,
    /// The scenario's metrics, in catalogue order.
    pub metrics: Vec<Metric>,
    pub summary_lines: Vec<String>,
    pub summary: serde_json::Value,
    pub figures: Vec<Figure>,
    pub history: History,
    pub channels: Vec<Channel>,
    /// Indices into `channels` of the user's time-history selection.
    pub selected: Vec<usize>,
    pub initial_state: Vec<f64>,
    /// |energy residual| / (kinetic energy at release + weight × travel of the gear).
    pub energy_balance_error: f64,
    pub wall_time_s: f64,
}

impl CaseResult {
    /// A metric's value by name.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics.iter().find(|m| m.name == name).map(|m| m.value)
    }
}

/// Resolves channel names to channels, `time` first.
pub fn select_channels(model: &Model, names: &[String], file: &std::path::Path) -> Result<Vec<Channel>, RunError> {
    let mut out = Vec::with_capacity(names.len() + 1);
    if !names.iter().any(|n| n == "time") {
        out.push(model.channels()[0].clone());
    }
    for n in names {
        match model.channel_index(n) {
            Some(i) => out.push(model.channels()[i].clone()),
            None => return Err(RunError::UnknownChannel { file: file.to_path_buf(), name: n.clone() }),
        }
    }
    Ok(out)
}

/// The assembled model of a checked configuration.
pub fn assemble(cfg: &Config) -> Result<Arc<Model>, RunError> {
    assemble_cached(cfg, None)
}

/// As [`assemble`], taking built components from a study's cache when it has them.
pub fn assemble_cached(cfg: &Config, cache: Option<&crate::system::ComponentCache>) -> Result<Arc<Model>, RunError> {
    let built = match cache {
        Some(c) => Model::build_with(&cfg.system, &cfg.events, &mut |t| c.tyre(t), &mut |o| c.oleo(o), &mut |m| c.catalogue(m)),
        None => Model::build(&cfg.system, &cfg.events),
    };
    let mut m = built.map_err(|source| RunError::Assembly { file: cfg.path.clone(), source })?;
    m.fixed_step = match cfg.solver {
        super::Solver::Rk4 { step, .. } => step,
        super::Solver::Dopri5 { .. } | super::Solver::Auto { .. } | super::Solver::Rosenbrock { .. } => 0.0,
    };
    Ok(Arc::new(m))
}

/// The study path: one case with the scenario's metrics and the generic reducers reduced
/// online, and no time history kept. The values are the scenario's metrics in catalogue
/// order, then one per reducer.
pub fn run_metrics(cfg: &Config, model: &Arc<Model>, reducers: &[(String, Reduce)]) -> Result<(RunOutcome, Vec<f64>), RunError> {
    with_scenario!(&cfg.scenario, s => metrics_of(s, cfg, model, reducers))
}

fn metrics_of<S: Scenario>(
    s: &S,
    cfg: &Config,
    model: &Arc<Model>,
    reducers: &[(String, Reduce)],
) -> Result<(RunOutcome, Vec<f64>), RunError> {
    let mut sim = Sim::new(model.clone());
    let mut metrics = s.metrics(model);
    let mut names = metrics.required_channels();
    for (c, _) in reducers {
        if !names.contains(c) {
            names.push(c.clone());
        }
    }
    let channels = select_channels(model, &names, &cfg.path)?;
    let (x0, _) = s.initial_state(&mut sim).map_err(|source| RunError::Trim { file: cfg.path.clone(), source })?;
    let mut generic = ChannelReducers::new(reducers);
    let outcome = simulate(&mut sim, &x0, 0.0, s.duration(), &cfg.solver, &channels, &mut (&mut metrics, &mut generic), &mut Quiet);
    let mut v = metrics.values();
    v.extend(generic.values());
    Ok((outcome, v))
}

/// Simulates the configured case with its metrics and an in-memory history for the
/// figures; `writer`, when given, receives the selected time-history columns as they come.
pub fn run_case<R: Recorder>(cfg: &Config, writer: Option<R>, observer: &mut dyn Observer) -> Result<CaseResult, RunError> {
    run_case_with(cfg, writer, observer, &mut |_| {})
}

/// As [`run_case`], with `setup` given the case's [`Sim`] before it is trimmed: the place
/// to add a sampled controller of your own — an anti-skid law you wrote, say — to
/// `sim.ws.controllers`, or to replace the configured ones (see
/// `examples/custom_antiskid.rs`).
pub fn run_case_with<R: Recorder>(
    cfg: &Config,
    writer: Option<R>,
    observer: &mut dyn Observer,
    setup: &mut dyn FnMut(&mut Sim),
) -> Result<CaseResult, RunError> {
    with_scenario!(&cfg.scenario, s => case_of(s, cfg, writer, observer, setup))
}

/// Row recorder that forwards only the selected columns (to a writer, or to the figures'
/// in-memory history).
struct Select<'a, R> {
    keep: &'a [usize],
    inner: R,
    buf: Vec<f64>,
}

impl<R: Recorder> Recorder for Select<'_, R> {
    fn begin(&mut self, c: &[Channel]) {
        let sel: Vec<Channel> = self.keep.iter().map(|&i| c[i].clone()).collect();
        self.buf = vec![0.0; sel.len()];
        self.inner.begin(&sel);
    }
    fn record(&mut self, t: f64, row: &[f64]) {
        for (b, &i) in self.buf.iter_mut().zip(self.keep) {
            *b = row[i];
        }
        self.inner.record(t, &self.buf);
    }
    /// A selection goes to a history or a writer, which keep what rows come.
    fn needs_between(&self, _: f64, _: &[f64], _: f64, _: &[f64]) -> bool {
        false
    }
    fn finish(&mut self) {
        self.inner.finish();
    }
}

/// Most rows the figures' in-memory history keeps (it thins itself past this).
const PLOT_ROWS: usize = 20_000;

fn case_of<S: Scenario, R: Recorder>(
    s: &S,
    cfg: &Config,
    writer: Option<R>,
    observer: &mut dyn Observer,
    setup: &mut dyn FnMut(&mut Sim),
) -> Result<CaseResult, RunError> {
    let start = std::time::Instant::now();
    let model = assemble(cfg)?;
    let mut sim = Sim::new(model.clone());
    setup(&mut sim);
    let mut metrics = s.metrics(&model);
    let wanted = if cfg.output.channels.is_empty() {
        let mut v = s.default_channels(&model);
        // Whatever the scenario, a bogie's attitude, restraint and axle loads.
        for leg in model.legs.iter().filter(|l| l.bogie.is_some()) {
            let p = format!("gear.{}.bogie", leg.name);
            v.extend(["pitch", "pitch_rate", "actuator_force", "restraint_moment"].map(|q| format!("{p}.{q}")));
            v.extend((0..leg.bogie.as_ref().map_or(0, |b| b.params.axles.len())).map(|k| format!("{p}.axle[{k}].vertical_load")));
        }
        v
    } else if cfg.output.channels.iter().any(|c| c == "all") {
        model.channels().iter().map(|c| c.name.clone()).collect()
    } else {
        cfg.output.channels.clone()
    };
    // The row: time, the user's channels, then whatever the metrics and figures read.
    let figures_probe = s.figures(&model, &metrics);
    let mut names = vec!["time".to_string()];
    names.extend(wanted.iter().cloned());
    names.extend(metrics.required_channels());
    let mut plotted_names = vec!["time".to_string()];
    for f in &figures_probe {
        if let Some(s) = &f.shade {
            plotted_names.push(s.channel.clone());
        }
        for p in &f.panels {
            for sr in &p.series {
                plotted_names.push(sr.x.clone());
                plotted_names.push(sr.y.clone());
            }
        }
    }
    names.extend(plotted_names.iter().cloned());
    let mut seen = std::collections::HashSet::new();
    names.retain(|n| seen.insert(n.clone()));
    let channels = select_channels(&model, &names, &cfg.path)?;
    let position = |n: &String| channels.iter().position(|c| &c.name == n).expect("selected");
    let mut selected: Vec<usize> = vec![0];
    for w in &wanted {
        let i = position(w);
        if !selected.contains(&i) {
            selected.push(i);
        }
    }
    let mut plotted: Vec<usize> = plotted_names.iter().map(position).collect();
    let mut seen = std::collections::HashSet::new();
    plotted.retain(|i| seen.insert(*i));
    let (x0, trim) = s.initial_state(&mut sim).map_err(|source| RunError::Trim { file: cfg.path.clone(), source })?;
    let mut history = Select { keep: &plotted, inner: History::bounded(cfg.output.every, PLOT_ROWS), buf: Vec::new() };
    let duration = s.duration();
    let outcome = match writer {
        Some(w) => {
            let mut sel = Select { keep: &selected, inner: w, buf: Vec::new() };
            let mut rec = (&mut metrics, (&mut history, &mut sel));
            simulate(&mut sim, &x0, 0.0, duration, &cfg.solver, &channels, &mut rec, observer)
        }
        None => {
            let mut rec = (&mut metrics, &mut history);
            simulate(&mut sim, &x0, 0.0, duration, &cfg.solver, &channels, &mut rec, observer)
        }
    };
    let history = history.inner;
    let ground = |t: f64| model.ground_elevations(&sim.ws.inputs, t);
    let residual = model.energy_residual(&x0, &ground(0.0), &outcome.final_state, &ground(outcome.final_time));
    // The energy scale of the case: kinetic energy at release plus the work of the weight
    // over the gear's travel.
    let to_absorb = metrics.energy_scale(&model, &x0).unwrap_or_else(|| model.kinetic_energy(&x0) + model.drop_weight() * metrics.travel());
    let (catalogue, values) = (metrics.catalogue(), metrics.values());
    let metrics_out = catalogue.into_iter().zip(values).map(|((name, unit), value)| super::Metric { name, unit, value }).collect();
    Ok(CaseResult {
        trim,
        summary_lines: metrics.summary_lines(),
        summary: metrics.summary_json(),
        figures: s.figures(&model, &metrics),
        metrics: metrics_out,
        outcome,
        history,
        channels,
        selected,
        initial_state: x0,
        energy_balance_error: residual.abs() / to_absorb.max(1.0),
        model,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}
