//! `gearsim._gearsim`: the compiled half of the Python package. It runs cases, studies
//! and optimisations with the GIL released, hands time histories to Python as Arrow
//! record batches through the Arrow PyCapsule interface (`__arrow_c_stream__`: pyarrow,
//! polars and DuckDB take them without a copy), reports study progress to a callback,
//! and stops a study cleanly on Ctrl-C (the finished batches stay; `resume=True` goes on).
//!
//! Errors in the inputs are raised as `gearsim.ConfigError` (defined in Python, in
//! `gearsim/_errors.py`) carrying each problem's file, field, value and rule.

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use arrow_array::{ArrayRef, Float64Array, RecordBatch, RecordBatchIterator};
use arrow_schema::{DataType, Field, Schema};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyCapsule, PyList};

use gearsim::config::ConfigError;
use gearsim::study::{runner, RunOptions, Shard, StudyError, StudyObserver};

/// One problem as the Python exception carries it.
fn problem(py: Python<'_>, file: &str, field: &str, value: &str, rule: &str) -> PyResult<Py<PyAny>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("file", file)?;
    d.set_item("field", field)?;
    d.set_item("value", value)?;
    d.set_item("rule", rule)?;
    Ok(d.into_any().unbind())
}

/// `gearsim.ConfigError(message, problems)`.
fn raise_config(py: Python<'_>, message: String, problems: Vec<Py<PyAny>>) -> PyErr {
    let make = || -> PyResult<PyErr> {
        let cls = py.import("gearsim._errors")?.getattr("ConfigError")?;
        let obj = cls.call1((message.clone(), PyList::new(py, problems)?))?;
        Ok(PyErr::from_value(obj))
    };
    make().unwrap_or_else(|e| e)
}

/// A problem's (file, field, value, rule).
type Problem = (String, String, String, String);

fn config_problem(p: &ConfigError) -> Problem {
    match p {
        ConfigError::Io { file, message } => {
            (file.display().to_string(), String::new(), String::new(), format!("cannot be read: {message}"))
        }
        ConfigError::Syntax { file, message } => {
            (file.display().to_string(), String::new(), String::new(), format!("is not valid TOML: {message}"))
        }
        ConfigError::Field { file, field, message } => (file.display().to_string(), field.clone(), String::new(), message.clone()),
        ConfigError::Invalid { file, field, value, rule } => (file.display().to_string(), field.clone(), value.clone(), rule.clone()),
        ConfigError::Override { spec, message } => ("set".to_string(), spec.clone(), String::new(), message.clone()),
        other => (String::new(), String::new(), String::new(), other.to_string()),
    }
}

/// The problems of a study (or optimisation problem) error.
fn study_problems(e: &StudyError, out: &mut Vec<Problem>) {
    match e {
        StudyError::Invalid { file, field, value, rule } => {
            out.push((file.display().to_string(), field.clone(), value.clone(), rule.clone()))
        }
        StudyError::Field { file, field, message } => out.push((file.display().to_string(), field.clone(), String::new(), message.clone())),
        StudyError::Io { file, message } => {
            out.push((file.display().to_string(), String::new(), String::new(), format!("cannot be read: {message}")))
        }
        StudyError::Many(v) => v.iter().for_each(|x| study_problems(x, out)),
        StudyError::Config(c) => out.extend(c.problems().into_iter().map(config_problem)),
    }
}

fn raise_problems(py: Python<'_>, message: String, problems: Vec<Problem>) -> PyErr {
    let mut ps = Vec::new();
    for (file, field, value, rule) in problems {
        match problem(py, &file, &field, &value, &rule) {
            Ok(d) => ps.push(d),
            Err(e) => return e,
        }
    }
    raise_config(py, message, ps)
}

fn config_error(py: Python<'_>, e: &ConfigError) -> PyErr {
    raise_problems(py, e.to_string(), e.problems().into_iter().map(config_problem).collect())
}

/// A study or problem file that does not load: every problem (an unreadable file among
/// them) as ConfigError.
fn input_error(py: Python<'_>, e: &StudyError) -> PyErr {
    let mut ps = Vec::new();
    study_problems(e, &mut ps);
    raise_problems(py, e.to_string(), ps)
}

/// A study that fails while running: bad input as ConfigError, a failed write as
/// RuntimeError.
fn study_error(py: Python<'_>, e: &StudyError) -> PyErr {
    match e {
        StudyError::Io { .. } => PyRuntimeError::new_err(e.to_string()),
        _ => input_error(py, e),
    }
}

/// A time history as one Arrow record batch; `__arrow_c_stream__` exports it.
#[pyclass(module = "gearsim._gearsim", frozen)]
struct TimeHistory {
    batch: RecordBatch,
}

/// The exported stream, moved into the capsule (its release callback frees it). The
/// consumer reads the C struct at the capsule's pointer, hence transparent.
#[repr(transparent)]
#[allow(dead_code)] // read through the capsule pointer, not by name
struct Stream(FFI_ArrowArrayStream);
// SAFETY: the stream owns its record batches (Arc'd Arrow buffers, which are Send); the
// raw pointers in the C struct point at its own private data.
unsafe impl Send for Stream {}

#[pymethods]
impl TimeHistory {
    /// The Arrow PyCapsule stream interface: one record batch, its buffers shared.
    #[pyo3(signature = (requested_schema=None))]
    fn __arrow_c_stream__<'py>(&self, py: Python<'py>, requested_schema: Option<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyCapsule>> {
        let _ = requested_schema; // the schema is fixed: float64 columns
        let reader = RecordBatchIterator::new(vec![Ok(self.batch.clone())], self.batch.schema());
        let stream = Stream(FFI_ArrowArrayStream::new(Box::new(reader)));
        // The capsule owns the stream struct; a consumer moves it out (setting its
        // release to null), and dropping what is left releases nothing twice.
        let name = CString::new("arrow_array_stream").expect("no NUL");
        PyCapsule::new_with_destructor(py, stream, Some(name), |s, _| drop(s))
    }

    #[getter]
    fn num_rows(&self) -> usize {
        self.batch.num_rows()
    }

    #[getter]
    fn column_names(&self) -> Vec<String> {
        self.batch.schema().fields().iter().map(|f| f.name().clone()).collect()
    }

    /// Units by column name (SI; "-" for dimensionless).
    #[getter]
    fn units(&self) -> Vec<(String, String)> {
        self.batch.schema().fields().iter().map(|f| (f.name().clone(), f.metadata().get("unit").cloned().unwrap_or_default())).collect()
    }

    fn __len__(&self) -> usize {
        self.batch.num_rows()
    }

    fn __repr__(&self) -> String {
        format!("TimeHistory({} rows × {} channels)", self.batch.num_rows(), self.batch.num_columns())
    }
}

/// Stops a run when Python asks (Ctrl-C), checked every few hundred steps.
struct Interruptible {
    stop: Arc<AtomicBool>,
}

impl gearsim::scenario::driver::Observer for Interruptible {
    fn progress(&mut self, _t: f64, _t_end: f64) -> bool {
        !self.stop.load(Ordering::Relaxed)
    }
}

/// Runs `work` on a thread of its own with the GIL released, checking every 100 ms for
/// Ctrl-C (setting `stop`) and calling `tick` (which may raise, stopping too). Returns the
/// work's result and the Python error that stopped it, if any.
fn supervised<T: Send>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send,
    mut tick: impl FnMut(Python<'_>) -> PyResult<()> + Send,
) -> (T, Option<PyErr>) {
    py.detach(|| {
        std::thread::scope(|s| {
            let handle = s.spawn(work);
            let mut raised = None;
            loop {
                let finished = handle.is_finished();
                Python::attach(|py| {
                    if raised.is_none() {
                        if let Err(e) = py.check_signals().and_then(|_| tick(py)) {
                            stop.store(true, Ordering::Relaxed);
                            raised = Some(e);
                        }
                    }
                });
                if finished {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            (handle.join().unwrap_or_else(|p| std::panic::resume_unwind(p)), raised)
        })
    })
}

/// Runs a configuration; returns (TimeHistory, summary JSON, metrics JSON, status JSON).
#[pyfunction]
#[pyo3(signature = (config, overrides))]
fn run(py: Python<'_>, config: PathBuf, overrides: Vec<String>) -> PyResult<(TimeHistory, String, String, String)> {
    let cfg = gearsim::config::load(&config, &overrides).map_err(|e| config_error(py, &e))?;
    let stop = Arc::new(AtomicBool::new(false));
    let obs_stop = stop.clone();
    let (result, raised) = supervised(
        py,
        &stop,
        move || {
            let mut history = gearsim::record::History::new(cfg.output.every);
            let r = gearsim::scenario::run_case(&cfg, Some(&mut history), &mut Interruptible { stop: obs_stop });
            r.map(|r| (r, history))
        },
        |_| Ok(()),
    );
    if let Some(e) = raised {
        return Err(e);
    }
    let (r, h) = result.map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", config.display())))?;
    let fields: Vec<Field> = h
        .names
        .iter()
        .zip(&h.units)
        .map(|(n, u)| Field::new(n, DataType::Float64, false).with_metadata([("unit".to_string(), u.to_string())].into()))
        .collect();
    let columns: Vec<ArrayRef> = h.columns.into_iter().map(|c| Arc::new(Float64Array::from(c)) as ArrayRef).collect();
    let schema = Arc::new(Schema::new(fields).with_metadata([("producer".to_string(), format!("gearsim {}", gearsim::version()))].into()));
    let batch = RecordBatch::try_new(schema, columns).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let metrics: serde_json::Map<String, serde_json::Value> =
        r.metrics.iter().map(|m| (m.name.clone(), serde_json::json!(m.value))).collect();
    let status = serde_json::to_string(&r.outcome.status).unwrap_or_else(|_| "null".into());
    Ok((TimeHistory { batch }, r.summary.to_string(), serde_json::Value::Object(metrics).to_string(), status))
}

/// Checks a configuration; raises ConfigError with every problem.
#[pyfunction]
#[pyo3(signature = (config, overrides))]
fn check(py: Python<'_>, config: PathBuf, overrides: Vec<String>) -> PyResult<String> {
    let cfg = gearsim::config::load(&config, &overrides).map_err(|e| config_error(py, &e))?;
    gearsim::scenario::run::assemble(&cfg).map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", config.display())))?;
    Ok(format!("{}: ok ({})", config.display(), cfg.name))
}

/// Study progress counted for the supervising thread.
#[derive(Default)]
struct Counts {
    total: AtomicU64,
    done: AtomicU64,
    failed: AtomicU64,
}

impl StudyObserver for Counts {
    fn start(&self, cases: u64) {
        self.total.store(cases, Ordering::Relaxed);
    }
    fn done(&self, count: u64, failed_so_far: u64) {
        self.done.fetch_add(count, Ordering::Relaxed);
        self.failed.store(failed_so_far, Ordering::Relaxed);
    }
}

/// Loads a study (validating it): its name, case count and plan lines.
#[pyfunction]
fn study_plan(py: Python<'_>, path: PathBuf) -> PyResult<(String, u64, Vec<String>)> {
    let s = gearsim::study::Study::load(&path).map_err(|e| input_error(py, &e))?;
    Ok((s.file.name.clone(), s.cases(), gearsim::study::describe_plan(&s)))
}

/// Runs a study (one shard) into `out`; after a complete run, its envelopes, sensitivity
/// indices, critical histories and, with `report`, its HTML report. `progress(done,
/// total, failed)` is called about ten times a second. Returns the run report as JSON.
#[pyfunction]
#[pyo3(signature = (path, out, threads=None, shard=(0, 1), resume=false, progress=None, report=false))]
#[allow(clippy::too_many_arguments)]
fn study_run(
    py: Python<'_>,
    path: PathBuf,
    out: PathBuf,
    threads: Option<usize>,
    shard: (usize, usize),
    resume: bool,
    progress: Option<Py<PyAny>>,
    report: bool,
) -> PyResult<String> {
    let s = gearsim::study::Study::load(&path).map_err(|e| input_error(py, &e))?;
    if shard.1 == 0 || shard.0 >= shard.1 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!("shard {shard:?}: needs 0 ≤ index < count")));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let opts = RunOptions { out: out.clone(), threads, shard: Shard { index: shard.0, count: shard.1 }, resume, cancel: stop.clone() };
    let counts = Counts::default();
    let last = AtomicU64::new(u64::MAX);
    let (result, raised) = supervised(
        py,
        &stop,
        || {
            // The runner makes its own pool for the cases; this one bounds the
            // post-processing (the critical histories run on the current pool) to
            // `threads` too.
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads.unwrap_or(0))
                .build()
                .map_err(|e| StudyError::Io { file: out.clone(), message: e.to_string() })?;
            pool.install(|| {
                let r = runner::run(&s, &opts, &counts)?;
                if !r.stopped && shard.1 == 1 {
                    gearsim::study::post_process(&s, &out)?;
                    if report {
                        gearsim::report::write(&out, None).map_err(|e| StudyError::Io { file: out.clone(), message: e.to_string() })?;
                    }
                }
                Ok::<_, StudyError>(r)
            })
        },
        |py| {
            if let Some(cb) = &progress {
                let done = counts.done.load(Ordering::Relaxed);
                if done != last.swap(done, Ordering::Relaxed) {
                    cb.call1(py, (done, counts.total.load(Ordering::Relaxed), counts.failed.load(Ordering::Relaxed)))?;
                }
            }
            Ok(())
        },
    );
    let r = result.map_err(|e| study_error(py, &e))?;
    if let Some(e) = raised {
        // Ctrl-C (or the callback raised): the finished batches are written; the study
        // resumes with resume=True.
        if e.is_instance_of::<PyKeyboardInterrupt>(py) {
            return Err(PyKeyboardInterrupt::new_err(format!(
                "study stopped after {} of {} cases; the finished batches are kept in {} — run again with resume=True to finish",
                r.ran + r.resumed,
                r.cases_in_shard,
                out.display()
            )));
        }
        return Err(e);
    }
    Ok(serde_json::to_string(&r).unwrap_or_default())
}

/// Writes the HTML report of a results folder; returns its path.
#[pyfunction]
#[pyo3(signature = (dir, out=None))]
fn report(py: Python<'_>, dir: PathBuf, out: Option<PathBuf>) -> PyResult<PathBuf> {
    py.detach(|| gearsim::report::write(&dir, out.as_deref())).map(|w| w.path).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Runs an optimisation problem into `out`; returns its report as JSON.
#[pyfunction]
#[pyo3(signature = (path, out, threads=None, report=false))]
fn optimize(py: Python<'_>, path: PathBuf, out: PathBuf, threads: Option<usize>, report: bool) -> PyResult<String> {
    let problem = gearsim::optimise::DesignProblem::load(&path).map_err(|e| input_error(py, &e))?;
    let opts = gearsim::optimise::OptimiseOptions { out: out.clone(), threads, progress: None };
    let stop = Arc::new(AtomicBool::new(false));
    let (result, raised) = supervised(
        py,
        &stop,
        || {
            let r = gearsim::optimise::run(&problem, &opts)?;
            if report {
                gearsim::report::write(&out, None).map_err(|e| StudyError::Io { file: out.clone(), message: e.to_string() })?;
            }
            Ok::<_, StudyError>(r)
        },
        |_| Ok(()),
    );
    if let Some(e) = raised {
        return Err(e);
    }
    let r = result.map_err(|e| study_error(py, &e))?;
    Ok(serde_json::to_string(&r).unwrap_or_default())
}

/// The default results folder of a study or problem file: results/<name>.
#[pyfunction]
fn default_out(path: PathBuf) -> PyResult<PathBuf> {
    let text = std::fs::read_to_string(&path).map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))?;
    let v: toml::Value = toml::from_str(&text).map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))?;
    let name = v.get("name").and_then(|n| n.as_str()).unwrap_or_else(|| path.file_stem().and_then(|s| s.to_str()).unwrap_or("study"));
    Ok(Path::new("results").join(name))
}

#[pymodule]
fn _gearsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", gearsim::version())?;
    m.add_class::<TimeHistory>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(study_plan, m)?)?;
    m.add_function(wrap_pyfunction!(study_run, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(default_out, m)?)?;
    Ok(())
}
