//! The study engine: designs over configuration parameters, the parallel case runner, the
//! Parquet case dataset, envelopes, sensitivity indices, sharding and resume.
//!
//! `gearsim study run FILE` runs every case of a study file (or one shard of them) in
//! batches on rayon, reduces each case to metrics while it runs, and writes one row per
//! case to `results/<study>/cases/shard=K/part-*.parquet`; after a complete run it computes the
//! envelopes (polars), the Sobol' indices of a Saltelli design, and the time histories of
//! the critical cases when asked.

pub mod dataset;
pub mod design;
pub mod distribution;
pub mod envelope;
pub mod runner;
pub mod sensitivity;
pub mod spec;

use std::path::{Path, PathBuf};

pub use runner::{RunOptions, RunReport, Shard, StudyObserver, Unobserved};
pub use spec::{Study, StudyError};

use dataset::{Cell, Column, ColumnKind};
use design::BlockKind;
use spec::HistoryCases;

/// Everything a complete run produced after the cases.
#[derive(Debug, Default)]
pub struct PostProcess {
    pub extremes: Vec<envelope::Extreme>,
    pub grouped: Vec<(String, polars::prelude::DataFrame)>,
    pub sensitivity: Vec<(String, String, sensitivity::Indices)>,
    pub histories: Vec<PathBuf>,
    /// The study's plots (PNG and SVG).
    pub plots: Vec<PathBuf>,
}

/// Names of the metric columns (everything between the parameters and `status`).
pub fn metric_columns(study: &Study, cols: &[Column]) -> Vec<Column> {
    cols[1 + study.params.len()..cols.len() - 3].to_vec()
}

/// Envelopes, sensitivity indices and critical time histories of a complete dataset.
pub fn post_process(study: &Study, dir: &Path) -> Result<PostProcess, StudyError> {
    let io = |message: String| StudyError::Io { file: dir.to_path_buf(), message };
    let cols = runner::columns(study)?;
    let metrics = metric_columns(study, &cols);
    let names: Vec<String> = metrics.iter().map(|c| c.name.clone()).collect();
    let params = cols[1..1 + study.params.len()].to_vec();
    let env = |e: envelope::EnvelopeError| io(e.to_string());
    let mut pp = PostProcess { extremes: envelope::extremes(dir, study, &names).map_err(env)?, ..Default::default() };
    let unit_of = |m: &str| metrics.iter().find(|c| c.name == m).map(|c| c.unit.clone()).unwrap_or_default();
    envelope::write_extremes(&dir.join("envelope.parquet"), &pp.extremes, &unit_of, &params).map_err(env)?;
    pp.grouped = envelope::grouped(dir, study, &names, dir).map_err(env)?;
    for p in &study.file.plots {
        if !names.contains(&p.y) {
            return Err(StudyError::Many(vec![StudyError::Invalid {
                file: study.path.clone(),
                field: format!("plots.{}.y", p.name),
                value: format!("\"{}\"", p.y),
                rule: format!("is not a metric of this study ({})", names.join(", ")),
            }]));
        }
        let labelled = |n: &str| match study.params.iter().find(|q| q.name == n) {
            Some(q) if !q.unit.is_empty() => format!("{n} ({})", q.unit),
            _ => n.to_string(),
        };
        pp.plots.extend(
            match p.kind {
                spec::PlotKind::Lines => envelope::plot(dir, p, &unit_of(&p.y), &labelled(&p.x)),
                spec::PlotKind::Boundary => envelope::boundary_plot(dir, p, &labelled(&p.x), &labelled(p.across.as_deref().unwrap_or(""))),
            }
            .map_err(env)?,
        );
    }
    // Sobol' indices from a Saltelli design, with its sample matrices kept beside them.
    if let [b] = study.design.blocks.as_slice() {
        if let BlockKind::Saltelli { base_samples } = b.kind {
            let d = b.params.len();
            let mut rows = Vec::new();
            for m in &names {
                let f = envelope::metric_by_case(dir, m).map_err(env)?;
                for (i, idx) in sensitivity::sobol_indices(&f, d, 200, study.file.seed).into_iter().enumerate() {
                    pp.sensitivity.push((m.clone(), study.params[b.params[i]].name.clone(), idx));
                }
            }
            for (m, p, idx) in &pp.sensitivity {
                rows.push(vec![
                    Cell::Text(m.clone()),
                    Cell::Text(p.clone()),
                    Cell::Float(idx.first_order),
                    Cell::Float(idx.first_order_low),
                    Cell::Float(idx.first_order_high),
                    Cell::Float(idx.total),
                    Cell::Float(idx.total_low),
                    Cell::Float(idx.total_high),
                ]);
            }
            let text = |n: &str| Column { name: n.into(), unit: String::new(), kind: ColumnKind::Text };
            let float = |n: &str| Column { name: n.into(), unit: "-".into(), kind: ColumnKind::Float };
            let sc = vec![
                text("metric"),
                text("parameter"),
                float("first_order"),
                float("first_order_low"),
                float("first_order_high"),
                float("total"),
                float("total_low"),
                float("total_high"),
            ];
            let sch = dataset::schema(&sc, &format!("gearsim {}", crate::version()));
            dataset::write_part(&dir.join("sensitivity.parquet"), &sch, &sc, &rows).map_err(|e| io(e.to_string()))?;
            // The A and B sample matrices (parameter values), so the indices can be
            // recomputed with any tool: rows 0..N of the dataset are A, N..2N are B.
            for (name, offset) in [("A", 0u64), ("B", base_samples as u64)] {
                let mc: Vec<Column> = std::iter::once(Column { name: "case_id".into(), unit: String::new(), kind: ColumnKind::Id })
                    .chain(params.iter().cloned())
                    .collect();
                let mrows: Vec<Vec<Cell>> = (0..base_samples as u64)
                    .map(|j| {
                        let c = offset + j;
                        let mut r = vec![Cell::Id(c)];
                        r.extend(runner::param_cells(study, c));
                        r
                    })
                    .collect();
                let sch = dataset::schema(&mc, &format!("gearsim {}", crate::version()));
                dataset::write_part(&dir.join(format!("saltelli_{name}.parquet")), &sch, &mc, &mrows).map_err(|e| io(e.to_string()))?;
            }
        }
    }
    // Time histories, re-run exactly (the cases are deterministic): of the critical cases,
    // or of every case whose inputs are valid (in parallel; a case that fails is already a
    // row with its reason, and gets no history).
    match study.file.time_histories.cases {
        HistoryCases::None => {}
        HistoryCases::Critical => {
            let mut ids: Vec<u64> = pp.extremes.iter().filter(|e| e.stat == "max").map(|e| e.case_id).collect();
            ids.sort();
            ids.dedup();
            // Each history is an independent re-run into its own folder: in parallel,
            // gathered in case order.
            use rayon::prelude::*;
            let written: Vec<PathBuf> = ids.par_iter().map(|&id| write_history(study, id, dir)).collect::<Result<_, _>>()?;
            pp.histories.extend(written);
        }
        HistoryCases::All => {
            use rayon::prelude::*;
            // A case that fails (its inputs, its trim) is already a row with its reason and
            // gets no history; failing to write one stops.
            let written: Vec<Option<PathBuf>> = (0..study.cases())
                .into_par_iter()
                .map(|id| {
                    let Ok(cfg) = study.case_config_from_document(id) else { return Ok(None) };
                    let out = dir.join("histories").join(format!("case_{id}"));
                    match crate::output::run_to_folder(&cfg, &out, &mut crate::scenario::driver::Quiet) {
                        Ok(_) => Ok(Some(out)),
                        Err(e @ crate::output::ResultsError::Output(_)) => Err(StudyError::Io { file: out, message: e.to_string() }),
                        Err(_) => Ok(None),
                    }
                })
                .collect::<Result<_, _>>()?;
            pp.histories.extend(written.into_iter().flatten());
        }
    }
    Ok(pp)
}

/// Re-runs one case and writes its time history to `histories/case_<id>/`.
pub fn write_history(study: &Study, case: u64, dir: &Path) -> Result<PathBuf, StudyError> {
    let cfg = study.case_config_from_document(case)?;
    let out = dir.join("histories").join(format!("case_{case}"));
    crate::output::run_to_folder(&cfg, &out, &mut crate::scenario::driver::Quiet)
        .map_err(|e| StudyError::Io { file: out.clone(), message: e.to_string() })?;
    Ok(out)
}

/// A line per design block and the case count, for `study plan`.
pub fn describe_plan(study: &Study) -> Vec<String> {
    let mut lines = Vec::new();
    for b in &study.design.blocks {
        let names: Vec<String> = b
            .params
            .iter()
            .map(|&i| {
                let p = &study.params[i];
                match (&p.kind, &b.kind) {
                    (spec::ParamKind::Number { values, .. }, BlockKind::Grid { .. }) => format!("{} ∈ {values:?}", p.name),
                    (spec::ParamKind::File { names, .. }, BlockKind::Grid { .. }) => format!("{} ∈ {names:?}", p.name),
                    (spec::ParamKind::Number { distribution: Some(d), .. }, _) => format!("{} ~ {d:?}", p.name),
                    (spec::ParamKind::File { names, .. }, _) => format!("{} uniform over {} files", p.name, names.len()),
                    _ => p.name.clone(),
                }
            })
            .collect();
        lines.push(format!("{:>8} rows  {:<16} {}", b.rows(), b.kind_name(), names.join(", ")));
    }
    for q in &study.copulas {
        lines.push(format!("         correlated (Gaussian copula) within block {}", q.block));
    }
    lines.push(format!(
        "{:>8} cases in all (blocks crossed), seed {}, batches of {}",
        study.cases(),
        study.file.seed,
        study.file.batch_size
    ));
    lines
}
