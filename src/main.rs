//! The `gearsim` command: parses arguments, calls the library, maps errors to exit codes.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};

/// Landing-gear dynamics simulator.
///
/// Components (oleo, tyre, wheel, leg, aircraft, runway) are TOML files under
/// studies/components/; a configuration in studies/configs/ links them into a system and
/// names the scenario. Units are SI throughout; axes are x forward, z down; stroke is
/// positive in compression and drag positive aft.
#[derive(Parser)]
#[command(name = "gearsim", version = gearsim::version(), about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a configuration: trim, integrate, write results/<name>/ (time history as
    /// Parquet, summary.json, manifest.json, PNG and SVG plots).
    Run {
        /// Configuration file, e.g. studies/configs/main_gear_drop_3p05.toml
        config: PathBuf,
        /// Results folder (default: results/<configuration name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a value by dotted path, e.g. --set gear.main.oleo.discharge_coefficient=0.72
        /// (a path starting oleo., tyre., wheel. or structure. applies to every leg). Repeatable.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Check a configuration and every file it names, without running anything.
    /// Reports every problem with its file, field, value and rule; exit code 2 if any.
    Check {
        config: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
    },
    /// List every output channel of a configuration with its unit.
    Channels {
        config: PathBuf,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
    },
}

/// Exit code for invalid input (configuration errors).
const EXIT_INVALID: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn load(config: &PathBuf, overrides: &[String]) -> Result<gearsim::config::Config, ExitCode> {
    gearsim::config::load(config, overrides).map_err(|e| {
        let problems = e.problems();
        eprintln!("error: {} has {} problem{}:", config.display(), problems.len(), if problems.len() == 1 { "" } else { "s" });
        for p in problems {
            eprintln!("  {p}");
        }
        ExitCode::from(EXIT_INVALID)
    })
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Check { config, overrides } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let legs: Vec<String> = cfg.system.legs.iter().map(|l| format!("{} ({} wheels)", l.name, l.wheels.len())).collect();
            println!("{}: ok — {} file(s) read; legs: {}", config.display(), cfg.files.len(), legs.join(", "));
            Ok(ExitCode::SUCCESS)
        }
        Command::Channels { config, overrides } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let sys = gearsim::system::System::assemble(&cfg.system);
            let width = sys.channels().iter().map(|c| c.name.len()).max().unwrap_or(0);
            for c in sys.channels() {
                println!("{:width$}  {}", c.name, c.unit);
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { config, out, overrides, quiet } => {
            let cfg = match load(&config, &overrides) {
                Ok(c) => c,
                Err(code) => return Ok(code),
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&cfg.name));
            let w = gearsim::job::run_to_folder(&cfg, &dir).with_context(|| format!("running {}", config.display()))?;
            if !quiet {
                print_summary(&cfg, &w);
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn print_summary(cfg: &gearsim::config::Config, w: &gearsim::job::Written) {
    let r = &w.result;
    println!("{} — {}", cfg.name, cfg.description);
    match &r.outcome.status {
        gearsim::scenario::RunStatus::Completed => println!("  completed {} steps in {:.3} s wall", r.outcome.steps, r.wall_time_s),
        gearsim::scenario::RunStatus::Diverged { time, reason } => println!("  DIVERGED at t = {time:.4} s: {reason}"),
    }
    for s in &r.summary {
        println!("  gear.{}:", s.leg);
        println!("    peak vertical load   {:10.1} kN at {:.3} s (load factor {:.2} g)", s.peak_vertical_load * 1e-3, s.time_of_peak_vertical_load, s.peak_load_factor);
        println!("    spin-up (aft) load   {:10.1} kN at {:.3} s", s.spin_up_load * 1e-3, s.time_of_spin_up_load);
        println!("    spring-back (fwd)    {:10.1} kN at {:.3} s", s.spring_back_load * 1e-3, s.time_of_spring_back_load);
        println!("    max stroke           {:10.4} m  (margin to stop {:.4} m)", s.max_stroke, s.stroke_margin);
        println!("    max tyre deflection  {:10.4} m  (margin to rim {:.4} m)", s.max_tyre_deflection, s.tyre_bottoming_margin);
        println!("    strut efficiency     {:10.1} %  ({:.1} kJ absorbed in compression)", s.strut_efficiency * 100.0, s.strut_energy * 1e-3);
        println!("    gear efficiency      {:10.1} %", s.gear_efficiency * 100.0);
    }
    println!("  energy balance error  {:.2e} of the energy to absorb", r.energy_balance_error);
    println!("  wrote {}/", w.dir.display());
}
