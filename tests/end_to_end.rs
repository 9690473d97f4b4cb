//! End to end: `gearsim run` on the shipped example into a temporary folder, then the
//! files, the Parquet schema, the summary, the manifest and the plots are checked.

use std::fs::File;

use arrow_array::Float64Array;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::{example, gearsim};

#[test]
fn run_writes_parquet_summary_manifest_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drop");
    let o = gearsim().arg("run").arg(example("main_gear_drop_3p05_spinup")).arg("--out").arg(&out).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("peak vertical load") && stdout.contains("spin-up"), "{stdout}");
    for f in [
        "time_history.parquet",
        "summary.json",
        "manifest.json",
        "time_history.png",
        "time_history.svg",
        "load_stroke.png",
        "load_stroke.svg",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    assert!(std::fs::read_dir(&out).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains("partial")));

    // Parquet: Float64 columns named as channels with units; 1 s, every 5th row and the last.
    let r = ParquetRecordBatchReaderBuilder::try_new(File::open(out.join("time_history.parquet")).unwrap()).unwrap();
    let schema = r.schema().clone();
    let unit = |name: &str| schema.field_with_name(name).unwrap_or_else(|_| panic!("no column {name}")).metadata().get("unit").cloned();
    assert_eq!(schema.field(0).name(), "time");
    assert_eq!(unit("time").as_deref(), Some("s"));
    assert_eq!(unit("gear.main.vertical_load").as_deref(), Some("N"));
    assert_eq!(unit("gear.main.oleo.stroke").as_deref(), Some("m"));
    assert_eq!(unit("gear.main.wheel[1].omega").as_deref(), Some("rad/s"));
    assert!(schema.fields().iter().all(|f| f.data_type() == &arrow_schema::DataType::Float64));
    let mut rows = 0;
    let mut t_last = 0.0;
    for b in r.build().unwrap() {
        let b = b.unwrap();
        rows += b.num_rows();
        let t = b.column(0).as_any().downcast_ref::<Float64Array>().unwrap();
        t_last = t.value(t.len() - 1);
    }
    // Every 5th of the steps' rows (one per accepted step and the start), and the last.
    let m: serde_json::Value = serde_json::from_reader(File::open(out.join("manifest.json")).unwrap()).unwrap();
    let all = m["steps"].as_u64().unwrap() as usize + 1;
    assert_eq!(rows, all.div_ceil(5) + usize::from((all - 1) % 5 != 0));
    assert!((t_last - 1.0).abs() < 1e-12, "{t_last}");

    // Summary and manifest.
    let s: serde_json::Value = serde_json::from_reader(File::open(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"]["status"], "completed");
    let leg = &s["legs"][0];
    assert!(leg["peak_vertical_load"].as_f64().unwrap() > 3e5);
    assert!(leg["stroke_margin"].as_f64().unwrap() > 0.0);
    assert!(leg["strut_efficiency"].as_f64().unwrap() > 0.7 && leg["strut_efficiency"].as_f64().unwrap() < 1.0);
    let m: serde_json::Value = serde_json::from_reader(File::open(out.join("manifest.json")).unwrap()).unwrap();
    assert!(m["gearsim_version"].as_str().unwrap().starts_with(env!("CARGO_PKG_VERSION")));
    assert_eq!(m["trim"]["converged"], true);
    assert!(m["inputs"].as_array().unwrap().len() >= 6, "config and every component file");
    assert!(m["inputs"][0]["text"].as_str().unwrap().contains("[scenario]"));
    assert!(m["energy_balance_error"].as_f64().unwrap() < 1e-6);

    // Plots: a real PNG of the requested size and an SVG with text.
    let png = std::fs::read(out.join("time_history.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (w, h) = (u32::from_be_bytes(png[16..20].try_into().unwrap()), u32::from_be_bytes(png[20..24].try_into().unwrap()));
    assert_eq!((w, h), (1000, 1200));
    let svg = std::fs::read_to_string(out.join("load_stroke.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("efficiency"));
}

#[test]
fn quiet_run_prints_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = gearsim()
        .arg("run")
        .arg(example("main_gear_drop_3p05_vertical"))
        .arg("--out")
        .arg(dir.path().join("q"))
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(o.stdout.is_empty() && o.stderr.is_empty());
}

#[test]
fn channels_lists_every_channel_with_its_unit() {
    let o = gearsim().arg("channels").arg(example("main_gear_drop_3p05_spinup")).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines.len() > 50, "{} channels", lines.len());
    for needle in ["gear.main.oleo.gas_pressure", "gear.main.wheel[1].tyre.slip", "energy.orifice", "aircraft.load_factor"] {
        assert!(lines.iter().any(|l| l.starts_with(needle) && l.split_whitespace().count() == 2), "{needle} missing");
    }
}

#[test]
fn every_shipped_configuration_checks() {
    for p in crate::common::shipped_configs() {
        let o = gearsim().arg("check").arg(&p).output().unwrap();
        assert!(o.status.success(), "{}: {}", p.display(), String::from_utf8_lossy(&o.stderr));
    }
}

/// Every shipped scenario's metrics read each channel once: a channel that two recorders
/// read (a leg's vertical load: its drop metrics and its load factors) is one column of
/// the row each step, not two.
#[test]
fn every_metric_set_reads_each_channel_once() {
    use gearsim::scenario::{MetricSet, Scenario};
    for p in crate::common::shipped_configs() {
        let cfg = gearsim::config::load(&p, &[]).unwrap();
        let model = gearsim::scenario::run::assemble(&cfg).unwrap();
        let names = gearsim::with_scenario!(&cfg.scenario, s => s.metrics(&model).required_channels());
        let mut seen = std::collections::HashSet::new();
        for n in &names {
            assert!(seen.insert(n), "{}: channel {n} read twice", p.display());
        }
    }
}

#[test]
fn unknown_output_channel_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = gearsim()
        .arg("run")
        .arg(example("main_gear_drop_3p05_spinup"))
        .arg("--out")
        .arg(dir.path().join("x"))
        .args(["--set", "output.channels=[\"gear.main.oleo.strok\"]"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("gear.main.oleo.strok") && e.contains("gearsim channels"), "{e}");
}

/// A whole-aircraft run writes, besides the Parquet history and the summary, the legs' loads
/// and strokes, the aircraft's pitch and load factor, and a side-view sketch of the
/// aircraft at release (real PNGs, SVGs with their titles), and prints every leg's summary.
#[test]
fn touchdown_run_writes_its_figures_and_side_view() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("td");
    let o = gearsim().arg("run").arg(example("single_aisle_touchdown_3p05")).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for leg in ["gear.nose:", "gear.left_main:", "gear.right_main:", "peak CG load factor"] {
        assert!(stdout.contains(leg), "{stdout}");
    }
    for f in ["time_history.parquet", "summary.json", "time_history.png", "aircraft.png", "aircraft.svg", "side_view.png", "side_view.svg"]
    {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let png = std::fs::read(out.join("side_view.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("side_view.svg")).unwrap();
    assert!(svg.contains("Side view at release") && svg.contains("nose") && svg.contains("CG"), "side view lacks its labels");
    assert!(svg.contains("mm above the runway"), "released in the air, its lowest tyre's height");
    let s: serde_json::Value = serde_json::from_reader(File::open(out.join("summary.json")).unwrap()).unwrap();
    assert!(s["aircraft"]["peak_load_factor"].as_f64().unwrap() > 1.5);
    assert_eq!(s["legs"].as_array().unwrap().len(), 3);
}

/// `gearsim linearise` on the flexible aircraft prints its modes and writes
/// `linearisation.json` (A of the dynamic states, B of every input, C and D of the chosen
/// channel, the modes) and `modes.parquet`; among the modes the wing bending at 2.79 Hz.
#[test]
fn linearise_writes_the_state_space_and_modes() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("lin");
    let o = crate::common::gearsim()
        .args(["linearise"])
        .arg(crate::common::example("single_aisle_flexible_touchdown_3p05"))
        .arg("--out")
        .arg(&out)
        .args(["--channel", "aircraft.load_factor"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("wing_bending"), "{stdout}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("linearisation.json")).unwrap()).unwrap();
    let n = j["states"].as_array().unwrap().len();
    assert_eq!(j["a"].as_array().unwrap().len(), n);
    assert_eq!(j["a"][0].as_array().unwrap().len(), n);
    assert_eq!(j["b"][0].as_array().unwrap().len(), j["inputs"].as_array().unwrap().len());
    assert_eq!(j["c"].as_array().unwrap().len(), 1);
    let wing = j["modes"].as_array().unwrap().iter().any(|m| (m["natural_frequency"].as_f64().unwrap() - 2.7888).abs() < 1e-3);
    assert!(wing, "no wing mode among {}", j["modes"]);
    assert!(std::fs::metadata(out.join("modes.parquet")).unwrap().len() > 100);
}

/// Every shipped configuration's channel catalogue names each channel once (a time
/// history with every channel would otherwise hold two columns of one name).
#[test]
fn channel_names_are_unique() {
    for p in crate::common::shipped_configs() {
        let cfg = gearsim::config::load(&p, &[]).unwrap();
        let model = gearsim::scenario::run::assemble(&cfg).unwrap();
        let mut seen = std::collections::HashSet::new();
        for c in model.channels() {
            assert!(seen.insert(c.name.clone()), "{}: channel {} twice", p.display(), c.name);
        }
    }
}

/// Every command's `--help` explains each of its arguments and options: no line under
/// "Arguments:" or "Options:" is a bare name (a configuration path or a `--set` without a
/// word of what it takes was what `check`, `channels` and `linearise` showed).
#[test]
fn every_help_explains_every_argument() {
    let commands: &[&[&str]] = &[
        &["run"],
        &["check"],
        &["channels"],
        &["linearise"],
        &["optimize"],
        &["report"],
        &["study", "check"],
        &["study", "plan"],
        &["study", "run"],
        &["study", "verify"],
        &["study", "envelope"],
    ];
    for cmd in commands {
        let o = gearsim().args(*cmd).arg("--help").output().unwrap();
        assert!(o.status.success(), "{cmd:?}");
        let help = String::from_utf8_lossy(&o.stdout);
        let mut section = false;
        for line in help.lines() {
            if line == "Arguments:" || line == "Options:" {
                section = true;
                continue;
            }
            if line.is_empty() || !line.starts_with(' ') {
                section = false;
                continue;
            }
            if section {
                // "  <CONFIG>  text" or "      --set <PATH=VALUE>  text": the name, then at
                // least two spaces, then its explanation.
                let trimmed = line.trim_start();
                let explained = trimmed.split_once("  ").is_some_and(|(_, text)| !text.trim().is_empty());
                assert!(explained, "gearsim {} --help: {line:?} has no explanation", cmd.join(" "));
            }
        }
    }
}
