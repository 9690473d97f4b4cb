//! A self-contained HTML report of a results folder — a study, an optimisation or a single
//! run — for people to look at before they read tables, and to attach to their own
//! reports: one file, plots as inline SVG, a few lines of inline script, no fetches.
//!
//! A study's report has its description, design and provenance; the envelope with each
//! extreme's critical case, linked to that case's time histories; the grouped envelopes;
//! a histogram of each metric and scatter plots of it against each parameter with the
//! critical points marked; Sobol' indices with their intervals (Saltelli designs); and the
//! failed cases with their reasons. It stays light however large the study: histograms
//! bin every case, scatter plots draw a fixed sample of them (plus the critical ones), and
//! time histories are thinned to the pixel columns they are drawn on.
//!
//! `gearsim report DIR [--out FILE]`, or `study run … --report`, writes it.

pub mod html;
pub mod svg;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::*;
use serde_json::Value as Json;

use crate::output::manifest::write_atomic;
use crate::output::OutputError;
use crate::scenario::Figure;
use crate::study::spec::StudyFile;
use html::{esc, table, Section, Td};

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    #[error("{dir}: not a gearsim results folder ({reason})")]
    NotResults { dir: PathBuf, reason: String },
    #[error("{file}: {message}")]
    Read { file: PathBuf, message: String },
    #[error(transparent)]
    Write(#[from] OutputError),
}

fn read_err(file: &Path) -> impl Fn(PolarsError) -> ReportError + '_ {
    move |e| ReportError::Read { file: file.to_path_buf(), message: e.to_string() }
}

/// What was written.
#[derive(Debug, Clone)]
pub struct Written {
    pub path: PathBuf,
    pub bytes: usize,
    /// What kind of folder it reported on: "study", "optimisation" or "run".
    pub kind: &'static str,
    pub sections: Vec<String>,
    pub charts: usize,
}

/// Most points a scatter plot draws (besides its critical points); fewer when a study
/// has many metric–parameter pairs, so the report stays a few megabytes.
const SCATTER_POINTS: usize = 400;
/// Most bytes of critical-case time histories; cases past it are listed, not drawn.
const HISTORY_BYTES: usize = 2_500_000;
/// Most failed cases listed one by one.
const MAX_FAILURES: usize = 500;

/// Writes the report of results folder `dir` to `out` (default `dir/report.html`).
pub fn write(dir: &Path, out: Option<&Path>) -> Result<Written, ReportError> {
    let out = out.map(Path::to_path_buf).unwrap_or_else(|| dir.join("report.html"));
    let (kind, title, subtitle, sections) = if has_study_manifest(dir) {
        let (t, s, x) = study_report(dir)?;
        ("study", t, s, x)
    } else if dir.join("history.parquet").exists() && dir.join("manifest.json").exists() {
        let (t, s, x) = optimisation_report(dir)?;
        ("optimisation", t, s, x)
    } else if dir.join("manifest.json").exists() && dir.join("summary.json").exists() {
        let (t, s, x) = run_report(dir)?;
        ("run", t, s, x)
    } else {
        return Err(ReportError::NotResults { dir: dir.to_path_buf(), reason: "no manifest-shard-*.json (a study), history.parquet with manifest.json (an optimisation) or manifest.json with summary.json (a run)".into() });
    };
    let footer = format!("Written by gearsim {} at {} from {}.", crate::version(), crate::output::manifest::utc_now(), dir.display());
    let page = html::page(&title, &subtitle, &sections, &footer);
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| OutputError::write(parent, e))?;
    }
    write_atomic(&out, page.as_bytes())?;
    Ok(Written {
        bytes: page.len(),
        kind,
        charts: page.matches("<svg").count(),
        sections: sections.iter().map(|s| s.title.clone()).collect(),
        path: out,
    })
}

fn has_study_manifest(dir: &Path) -> bool {
    !shard_manifests(dir).is_empty()
}

/// The shard manifests of a study folder, in name order.
fn shard_manifests(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("manifest-shard-") && n.ends_with(".json")))
        .collect();
    v.sort();
    v
}

fn read_json(path: &Path) -> Result<Json, ReportError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReportError::Read { file: path.to_path_buf(), message: e.to_string() })?;
    serde_json::from_str(&text).map_err(|e| ReportError::Read { file: path.to_path_buf(), message: format!("not valid JSON: {e}") })
}

fn read_parquet(path: &Path) -> Result<DataFrame, ReportError> {
    LazyFrame::scan_parquet(PlRefPath::new(path.to_string_lossy().as_ref()), ScanArgsParquet::default())
        .and_then(|l| l.collect())
        .map_err(read_err(path))
}

fn jstr<'a>(v: &'a Json, k: &str) -> &'a str {
    v.get(k).and_then(Json::as_str).unwrap_or("")
}

/// A column as numbers (NaN where null or not numeric).
fn floats(df: &DataFrame, name: &str) -> Vec<f64> {
    match df.column(name).and_then(|c| c.cast(&DataType::Float64)) {
        Ok(c) => match c.f64() {
            Ok(ca) => (0..ca.len()).map(|i| ca.get(i).unwrap_or(f64::NAN)).collect(),
            Err(_) => vec![f64::NAN; df.height()],
        },
        Err(_) => vec![f64::NAN; df.height()],
    }
}

/// A column as text.
fn texts(df: &DataFrame, name: &str) -> Vec<String> {
    match df.column(name).and_then(|c| c.cast(&DataType::String)) {
        Ok(c) => match c.str() {
            Ok(ca) => (0..ca.len()).map(|i| ca.get(i).unwrap_or("").to_string()).collect(),
            Err(_) => vec![String::new(); df.height()],
        },
        Err(_) => vec![String::new(); df.height()],
    }
}

/// A cell of any frame, for a table.
fn cell(df: &DataFrame, col: &str, i: usize) -> Td {
    match df.column(col).and_then(|c| c.get(i)) {
        Ok(AnyValue::Float64(v)) => Td::Num(v),
        Ok(AnyValue::Float32(v)) => Td::Num(v as f64),
        Ok(AnyValue::Null) => Td::Text("–".into()),
        Ok(AnyValue::String(s)) => Td::Text(s.to_string()),
        Ok(v) => Td::Text(v.to_string()),
        Err(_) => Td::Text("?".into()),
    }
}

/// A whole frame as a table, its columns in order.
fn frame_table(df: &DataFrame) -> String {
    let names: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
    let rows: Vec<Vec<Td>> = (0..df.height()).map(|i| names.iter().map(|n| cell(df, n, i)).collect()).collect();
    table("data", &names, &rows)
}

fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() || unit == "-" {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// The `<pre>` of each input file, folded.
fn inputs_block(files: &[(String, String)]) -> String {
    let mut s = String::new();
    for (p, text) in files {
        s.push_str(&format!("<details><summary>{}</summary><pre>{}</pre></details>", esc(p), esc(text)));
    }
    s
}

/// `[[path, text], …]` or `[{path, text}, …]` from a manifest.
fn file_list(v: Option<&Json>) -> Vec<(String, String)> {
    v.and_then(Json::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|e| match e {
                    Json::Array(pt) if pt.len() == 2 => Some((pt[0].as_str()?.to_string(), pt[1].as_str()?.to_string())),
                    Json::Object(_) => Some((jstr(e, "path").to_string(), jstr(e, "text").to_string())),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default()
}

/// "0.1.0 (abc123)" → ("0.1.0", "abc123").
fn version_parts(v: &str) -> (String, String) {
    match v.split_once(" (") {
        Some((a, b)) => (a.to_string(), b.trim_end_matches(')').to_string()),
        None => (v.to_string(), "unknown".into()),
    }
}

fn kv_table(rows: &[(&str, String)]) -> String {
    let r: Vec<Vec<Td>> = rows.iter().map(|(k, v)| vec![Td::Text(k.to_string()), Td::Text(v.clone())]).collect();
    table("kv", &["".into(), "".into()], &r).replacen("<thead><tr><th></th><th></th></tr></thead>", "", 1)
}

// ---------------------------------------------------------------------------------------
// Study

struct Param {
    name: String,
    unit: String,
    numbers: Vec<f64>,
    /// For file-valued parameters: the name index of each row, and the names.
    categories: Option<(Vec<usize>, Vec<String>)>,
}

type Sections = (String, String, Vec<Section>);

fn study_report(dir: &Path) -> Result<Sections, ReportError> {
    let manifests = shard_manifests(dir);
    let ms: Vec<Json> = manifests.iter().map(|p| read_json(p)).collect::<Result<_, _>>()?;
    let m = &ms[0];
    let study: StudyFile = toml::from_str(jstr(m, "study_text"))
        .map_err(|e| ReportError::Read { file: manifests[0].clone(), message: format!("its study_text is not a study file: {e}") })?;
    let columns: Vec<(String, String)> = m.get("columns").and_then(|c| serde_json::from_value(c.clone()).ok()).unwrap_or_default();
    let unit_of = |n: &str| columns.iter().find(|c| c.0 == n).map(|c| c.1.clone()).unwrap_or_default();
    let total = m.get("cases").and_then(Json::as_u64).unwrap_or(0);
    let cases_dir = crate::study::dataset::cases_dir(dir);
    if crate::study::dataset::parts(dir).is_empty() {
        return Err(ReportError::NotResults {
            dir: dir.to_path_buf(),
            reason: format!("{} holds no Parquet parts yet", cases_dir.display()),
        });
    }
    let lazy = crate::study::envelope::scan(dir).map_err(|e| ReportError::Read { file: cases_dir.clone(), message: e.to_string() })?;
    let df = lazy.sort(["case_id"], SortMultipleOptions::default()).collect().map_err(read_err(&cases_dir))?;
    let n = df.height();
    let ids: Vec<u64> = floats(&df, "case_id").into_iter().map(|v| v as u64).collect();
    let status = texts(&df, "status");
    let ok: Vec<usize> = (0..n).filter(|&i| status[i] == "ok").collect();
    let param_names: Vec<String> = study.parameters.iter().map(|p| p.name.clone()).collect();
    let metric_names: Vec<String> = {
        let start = 1 + param_names.len();
        let stop = columns.iter().position(|c| c.0 == "status").unwrap_or(columns.len());
        columns.get(start..stop).map(|c| c.iter().map(|c| c.0.clone()).collect()).unwrap_or_default()
    };
    let params: Vec<Param> = study
        .parameters
        .iter()
        .map(|p| {
            let unit = unit_of(&p.name);
            if p.files.is_empty() {
                Param { name: p.name.clone(), unit, numbers: floats(&df, &p.name), categories: None }
            } else {
                let t = texts(&df, &p.name);
                let mut names: Vec<String> = t.clone();
                names.sort();
                names.dedup();
                let idx = t.iter().map(|v| names.iter().position(|n| n == v).unwrap_or(0)).collect();
                Param { name: p.name.clone(), unit, numbers: vec![f64::NAN; n], categories: Some((idx, names)) }
            }
        })
        .collect();
    let row_of: BTreeMap<u64, usize> = ids.iter().enumerate().map(|(i, &c)| (c, i)).collect();
    let histories: BTreeMap<u64, PathBuf> = std::fs::read_dir(dir.join("histories"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let id = name.strip_prefix("case_")?.parse::<u64>().ok()?;
            Some((id, e.path()))
        })
        .collect();

    let mut sections = Vec::new();

    // The study: description, design, provenance.
    {
        let mut b = String::new();
        if !study.description.is_empty() {
            b.push_str(&format!("<p>{}</p>", esc(&study.description)));
        }
        let failed = n - ok.len();
        let done = format!(
            "{n} of {total} cases in the dataset{}; {} completed, {failed} failed or diverged",
            if (n as u64) < total { " (incomplete: run the remaining shards or resume)" } else { "" },
            ok.len()
        );
        b.push_str(&format!("<p class=\"{}\">{}</p>", if failed == 0 && n as u64 == total { "ok" } else { "bad" }, esc(&done)));
        b.push_str("<h3>Design</h3>");
        let plan: Vec<String> = m
            .get("plan")
            .and_then(|p| serde_json::from_value(p.clone()).ok())
            .unwrap_or_else(|| m.get("design").and_then(|p| serde_json::from_value(p.clone()).ok()).unwrap_or_default());
        b.push_str(&format!("<pre>{}</pre>", esc(&plan.join("\n"))));
        let rows: Vec<Vec<Td>> = study
            .parameters
            .iter()
            .map(|p| {
                let how = if !p.values.is_empty() {
                    format!("values {}", p.values.iter().map(|v| svg::num(*v)).collect::<Vec<_>>().join(", "))
                } else if !p.files.is_empty() {
                    format!("files {}", p.files.join(", "))
                } else if let Some(d) = &p.distribution {
                    serde_json::to_string(d).unwrap_or_default().replace(['{', '}', '"'], "").replace(',', ", ").replace(':', " ")
                } else {
                    "from the design rows".into()
                };
                let paths = std::iter::once(&p.path).chain(&p.also).cloned().collect::<Vec<_>>().join(", ");
                vec![Td::Text(p.name.clone()), Td::Text(paths), Td::Text(unit_of(&p.name)), Td::Text(how)]
            })
            .collect();
        b.push_str(&table(
            "data",
            &["parameter".into(), "configuration path".into(), "unit".into(), "values or distribution".into()],
            &rows,
        ));
        b.push_str("<h3>Provenance</h3>");
        let (version, rev) = version_parts(jstr(m, "gearsim_version"));
        let shards: Vec<String> = ms
            .iter()
            .map(|s| {
                format!(
                    "{}/{} ({} ran, {} resumed, {} failed, {:.1} s on {} threads, {} → {})",
                    s["shard"]["index"],
                    s["shard"]["count"],
                    s["report"]["ran"],
                    s["report"]["resumed"],
                    s["report"]["failed"],
                    s["report"]["wall_time_s"].as_f64().unwrap_or(f64::NAN),
                    s["threads"],
                    jstr(s, "started_utc"),
                    jstr(s, "finished_utc")
                )
            })
            .collect();
        b.push_str(&kv_table(&[
            ("gearsim version", version),
            ("git revision", rev),
            ("study file", jstr(m, "study").to_string()),
            ("base configuration", jstr(m, "base_configuration").to_string()),
            ("seed", m["seed"].to_string()),
            ("shards", shards.join("; ")),
        ]));
        let mut files = vec![(jstr(m, "study").to_string(), jstr(m, "study_text").to_string())];
        files.extend(file_list(m.get("configuration_files")));
        b.push_str("<h3>Input files</h3>");
        b.push_str(&inputs_block(&files));
        sections.push(Section { id: "study".into(), title: "Study".into(), body: b });
    }

    // The envelope.
    let mut critical: BTreeMap<u64, Vec<String>> = BTreeMap::new();
    let mut marks: BTreeMap<String, Vec<(u64, &'static str)>> = BTreeMap::new();
    {
        let mut b = String::new();
        let ep = dir.join("envelope.parquet");
        if ep.exists() {
            let e = read_parquet(&ep)?;
            let (metric, stat, unit, value, case) =
                (texts(&e, "metric"), texts(&e, "stat"), texts(&e, "unit"), floats(&e, "value"), floats(&e, "case_id"));
            let mut header: Vec<String> = ["metric", "stat", "value", "unit", "critical case"].map(String::from).to_vec();
            header.extend(param_names.iter().map(|p| with_unit(p, &unit_of(p))));
            let mut rows = Vec::new();
            for i in 0..e.height() {
                let id = case[i] as u64;
                let link = if histories.contains_key(&id) { format!("<a href=\"#case-{id}\">case {id}</a>") } else { format!("case {id}") };
                let mut r = vec![
                    Td::Text(metric[i].clone()),
                    Td::Text(stat[i].clone()),
                    Td::Num(value[i]),
                    Td::Text(unit[i].clone()),
                    Td::Html(link),
                ];
                r.extend(param_names.iter().map(|p| cell(&e, p, i)));
                rows.push(r);
                critical.entry(id).or_default().push(format!("{} {}", stat[i], metric[i]));
                marks.entry(metric[i].clone()).or_default().push((id, if stat[i] == "max" { "max" } else { "min" }));
            }
            b.push_str("<p>Each metric's largest and smallest value over the completed cases, and the case that reaches it (ties: the lowest case id). Cases with time histories link to them.</p>");
            b.push_str(&table("data", &header, &rows));
        } else {
            b.push_str("<p class=\"muted\">No envelope.parquet: the envelope is computed after a complete run (all shards). <code>gearsim study envelope</code> computes it from the merged shards.</p>");
        }
        sections.push(Section { id: "envelope".into(), title: "Envelope".into(), body: b });
    }

    // Grouped envelopes.
    {
        let mut grouped: Vec<PathBuf> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("envelope_") && n.ends_with(".parquet")))
            .collect();
        grouped.sort();
        if !grouped.is_empty() {
            let mut b = String::new();
            for g in &grouped {
                let name = g.file_stem().and_then(|s| s.to_str()).unwrap_or("").trim_start_matches("envelope_").to_string();
                let spec = study.envelopes.iter().find(|e| e.name == name);
                let by = spec.map(|e| format!(" — maximum of each metric per {}", e.by.join(" × "))).unwrap_or_default();
                b.push_str(&format!("<h3>{}{}</h3>", esc(&name), esc(&by)));
                b.push_str(&frame_table(&read_parquet(g)?));
            }
            sections.push(Section { id: "grouped".into(), title: "Grouped envelopes".into(), body: b });
        }
    }

    // Study plots the study file asked for ([[plots]]), as written.
    {
        let mut b = String::new();
        for p in &study.plots {
            let f = dir.join(format!("plot_{}.svg", p.name));
            if let Ok(text) = std::fs::read_to_string(&f) {
                b.push_str(&format!("<h3>{}</h3>{}", esc(&p.name), inline_svg(&text)));
            }
        }
        if !b.is_empty() {
            sections.push(Section { id: "study-plots".into(), title: "Study plots".into(), body: b });
        }
    }

    // Distributions and scatter plots.
    {
        let varying: Vec<&Param> =
            params.iter().filter(|p| p.categories.as_ref().map_or_else(|| is_varying(&p.numbers, &ok), |c| c.1.len() > 1)).collect();
        // Each metric column read once; the constant ones are named, not drawn.
        let plotted: Vec<(&String, Vec<f64>)> =
            metric_names.iter().map(|m| (m, floats(&df, m))).filter(|(_, v)| is_varying(v, &ok)).collect();
        let pairs = (plotted.len() * varying.len()).max(1);
        let per = (120_000 / pairs).clamp(60, SCATTER_POINTS);
        let sample: Vec<usize> = if ok.len() <= per { ok.clone() } else { (0..per).map(|k| ok[k * ok.len() / per]).collect() };
        let mut b = format!(
            "<p>Histograms bin all {} completed cases; scatter plots show {} of them, evenly spread over the case ids, with the critical cases in red. {}</p>",
            ok.len(),
            sample.len(),
            if plotted.len() < metric_names.len() { format!("Metrics that are the same in every case are left out: {}.", metric_names.iter().filter(|m| !plotted.iter().any(|(p, _)| p == m)).map(|s| s.as_str()).collect::<Vec<_>>().join(", ")) } else { String::new() }
        );
        for (k, (mname, y)) in plotted.iter().enumerate() {
            let unit = unit_of(mname);
            let label = with_unit(mname, &unit);
            let crit: Vec<(usize, String)> = marks
                .get(*mname)
                .map(|v| v.iter().filter_map(|(id, st)| row_of.get(id).map(|&r| (r, format!("{st}: case {id}")))).collect())
                .unwrap_or_default();
            let crit_ref: Vec<(usize, &str)> = crit.iter().map(|(r, l)| (*r, l.as_str())).collect();
            let yok: Vec<f64> = ok.iter().map(|&i| y[i]).collect();
            let hmarks: Vec<(f64, &str)> = crit.iter().map(|(r, l)| (y[*r], l.as_str())).collect();
            b.push_str(&format!(
                "<details id=\"metric-{}\"{}><summary>{}</summary><div class=\"charts\">",
                esc(mname),
                if k < 2 { " open" } else { "" },
                esc(&label)
            ));
            b.push_str(&svg::histogram(&format!("Distribution of {mname}"), &yok, 30, &label, &hmarks));
            for p in &varying {
                let xl = with_unit(&p.name, &p.unit);
                let x = match &p.categories {
                    Some((idx, names)) => svg::XAxis::Categories { index: idx, names },
                    None => svg::XAxis::Numbers(&p.numbers),
                };
                b.push_str(&svg::scatter(&format!("{mname} against {}", p.name), x, y, &sample, &crit_ref, &xl, mname));
            }
            b.push_str("</div></details>");
        }
        sections.push(Section { id: "distributions".into(), title: "Distributions".into(), body: b });
    }

    // Sobol' indices.
    let sp = dir.join("sensitivity.parquet");
    if sp.exists() {
        let s = read_parquet(&sp)?;
        let (metric, param) = (texts(&s, "metric"), texts(&s, "parameter"));
        let cols: Vec<Vec<f64>> = ["first_order", "first_order_low", "first_order_high", "total", "total_low", "total_high"]
            .iter()
            .map(|c| floats(&s, c))
            .collect();
        let mut b = String::from("<p>Sobol' first-order (S<sub>i</sub>) and total (S<sub>Ti</sub>) indices from the Saltelli design (Saltelli 2010, Jansen 1999 estimators), with bootstrap 95 % intervals.</p><div class=\"charts\">");
        let mut metrics_seen: Vec<&String> = Vec::new();
        for mm in &metric {
            if !metrics_seen.contains(&mm) {
                metrics_seen.push(mm);
            }
        }
        for mm in metrics_seen {
            let rows: Vec<usize> = (0..s.height()).filter(|&i| &metric[i] == mm).collect();
            let labels: Vec<String> = rows.iter().map(|&i| param[i].clone()).collect();
            let bar = |v: usize, lo: usize, hi: usize| {
                rows.iter().map(|&i| svg::Bar { value: cols[v][i], low: cols[lo][i], high: cols[hi][i] }).collect::<Vec<_>>()
            };
            b.push_str(&svg::bars(
                &format!("Sobol' indices of {mm}"),
                &labels,
                &[("first order", bar(0, 1, 2)), ("total", bar(3, 4, 5))],
                mm,
            ));
        }
        b.push_str("</div>");
        b.push_str("<details><summary>Table</summary>");
        b.push_str(&frame_table(&s));
        b.push_str("</details>");
        sections.push(Section { id: "sensitivity".into(), title: "Sensitivity".into(), body: b });
    }

    // Failures.
    {
        let msg = texts(&df, "message");
        let bad: Vec<usize> = (0..n).filter(|&i| status[i] != "ok").collect();
        let mut b = String::new();
        if bad.is_empty() {
            b.push_str("<p class=\"ok\">Every case completed.</p>");
        } else {
            let mut by: BTreeMap<&str, usize> = BTreeMap::new();
            for &i in &bad {
                *by.entry(status[i].as_str()).or_default() += 1;
            }
            b.push_str(&format!(
                "<p class=\"bad\">{} cases did not complete: {}.{}</p>",
                bad.len(),
                by.iter().map(|(k, v)| format!("{v} {k}")).collect::<Vec<_>>().join(", "),
                if bad.len() > MAX_FAILURES {
                    format!(" The first {MAX_FAILURES} are listed; the dataset has them all.")
                } else {
                    String::new()
                }
            ));
            let mut header: Vec<String> = ["case", "status", "reason"].map(String::from).to_vec();
            header.extend(param_names.iter().map(|p| with_unit(p, &unit_of(p))));
            let rows: Vec<Vec<Td>> = bad
                .iter()
                .take(MAX_FAILURES)
                .map(|&i| {
                    let mut r = vec![Td::Num(ids[i] as f64), Td::Text(status[i].clone()), Td::Text(msg[i].clone())];
                    r.extend(param_names.iter().map(|p| cell(&df, p, i)));
                    r
                })
                .collect();
            b.push_str(&table("data", &header, &rows));
        }
        sections.push(Section { id: "failures".into(), title: "Failures".into(), body: b });
    }

    // Critical cases with their time histories.
    if !histories.is_empty() {
        let mut b = String::from("<p>Each case's time histories, re-run exactly from its parameters and thinned for display (the full histories are in <code>histories/</code>).</p>");
        let mut shown: Vec<u64> = critical.keys().copied().filter(|id| histories.contains_key(id)).collect();
        if shown.is_empty() {
            shown = histories.keys().copied().collect();
        }
        for id in shown {
            let why = critical.get(&id).map(|v| v.join(", ")).unwrap_or_default();
            b.push_str(&format!(
                "<details id=\"case-{id}\"><summary>case {id}{}</summary>",
                if why.is_empty() { String::new() } else { format!(" — {}", esc(&why)) }
            ));
            if let Some(&r) = row_of.get(&id) {
                let kv: Vec<(&str, String)> = param_names
                    .iter()
                    .map(|p| {
                        (
                            p.as_str(),
                            match cell(&df, p, r) {
                                Td::Num(v) => format!("{} {}", svg::num(v), unit_of(p).trim_start_matches('-')),
                                Td::Text(t) => t,
                                Td::Html(h) => h,
                            },
                        )
                    })
                    .collect();
                b.push_str(&kv_table(&kv));
            }
            if b.len() > HISTORY_BYTES {
                b.push_str("<p class=\"muted\">Not drawn here, to keep the report small: the history is in <code>histories/</code>.</p>");
            } else {
                b.push_str(&history_figures(&histories[&id])?);
            }
            b.push_str("</details>");
        }
        sections.push(Section { id: "cases".into(), title: "Critical cases".into(), body: b });
    }

    let title = format!("Study {}", study.name);
    let subtitle = format!(
        "{} cases · {}",
        total,
        if study.description.is_empty() { jstr(m, "study").to_string() } else { study.description.clone() }
    );
    Ok((title, subtitle, sections))
}

/// Whether the values of rows `rows` are not all the same (NaN left out).
fn is_varying(v: &[f64], rows: &[usize]) -> bool {
    let mut it = rows.iter().map(|&i| v[i]).filter(|x| x.is_finite());
    match it.next() {
        Some(first) => it.any(|x| x != first),
        None => false,
    }
}

/// An SVG file (as plotters writes it) for inlining: without an XML declaration.
fn inline_svg(text: &str) -> String {
    let start = text.find("<svg").unwrap_or(0);
    text[start..].to_string()
}

/// The figures of a run folder (as its manifest lists them), drawn from its time history.
fn history_figures(dir: &Path) -> Result<String, ReportError> {
    let mp = dir.join("manifest.json");
    let th = dir.join("time_history.parquet");
    if !mp.exists() || !th.exists() {
        return Ok("<p class=\"muted\">No time history in this folder.</p>".into());
    }
    let m = read_json(&mp)?;
    let figures: Vec<Figure> = m.get("figures").and_then(|f| serde_json::from_value(f.clone()).ok()).unwrap_or_default();
    let df = read_parquet(&th)?;
    let names: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
    let mut cache: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut col = |n: &str| cache.entry(n.to_string()).or_insert_with(|| floats(&df, n)).clone();
    let mut s = String::from("<div class=\"charts\">");
    let mut drawn = 0;
    for f in &figures {
        type Panel = (String, Vec<(String, Vec<f64>, Vec<f64>)>);
        let mut panels_data: Vec<Panel> = Vec::new();
        for p in &f.panels {
            let series: Vec<(String, Vec<f64>, Vec<f64>)> = p
                .series
                .iter()
                .filter(|sr| names.contains(&sr.x) && names.contains(&sr.y))
                .map(|sr| (sr.label.clone(), col(&sr.x), col(&sr.y).into_iter().map(|v| v * sr.scale).collect()))
                .collect();
            if !series.is_empty() {
                panels_data.push((p.y_label.clone(), series));
            }
        }
        if panels_data.is_empty() {
            continue;
        }
        let panels: Vec<svg::LinePanel> = panels_data
            .iter()
            .map(|(yl, ser)| svg::LinePanel {
                y_label: yl.clone(),
                lines: ser.iter().map(|(l, x, y)| svg::Line { label: l.clone(), x, y: y.clone() }).collect(),
            })
            .collect();
        s.push_str(&svg::line_panels(&f.title, &f.x_label, &panels, 640.0));
        drawn += 1;
    }
    if drawn == 0 {
        // A folder from before figures were listed: the time history's first channels.
        let t = col("time");
        let chosen: Vec<&String> = names.iter().filter(|n| *n != "time").take(6).collect();
        let data: Vec<(String, Vec<f64>)> = chosen.iter().map(|n| (n.to_string(), col(n))).collect();
        let panels: Vec<svg::LinePanel> = data
            .iter()
            .map(|(n, y)| svg::LinePanel { y_label: n.clone(), lines: vec![svg::Line { label: String::new(), x: &t, y: y.clone() }] })
            .collect();
        if !panels.is_empty() {
            s.push_str(&svg::line_panels("Time history", "time (s)", &panels, 640.0));
        }
    }
    s.push_str("</div>");
    Ok(s)
}

// ---------------------------------------------------------------------------------------
// Optimisation

fn optimisation_report(dir: &Path) -> Result<Sections, ReportError> {
    let mp = dir.join("manifest.json");
    let m = read_json(&mp)?;
    let r = &m["report"];
    let h = read_parquet(&dir.join("history.parquet"))?;
    let variables: Vec<(String, f64, f64)> = r.get("variables").and_then(|v| serde_json::from_value(v.clone()).ok()).unwrap_or_default();
    let names: Vec<String> = h.get_column_names().iter().map(|s| s.to_string()).collect();
    let mut sections = Vec::new();
    {
        let mut b = String::new();
        let feasible = r["feasible"].as_bool().unwrap_or(false);
        b.push_str(&format!(
            "<p class=\"{}\">{}</p>",
            if feasible { "ok" } else { "bad" },
            esc(&format!(
                "{}: {} — objective {} → {} {} ({:+.2} %), {}",
                if feasible { "feasible" } else { "infeasible" },
                jstr(r, "termination"),
                svg::num(r["baseline_objective"].as_f64().unwrap_or(f64::NAN)),
                svg::num(r["optimum_objective"].as_f64().unwrap_or(f64::NAN)),
                jstr(r, "objective_unit"),
                100.0 * (r["optimum_objective"].as_f64().unwrap_or(f64::NAN) / r["baseline_objective"].as_f64().unwrap_or(f64::NAN) - 1.0),
                if feasible { "every constraint holds" } else { "a constraint is violated" }
            ))
        ));
        let (version, rev) = version_parts(jstr(&m, "gearsim_version"));
        b.push_str(&kv_table(&[
            ("problem file", jstr(&m, "problem").to_string()),
            ("iterations", r["iterations"].to_string()),
            ("simulations", r["simulations"].to_string()),
            ("wall time", format!("{:.1} s", r["wall_time_s"].as_f64().unwrap_or(f64::NAN))),
            ("gearsim version", version),
            ("git revision", rev),
            ("started", jstr(&m, "started_utc").to_string()),
            ("finished", jstr(&m, "finished_utc").to_string()),
        ]));
        let mut files = vec![(jstr(&m, "problem").to_string(), jstr(&m, "problem_text").to_string())];
        files.extend(file_list(m.get("configuration_files")));
        b.push_str("<h3>Input files</h3>");
        b.push_str(&inputs_block(&files));
        sections.push(Section { id: "problem".into(), title: "Problem".into(), body: b });
    }
    {
        // Convergence: the objective, the worst violation and the trust radius by iteration.
        let it = floats(&h, "iteration");
        let obj_col = names.get(2 + variables.len()).cloned().unwrap_or_default();
        let mut panels_data = vec![(with_unit(&obj_col, jstr(r, "objective_unit")), floats(&h, &obj_col))];
        for (c, label) in
            [("max_violation", "worst constraint violation (scaled)"), ("merit", "merit"), ("radius", "trust radius (scaled)")]
        {
            if names.iter().any(|n| n == c) {
                panels_data.push((label.to_string(), floats(&h, c)));
            }
        }
        let panels: Vec<svg::LinePanel> = panels_data
            .iter()
            .map(|(l, y)| svg::LinePanel { y_label: l.clone(), lines: vec![svg::Line { label: String::new(), x: &it, y: y.clone() }] })
            .collect();
        let mut b = format!("<div class=\"charts\">{}</div>", svg::line_panels("Convergence", "iteration", &panels, 720.0));
        b.push_str("<details><summary>Iteration history</summary>");
        b.push_str(&frame_table(&h));
        b.push_str("</details>");
        sections.push(Section { id: "convergence".into(), title: "Convergence".into(), body: b });
    }
    {
        let rows: Vec<Vec<Td>> =
            variables.iter().map(|(n, a, b)| vec![Td::Text(n.clone()), Td::Num(*a), Td::Num(*b), Td::Num(100.0 * (b / a - 1.0))]).collect();
        let mut b = table("data", &["variable".into(), "baseline".into(), "optimum".into(), "change (%)".into()], &rows);
        let comps = r.get("comparisons").and_then(Json::as_array).cloned().unwrap_or_default();
        let rows: Vec<Vec<Td>> = comps
            .iter()
            .map(|c| {
                let f = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
                let bound = jstr(c, "bound");
                let margin = bound.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()).map(|bv| {
                    if bound.starts_with('≤') {
                        bv - f("optimum")
                    } else {
                        f("optimum") - bv
                    }
                });
                let holds = match c["holds"].as_bool() {
                    Some(true) => "<span class=\"ok\">holds</span>".to_string(),
                    Some(false) => "<span class=\"bad\">violated</span>".to_string(),
                    None => "objective".to_string(),
                };
                vec![
                    Td::Text(jstr(c, "case").into()),
                    Td::Text(jstr(c, "metric").into()),
                    Td::Text(jstr(c, "unit").into()),
                    Td::Num(f("baseline")),
                    Td::Num(f("optimum")),
                    Td::Num(f("recheck")),
                    Td::Text(bound.into()),
                    margin.map_or(Td::Text("–".into()), Td::Num),
                    Td::Html(holds),
                ]
            })
            .collect();
        b.push_str("<h3>Load cases: baseline, optimum and the study-engine re-check</h3>");
        b.push_str(&table(
            "data",
            &["case", "metric", "unit", "baseline", "optimum", "re-check", "bound", "margin", ""].map(String::from),
            &rows,
        ));
        if let Ok(text) = std::fs::read_to_string(dir.join("before_after.svg")) {
            b.push_str(&format!("<h3>Baseline against optimum</h3>{}", inline_svg(&text)));
        }
        sections.push(Section { id: "result".into(), title: "Baseline and optimum".into(), body: b });
    }
    let name = Path::new(jstr(&m, "problem")).file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
    Ok((format!("Optimisation {name}"), jstr(r, "termination").to_string(), sections))
}

// ---------------------------------------------------------------------------------------
// Single run

fn run_report(dir: &Path) -> Result<Sections, ReportError> {
    let m = read_json(&dir.join("manifest.json"))?;
    let summary = read_json(&dir.join("summary.json"))?;
    let mut sections = Vec::new();
    {
        let status = summary["status"]["status"].as_str().unwrap_or("unknown").to_string();
        let (version, rev) = version_parts(jstr(&m, "gearsim_version"));
        let mut b = String::new();
        if !jstr(&m, "description").is_empty() {
            b.push_str(&format!("<p>{}</p>", esc(jstr(&m, "description"))));
        }
        b.push_str(&kv_table(&[
            ("configuration", jstr(&m, "configuration").to_string()),
            (
                "overrides",
                m["overrides"].as_array().map(|a| a.iter().filter_map(Json::as_str).collect::<Vec<_>>().join(", ")).unwrap_or_default(),
            ),
            ("status", status),
            ("steps", m["steps"].to_string()),
            ("derivative evaluations", m["derivative_evaluations"].to_string()),
            ("energy balance error", format!("{:.2e} of the energy to absorb", m["energy_balance_error"].as_f64().unwrap_or(f64::NAN))),
            ("wall time", format!("{:.3} s", m["wall_time_s"].as_f64().unwrap_or(f64::NAN))),
            ("gearsim version", version),
            ("git revision", rev),
            ("started", jstr(&m, "started_utc").to_string()),
        ]));
        b.push_str("<h3>Input files</h3>");
        b.push_str(&inputs_block(&file_list(m.get("inputs"))));
        sections.push(Section { id: "case".into(), title: "Case".into(), body: b });
    }
    {
        let mut rows = Vec::new();
        flatten("", &summary, &mut rows);
        let r: Vec<Vec<Td>> =
            rows.into_iter().filter(|(k, _)| k != "name" && !k.starts_with("status")).map(|(k, v)| vec![Td::Text(k), v]).collect();
        let b = table("data", &["quantity".into(), "value".into()], &r);
        sections.push(Section { id: "summary".into(), title: "Summary".into(), body: b });
    }
    sections.push(Section { id: "figures".into(), title: "Figures".into(), body: history_figures(dir)? });
    let name = jstr(&m, "name").to_string();
    Ok((format!("Run {name}"), jstr(&m, "description").to_string(), sections))
}

/// A JSON tree as (dotted path, value) rows: arrays of objects named by their `leg` or
/// `name` field when they have one.
fn flatten(prefix: &str, v: &Json, out: &mut Vec<(String, Td)>) {
    let join = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
    match v {
        Json::Object(o) => {
            for (k, x) in o {
                flatten(&join(k), x, out);
            }
        }
        Json::Array(a) if a.iter().all(Json::is_number) && !a.is_empty() => out.push((
            prefix.to_string(),
            Td::Text(a.iter().map(|x| svg::num(x.as_f64().unwrap_or(f64::NAN))).collect::<Vec<_>>().join(", ")),
        )),
        Json::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let key = x.get("leg").or_else(|| x.get("name")).and_then(Json::as_str).map(String::from).unwrap_or_else(|| i.to_string());
                flatten(&join(&key), x, out);
            }
        }
        Json::Number(n) => out.push((prefix.to_string(), Td::Num(n.as_f64().unwrap_or(f64::NAN)))),
        Json::Null => out.push((prefix.to_string(), Td::Text("–".into()))),
        Json::Bool(b) => out.push((prefix.to_string(), Td::Text(b.to_string()))),
        Json::String(s) => out.push((prefix.to_string(), Td::Text(s.clone()))),
    }
}
