//! Envelopes computed with polars from the case dataset: for each metric its maximum and
//! minimum over the cases that completed, with the critical case and its parameters; and
//! grouped envelopes declared in the study (the maximum of each metric per group, e.g. per
//! weight and sink rate). Both are written as Parquet next to the dataset.

use std::path::Path;

use polars::prelude::*;

use super::dataset::{write_part, Cell, Column, ColumnKind};
use super::spec::Study;

/// One envelope entry: the extreme of a metric and the case that reaches it.
#[derive(Debug, Clone, PartialEq)]
pub struct Extreme {
    pub metric: String,
    pub stat: &'static str,
    pub value: f64,
    pub case_id: u64,
    pub params: Vec<Cell>,
}

fn pl_err(e: PolarsError) -> String {
    e.to_string()
}

/// Scans every part of the dataset of results folder `dir` as one lazy table.
pub fn scan(dir: &Path) -> Result<LazyFrame, String> {
    let glob = format!("{}/shard=*/*.parquet", super::dataset::cases_dir(dir).display());
    let args = ScanArgsParquet { hive_options: polars::io::HiveOptions::new_enabled(), ..Default::default() };
    LazyFrame::scan_parquet(PlRefPath::new(glob.as_str()), args).map_err(pl_err)
}

fn cell(df: &DataFrame, name: &str, kind: ColumnKind) -> Result<Cell, String> {
    let c = df.column(name).map_err(pl_err)?;
    Ok(match kind {
        ColumnKind::Id => Cell::Id(c.u64().map_err(pl_err)?.get(0).unwrap_or(0)),
        ColumnKind::Float => Cell::Float(c.f64().map_err(pl_err)?.get(0).unwrap_or(f64::NAN)),
        ColumnKind::Text => Cell::Text(c.str().map_err(pl_err)?.get(0).unwrap_or("").to_string()),
    })
}

/// The maximum and minimum of every metric column over the cases with status `ok`.
pub fn extremes(dir: &Path, columns: &[Column], metrics: &[String], params: &[Column]) -> Result<Vec<Extreme>, String> {
    let ok = scan(dir)?.filter(col("status").eq(lit("ok")));
    let mut out = Vec::new();
    for m in metrics {
        for (stat, descending) in [("max", true), ("min", false)] {
            let df = ok
                .clone()
                .filter(col(m.as_str()).is_not_nan())
                .sort([m.as_str()], SortMultipleOptions::default().with_order_descending(descending).with_maintain_order(true))
                .limit(1)
                .collect()
                .map_err(pl_err)?;
            if df.height() == 0 {
                continue;
            }
            let Cell::Float(value) = cell(&df, m, ColumnKind::Float)? else { unreachable!() };
            let Cell::Id(case_id) = cell(&df, "case_id", ColumnKind::Id)? else { unreachable!() };
            let p = params.iter().map(|c| cell(&df, &c.name, c.kind)).collect::<Result<Vec<_>, _>>()?;
            out.push(Extreme { metric: m.clone(), stat, value, case_id, params: p });
        }
    }
    let _ = columns;
    Ok(out)
}

/// Writes `envelope.parquet`: metric, stat, unit, value, case_id and the parameters.
pub fn write_extremes(path: &Path, ex: &[Extreme], units: &dyn Fn(&str) -> String, params: &[Column]) -> Result<(), String> {
    let mut cols = vec![
        Column { name: "metric".into(), unit: String::new(), kind: ColumnKind::Text },
        Column { name: "stat".into(), unit: String::new(), kind: ColumnKind::Text },
        Column { name: "unit".into(), unit: String::new(), kind: ColumnKind::Text },
        Column { name: "value".into(), unit: String::new(), kind: ColumnKind::Float },
        Column { name: "case_id".into(), unit: String::new(), kind: ColumnKind::Id },
    ];
    cols.extend(params.iter().cloned());
    let rows: Vec<Vec<Cell>> = ex
        .iter()
        .map(|e| {
            let mut r = vec![Cell::Text(e.metric.clone()), Cell::Text(e.stat.into()), Cell::Text(units(&e.metric)), Cell::Float(e.value), Cell::Id(e.case_id)];
            r.extend(e.params.iter().cloned());
            r
        })
        .collect();
    let sch = super::dataset::schema(&cols, &format!("gearsim {}", crate::version()));
    write_part(path, &sch, &cols, &rows).map_err(|e| e.to_string())
}

/// Grouped envelopes: the maximum (and the case count) of each metric per group of the
/// `by` parameters, written to `envelope_<name>.parquet`; returns the polars frames.
pub fn grouped(dir: &Path, study: &Study, metrics: &[String], out: &Path) -> Result<Vec<(String, DataFrame)>, String> {
    let mut frames = Vec::new();
    for e in &study.file.envelopes {
        let ms: Vec<&String> = if e.metrics.is_empty() { metrics.iter().collect() } else { e.metrics.iter().collect() };
        let by: Vec<Expr> = e.by.iter().map(|b| col(b.as_str())).collect();
        let mut aggs: Vec<Expr> = ms.iter().map(|m| col(m.as_str()).max().alias(format!("max_{m}"))).collect();
        aggs.push(len().alias("cases"));
        let mut df = scan(dir)?
            .filter(col("status").eq(lit("ok")))
            .group_by(by)
            .agg(aggs)
            .sort(e.by.iter().map(|s| s.as_str()).collect::<Vec<_>>(), SortMultipleOptions::default())
            .collect()
            .map_err(pl_err)?;
        let path = out.join(format!("envelope_{}.parquet", e.name));
        let tmp = path.with_extension("parquet.partial");
        let f = std::fs::File::create(&tmp).map_err(|err| format!("{}: {err}", tmp.display()))?;
        ParquetWriter::new(f).finish(&mut df).map_err(pl_err)?;
        std::fs::rename(&tmp, &path).map_err(|err| format!("{}: {err}", path.display()))?;
        frames.push((e.name.clone(), df));
    }
    Ok(frames)
}

/// A metric column read back in case-id order (for sensitivity indices).
pub fn metric_by_case(dir: &Path, metric: &str) -> Result<Vec<f64>, String> {
    let df = scan(dir)?
        .select([col("case_id"), col(metric), col("status")])
        .sort(["case_id"], SortMultipleOptions::default())
        .collect()
        .map_err(pl_err)?;
    let v = df.column(metric).map_err(pl_err)?.f64().map_err(pl_err)?.clone();
    let s = df.column("status").map_err(pl_err)?.str().map_err(pl_err)?.clone();
    Ok((0..v.len()).map(|i| if s.get(i) == Some("ok") { v.get(i).unwrap_or(f64::NAN) } else { f64::NAN }).collect())
}
