//! One simulation job: a checked configuration run into a results folder — the time
//! history (Parquet), the summary of metrics (JSON), the manifest and the plots.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::config::{Config, Scenario};
use crate::output::manifest::{write_atomic, Manifest};
use crate::output::parquet::TimeHistoryWriter;
use crate::output::plot::{self, Panel};
use crate::output::OutputError;
use crate::record::{ChannelReducers, DropMetrics, DropSummary, History, Recorder, Reduce};
use crate::scenario::trim::{TrimError, TrimReport};
use crate::scenario::{select_channels, simulate, RunOutcome, RunStatus};
use crate::system::{Channel, System};

/// Why a job could not run.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error("{file}: output.channels: unknown channel `{name}` (list them with `gearsim channels {file}`)")]
    UnknownChannel { file: PathBuf, name: String },
    #[error("{file}: trim failed: {source}")]
    Trim { file: PathBuf, source: TrimError },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The channels a drop-test time history holds unless the configuration chooses.
pub fn default_channels(sys: &System) -> Vec<String> {
    let mut v: Vec<String> = ["aircraft.z", "aircraft.w", "aircraft.u", "aircraft.load_factor", "input.lift_factor"].iter().map(|s| s.to_string()).collect();
    for l in 0..sys.leg_count() {
        let n = sys.leg_name(l);
        for q in [
            "vertical_load",
            "drag_load",
            "oleo.stroke",
            "oleo.stroke_rate",
            "oleo.force",
            "oleo.gas_force",
            "oleo.orifice_force",
            "oleo.friction_force",
            "oleo.gas_pressure",
            "axle.fore_aft_deflection",
            "axle.bending_force",
        ] {
            v.push(format!("gear.{n}.{q}"));
        }
        for w in 0..sys.wheel_offsets(l).len() {
            v.push(format!("gear.{n}.wheel[{w}].omega"));
            for q in ["tyre.deflection", "tyre.vertical_force", "tyre.drag", "tyre.slip"] {
                v.push(format!("gear.{n}.wheel[{w}].{q}"));
            }
        }
    }
    v
}

/// What a simulated case produced, before anything is written.
pub struct CaseResult {
    pub system: System,
    pub trim: TrimReport,
    pub outcome: RunOutcome,
    pub summary: Vec<DropSummary>,
    pub history: History,
    pub channels: Vec<Channel>,
    /// Indices into `channels` of the user's time-history selection.
    pub selected: Vec<usize>,
    pub initial_state: Vec<f64>,
    /// |energy residual| / (kinetic + potential energy to absorb).
    pub energy_balance_error: f64,
    pub wall_time_s: f64,
}

/// Row recorder that forwards only the selected columns to the writer.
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
    fn finish(&mut self) {
        self.inner.finish();
    }
}

/// Builds the row layout: the user's channels, then whatever metrics and plots need.
fn layout(cfg: &Config, sys: &System) -> Result<(Vec<Channel>, Vec<usize>), JobError> {
    let wanted = if cfg.output.channels.is_empty() {
        default_channels(sys)
    } else if cfg.output.channels.iter().any(|c| c == "all") {
        sys.channels().iter().map(|c| c.name.clone()).collect()
    } else {
        cfg.output.channels.clone()
    };
    let mut names = vec!["time".to_string()];
    names.extend(wanted.iter().cloned());
    for l in 0..sys.leg_count() {
        let n = sys.leg_name(l).to_string();
        names.extend(DropMetrics::required_channels(&n, sys.wheel_offsets(l).len()));
        names.push(format!("gear.{n}.wheel[0].omega"));
        names.push(format!("gear.{n}.axle.fore_aft_deflection"));
    }
    let mut seen = std::collections::HashSet::new();
    names.retain(|n| seen.insert(n.clone()));
    let channels = select_channels(sys, &names).map_err(|name| JobError::UnknownChannel { file: cfg.path.clone(), name })?;
    let mut selected: Vec<usize> = vec![0];
    for w in &wanted {
        if let Some(i) = channels.iter().position(|c| &c.name == w) {
            if !selected.contains(&i) {
                selected.push(i);
            }
        }
    }
    Ok((channels, selected))
}

/// The assembled system with the configuration's events scheduled.
pub fn assemble(cfg: &Config) -> System {
    let mut sys = System::assemble(&cfg.system);
    sys.inputs.events = cfg.events.clone();
    sys
}

/// The study path: one case with its metrics reduced online and no time history kept.
pub fn simulate_metrics(cfg: &Config) -> Result<(RunOutcome, DropSummary), JobError> {
    simulate_metrics_with(cfg, &[]).map(|(o, s, _)| (o, s))
}

/// As [`simulate_metrics`], plus generic reducers over named channels.
pub fn simulate_metrics_with(cfg: &Config, reducers: &[(String, Reduce)]) -> Result<(RunOutcome, DropSummary, Vec<f64>), JobError> {
    let mut sys = assemble(cfg);
    let leg = &cfg.system.legs[0];
    let mut names = DropMetrics::required_channels(&leg.name, leg.wheels.len());
    for (c, _) in reducers {
        if !names.contains(c) {
            names.push(c.clone());
        }
    }
    let channels = select_channels(&sys, &names).map_err(|name| JobError::UnknownChannel { file: cfg.path.clone(), name })?;
    let Scenario::DropTest(drop) = &cfg.scenario;
    let (x0, _) = drop.initial_state(&mut sys).map_err(|source| JobError::Trim { file: cfg.path.clone(), source })?;
    let bottoming = leg.wheels.iter().map(|(t, _)| t.bottoming()).fold(f64::INFINITY, f64::min);
    let mut metrics = DropMetrics::new(&leg.name, leg.oleo.stroke(), bottoming);
    let mut generic = ChannelReducers::new(reducers);
    let outcome = simulate(&mut sys, &x0, 0.0, cfg.scenario.duration(), &cfg.solver, &channels, &mut (&mut metrics, &mut generic));
    Ok((outcome, metrics.summary(), generic.values()))
}

/// Simulates the configured case, with metrics and an in-memory history for plots;
/// `writer`, when given, receives the selected time-history columns.
pub fn simulate_case<R: Recorder>(cfg: &Config, writer: Option<R>) -> Result<CaseResult, JobError> {
    let start = std::time::Instant::now();
    let mut sys = assemble(cfg);
    let (channels, selected) = layout(cfg, &sys)?;
    let Scenario::DropTest(drop) = &cfg.scenario;
    let (x0, trim) = drop.initial_state(&mut sys).map_err(|source| JobError::Trim { file: cfg.path.clone(), source })?;
    let leg = &cfg.system.legs[0];
    let bottoming = leg.wheels.iter().map(|(t, _)| t.bottoming()).fold(f64::INFINITY, f64::min);
    let mut metrics = DropMetrics::new(&leg.name, leg.oleo.stroke(), bottoming);
    let mut history = History::new(cfg.output.every);
    let duration = cfg.scenario.duration();
    let outcome = match writer {
        Some(w) => {
            let mut sel = Select { keep: &selected, inner: w, buf: Vec::new() };
            let mut rec = (&mut metrics, (&mut history, &mut sel));
            simulate(&mut sys, &x0, 0.0, duration, &cfg.solver, &channels, &mut rec)
        }
        None => {
            let mut rec = (&mut metrics, &mut history);
            simulate(&mut sys, &x0, 0.0, duration, &cfg.solver, &channels, &mut rec)
        }
    };
    let residual = sys.energy_residual(&x0, &outcome.final_state);
    let summary = metrics.summary();
    // The energy scale of the case: kinetic energy at release plus the potential energy
    // released over the gear's travel.
    let to_absorb = kinetic_energy(&sys, &x0)
        + sys.drop_weight() * (summary.max_stroke.max(0.0) + summary.max_tyre_deflection);
    Ok(CaseResult {
        summary: vec![summary],
        trim,
        outcome,
        history,
        channels,
        selected,
        initial_state: x0,
        energy_balance_error: residual.abs() / to_absorb.max(1.0),
        system: sys,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Kinetic energy of the aircraft mass, the unsprung masses and the wheels (J).
fn kinetic_energy(sys: &System, x: &[f64]) -> f64 {
    let a = sys.aircraft_offset();
    let mut e = 0.5 * sys.aircraft_mass() * (x[a + 2].powi(2) + x[a + 3].powi(2));
    for l in 0..sys.leg_count() {
        let o = sys.leg_axle_offset(l);
        e += 0.5 * sys.leg_unsprung_mass(l) * (x[o + 2].powi(2) + x[o + 3].powi(2));
        for (w, wo) in sys.wheel_offsets(l).into_iter().enumerate() {
            e += 0.5 * sys.wheel_inertia(l, w) * x[wo].powi(2);
        }
    }
    e
}

/// The summary file: status and the metrics of each leg.
#[derive(Serialize)]
struct SummaryFile<'a> {
    name: &'a str,
    status: &'a RunStatus,
    legs: &'a [DropSummary],
}

/// Files a job wrote.
pub struct Written {
    pub dir: PathBuf,
    pub files: Vec<PathBuf>,
    pub result: CaseResult,
}

/// Runs the configured case and writes `dir/`: `time_history.parquet`, `summary.json`,
/// `manifest.json`, and `time_history.{png,svg}`, `load_stroke.{png,svg}`.
pub fn run_to_folder(cfg: &Config, dir: &Path) -> Result<Written, JobError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::write(dir, e))?;
    let started = crate::output::manifest::utc_now();
    let th_path = dir.join("time_history.parquet");
    let mut writer = TimeHistoryWriter::new(&th_path, cfg.output.every);
    let mut files = vec![th_path.clone()];
    let result = simulate_case(cfg, Some(&mut writer))?;
    writer.close()?;
    let summary = SummaryFile { name: &cfg.name, status: &result.outcome.status, legs: &result.summary };
    let sp = dir.join("summary.json");
    write_atomic(&sp, serde_json::to_string_pretty(&summary).expect("serialisable").as_bytes())?;
    files.push(sp);
    if cfg.output.plots {
        files.extend(write_plots(&result, dir)?);
    }
    let mp = dir.join("manifest.json");
    files.push(mp.clone());
    let manifest = Manifest {
        gearsim_version: crate::version(),
        configuration: cfg.path.display().to_string(),
        name: &cfg.name,
        description: &cfg.description,
        overrides: &cfg.overrides,
        started_utc: started,
        wall_time_s: result.wall_time_s,
        inputs: cfg.files.iter().map(|(p, t)| crate::output::manifest::InputFile { path: p.display().to_string(), text: t.clone() }).collect(),
        resolved: &cfg.resolved,
        trim: &result.trim,
        solver: &cfg.solver,
        status: &result.outcome.status,
        steps: result.outcome.steps,
        derivative_evaluations: result.outcome.evaluations,
        energy_balance_error: result.energy_balance_error,
        outputs: files.iter().map(|p| p.file_name().unwrap_or_default().to_string_lossy().into_owned()).collect(),
    };
    manifest.write(&mp)?;
    Ok(Written { dir: dir.to_path_buf(), files, result })
}

fn write_plots(r: &CaseResult, dir: &Path) -> Result<Vec<PathBuf>, JobError> {
    let h = &r.history;
    let leg = r.system.leg_name(0).to_string();
    let col = |n: &str| h.column(n).map(|c| c.to_vec()).unwrap_or_default();
    let t = col("time");
    let scale = |v: Vec<f64>, k: f64| v.into_iter().map(|x| x * k).collect::<Vec<_>>();
    let g = |q: &str| col(&format!("gear.{leg}.{q}"));
    let panels = vec![
        Panel { y_label: "vertical load (kN)".into(), series: vec![(String::new(), &t[..], scale(g("vertical_load"), 1e-3))] },
        Panel {
            y_label: "fore-aft load (kN)".into(),
            series: vec![("ground drag".into(), &t[..], scale(g("drag_load"), 1e-3)), ("leg (aft +)".into(), &t[..], scale(g("axle.bending_force"), -1e-3))],
        },
        Panel { y_label: "stroke (m)".into(), series: vec![(String::new(), &t[..], g("oleo.stroke"))] },
        Panel { y_label: "wheel speed (rad/s)".into(), series: vec![(String::new(), &t[..], g("wheel[0].omega"))] },
        Panel { y_label: "axle fore-aft (mm)".into(), series: vec![(String::new(), &t[..], scale(g("axle.fore_aft_deflection"), 1e3))] },
    ];
    let stem = dir.join("time_history");
    plot::panels(&stem, &format!("Drop test — gear.{leg}"), "time (s)", &panels, (1000, 1200))?;
    let s = &r.summary[0];
    let stroke = g("oleo.stroke");
    let title = format!(
        "Load–stroke — absorbed {:.1} kJ, strut efficiency {:.1} %, gear efficiency {:.1} %",
        s.strut_energy * 1e-3,
        s.strut_efficiency * 100.0,
        s.gear_efficiency * 100.0
    );
    let ls = vec![Panel {
        y_label: "load (kN)".into(),
        series: vec![
            ("vertical ground load".into(), &stroke[..], scale(g("vertical_load"), 1e-3)),
            ("strut force".into(), &stroke[..], scale(g("oleo.force"), 1e-3)),
        ],
    }];
    let stem2 = dir.join("load_stroke");
    plot::panels(&stem2, &title, "oleo closure (m)", &ls, (1000, 700))?;
    Ok(vec![stem.with_extension("png"), stem.with_extension("svg"), stem2.with_extension("png"), stem2.with_extension("svg")])
}
