//! The `gearsim` command: parses arguments, calls the library, maps errors to exit codes.
//! It is the only place that prints, shows progress or handles signals.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Context;
use clap::{Parser, Subcommand};

/// Landing-gear dynamics simulator.
///
/// Components (oleo, tyre, wheel, leg, brake, brake hydraulics, steering, anti-skid,
/// aircraft, runway) are TOML files under studies/components/; a configuration in studies/configs/
/// links them into a system and names the scenario. Units are SI throughout; axes are x
/// forward, y right, z down; stroke is positive in compression and drag positive aft.
///
/// Scenarios ([scenario] kind): drop_test (a single-leg mass on one leg), braking (a leg
/// on a carriage, or a dynamometer wheel on its flywheel, braked to rest), steering_rig (a
/// steered leg on a road at speed, kicked in yaw: shimmy damping), taxi (a whole aircraft
/// at a held speed steered into a steady turn, CS/FAR 25.495; pivoting on locked brakes,
/// 25.503; rolling over a rough runway, 25.491 — a 3-DOF aircraft rolls straight only),
/// touchdown and rollout (a whole aircraft,
/// trimmed in the approach or on the ground; braked legs stop it), takeoff (ground roll,
/// rotation at V_R, lift-off and the screen; with reject_speed a rejected take-off to a
/// stop). Airframes (the
/// aircraft file's kind): drop_mass, longitudinal (3-DOF), five_dof (roll locked, for
/// ground handling), rigid_body (6-DOF), each whole aircraft optionally flexible with
/// [[modes]].
///
/// A configuration's sections: `name` and `description`; `aircraft` and `runway` (their
/// component files); `[gear.<leg>]` for each leg (`attachment`, `oleo`, `structure` — a
/// lumped leg's stiffnesses, or its tubes, torque link and stays as `[beam]` —, `tyre`
/// or `[gear.<leg>.tyre_at]`, `wheel`, `wheel_count`, and where fitted `brake`,
/// `brake_hydraulics`, `steering`, `bogie`; `mirror_of` copies another leg mirrored);
/// `[scenario]` (its `kind` and that scenario's settings); `[solver]` (`method` = dopri5,
/// the default, auto, rosenbrock or rk4, with `rtol`, `atol`, `step`, `rows_per_step`,
/// `max_steps`); `[output]` (`every`, `channels`, `plots`); `[[events]]` (an input set,
/// ramped or swept at a time, distance, speed, contact or pitch); `[antiskid]` (the law of
/// every braked leg) and `[autobrake]`; `[strut_friction]` (`law` = regularised or stick,
/// `stick_time`) for every leg's oleo. `gearsim check` validates one, `gearsim channels`
/// lists its outputs.
///
/// Exit codes: 0 success; 1 an error (a file that cannot be written, say); 2 invalid
/// input (every problem is listed with its file, field, value and rule); 3 a study case
/// failed (with --fail-on-case-error); 4 a study dataset is incomplete; 5 a single run
/// diverged (its results are still written, up to the divergence); 130 interrupted.
#[derive(Parser)]
#[command(name = "gearsim", version = gearsim::version(), about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a configuration: trim, integrate, write results/<name>/ (time history as
    /// Parquet, summary.json, manifest.json, PNG and SVG plots). A run that diverges
    /// writes what it has and exits with code 5; Ctrl-C stops it (code 130).
    Run {
        /// Configuration file, e.g. studies/configs/main_gear_drop_3p05_spinup.toml or
        /// studies/configs/single_aisle_touchdown_3p05.toml. Its [scenario] kind is one of
        /// drop_test, braking, steering_rig, shaker, touchdown, rollout, taxi, takeoff (with
        /// reject_speed a rejected take-off, with engine_failure_speed a VMCG case)
        config: PathBuf,
        /// Results folder (default: results/<configuration name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a value by dotted path, e.g. --set gear.main.oleo.discharge_coefficient=0.72
        /// (a path starting oleo., tyre., wheel. or structure. applies to every leg; a path
        /// under one leg does not reach the leg that mirrors it, and a note says so; setting
        /// scenario.speed_over_stall takes the file's scenario.forward_speed out, and the other
        /// way round). Repeatable.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Check a configuration and every file it names, without running anything.
    /// Reports every problem with its file, field, value and rule; exit code 2 if any.
    Check {
        /// Configuration file, e.g. studies/configs/main_gear_drop_3p05_spinup.toml
        config: PathBuf,
        /// Override a value by dotted path before the command, as for `gearsim run`, e.g.
        /// --set gear.main.oleo.discharge_coefficient=0.72. Repeatable.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
    },
    /// List every output channel of a configuration with its unit.
    Channels {
        /// Configuration file, e.g. studies/configs/main_gear_drop_3p05_spinup.toml
        config: PathBuf,
        /// Override a value by dotted path before the command, as for `gearsim run`, e.g.
        /// --set gear.main.oleo.discharge_coefficient=0.72. Repeatable.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
    },
    /// Linearise a configuration about its trimmed initial state (or the state it reaches
    /// at --at TIME): the state-space matrices A, B, C, D by central differences, and the
    /// modes with their natural and damped frequencies, damping ratios and the states
    /// taking part. Prints the modes; writes results/<name>/linearisation/
    /// (linearisation.json, modes.parquet).
    Linearise {
        /// Configuration file, e.g. studies/configs/main_gear_drop_3p05_spinup.toml
        config: PathBuf,
        /// Time (s) of the point, integrated from the trimmed start; 0: the trim itself.
        #[arg(long, conflicts_with = "trim")]
        at: Option<f64>,
        /// About the trimmed start (the default).
        #[arg(long)]
        trim: bool,
        /// Output channels for C and D (repeat the option).
        #[arg(long = "channel", value_name = "NAME")]
        channels: Vec<String>,
        /// Results folder (default results/<name>/linearisation).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a value by dotted path before the command, as for `gearsim run`, e.g.
        /// --set gear.main.oleo.discharge_coefficient=0.72. Repeatable.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
    },
    /// Parametric studies: sweeps, Monte Carlo and sensitivity over a configuration.
    #[command(subcommand)]
    Study(StudyCommand),
    /// Tune design variables (any numeric value by dotted path: orifice areas, a metering-pin
    /// profile, gas pre-charge, damper coefficients) to minimise a metric over load cases
    /// (minimax or weighted sum) under constraints, by trust-region SQP with clarabel QPs.
    /// Writes results/<problem>/: history.parquet, <component>_optimised.toml ready to use,
    /// before_after.png/.svg, recheck.toml and its study-engine re-run, manifest.json.
    #[command(alias = "optimise")]
    Optimize {
        /// Problem file, e.g. studies/oleo_tune.toml
        problem: PathBuf,
        /// Results folder (default: results/<problem name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads for the load cases and finite differences (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Check the problem file and exit.
        #[arg(long)]
        check: bool,
        /// No per-iteration progress or summary.
        #[arg(long, short)]
        quiet: bool,
        /// Also write the results folder's HTML report (report.html; see `gearsim report`).
        #[arg(long)]
        report: bool,
    },
    /// Write a self-contained HTML report of a results folder — a study's (its design and
    /// provenance, the envelope with each critical case and its time histories, grouped
    /// envelopes, a histogram of every metric and scatter plots against every parameter,
    /// Sobol' indices, failed cases), an optimisation's (convergence, baseline against
    /// optimum, constraint margins) or a single run's (summary and figures). One HTML
    /// file with inline SVG plots and no network fetches: it opens offline and can be
    /// attached to a report. Large studies are binned and sampled, never drawn point by
    /// point.
    Report {
        /// A results folder: results/<study>, results/<problem> or results/<configuration>.
        dir: PathBuf,
        /// The HTML file to write (default: DIR/report.html).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum StudyCommand {
    /// Check a study file, its base configuration and a sample of its cases.
    Check {
        /// Study file, e.g. studies/drop_envelope.toml
        study: PathBuf,
    },
    /// Print how many cases the study has and what they vary, without running them.
    Plan {
        /// Study file, e.g. studies/drop_envelope.toml
        study: PathBuf,
    },
    /// Run the cases in parallel into results/<study>/ (a hive-partitioned Parquet dataset
    /// cases/shard=K/part-*.parquet, one row per case), then write the envelopes, sensitivity
    /// indices and critical-case time histories. Ctrl-C stops after the running cases,
    /// keeping every finished batch; --resume finishes an interrupted run.
    Run {
        /// Study file, e.g. studies/drop_envelope.toml
        study: PathBuf,
        /// Results folder (default: results/<study name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Run shard i of N (contiguous case ranges), e.g. --shard 3/8. Without it, the
        /// index is read from SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX or
        /// AWS_BATCH_JOB_ARRAY_INDEX when set.
        #[arg(long, value_name = "i/N")]
        shard: Option<String>,
        /// The shard count for schedulers whose index variable does not carry it
        /// (Kubernetes Indexed Jobs, AWS Batch); also GEARSIM_SHARD_COUNT.
        #[arg(long)]
        shard_count: Option<usize>,
        /// Finish an interrupted run: batches already written are kept, not recomputed.
        #[arg(long)]
        resume: bool,
        /// Exit with code 3 if any case failed (by default failures are rows, exit 0).
        #[arg(long)]
        fail_on_case_error: bool,
        /// No progress bar or summary.
        #[arg(long, short)]
        quiet: bool,
        /// Also write the results folder's HTML report (report.html; see `gearsim report`).
        #[arg(long)]
        report: bool,
    },
    /// Check that every case of the plan is in the dataset exactly once (after sharded runs).
    Verify {
        /// The study's results folder, e.g. results/drop_envelope
        dir: PathBuf,
    },
    /// Compute envelopes, sensitivity indices and critical histories of a complete dataset
    /// (after the shards of a sharded run are all in).
    Envelope {
        /// Study file, e.g. studies/drop_envelope.toml
        study: PathBuf,
        /// Results folder holding the dataset; the envelopes are written there too (default:
        /// results/<study name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Exit code for invalid input (configuration errors).
const EXIT_INVALID: u8 = 2;
/// Exit code of a single run that diverged.
const EXIT_DIVERGED: u8 = 5;
/// Exit code after Ctrl-C.
const EXIT_INTERRUPTED: u8 = 130;

/// Prints a line to standard output; a closed pipe (`gearsim … | head`) ends the program
/// quietly with success, as ripgrep does.
macro_rules! say {
    ($($arg:tt)*) => {{
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
        }
    }};
}

/// The Ctrl-C flag, installed once.
fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let f = Arc::new(AtomicBool::new(false));
        let g = f.clone();
        let _ = ctrlc::set_handler(move || g.store(true, Ordering::Relaxed));
        f
    })
    .clone()
}

/// Progress of a single long run on stderr, and Ctrl-C.
struct RunProgress {
    bar: Option<indicatif::ProgressBar>,
    stop: Arc<AtomicBool>,
}

impl gearsim::scenario::driver::Observer for RunProgress {
    fn progress(&mut self, t: f64, t_end: f64) -> bool {
        if self.bar.is_none() && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} simulated {msg}  ETA {eta}")
                    .expect("template"),
            );
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position((1000.0 * t / t_end) as u64);
            b.set_message(format!("{t:.3} of {t_end} s"));
        }
        !self.stop.load(Ordering::Relaxed)
    }
}

/// The study progress bar.
struct StudyBar(indicatif::ProgressBar);

impl gearsim::study::StudyObserver for StudyBar {
    fn start(&self, cases: u64) {
        self.0.set_length(cases);
    }
    fn done(&self, count: u64, failed: u64) {
        self.0.inc(count);
        if failed > 0 {
            self.0.set_message(format!("{failed} failed"));
        }
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            // The chain of causes, each once: the library's messages already embed their
            // sources.
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !msg.contains(&c) {
                    msg = format!("{msg}: {c}");
                }
            }
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}

fn load(config: &Path, overrides: &[String]) -> Result<gearsim::config::Config, ExitCode> {
    let cfg = gearsim::config::load(config, overrides).map_err(|e| {
        let problems = e.problems();
        eprintln!("error: {} has {} problem{}:", config.display(), problems.len(), if problems.len() == 1 { "" } else { "s" });
        for p in problems {
            eprintln!("  {p}");
        }
        ExitCode::from(EXIT_INVALID)
    })?;
    // The overrides parsed as the load did (all of them, since it succeeded).
    let paths: Vec<String> = overrides.iter().filter_map(|o| gearsim::config::parse_override(o).ok()).map(|(p, _)| p).collect();
    for note in gearsim::config::mirror_notes(&cfg.resolved, &paths.iter().map(String::as_str).collect::<Vec<_>>()) {
        eprintln!("note: --set {note}");
    }
    Ok(cfg)
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Check { config, overrides } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let legs: Vec<String> = cfg.system.legs.iter().map(|l| format!("{} ({} wheels)", l.name, l.wheels.len())).collect();
            say!("{}: ok — {} file(s) read; legs: {}", config.display(), cfg.files.len(), legs.join(", "));
            for l in &cfg.system.legs {
                let Some(beam) = &l.structure.beam else { continue };
                // The modes with what the axle carries: the unsprung mass and the wheels,
                // and the wheels' moment about the strut at their offsets.
                let n = l.wheels.len();
                let mass = l.axle_mass();
                let inertia: f64 = l.wheels.iter().enumerate().map(|(i, (_, w))| w.mass * l.structure.wheel_offset(i, n).powi(2)).sum();
                say!("gear.{}.structure: beam leg, the axle carrying {:.0} kg", l.name, mass);
                for line in beam.describe(l.structure.length, mass, inertia, 5)? {
                    say!("  {line}");
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Channels { config, overrides } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let sys = gearsim::scenario::run::assemble(&cfg)?;
            let width = sys.channels().iter().map(|c| c.name.len()).max().unwrap_or(0);
            for c in sys.channels() {
                say!("{:width$}  {}", c.name, c.unit);
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Linearise { config, at, trim: _, channels, out, overrides } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let lin = gearsim::scenario::linearise::linearise_case(&cfg, at, &channels)?;
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&cfg.name).join("linearisation"));
            let files = gearsim::output::linearisation::write(&lin, &dir)?;
            say!(
                "{}: linearised at t = {} s: {} states, {} inputs, {} outputs",
                cfg.name,
                lin.time,
                lin.states.len(),
                lin.inputs.len(),
                lin.outputs.len()
            );
            say!("  {:>12} {:>12} {:>9}  {}", "f_n (Hz)", "f_d (Hz)", "ζ", "states taking part");
            for m in &lin.modes {
                let part: Vec<String> = m.participation.iter().take(3).map(|(s, v)| format!("{s} {v:.2}")).collect();
                say!("  {:>12.4} {:>12.4} {:>9.4}  {}", m.natural_frequency, m.damped_frequency, m.damping_ratio, part.join(", "));
            }
            for f in files {
                say!("wrote {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Study(sc) => study(sc),
        Command::Optimize { problem, out, threads, check, quiet, report } => optimize(problem, out, threads, check, quiet, report),
        Command::Report { dir, out } => write_report(&dir, out.as_deref(), false).map(|_| ExitCode::SUCCESS),
        Command::Run { config, out, overrides, quiet } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&cfg.name));
            let mut observer = RunProgress { bar: None, stop: interrupt_flag() };
            let w = gearsim::output::run_to_folder(&cfg, &dir, &mut observer).with_context(|| format!("running {}", config.display()))?;
            if let Some(b) = &observer.bar {
                b.finish_and_clear();
            }
            if !quiet {
                print_summary(&cfg, &w);
            }
            Ok(match w.result.outcome.status {
                gearsim::scenario::RunStatus::Completed => ExitCode::SUCCESS,
                gearsim::scenario::RunStatus::Diverged { .. } => ExitCode::from(EXIT_DIVERGED),
                gearsim::scenario::RunStatus::Cancelled { .. } => ExitCode::from(EXIT_INTERRUPTED),
            })
        }
    }
}

fn load_study(path: &Path) -> Result<gearsim::study::Study, ExitCode> {
    let s = gearsim::study::Study::load(path).map_err(|e| {
        let problems = e.problems();
        eprintln!("error: {} has {} problem{}:", path.display(), problems.len(), if problems.len() == 1 { "" } else { "s" });
        for p in problems {
            eprintln!("  {p}");
        }
        ExitCode::from(EXIT_INVALID)
    })?;
    for note in s.mirror_notes() {
        eprintln!("note: {}: {note}", path.display());
    }
    Ok(s)
}

fn print_post(pp: &gearsim::study::PostProcess, dir: &std::path::Path) {
    say!("envelope over the cases with status ok (envelope.parquet has each critical case's parameters):");
    say!("  {:<34} {:>14} {:>8} {:>14} {:>8}", "metric", "max", "case", "min", "case");
    for e in pp.extremes.iter().filter(|e| e.stat == "max") {
        let min = pp.extremes.iter().find(|m| m.stat == "min" && m.metric == e.metric);
        let (mv, mc) = min.map(|m| (format!("{:.6e}", m.value), m.case_id.to_string())).unwrap_or_default();
        say!("  {:<34} {:>14.6e} {:>8} {:>14} {:>8}", e.metric, e.value, e.case_id, mv, mc);
    }
    for (name, df) in &pp.grouped {
        say!("grouped envelope {name} (envelope_{name}.parquet):");
        for line in gearsim::study::envelope::format_table(df) {
            say!("  {line}");
        }
    }
    if !pp.sensitivity.is_empty() {
        say!("Sobol' indices (95 % bootstrap intervals):");
        for (m, p, i) in &pp.sensitivity {
            say!(
                "  {m:<30} {p:<12} S1 {:6.3} [{:6.3}, {:6.3}]  ST {:6.3} [{:6.3}, {:6.3}]",
                i.first_order,
                i.first_order_low,
                i.first_order_high,
                i.total,
                i.total_low,
                i.total_high
            );
        }
    }
    for h in &pp.histories {
        say!("time history: {}", h.display());
    }
    for p in pp.plots.iter().filter(|p| p.extension().is_some_and(|e| e == "png")) {
        say!("plot: {}", p.display());
    }
    say!("wrote {}/", dir.display());
}

fn study(cmd: StudyCommand) -> anyhow::Result<ExitCode> {
    use gearsim::study::{post_process, runner, RunOptions, Shard};
    match cmd {
        StudyCommand::Check { study } => {
            let s = match load_study(&study) {
                Ok(s) => s,
                Err(c) => return Ok(c),
            };
            if let Err(e) = runner::columns(&s) {
                eprintln!("error: {e}");
                return Ok(ExitCode::from(EXIT_INVALID));
            }
            say!("{}: ok — {} cases", study.display(), s.cases());
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Plan { study } => {
            let s = match load_study(&study) {
                Ok(s) => s,
                Err(c) => return Ok(c),
            };
            say!("{} — {}", s.file.name, s.file.description);
            for l in gearsim::study::describe_plan(&s) {
                say!("  {l}");
            }
            say!("  first case: {}", s.describe_case(0));
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Verify { dir } => {
            let total = runner::recorded_cases(&dir)?;
            let v = gearsim::study::dataset::verify(&dir, total)?;
            let show = |ids: &[u64]| {
                ids.iter().take(20).map(|i| i.to_string()).collect::<Vec<_>>().join(", ") + if ids.len() > 20 { ", …" } else { "" }
            };
            say!("{}: {} parts, {} cases planned", dir.display(), v.parts, total);
            if v.is_complete() {
                say!("complete: every case is present exactly once");
                return Ok(ExitCode::SUCCESS);
            }
            if !v.missing.is_empty() {
                say!("missing {} cases: {}", v.missing.len(), show(&v.missing));
            }
            if !v.duplicated.is_empty() {
                say!("duplicated {} cases: {}", v.duplicated.len(), show(&v.duplicated));
            }
            if !v.unexpected.is_empty() {
                say!("{} case ids outside the plan: {}", v.unexpected.len(), show(&v.unexpected));
            }
            Ok(ExitCode::from(4))
        }
        StudyCommand::Envelope { study, out } => {
            let s = match load_study(&study) {
                Ok(s) => s,
                Err(c) => return Ok(c),
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&s.file.name));
            let v = gearsim::study::dataset::verify(&dir, s.cases())?;
            if !v.is_complete() {
                eprintln!(
                    "error: {} is incomplete ({} missing, {} duplicated): run `gearsim study verify {}`",
                    dir.display(),
                    v.missing.len(),
                    v.duplicated.len(),
                    dir.display()
                );
                return Ok(ExitCode::from(4));
            }
            let pp = post_process(&s, &dir)?;
            print_post(&pp, &dir);
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Run { study, out, threads, shard, shard_count, resume, fail_on_case_error, quiet, report: html_report } => {
            let s = match load_study(&study) {
                Ok(s) => s,
                Err(c) => return Ok(c),
            };
            let shard = match shard {
                Some(text) => Shard::parse(&text)?,
                None => Shard::from_env(|k| std::env::var(k).ok(), shard_count)?.unwrap_or_default(),
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&s.file.name));
            if let Some(n) = threads {
                // The post-processing (critical histories) runs on the global pool.
                let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
            }
            use std::io::IsTerminal;
            let opts = RunOptions { out: dir.clone(), threads, shard, resume, cancel: interrupt_flag() };
            let bar = if !quiet && std::io::stderr().is_terminal() {
                let b = indicatif::ProgressBar::new(0);
                b.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} cases  {per_sec}  ETA {eta}  {msg}",
                    )
                    .expect("template")
                    .progress_chars("=> "),
                );
                b
            } else {
                indicatif::ProgressBar::hidden()
            };
            // A case that panics becomes a row with the panic's message: keep the default
            // hook from printing it over the progress bar.
            let hook = std::panic::take_hook();
            std::panic::set_hook(Box::new(|_| {}));
            let report = runner::run(&s, &opts, &StudyBar(bar));
            std::panic::set_hook(hook);
            let report = match report {
                Ok(r) => r,
                Err(e @ gearsim::study::StudyError::Invalid { .. }) => {
                    eprintln!("error: {e}");
                    return Ok(ExitCode::from(EXIT_INVALID));
                }
                Err(e) => return Err(e.into()),
            };
            if !quiet {
                say!(
                    "{}: shard {}/{}: {} cases ({} run, {} resumed), {} failed, {:.1} s wall ({:.2} ms per case)",
                    s.file.name,
                    shard.index,
                    shard.count,
                    report.cases_in_shard,
                    report.ran,
                    report.resumed,
                    report.failed,
                    report.wall_time_s,
                    if report.ran > 0 { report.wall_time_s * 1e3 / report.ran as f64 } else { 0.0 }
                );
            }
            if report.stopped {
                eprintln!("stopped: finished batches are kept in {}; finish with --resume", dir.display());
                return Ok(ExitCode::from(130));
            }
            if shard.count == 1 {
                let pp = post_process(&s, &dir)?;
                if !quiet {
                    print_post(&pp, &dir);
                }
                if html_report {
                    write_report(&dir, None, quiet)?;
                }
            } else if !quiet {
                say!(
                    "shard done; when every shard is in: gearsim study verify {0} && gearsim study envelope {1} --out {0}",
                    dir.display(),
                    study.display()
                );
            }
            if fail_on_case_error && report.failed > 0 {
                return Ok(ExitCode::from(3));
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn print_summary(cfg: &gearsim::config::Config, w: &gearsim::output::Written) {
    let r = &w.result;
    say!("{} — {}", cfg.name, cfg.description);
    match &r.outcome.status {
        gearsim::scenario::RunStatus::Completed => say!("  completed {} steps in {:.3} s wall", r.outcome.steps, r.wall_time_s),
        gearsim::scenario::RunStatus::Diverged { time, reason } => say!("  DIVERGED at t = {time:.4} s: {reason}"),
        gearsim::scenario::RunStatus::Cancelled { time } => say!("  INTERRUPTED at t = {time:.4} s"),
    }
    for line in &r.summary_lines {
        say!("  {line}");
    }
    say!("  energy balance error  {:.2e} of the energy to absorb", r.energy_balance_error);
    say!("  wrote {}/", w.dir.display());
}

fn optimize(
    path: PathBuf,
    out: Option<PathBuf>,
    threads: Option<usize>,
    check: bool,
    quiet: bool,
    html_report: bool,
) -> anyhow::Result<ExitCode> {
    let problem = match gearsim::optimise::DesignProblem::load(&path) {
        Ok(p) => p,
        Err(e) => {
            let problems = e.problems();
            eprintln!("error: {} has {} problem{}:", path.display(), problems.len(), if problems.len() == 1 { "" } else { "s" });
            for p in problems {
                eprintln!("  {p}");
            }
            return Ok(ExitCode::from(EXIT_INVALID));
        }
    };
    for note in problem.mirror_notes() {
        eprintln!("note: {}: {note}", path.display());
    }
    if check {
        say!(
            "{}: ok ({} variables in {} entries, {} load cases, {} constraint values)",
            path.display(),
            problem.variables.len(),
            problem.x0.len(),
            problem.cases.len(),
            problem.constraints.iter().map(|c| c.cases.len()).sum::<usize>()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&problem.file.name));
    let opts = gearsim::optimise::OptimiseOptions {
        out: dir.clone(),
        threads,
        progress: if quiet { None } else { Some(|line: &str| eprintln!("{line}")) },
    };
    let r = gearsim::optimise::run(&problem, &opts).with_context(|| format!("optimising {}", path.display()))?;
    if !quiet {
        say!(
            "{}: {} after {} iterations, {} simulations, {:.1} s",
            problem.file.name,
            r.termination,
            r.iterations,
            r.simulations,
            r.wall_time_s
        );
        say!(
            "objective {} ({}): baseline {:.6} → optimum {:.6} ({:+.2} %)",
            problem.file.objective.metric,
            r.objective_unit,
            r.baseline_objective,
            r.optimum_objective,
            100.0 * (r.optimum_objective / r.baseline_objective - 1.0)
        );
        say!("  {:<28} {:>14} {:>14}", "variable", "baseline", "optimum");
        for (n, a, b) in &r.variables {
            say!("  {n:<28} {a:>14.6e} {b:>14.6e}");
        }
        say!("  {:<14} {:<28} {:>12} {:>12} {:>12}  {}", "load case", "metric", "baseline", "optimum", "re-check", "constraint");
        for c in &r.comparisons {
            let bound = match (&c.bound, c.holds) {
                (Some(b), Some(h)) => format!("{b} {}", if h { "holds" } else { "VIOLATED" }),
                _ => "objective".into(),
            };
            say!("  {:<14} {:<28} {:>12.6} {:>12.6} {:>12.6}  {bound}", c.case, c.metric, c.baseline, c.optimum, c.recheck);
        }
        say!("results in {}", dir.display());
    }
    if html_report {
        write_report(&dir, None, quiet)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes the HTML report of results folder `dir`.
fn write_report(dir: &std::path::Path, out: Option<&std::path::Path>, quiet: bool) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let w = gearsim::report::write(dir, out)?;
    if !quiet {
        say!(
            "report of the {} in {}: {} ({:.0} kB, {} charts, {:.1} s)",
            w.kind,
            dir.display(),
            w.path.display(),
            w.bytes as f64 / 1e3,
            w.charts,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
