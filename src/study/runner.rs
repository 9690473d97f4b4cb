//! The case runner: cases of one shard in batches, each batch in parallel on rayon and
//! gathered back in case order, each batch written as one Parquet part. Failures — a
//! case whose inputs fail validation, that diverges, or that panics — are rows with their
//! status and reason; the study goes on.

use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::dataset::{part_path, schema, write_part, Cell, Column, ColumnKind};
use super::spec::{MetricSpec, ParamKind, ParamValue, Study, StudyError};
use crate::output::manifest::{utc_now, write_atomic};
use crate::output::OutputError;
use crate::record::Reduce;
use crate::scenario::{run_metrics, RunError, RunStatus};

/// Shard `index` of `count` takes a contiguous range of case ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

/// A shard that cannot be worked out from the command line or the scheduler's variables.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ShardError {
    #[error("--shard {spec}: expected i/N, e.g. 0/4")]
    Format { spec: String },
    #[error("--shard {spec}: `{part}` is not a number")]
    NotANumber { spec: String, part: String },
    #[error("--shard {spec}: needs 0 ≤ i < N")]
    OutOfRange { spec: String },
    #[error("{var}={value} is not a whole number")]
    BadVariable { var: String, value: String },
    #[error("{var} is set but the shard count is not: pass --shard-count N")]
    NoCount { var: &'static str },
    #[error("{var} = {index} is not below the shard count {count}")]
    IndexPastCount { var: &'static str, index: usize, count: usize },
}

impl Shard {
    /// Parses "i/N".
    pub fn parse(s: &str) -> Result<Shard, ShardError> {
        let (i, n) = s.split_once('/').ok_or_else(|| ShardError::Format { spec: s.into() })?;
        let num = |part: &str| part.trim().parse::<usize>().map_err(|_| ShardError::NotANumber { spec: s.into(), part: part.into() });
        let (index, count) = (num(i)?, num(n)?);
        if count == 0 || index >= count {
            return Err(ShardError::OutOfRange { spec: s.into() });
        }
        Ok(Shard { index, count })
    }

    /// The shard given by the batch scheduler running this task, if any: Slurm job arrays
    /// (`SLURM_ARRAY_TASK_ID`, with `SLURM_ARRAY_TASK_COUNT`, minus `SLURM_ARRAY_TASK_MIN`
    /// when the array does not start at 0), Kubernetes Indexed Jobs
    /// (`JOB_COMPLETION_INDEX`) and AWS Batch array jobs (`AWS_BATCH_JOB_ARRAY_INDEX`), the
    /// latter two with the count given (`--shard-count`, or `GEARSIM_SHARD_COUNT`).
    pub fn from_env(get: impl Fn(&str) -> Option<String>, count: Option<usize>) -> Result<Option<Shard>, ShardError> {
        let num = |k: &str| -> Result<Option<usize>, ShardError> {
            match get(k) {
                None => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| ShardError::BadVariable { var: k.into(), value: v }),
            }
        };
        let count = match count {
            Some(c) => Some(c),
            None => num("GEARSIM_SHARD_COUNT")?,
        };
        let make = |index: usize, count: Option<usize>, var: &'static str| -> Result<Option<Shard>, ShardError> {
            let count = count.ok_or(ShardError::NoCount { var })?;
            if index >= count {
                return Err(ShardError::IndexPastCount { var, index, count });
            }
            Ok(Some(Shard { index, count }))
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let c = count.or(num("SLURM_ARRAY_TASK_COUNT")?);
            return make(id.saturating_sub(min), c, "SLURM_ARRAY_TASK_ID");
        }
        if let Some(id) = num("JOB_COMPLETION_INDEX")? {
            return make(id, count, "JOB_COMPLETION_INDEX");
        }
        if let Some(id) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
            return make(id, count, "AWS_BATCH_JOB_ARRAY_INDEX");
        }
        Ok(None)
    }

    pub fn range(&self, total: u64) -> Range<u64> {
        let (i, n) = (self.index as u64, self.count as u64);
        (total * i / n)..(total * (i + 1) / n)
    }
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Worker threads (all cores when None).
    pub threads: Option<usize>,
    pub shard: Shard,
    pub resume: bool,
    /// Set (by Ctrl-C, say) to stop: no new batch starts, unfinished batches are dropped,
    /// finished ones kept.
    pub cancel: Arc<AtomicBool>,
}

impl RunOptions {
    /// One shard of one, all cores, no resume, into `out`.
    pub fn new(out: PathBuf) -> Self {
        Self { out, threads: None, shard: Shard::default(), resume: false, cancel: Arc::new(AtomicBool::new(false)) }
    }
}

/// Sees a study's progress (a progress bar, a log); called from worker threads.
pub trait StudyObserver: Sync {
    /// Before the first case, with the number of cases in the shard.
    fn start(&self, _cases: u64) {}
    /// After each case (or each resumed batch, `count` cases at once), with the number
    /// of failed cases so far.
    fn done(&self, _count: u64, _failed_so_far: u64) {}
    fn finish(&self) {}
}

/// Observes nothing.
pub struct Unobserved;
impl StudyObserver for Unobserved {}

/// What a run did.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RunReport {
    pub cases_in_shard: u64,
    pub ran: u64,
    pub resumed: u64,
    pub failed: u64,
    pub parts_written: usize,
    pub stopped: bool,
    pub wall_time_s: f64,
}

/// The columns of the case table, in order.
pub fn columns(study: &Study) -> Result<Vec<Column>, StudyError> {
    let mut c = vec![Column { name: "case_id".into(), unit: String::new(), kind: ColumnKind::Id }];
    for p in &study.params {
        let kind = match p.kind {
            ParamKind::Number { .. } => ColumnKind::Float,
            ParamKind::File { .. } => ColumnKind::Text,
        };
        c.push(Column { name: p.name.clone(), unit: p.unit.clone(), kind });
    }
    // The base configuration fixes the legs and channels; parameters only change values.
    let cfg = study.base.build(&study.base_overrides)?;
    c.extend(metric_columns(&cfg, &study.file.metrics, &study.path)?);
    for m in &study.file.modal_metrics {
        c.push(Column { name: m.name.clone(), unit: "-".into(), kind: ColumnKind::Float });
    }
    for n in ["status", "message"] {
        c.push(Column { name: n.into(), unit: String::new(), kind: ColumnKind::Text });
    }
    c.push(Column { name: "wall_time_s".into(), unit: "s".into(), kind: ColumnKind::Float });
    let mut seen = std::collections::HashSet::new();
    for col in &c {
        if !seen.insert(col.name.clone()) {
            return Err(StudyError::Invalid {
                file: study.path.clone(),
                field: "parameters/metrics".into(),
                value: format!("\"{}\"", col.name),
                rule: "names a column twice".into(),
            });
        }
    }
    Ok(c)
}

/// The metric columns a case of configuration `cfg` produces: the scenario's metrics (for
/// the drop test, every leg's `<leg>_<metric>`), then the generic reducers of `metrics`
/// (declared in `file`).
pub fn metric_columns(cfg: &crate::config::Config, metrics: &[MetricSpec], file: &Path) -> Result<Vec<Column>, StudyError> {
    let mut c = Vec::new();
    let sys = crate::scenario::run::assemble(cfg).map_err(|e| StudyError::Invalid {
        file: file.to_path_buf(),
        field: "config".into(),
        value: cfg.path.display().to_string(),
        rule: e.to_string(),
    })?;
    for (name, unit) in cfg.scenario.metric_catalogue(&sys) {
        c.push(Column { name, unit: unit.into(), kind: ColumnKind::Float });
    }
    for (i, m) in metrics.iter().enumerate() {
        let ch = sys.channel_index(&m.channel).ok_or_else(|| StudyError::Invalid {
            file: file.to_path_buf(),
            field: format!("metrics[{i}].channel"),
            value: format!("\"{}\"", m.channel),
            rule: format!("is not an output channel (list them with `gearsim channels {}`)", cfg.path.display()),
        })?;
        c.push(Column { name: m.name.clone(), unit: m.reduce.unit(sys.channels()[ch].unit), kind: ColumnKind::Float });
    }
    Ok(c)
}

/// Why a case gave no metrics.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CaseError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error("panicked: {0}")]
    Panic(String),
}

/// Simulates one checked configuration into its metric values (in [`metric_columns`]
/// order) and run status; a panic is caught and returned as an error like any other.
pub fn evaluate(
    cfg: &crate::config::Config,
    reducers: &[(String, Reduce)],
    cache: &crate::system::ComponentCache,
) -> Result<(RunStatus, Vec<f64>), CaseError> {
    let run = || -> Result<(RunStatus, Vec<f64>), RunError> {
        let model = crate::scenario::run::assemble_cached(cfg, Some(cache))?;
        let (outcome, m) = run_metrics(cfg, &model, reducers)?;
        Ok((outcome.status, m))
    };
    match catch_unwind(AssertUnwindSafe(run)) {
        Ok(r) => r.map_err(CaseError::from),
        Err(p) => Err(CaseError::Panic(panic_message(p.as_ref()))),
    }
}

/// The modal metrics of a configured case, one linearisation per point they ask for (the
/// study engine's and the optimiser's), or why it could not be linearised.
pub fn modal_values(cfg: &crate::config::Config, modal: &[super::spec::ModalMetricSpec]) -> Result<Vec<f64>, String> {
    let mut points: Vec<Option<f64>> = modal.iter().map(|s| s.at).collect();
    points.dedup();
    let mut lins = Vec::new();
    for at in points {
        let lin = catch_unwind(AssertUnwindSafe(|| crate::scenario::linearise::linearise_case(cfg, at, &[])))
            .map_err(|p| format!("linearisation panicked: {}", panic_message(p.as_ref())))?
            .map_err(|e| e.to_string())?;
        lins.push((at, lin));
    }
    Ok(modal.iter().map(|s| s.value(&lins.iter().find(|(a, _)| *a == s.at).expect("linearised").1.modes)).collect())
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "panic".into())
}

/// The parameter values of case `case` as table cells: numbers, or a file parameter's
/// file name.
pub fn param_cells(study: &Study, case: u64) -> Vec<Cell> {
    study
        .params
        .iter()
        .zip(study.case_values(case))
        .map(|(p, v)| match (&p.kind, v) {
            (_, ParamValue::Number(x)) => Cell::Float(x),
            (ParamKind::File { names, .. }, ParamValue::File(i)) => Cell::Text(names[i].clone()),
            (ParamKind::Number { .. }, ParamValue::File(_)) => unreachable!("numbers have no files"),
        })
        .collect()
}

/// Runs one case into its row, taking built components from `cache` when it has them.
pub fn run_case(study: &Study, case: u64, n_metrics: usize, cache: &crate::system::ComponentCache) -> Vec<Cell> {
    let start = Instant::now();
    let reducers: Vec<(String, Reduce)> = study.file.metrics.iter().map(|m| (m.channel.clone(), m.reduce)).collect();
    let mut row = vec![Cell::Id(case)];
    row.extend(param_cells(study, case));
    let modal = &study.file.modal_metrics;
    let result = match catch_unwind(AssertUnwindSafe(|| study.case_config(case))) {
        Ok(Ok(cfg)) => evaluate(&cfg, &reducers, cache).map_err(|e| ("error".to_string(), e.to_string())).and_then(|(status, mut m)| {
            m.extend(modal_values(&cfg, modal).map_err(|e| ("error".to_string(), e))?);
            Ok((status, m))
        }),
        Ok(Err(e)) => Err(("invalid".to_string(), e.problems().iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; "))),
        Err(p) => Err(("error".to_string(), format!("panicked: {}", panic_message(p.as_ref())))),
    };
    let (status, message, metrics) = match result {
        Ok((RunStatus::Completed, m)) => ("ok".to_string(), String::new(), m),
        Ok((RunStatus::Diverged { time, reason }, m)) => ("diverged".to_string(), format!("at t = {time:.4} s: {reason}"), m),
        Ok((RunStatus::Cancelled { time }, m)) => ("error".to_string(), format!("cancelled at t = {time:.4} s"), m),
        Err((status, message)) => (status, message, vec![f64::NAN; n_metrics]),
    };
    row.extend(metrics.into_iter().map(Cell::Float));
    row.push(Cell::Text(status));
    row.push(Cell::Text(message));
    row.push(Cell::Float(start.elapsed().as_secs_f64()));
    row
}

/// The manifest of one shard's run.
#[derive(Serialize)]
struct ShardManifest<'a> {
    gearsim_version: &'static str,
    study: String,
    study_text: &'a str,
    base_configuration: String,
    configuration_files: Vec<(String, String)>,
    seed: u64,
    cases: u64,
    design: Vec<String>,
    /// `gearsim study plan`'s lines: each block's rows and parameters, and the total.
    plan: Vec<String>,
    shard: Shard,
    batch_size: usize,
    threads: usize,
    started_utc: String,
    finished_utc: String,
    report: &'a RunReport,
    columns: Vec<(String, String)>,
}

/// Runs the cases of one shard into `opts.out`. Never fails because a case failed.
pub fn run(study: &Study, opts: &RunOptions, observer: &dyn StudyObserver) -> Result<RunReport, StudyError> {
    let started = utc_now();
    let t0 = Instant::now();
    let cols = columns(study)?;
    let n_metrics = cols.len() - 1 - study.params.len() - 3;
    let sch = schema(&cols, &format!("gearsim {}", crate::version()));
    let total = study.cases();
    let range = opts.shard.range(total);
    let shard_dir = super::dataset::cases_dir(&opts.out).join(format!("shard={}", opts.shard.index));
    if !opts.resume && shard_dir.exists() && std::fs::read_dir(&shard_dir).map(|mut d| d.next().is_some()).unwrap_or(false) {
        return Err(StudyError::Invalid {
            file: study.path.clone(),
            field: "--out".into(),
            value: shard_dir.display().to_string(),
            rule: "already holds parts of an earlier run: pass --resume to finish it, or remove the folder".into(),
        });
    }
    std::fs::create_dir_all(&shard_dir)
        .map_err(|e| StudyError::Config(crate::config::ConfigError::Io { file: shard_dir.clone(), message: e.to_string() }))?;
    let threads = opts.threads.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    observer.start(range.end - range.start);
    let failed = AtomicU64::new(0);
    let mut report = RunReport { cases_in_shard: range.end - range.start, ..Default::default() };
    let stop = &*opts.cancel;
    let cache = crate::system::ComponentCache::default();
    let batch = study.file.batch_size as u64;
    let mut start = range.start;
    let mut b = 0usize;
    let result: Result<(), OutputError> = (|| {
        while start < range.end {
            let end = (start + batch).min(range.end);
            let path = part_path(&opts.out, opts.shard.index, b);
            if opts.resume && path.exists() {
                report.resumed += end - start;
                observer.done(end - start, failed.load(Ordering::Relaxed));
            } else {
                if stop.load(Ordering::Relaxed) {
                    report.stopped = true;
                    break;
                }
                let rows: Vec<Option<Vec<Cell>>> = pool.install(|| {
                    (start..end)
                        .into_par_iter()
                        .map(|c| {
                            if stop.load(Ordering::Relaxed) {
                                return None;
                            }
                            let row = run_case(study, c, n_metrics, &cache);
                            let f = if !matches!(&row[row.len() - 3], Cell::Text(s) if s == "ok") {
                                failed.fetch_add(1, Ordering::Relaxed) + 1
                            } else {
                                failed.load(Ordering::Relaxed)
                            };
                            observer.done(1, f);
                            Some(row)
                        })
                        .collect()
                });
                if rows.iter().any(|r| r.is_none()) {
                    report.stopped = true;
                    break;
                }
                let rows: Vec<Vec<Cell>> = rows.into_iter().map(|r| r.expect("checked")).collect();
                write_part(&path, &sch, &cols, &rows)?;
                report.ran += end - start;
                report.parts_written += 1;
            }
            start = end;
            b += 1;
        }
        Ok(())
    })();
    observer.finish();
    result.map_err(|e| StudyError::Io { file: opts.out.clone(), message: e.to_string() })?;
    report.failed = failed.load(Ordering::Relaxed);
    report.wall_time_s = t0.elapsed().as_secs_f64();
    let manifest = ShardManifest {
        gearsim_version: crate::version(),
        study: study.path.display().to_string(),
        study_text: &study.text,
        base_configuration: study.base.path.display().to_string(),
        configuration_files: study.base.files().iter().map(|(p, t)| (p.display().to_string(), t.clone())).collect(),
        seed: study.file.seed,
        cases: total,
        design: study
            .design
            .blocks
            .iter()
            .map(|b| format!("{:?} over {:?}", b.kind_name(), b.params.iter().map(|&i| study.params[i].name.as_str()).collect::<Vec<_>>()))
            .collect(),
        plan: super::describe_plan(study),
        shard: opts.shard,
        batch_size: study.file.batch_size,
        threads,
        started_utc: started,
        finished_utc: utc_now(),
        report: &report,
        columns: cols.iter().map(|c| (c.name.clone(), c.unit.clone())).collect(),
    };
    let mp = opts.out.join(format!("manifest-shard-{}-of-{}.json", opts.shard.index, opts.shard.count));
    write_atomic(&mp, serde_json::to_string_pretty(&manifest).expect("serialisable").as_bytes())
        .map_err(|e| StudyError::Io { file: mp.clone(), message: e.to_string() })?;
    Ok(report)
}

/// The total case count recorded in a results folder's manifests.
pub fn recorded_cases(dir: &Path) -> Result<u64, StudyError> {
    let io = |file: &Path, message: String| StudyError::Io { file: file.to_path_buf(), message };
    let rd = std::fs::read_dir(dir).map_err(|e| io(dir, e.to_string()))?;
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("manifest-shard-") && name.ends_with(".json") {
            let path = e.path();
            let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e.to_string()))?;
            let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| io(&path, e.to_string()))?;
            return v["cases"].as_u64().ok_or_else(|| io(&path, "no case count".into()));
        }
    }
    Err(io(dir, "no manifest-shard-*.json: is this a study results folder?".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cases() {
        let total = 1003;
        let mut all = Vec::new();
        for i in 0..3 {
            all.extend(Shard { index: i, count: 3 }.range(total));
        }
        assert_eq!(all, (0..total).collect::<Vec<_>>());
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        assert!(Shard::parse("5/5").is_err() && Shard::parse("x").is_err());
    }

    /// The scheduler's index variables give the shard; a missing count is an error.
    #[test]
    fn shard_from_scheduler_environment() {
        let env = |pairs: &'static [(&'static str, &'static str)]| move |k: &str| pairs.iter().find(|p| p.0 == k).map(|p| p.1.to_string());
        assert_eq!(
            Shard::from_env(env(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "8")]), None).unwrap(),
            Some(Shard { index: 3, count: 8 })
        );
        assert_eq!(
            Shard::from_env(env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_COUNT", "8")]), None)
                .unwrap(),
            Some(Shard { index: 3, count: 8 })
        );
        assert_eq!(Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "1")]), Some(4)).unwrap(), Some(Shard { index: 1, count: 4 }));
        assert_eq!(
            Shard::from_env(env(&[("AWS_BATCH_JOB_ARRAY_INDEX", "0"), ("GEARSIM_SHARD_COUNT", "2")]), None).unwrap(),
            Some(Shard { index: 0, count: 2 })
        );
        assert!(Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "1")]), None).is_err());
        assert_eq!(Shard::from_env(env(&[]), None).unwrap(), None);
    }
}
