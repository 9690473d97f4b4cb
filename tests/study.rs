//! The study engine end to end: determinism across threads, shards and resume; verify;
//! failures as rows; an independent Parquet reader; designs through the CLI.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::Command;

use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::{gearsim, root};

/// A small study over the shipped spin-up drop: 2 weight/sink rows × 2 speeds × 5 Monte
/// Carlo samples of C_d and seal friction = 20 cases in parts of 4.
fn small_study(dir: &Path, extra: &str) -> PathBuf {
    let cfg = root().join("studies/configs/main_gear_drop_3p05_spinup.toml");
    let text = format!(
        r#"name = "small"
config = "{}"
seed = 11
batch_size = 4

[[parameters]]
name = "drop_mass"
path = "aircraft.mass"
[[parameters]]
name = "sink_rate"
path = "scenario.sink_rate"
[[parameters]]
name = "forward_speed"
path = "scenario.forward_speed"
values = [0.0, 70.0]
[[parameters]]
name = "cd"
path = "oleo.discharge_coefficient"
distribution = {{ kind = "normal", mean = 0.69, sd = 0.03 }}
[[parameters]]
name = "seal_friction"
path = "oleo.friction.seal_coefficient"
distribution = {{ kind = "uniform", low = 0.01, high = 0.04 }}

[[design]]
kind = "list"
parameters = ["drop_mass", "sink_rate"]
rows = [[33370.0, 3.05], [38470.0, 1.83]]
[[design]]
kind = "grid"
parameters = ["forward_speed"]
[[design]]
kind = "monte_carlo"
parameters = ["cd", "seal_friction"]
samples = 5

[[metrics]]
name = "max_gas_pressure"
channel = "gear.main.oleo.gas_pressure"
reduce = "max"
{extra}
"#,
        cfg.display()
    );
    let p = dir.join("small.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(study: &Path, out: &Path, args: &[&str]) -> std::process::Output {
    let o = gearsim().args(["study", "run"]).arg(study).arg("--out").arg(out).args(args).output().unwrap();
    assert!(o.status.success(), "study run failed: {}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    o
}

/// Every row of a dataset, as text cells keyed by case id, sorted, without the wall time.
fn rows(dir: &Path) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for p in gearsim::study::dataset::parts(dir) {
        let r = ParquetRecordBatchReaderBuilder::try_new(File::open(&p).unwrap()).unwrap();
        for b in r.build().unwrap() {
            let b: RecordBatch = b.unwrap();
            for i in 0..b.num_rows() {
                let mut row = Vec::new();
                for (k, f) in b.schema().fields().iter().enumerate() {
                    if f.name() == "wall_time_s" {
                        continue;
                    }
                    let c = b.column(k);
                    row.push(if let Some(a) = c.as_any().downcast_ref::<Float64Array>() {
                        format!("{:016x}", a.value(i).to_bits())
                    } else if let Some(a) = c.as_any().downcast_ref::<UInt64Array>() {
                        format!("{:020}", a.value(i))
                    } else {
                        c.as_any().downcast_ref::<StringArray>().unwrap().value(i).to_string()
                    });
                }
                out.push(row);
            }
        }
    }
    out.sort();
    out
}

/// One thread and two threads give bitwise-identical rows (after sorting by case id);
/// three shards run as separate processes give the same dataset as one run.
#[test]
fn rows_are_identical_across_threads_and_shards() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "");
    run(&s, &d.path().join("t1"), &["--threads", "1", "--quiet"]);
    run(&s, &d.path().join("t2"), &["--threads", "2", "--quiet"]);
    let a = rows(&d.path().join("t1"));
    assert_eq!(a.len(), 20);
    assert_eq!(a, rows(&d.path().join("t2")));
    let sharded = d.path().join("sharded");
    let kids: Vec<_> = (0..3)
        .map(|i| {
            gearsim()
                .args(["study", "run"])
                .arg(&s)
                .arg("--out")
                .arg(&sharded)
                .args(["--shard", &format!("{i}/3"), "--quiet"])
                .spawn()
                .unwrap()
        })
        .collect();
    for mut k in kids {
        assert!(k.wait().unwrap().success());
    }
    assert_eq!(a, rows(&sharded));
    let v = gearsim().args(["study", "verify"]).arg(&sharded).output().unwrap();
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
    // The scheduler's index variable selects the shard as --shard does.
    let slurm = d.path().join("slurm");
    for i in 0..2 {
        let o = gearsim()
            .args(["study", "run"])
            .arg(&s)
            .arg("--out")
            .arg(&slurm)
            .arg("--quiet")
            .env("SLURM_ARRAY_TASK_ID", i.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(a, rows(&slurm));
}

/// `study verify` reports a missing part's cases and a duplicated part's cases.
#[test]
fn verify_catches_missing_and_duplicated_parts() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "");
    let out = d.path().join("r");
    run(&s, &out, &["--quiet"]);
    let ok = gearsim().args(["study", "verify"]).arg(&out).output().unwrap();
    assert!(ok.status.success());
    std::fs::remove_file(out.join("cases/shard=0/part-000002.parquet")).unwrap();
    let o = gearsim().args(["study", "verify"]).arg(&out).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(4));
    assert!(text.contains("missing 4 cases: 8, 9, 10, 11"), "{text}");
    std::fs::create_dir_all(out.join("cases/shard=1")).unwrap();
    std::fs::copy(out.join("cases/shard=0/part-000001.parquet"), out.join("cases/shard=1/part-000000.parquet")).unwrap();
    let o = gearsim().args(["study", "verify"]).arg(&out).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("duplicated 4 cases: 4, 5, 6, 7"), "{text}");
}

/// A run killed with SIGKILL part-way, then resumed, equals an uninterrupted run, and the
/// resume does not recompute the batches already written.
#[test]
fn resume_after_sigkill_equals_uninterrupted_run() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "");
    let full = d.path().join("full");
    run(&s, &full, &["--quiet", "--threads", "1"]);
    let killed = d.path().join("killed");
    let mut child = gearsim().args(["study", "run"]).arg(&s).arg("--out").arg(&killed).args(["--quiet", "--threads", "1"]).spawn().unwrap();
    let first = killed.join("cases/shard=0/part-000001.parquet");
    let t0 = std::time::Instant::now();
    while !first.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    Command::new("kill").args(["-9", &child.id().to_string()]).status().unwrap();
    let _ = child.wait();
    let before = gearsim::study::dataset::parts(&killed).len();
    assert!(before >= 2, "the kill came after two parts");
    // Without --resume the folder is refused, so nothing is mixed.
    let o = gearsim().args(["study", "run"]).arg(&s).arg("--out").arg(&killed).arg("--quiet").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = run(&s, &killed, &["--resume", "--threads", "2"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("resumed"), "{text}");
    assert_eq!(rows(&full), rows(&killed));
}

/// Cases whose sampled inputs fail validation, or that diverge, are rows with their
/// status and reason; the study goes on, and exits 0 unless --fail-on-case-error.
#[test]
fn failed_cases_are_rows() {
    let d = tempfile::tempdir().unwrap();
    // C_d sampled past 1 for some cases: those fail the oleo check.
    let s = small_study(d.path(), "").to_string_lossy().to_string();
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("kind = \"normal\", mean = 0.69, sd = 0.03", "kind = \"uniform\", low = 0.5, high = 1.2");
    std::fs::write(&s, text).unwrap();
    let out = d.path().join("f");
    let o = run(Path::new(&s), &out, &[]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let r = rows(&out);
    assert_eq!(r.len(), 20, "every case is a row");
    let status_col = 1 + 5 + gearsim::record::DropSummary::default().fields().len() + 1; // case_id, 5 parameters, the drop metrics, 1 custom
    let invalid = r.iter().filter(|row| row[status_col] == "invalid").count();
    let ok = r.iter().filter(|row| row[status_col] == "ok").count();
    assert!(invalid > 0 && ok > 0 && invalid + ok == 20, "{invalid} invalid, {ok} ok: {stdout}");
    assert!(
        r.iter().any(|row| row[status_col + 1].contains("discharge_coefficient") && row[status_col + 1].contains("[0.001, 1]")),
        "the reason names the field"
    );
    let o = gearsim()
        .args(["study", "run"])
        .arg(&s)
        .arg("--out")
        .arg(d.path().join("g"))
        .args(["--quiet", "--fail-on-case-error"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3));
}

/// pyarrow (an independent reader, installed by .ci/run and by the README's test command)
/// reads the hive-partitioned dataset as one table with the right types and units. A
/// missing pyarrow is a failure, not a pass: the test would otherwise prove nothing.
#[test]
fn pyarrow_reads_the_dataset_as_one_table() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "");
    let out = d.path().join("py");
    run(&s, &out, &["--quiet", "--shard", "0/2"]);
    run(&s, &out, &["--quiet", "--shard", "1/2"]);
    let script = r#"
import sys, pyarrow.dataset as ds
t = ds.dataset(sys.argv[1], format="parquet", partitioning="hive").to_table()
assert t.num_rows == 20, t.num_rows
s = t.schema
assert str(s.field("case_id").type) == "uint64"
assert str(s.field("cd").type) == "double"
assert str(s.field("status").type) == "string"
assert s.field("main_peak_vertical_load").metadata[b"unit"] == b"N"
assert s.field("max_gas_pressure").metadata[b"unit"] == b"Pa"
assert sorted(t.column("case_id").to_pylist()) == list(range(20))
assert set(t.column("shard").to_pylist()) == {0, 1}
print("pyarrow ok")
"#;
    match Command::new("python3").arg("-c").arg(script).arg(out.join("cases")).output() {
        Ok(o) if o.status.success() => assert!(String::from_utf8_lossy(&o.stdout).contains("pyarrow ok")),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            if err.contains("No module named 'pyarrow'") {
                panic!("pyarrow is not installed: `python3 -m pip install pyarrow` (the README's test command does it)");
            }
            panic!("pyarrow check failed: {err}");
        }
        Err(e) => panic!("python3 is needed for the independent Parquet reader: {e}"),
    }
}

/// `study check` names bad fields; `study plan` prints the case count.
#[test]
fn study_check_and_plan() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "");
    let o = gearsim().args(["study", "plan"]).arg(&s).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("20 cases in all") && text.contains("monte_carlo"), "{text}");
    let bad = std::fs::read_to_string(&s)
        .unwrap()
        .replace("path = \"oleo.discharge_coefficient\"", "path = \"oleo.discharge_coeficient\"")
        .replace("parameters = [\"forward_speed\"]", "parameters = [\"forward_sped\"]");
    std::fs::write(&s, bad).unwrap();
    let o = gearsim().args(["study", "check"]).arg(&s).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("design[1].parameters") && e.contains("forward_sped") && e.contains("not a declared parameter"), "{e}");
    let fixed = std::fs::read_to_string(&s).unwrap().replace("forward_sped", "forward_speed");
    std::fs::write(&s, fixed).unwrap();
    let o = gearsim().args(["study", "check"]).arg(&s).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("discharge_coeficient") && e.contains("case 0"), "{e}");
}

/// The shipped example studies check.
#[test]
fn shipped_studies_check() {
    for name in ["drop_envelope", "drop_sobol"] {
        let o = gearsim().args(["study", "check"]).arg(root().join(format!("studies/{name}.toml"))).output().unwrap();
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

/// A complete run writes the envelope with the critical case, grouped envelopes, and the
/// critical cases' time histories re-run exactly: the history's peak equals the row's.
#[test]
fn envelope_and_critical_histories() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "\n[[envelopes]]\nname = \"by_sink\"\nby = [\"sink_rate\"]\nmetrics = [\"main_peak_vertical_load\"]\n\n[time_histories]\ncases = \"critical\"\n");
    let out = d.path().join("e");
    let o = run(&s, &out, &[]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("main_peak_vertical_load") && text.contains("by_sink"), "{text}");
    for f in ["envelope.parquet", "envelope_by_sink.parquet"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let r = ParquetRecordBatchReaderBuilder::try_new(File::open(out.join("envelope.parquet")).unwrap())
        .unwrap()
        .build()
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let metric = r.column_by_name("metric").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    let stat = r.column_by_name("stat").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    let value = r.column_by_name("value").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    let case = r.column_by_name("case_id").unwrap().as_any().downcast_ref::<UInt64Array>().unwrap();
    let k = (0..r.num_rows()).find(|&i| metric.value(i) == "main_peak_vertical_load" && stat.value(i) == "max").unwrap();
    let (peak, id) = (value.value(k), case.value(k));
    // The maximum over all rows.
    let all = rows(&out);
    let col = 1 + 5; // first metric column after case_id and 5 parameters
    let max_row = all.iter().map(|row| f64::from_bits(u64::from_str_radix(&row[col], 16).unwrap())).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(peak, max_row);
    let summary: serde_json::Value =
        serde_json::from_reader(File::open(out.join(format!("histories/case_{id}/summary.json"))).unwrap()).unwrap();
    assert_eq!(summary["legs"][0]["peak_vertical_load"].as_f64().unwrap(), peak, "the re-run reproduces the row");
}

/// `time_histories.cases = "all"` writes a time history for every case, and each re-run
/// reproduces its row's peak vertical load bit for bit.
#[test]
fn all_histories_are_written_and_reproduce_their_rows() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), "\n[time_histories]\ncases = \"all\"\n");
    let out = d.path().join("h");
    run(&s, &out, &["--quiet"]);
    let all = rows(&out);
    assert_eq!(all.len(), 20);
    for row in &all {
        let id: u64 = row[0].parse().unwrap();
        let peak = f64::from_bits(u64::from_str_radix(&row[1 + 5], 16).unwrap());
        let summary: serde_json::Value =
            serde_json::from_reader(File::open(out.join(format!("histories/case_{id}/summary.json"))).unwrap()).unwrap();
        assert_eq!(summary["legs"][0]["peak_vertical_load"].as_f64().unwrap(), peak, "case {id}");
        assert!(out.join(format!("histories/case_{id}/time_history.parquet")).is_file());
    }
}

/// The Gaussian copula correlates two sampled inputs: with ρ = 0.7 on two normals the
/// sample correlation of 4000 Monte Carlo cases is 0.7 ± 0.05, the marginals keep their
/// means and deviations; a file parameter picks whole component files.
#[test]
fn copula_correlates_and_file_parameters_choose_components() {
    let d = tempfile::tempdir().unwrap();
    let cfg = root().join("studies/configs/main_gear_drop_3p05_spinup.toml");
    let tyres = root().join("studies/components/tyre");
    let text = format!(
        r#"name = "corr"
config = "{}"
[[parameters]]
name = "cd"
path = "oleo.discharge_coefficient"
distribution = {{ kind = "normal", mean = 0.69, sd = 0.02 }}
[[parameters]]
name = "seal"
path = "oleo.friction.seal_coefficient"
distribution = {{ kind = "normal", mean = 0.03, sd = 0.005 }}
[[parameters]]
name = "tyre"
path = "tyre"
files = ["{}", "{}"]
[[design]]
kind = "grid"
parameters = ["tyre"]
[[design]]
kind = "monte_carlo"
parameters = ["cd", "seal"]
samples = 4000
[[correlations]]
parameters = ["cd", "seal"]
coefficient = 0.7
"#,
        cfg.display(),
        tyres.join("46x17R20.toml").display(),
        tyres.join("46x17_smiley_horne.toml").display()
    );
    let p = d.path().join("corr.toml");
    std::fs::write(&p, text).unwrap();
    let s = gearsim::study::Study::load(&p).unwrap();
    assert_eq!(s.cases(), 8000);
    let num = |v: &gearsim::study::spec::ParamValue| match v {
        gearsim::study::spec::ParamValue::Number(x) => *x,
        _ => panic!(),
    };
    let pairs: Vec<(f64, f64)> = (0..4000)
        .map(|c| {
            let v = s.case_values(c);
            (num(&v[0]), num(&v[1]))
        })
        .collect();
    let n = pairs.len() as f64;
    let (ma, mb) = (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
    let (sa, sb) = (
        (pairs.iter().map(|p| (p.0 - ma).powi(2)).sum::<f64>() / n).sqrt(),
        (pairs.iter().map(|p| (p.1 - mb).powi(2)).sum::<f64>() / n).sqrt(),
    );
    let r = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum::<f64>() / n / (sa * sb);
    assert!((r - 0.7).abs() < 0.05, "correlation {r}");
    assert!((ma - 0.69).abs() < 0.002 && (sa - 0.02).abs() < 0.002, "{ma} {sa}");
    // Case 0 uses the table tyre, case 4000 the Smiley & Horne one: their configurations differ.
    let t0 = &s.case_config(0).unwrap().system.legs[0].wheels[0].0;
    let t1 = &s.case_config(4000).unwrap().system.legs[0].wheels[0].0;
    assert!(matches!(t0.vertical, gearsim::model::tyre::VerticalModel::Table { .. }));
    assert!(matches!(t1.vertical, gearsim::model::tyre::VerticalModel::SmileyHorne));
}

/// The fast path of a case — numbers set straight into the base configuration's typed
/// components — gives exactly the configuration the document path builds, for every
/// parameter kind of the shipped studies; and it is taken for them (a study parameter that
/// it cannot set, a file, falls back to the document).
#[test]
fn fast_case_patch_equals_the_document_path() {
    for name in ["drop_envelope", "drop_sobol"] {
        let s = gearsim::study::Study::load(&crate::common::root().join(format!("studies/{name}.toml"))).unwrap();
        let base = s.base_config.as_ref().expect("the base configuration builds");
        for case in (0..s.cases()).step_by((s.cases() / 37).max(1) as usize) {
            let own = s.case_overrides(case).split_off(s.base_overrides.len());
            let fast = base.patched(&own).unwrap_or_else(|| panic!("{name} case {case} takes the fast path"));
            let slow = s.case_config_from_document(case).unwrap();
            let show =
                |c: &gearsim::config::Config| format!("{:?} {:?} {:?} {:?} {:?}", c.system, c.scenario, c.solver, c.output, c.events);
            assert_eq!(show(&fast), show(&slow), "{name} case {case}");
        }
    }
    // A value that breaks a rule is not patched: the document path reports it.
    let s = gearsim::study::Study::load(&crate::common::root().join("studies/drop_envelope.toml")).unwrap();
    let bad = vec![("test".to_string(), "oleo.discharge_coefficient".to_string(), toml::Value::Float(2.0))];
    assert!(s.base_config.as_ref().unwrap().patched(&bad).is_none());
}

/// A per-leg grouped envelope (`per_leg = true`) writes one row per load condition and leg,
/// with a `leg` column and each metric under its name without the leg prefix; its values
/// are the wide envelope's per-leg maxima. Metrics listed in `minimum` (a margin, a
/// clearance) are enveloped by their least value, `min_<metric>`, per leg as well: the
/// cases' own minima per group.
#[test]
fn per_leg_envelope_has_a_row_per_condition_and_leg() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("ll.toml");
    let config = root().join("studies/configs/single_aisle_touchdown_3p05.toml");
    std::fs::write(
        &s,
        format!(
            "name = \"ll\"\nconfig = \"{}\"\nseed = 1\n\n[[parameters]]\nname = \"sink_rate\"\npath = \"scenario.sink_rate\"\nunit = \"m/s\"\nvalues = [2.0, 3.05]\n\n[[parameters]]\nname = \"cg_x\"\npath = \"aircraft.cg.0\"\nunit = \"m\"\nvalues = [-16.5, -16.8]\n\n[[design]]\nkind = \"grid\"\nparameters = [\"sink_rate\", \"cg_x\"]\n\n[[envelopes]]\nname = \"legs\"\nby = [\"sink_rate\"]\nper_leg = true\nmetrics = [\"peak_vertical_load\", \"max_stroke\", \"stroke_margin\"]\nminimum = [\"stroke_margin\"]\n\n[[envelopes]]\nname = \"wide\"\nby = [\"sink_rate\"]\nmetrics = [\"nose_peak_vertical_load\", \"left_main_peak_vertical_load\", \"aircraft_min_tail_clearance\"]\nminimum = [\"aircraft_min_tail_clearance\"]\n",
            config.display()
        ),
    )
    .unwrap();
    let out = d.path().join("o");
    let o = run(&s, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Read back with pyarrow, the users' reader (the envelopes are polars-written, zstd).
    let script = r#"
import sys, pyarrow.parquet as pq
long = pq.read_table(sys.argv[1] + "/envelope_legs.parquet").to_pylist()
wide = pq.read_table(sys.argv[1] + "/envelope_wide.parquet").to_pylist()
cases = pq.read_table(sys.argv[1] + "/cases").to_pylist()
assert len(long) == 2 * 3, len(long)
assert all("max_max_stroke" in r and "cases" in r for r in long)
for g, w in enumerate(wide):
    rows = long[3 * g:3 * g + 3]
    assert [r["leg"] for r in rows] == ["left_main", "nose", "right_main"], rows
    assert all(r["sink_rate"] == w["sink_rate"] for r in rows)
    assert rows[0]["max_peak_vertical_load"] == w["max_left_main_peak_vertical_load"]
    assert rows[1]["max_peak_vertical_load"] == w["max_nose_peak_vertical_load"]
    assert rows[2]["max_peak_vertical_load"] == rows[0]["max_peak_vertical_load"]
    mine = [c for c in cases if c["sink_rate"] == w["sink_rate"]]
    assert w["min_aircraft_min_tail_clearance"] == min(c["aircraft_min_tail_clearance"] for c in mine), w
    for r in rows:
        assert r["min_stroke_margin"] == min(c[r["leg"] + "_stroke_margin"] for c in mine), r
        assert "max_stroke_margin" not in r
print("per-leg ok")
"#;
    let o = Command::new("python3").arg("-c").arg(script).arg(&out).output().expect("python3 runs");
    assert!(String::from_utf8_lossy(&o.stdout).contains("per-leg ok"), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Every shipped study file passes `study check` — its configuration, parameters, designs
/// and a sample of its cases build — and every shipped optimisation problem `optimize
/// --check`.
#[test]
fn every_shipped_study_checks() {
    let mut n = 0;
    for e in std::fs::read_dir(root().join("studies")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            // Optimisation problems (an `[objective]`) sit beside the studies.
            let problem = std::fs::read_to_string(&p).unwrap().contains("\n[objective]");
            let o = if problem {
                gearsim().args(["optimize", "--check"]).arg(&p).output().unwrap()
            } else {
                gearsim().args(["study", "check"]).arg(&p).output().unwrap()
            };
            assert!(o.status.success(), "{}: {}", p.display(), String::from_utf8_lossy(&o.stderr));
            n += 1;
        }
    }
    assert!(n >= 4, "{n} studies");
}

/// A stopping-distance study on the braking dynamometer (Mark II anti-skid, full pressure):
/// speed × runway file. Its plot of stopping distance against speed by runway is written
/// (PNG and SVG), and the dataset says what the physics must: the stop lengthens with
/// speed on every runway, and the wet runway (25.109(c)(1)) stops longer than the dry one
/// at every speed.
#[test]
fn stopping_distance_study_plots_distance_against_speed_by_runway() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("sd.toml");
    let config = root().join("studies/configs/dynamometer_wet_patch_pbm.toml");
    let rw = |n: &str| root().join(format!("studies/components/runway/{n}.toml")).display().to_string();
    std::fs::write(
        &s,
        format!(
            "name = \"sd\"\nconfig = \"{}\"\nseed = 1\n\n[[parameters]]\nname = \"speed\"\npath = \"scenario.speed\"\nunit = \"m/s\"\nvalues = [40.0, 55.0, 70.0]\n\n[[parameters]]\nname = \"runway\"\npath = \"runway\"\nfiles = [\"{}\", \"{}\"]\n\n[[design]]\nkind = \"grid\"\nparameters = [\"runway\", \"speed\"]\n\n[[plots]]\nname = \"distance\"\nx = \"speed\"\ny = \"stopping_distance\"\nseries = \"runway\"\n",
            config.display(),
            rw("dry_runway"),
            rw("wet_runway")
        ),
    )
    .unwrap();
    let out = d.path().join("o");
    let o = run(&s, &out, &["--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for ext in ["png", "svg"] {
        let p = out.join(format!("plot_distance.{ext}"));
        assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing", p.display());
    }
    let mut cases: Vec<(String, f64, f64)> = Vec::new();
    for p in gearsim::study::dataset::parts(&out) {
        for b in ParquetRecordBatchReaderBuilder::try_new(File::open(&p).unwrap()).unwrap().build().unwrap() {
            let b: RecordBatch = b.unwrap();
            let f = |n: &str| {
                b.column_by_name(n).unwrap_or_else(|| panic!("no column {n}")).as_any().downcast_ref::<Float64Array>().unwrap().clone()
            };
            let r = b.column_by_name("runway").unwrap().as_any().downcast_ref::<StringArray>().unwrap().clone();
            let (v, dist) = (f("speed"), f("stopping_distance"));
            for i in 0..b.num_rows() {
                cases.push((r.value(i).to_string(), v.value(i), dist.value(i)));
            }
        }
    }
    assert_eq!(cases.len(), 6);
    let dist = |runway: &str, v: f64| cases.iter().find(|c| c.0.contains(runway) && c.1 == v).map(|c| c.2).unwrap();
    for runway in ["dry_runway", "wet_runway"] {
        assert!(dist(runway, 40.0) < dist(runway, 55.0) && dist(runway, 55.0) < dist(runway, 70.0), "{runway}");
    }
    for v in [40.0, 55.0, 70.0] {
        assert!(
            dist("wet_runway", v) > 1.1 * dist("dry_runway", v),
            "at {v} m/s: wet {} dry {}",
            dist("wet_runway", v),
            dist("dry_runway", v)
        );
    }
}

/// The fast path on braking parameters — the brake's friction, an anti-skid gain, the
/// pipe's length, the autobrake's target — gives exactly the configuration the document
/// path builds, and takes the fast path.
#[test]
fn braking_parameters_take_the_fast_path() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("b.toml");
    let config = root().join("studies/configs/single_aisle_landing_stop_wet.toml");
    let text = format!(
        "name = \"b\"\nconfig = \"{}\"\nseed = 3\n\n[[parameters]]\nname = \"mu\"\npath = \"brake.friction\"\nvalues = [0.25, 0.35]\n\n[[parameters]]\nname = \"rate\"\npath = \"antiskid.ceiling_rate\"\nvalues = [3e6, 9e6]\n\n[[parameters]]\nname = \"decel\"\npath = \"autobrake.deceleration\"\nvalues = [2.0, 3.0]\n\n[[design]]\nkind = \"grid\"\nparameters = [\"mu\", \"rate\", \"decel\"]\n",
        config.display()
    );
    std::fs::write(&s, text).unwrap();
    let study = gearsim::study::Study::load(&s).unwrap();
    let base = study.base_config.as_ref().unwrap();
    for case in 0..study.cases() {
        let own = study.case_overrides(case).split_off(study.base_overrides.len());
        let fast = base.patched(&own).unwrap_or_else(|| panic!("case {case} takes the fast path"));
        let slow = study.case_config_from_document(case).unwrap();
        let show = |c: &gearsim::config::Config| format!("{:?} {:?} {:?}", c.system, c.scenario, c.events);
        assert_eq!(show(&fast), show(&slow), "case {case}");
    }
    let dyno = gearsim::config::load(&root().join("studies/configs/dynamometer_wet_patch_pbm.toml"), &[]).unwrap();
    let pipe = vec![("len".to_string(), "brake_hydraulics.pipe.length".to_string(), toml::Value::Float(6.5))];
    let patched = dyno.patched(&pipe).expect("the pipe's length takes the fast path");
    assert_eq!(patched.system.legs[0].hydraulics.as_ref().unwrap().pipe.as_ref().unwrap().length, 6.5);
}

/// A modal metric — the least damping ratio of a case's linearised modes in a band —
/// follows the damping the study sweeps: the flexible aircraft's wing mode (2.79 Hz) at
/// ζ = 0.02 and 0.05 gives 0.02 and 0.05 within 0.002, and the band above it (3.3–4.5 Hz)
/// the fuselage mode's 0.02.
#[test]
fn modal_metric_reads_the_swept_damping() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("m.toml");
    let config = root().join("studies/configs/single_aisle_flexible_touchdown_3p05.toml");
    std::fs::write(
        &s,
        format!(
            "name = \"m\"\nconfig = \"{}\"\nseed = 1\n\n[[parameters]]\nname = \"zeta\"\npath = \"aircraft.modes.0.damping\"\nvalues = [0.02, 0.05]\n\n[[design]]\nkind = \"grid\"\nparameters = [\"zeta\"]\n\n[[modal_metrics]]\nname = \"wing_damping\"\nband = [2.0, 3.3]\n\n[[modal_metrics]]\nname = \"fuselage_damping\"\nband = [3.3, 4.5]\n",
            config.display()
        ),
    )
    .unwrap();
    let out = d.path().join("o");
    let o = run(&s, &out, &["--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut got = Vec::new();
    for p in gearsim::study::dataset::parts(&out) {
        for b in ParquetRecordBatchReaderBuilder::try_new(File::open(&p).unwrap()).unwrap().build().unwrap() {
            let b: RecordBatch = b.unwrap();
            let f = |n: &str| {
                b.column_by_name(n).unwrap_or_else(|| panic!("no column {n}")).as_any().downcast_ref::<Float64Array>().unwrap().clone()
            };
            let (z, w, fu) = (f("zeta"), f("wing_damping"), f("fuselage_damping"));
            for i in 0..b.num_rows() {
                got.push((z.value(i), w.value(i), fu.value(i)));
            }
        }
    }
    assert_eq!(got.len(), 2);
    for (z, w, fu) in got {
        assert!((w - z).abs() < 2e-3, "wing ζ {w} for {z}");
        assert!((fu - 0.02).abs() < 2e-3, "fuselage ζ {fu}");
    }
}

/// The shipped shimmy map: its two boundary plots are written; without freeplay, the
/// damping ratio fitted to each case's kick response is the linearised swivel mode's
/// within 0.005 wherever that mode is stable and lightly damped (ζ < 0.25, where the fit
/// has its crests), and negative wherever it is unstable; and freeplay raises the damper
/// coefficient the gear needs: the kick response's critical coefficient at each speed, load
/// and trail is no lower with freeplay than without.
#[test]
fn shimmy_map_study_gives_the_boundary() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let o = run(&root().join("studies/shimmy_map.toml"), &out, &["--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in ["plot_stability_boundary", "plot_kick_stability_boundary"] {
        let p = out.join(format!("{stem}.png"));
        assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing", p.display());
    }
    let mut rows: Vec<[f64; 7]> = Vec::new();
    for p in gearsim::study::dataset::parts(&out) {
        for b in ParquetRecordBatchReaderBuilder::try_new(File::open(&p).unwrap()).unwrap().build().unwrap() {
            let b: RecordBatch = b.unwrap();
            let f = |n: &str| {
                b.column_by_name(n).unwrap_or_else(|| panic!("no column {n}")).as_any().downcast_ref::<Float64Array>().unwrap().clone()
            };
            let cols = ["speed", "load", "damper", "trail", "freeplay", "nose_shimmy_damping", "swivel_damping"].map(f);
            for i in 0..b.num_rows() {
                rows.push(std::array::from_fn(|k| cols[k].value(i)));
            }
        }
    }
    assert_eq!(rows.len(), 1080);
    let mut compared = 0;
    // (At a walking pace, 5 m/s, two swivel modes lie close and the kick's crests follow
    // the one it excites most; the comparison starts at 10 m/s.)
    for r in rows.iter().filter(|r| r[0] >= 10.0 && r[4] == 0.0 && r[6].abs() < 0.25 && r[5].is_finite()) {
        if r[6] > 0.0 {
            assert!((r[5] - r[6]).abs() < 5e-3, "case {r:?}: kick ζ {} vs linearised {}", r[5], r[6]);
        } else if r[6] < -2e-3 {
            // Growing, the response soon leaves the linear range; it grows all the same.
            assert!(r[5] < 0.0, "case {r:?}: kick ζ {} vs linearised {}", r[5], r[6]);
        }
        compared += 1;
    }
    assert!(compared > 100, "{compared} cases compared");
    // The kick response's critical damper coefficient at each speed, load and trail, with
    // and without freeplay.
    let critical = |v: f64, load: f64, trail: f64, freeplay: f64| {
        let mut g: Vec<&[f64; 7]> = rows.iter().filter(|r| r[0] == v && r[1] == load && r[3] == trail && r[4] == freeplay).collect();
        g.sort_by(|a, b| a[2].total_cmp(&b[2]));
        let (xs, cs, ys): (Vec<f64>, Vec<f64>, Vec<f64>) =
            (g.iter().map(|_| 0.0).collect(), g.iter().map(|r| r[2]).collect(), g.iter().map(|r| r[5]).collect());
        gearsim::study::envelope::crossings(&xs, &cs, &ys).first().map(|c| c.1)
    };
    let mut raised = 0;
    for v in [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 55.0, 70.0, 85.0] {
        for load in [40.0e3, 80.0e3] {
            for trail in [0.04, 0.08, 0.16] {
                if let (Some(none), Some(some)) = (critical(v, load, trail, 0.0), critical(v, load, trail, 0.002)) {
                    assert!(some >= none - 1.0, "at {v} m/s, {load} N, trail {trail}: freeplay needs {some}, none {none}");
                    raised += 1;
                }
            }
        }
    }
    assert!(raised >= 4, "{raised} boundaries compared");
}

/// Bug: the fast patch path re-ran the oleo's, leg's, tyres' and wheels' checks but not
/// the brake's, its hydraulics' or the steering's, so a study case could run a brake
/// friction of −1 that the document path refuses. Fixed: every optional component is
/// checked; the fast path declines and the document path gives the message.
#[test]
fn fast_path_checks_brakes_and_steering_too() {
    let stop = gearsim::config::load(&root().join("studies/configs/single_aisle_landing_stop_wet.toml"), &[]).unwrap();
    let bad = |path: &str| vec![("p".to_string(), path.to_string(), toml::Value::Float(-1.0))];
    assert!(stop.patched(&bad("brake.friction")).is_none(), "a negative brake friction took the fast path");
    let rig = gearsim::config::load(&root().join("studies/configs/nose_gear_shimmy_rig.toml"), &[]).unwrap();
    assert!(rig.patched(&bad("gear.nose.steering.shimmy_damper.linear")).is_none(), "a negative damper took the fast path");
    assert!(
        rig.patched(&[("p".to_string(), "gear.nose.steering.shimmy_damper.linear".to_string(), toml::Value::Float(80.0))]).is_some(),
        "a valid damper takes the fast path"
    );
}

/// A parameter with `also` sets every path it names to the case's value: the rough-runway
/// study's main tyre pressure reaches both main legs' tyres (the right one a `mirror_of`
/// twin), in the checked typed configuration the model is built from; and naming a path twice is
/// refused with the field.
#[test]
fn a_parameter_sets_every_path_it_names() {
    let s = gearsim::study::Study::load(&root().join("studies/rough_runway.toml")).unwrap();
    assert_eq!(s.cases(), 36);
    let k = s.params.iter().position(|p| p.name == "main_tyre_pressure").unwrap();
    let mut seen = Vec::new();
    for case in 0..2 {
        let cfg = s.case_config(case).unwrap();
        let want = match s.case_values(case)[k] {
            gearsim::study::spec::ParamValue::Number(x) => x,
            _ => unreachable!(),
        };
        let legs = &cfg.system.legs;
        for leg in ["left_main", "right_main"] {
            let l = legs.iter().find(|l| l.name == leg).unwrap();
            assert!(l.wheels.iter().all(|w| w.0.inflation_pressure == want), "case {case}: {leg}");
        }
        let nose = legs.iter().find(|l| l.name == "nose").unwrap();
        assert!(nose.wheels.iter().all(|w| w.0.inflation_pressure != want), "the nose tyre is not a main tyre");
        seen.push(want);
    }
    assert_ne!(seen[0], seen[1], "the pressure varies between the first two cases");
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("studies/rough_runway.toml"))
        .unwrap()
        .replace("also = [\"gear.right_main.tyre.inflation_pressure\"]", "also = [\"gear.left_main.tyre.inflation_pressure\"]")
        .replace("configs/", &format!("{}/studies/configs/", root().display()))
        .replace("\"components/", &format!("\"{}/studies/components/", root().display()));
    let bad = d.path().join("bad.toml");
    std::fs::write(&bad, text).unwrap();
    let e = gearsim::study::Study::load(&bad).unwrap_err().to_string();
    assert!(e.contains("parameters[3].also[0]") && e.contains("already sets"), "{e}");
}

/// A catalogue is shared only between models of one shape, and is then the one each
/// would build: every shipped configuration assembled through one cache (twice over,
/// so each finds the others' entries) has a catalogue equal to its own fresh one —
/// the same names and units in order, and the same value from every probe after one
/// evaluation of its rest state; two vertical drops that differ in C_d share one; a
/// whole aircraft and a drop do not.
#[test]
fn shares_a_catalogue_only_between_models_of_one_shape() {
    use gearsim::integrate::OdeSystem;
    let dir = root().join("studies/configs");
    let mut paths: Vec<_> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    paths.sort();
    assert!(paths.len() > 20);
    let cache = gearsim::system::ComponentCache::default();
    let assemble = |p: &std::path::Path, o: &[String]| {
        let cfg = gearsim::config::load(p, o).unwrap_or_else(|e| panic!("{e}"));
        gearsim::scenario::run::assemble_cached(&cfg, Some(&cache)).unwrap()
    };
    for _ in 0..2 {
        for p in &paths {
            let m = assemble(p, &[]);
            let fresh = m.catalogue();
            let shared = m.channels();
            assert_eq!(shared.len(), fresh.len(), "{}", p.display());
            let mut sim = gearsim::system::Sim::new(m.clone());
            let x = m.rest_state();
            let mut d = vec![0.0; x.len()];
            sim.rhs(0.0, &x, &mut d);
            for (a, b) in shared.iter().zip(fresh.iter()) {
                assert!(a.name == b.name && a.unit == b.unit, "{}: {} against {}", p.display(), a.name, b.name);
                let (va, vb) = (sim.channel_value(&a.source, &x), sim.channel_value(&b.source, &x));
                assert_eq!(va.to_bits(), vb.to_bits(), "{}: {} {va} against {vb}", p.display(), a.name);
            }
        }
    }
    let drop = dir.join("main_gear_drop_3p05_vertical.toml");
    let a = assemble(&drop, &[]);
    let b = assemble(&drop, &["oleo.discharge_coefficient=0.6".to_string()]);
    assert!(std::ptr::eq(a.channels().as_ptr(), b.channels().as_ptr()));
    let aircraft = assemble(&dir.join("single_aisle_rough_runway.toml"), &[]);
    assert!(!std::ptr::eq(a.channels().as_ptr(), aircraft.channels().as_ptr()) && !aircraft.has_catalogue_key(&a.catalogue_key()));
}

/// The shipped leg-sizing study sweeps the beam-element leg's sliding tube (its wall and
/// diameter, through `structure.beam.lower.…`) on the spin-up drop: each case's leg is
/// the one those dimensions build — the spring-back drag load falls as the tube stiffens,
/// at every diameter and both sink rates (a softer leg winds back further at spin-up and
/// releases more), and every case's metrics are those of the configuration run alone with
/// the same `--set`.
#[test]
fn leg_sizing_study_sweeps_the_beam_legs_tube() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    run(&root().join("studies/leg_sizing.toml"), &out, &["--quiet"]);
    let mut cases: Vec<[f64; 4]> = Vec::new();
    for p in gearsim::study::dataset::parts(&out) {
        for b in ParquetRecordBatchReaderBuilder::try_new(File::open(&p).unwrap()).unwrap().build().unwrap() {
            let b: RecordBatch = b.unwrap();
            let f = |n: &str| {
                b.column_by_name(n).unwrap_or_else(|| panic!("no column {n}")).as_any().downcast_ref::<Float64Array>().unwrap().clone()
            };
            let (w, dia, sink, sb) = (f("wall_thickness"), f("outer_diameter"), f("sink_rate"), f("main_spring_back_load"));
            for i in 0..b.num_rows() {
                cases.push([w.value(i), dia.value(i), sink.value(i), sb.value(i)]);
            }
        }
    }
    assert_eq!(cases.len(), 30);
    cases.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for dia in [0.18, 0.20, 0.22] {
        for sink in [3.05, 3.66] {
            let sb: Vec<f64> = cases.iter().filter(|c| c[1] == dia && c[2] == sink).map(|c| c[3]).collect();
            assert_eq!(sb.len(), 5);
            assert!(sb.windows(2).all(|p| p[1] < p[0]), "{dia} m at {sink} m/s: {sb:?}");
        }
    }
    let one = cases.iter().find(|c| c[0] == 0.013 && c[1] == 0.22 && c[2] == 3.66).unwrap();
    let cfg = crate::common::load(
        "main_gear_drop_3p05_beam",
        &["structure.beam.lower.wall_thickness=0.013", "structure.beam.lower.outer_diameter=0.22", "scenario.sink_rate=3.66"],
    );
    assert_eq!(crate::common::run(&cfg).metric("main_spring_back_load"), one[3]);
}
