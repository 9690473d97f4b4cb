//! Envelopes computed with polars from the case dataset: for each metric its maximum and
//! minimum over the cases that completed, with the critical case and its parameters; and
//! grouped envelopes declared in the study (the maximum of each metric per group, e.g. per
//! weight and sink rate). Both are written as Parquet next to the dataset.

use std::path::{Path, PathBuf};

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

/// Why an envelope could not be computed or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvelopeError {
    #[error("{file}: {source}")]
    Polars { file: PathBuf, source: PolarsError },
    #[error("{file}: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

/// A polars failure on `file`.
fn pl(file: &Path) -> impl Fn(PolarsError) -> EnvelopeError + '_ {
    move |source| EnvelopeError::Polars { file: file.to_path_buf(), source }
}

/// Scans every part of the dataset of results folder `dir` as one lazy table.
pub fn scan(dir: &Path) -> Result<LazyFrame, EnvelopeError> {
    let glob = format!("{}/shard=*/*.parquet", super::dataset::cases_dir(dir).display());
    let args = ScanArgsParquet { hive_options: polars::io::HiveOptions::new_enabled(), ..Default::default() };
    LazyFrame::scan_parquet(PlRefPath::new(glob.as_str()), args).map_err(pl(dir))
}

/// Scans one part file.
fn scan_part(part: &Path) -> Result<LazyFrame, EnvelopeError> {
    LazyFrame::scan_parquet(PlRefPath::new(part.to_string_lossy().as_ref()), ScanArgsParquet::default()).map_err(pl(part))
}

/// The maximum and minimum of every metric column over the cases with status `ok`: one
/// polars query per part (an arg-max per metric, no sort), merged here, so memory stays
/// that of one part however many cases the study has. Ties go to the lowest case id. The
/// critical cases' parameters are recomputed from the study (each case is a pure function
/// of its id).
pub fn extremes(dir: &Path, study: &Study, metrics: &[String]) -> Result<Vec<Extreme>, EnvelopeError> {
    let mut exprs = Vec::new();
    for m in metrics {
        let v = || col(m.as_str()).fill_nan(lit(NULL));
        exprs.push(v().max().alias(format!("{m}__max")));
        exprs.push(col("case_id").gather(v().arg_max(), true).first().alias(format!("{m}__max_case")));
        exprs.push(v().min().alias(format!("{m}__min")));
        exprs.push(col("case_id").gather(v().arg_min(), true).first().alias(format!("{m}__min_case")));
    }
    // best[metric][0 = max, 1 = min] = (value, case id)
    let mut best: Vec<[Option<(f64, u64)>; 2]> = vec![[None, None]; metrics.len()];
    let names: Vec<[(String, String); 2]> =
        metrics.iter().map(|m| ["max", "min"].map(|stat| (format!("{m}__{stat}"), format!("{m}__{stat}_case")))).collect();
    for part in super::dataset::parts(dir) {
        let df = scan_part(&part)?.filter(col("status").eq(lit("ok"))).select(exprs.clone()).collect().map_err(pl(&part))?;
        for (k, pair) in names.iter().enumerate() {
            for (si, (value_col, case_col)) in pair.iter().enumerate() {
                let value = df.column(value_col).map_err(pl(&part))?.f64().map_err(pl(&part))?.get(0);
                let case = df.column(case_col).map_err(pl(&part))?.u64().map_err(pl(&part))?.get(0);
                let (Some(v), Some(c)) = (value, case) else { continue };
                let better = match best[k][si] {
                    None => true,
                    Some((bv, bc)) => (if si == 0 { v > bv } else { v < bv }) || (v == bv && c < bc),
                };
                if better {
                    best[k][si] = Some((v, c));
                }
            }
        }
    }
    let mut out = Vec::new();
    for (k, m) in metrics.iter().enumerate() {
        for (si, stat) in ["max", "min"].into_iter().enumerate() {
            let Some((value, case_id)) = best[k][si] else { continue };
            out.push(Extreme { metric: m.clone(), stat, value, case_id, params: super::runner::param_cells(study, case_id) });
        }
    }
    Ok(out)
}

/// Writes `envelope.parquet`: metric, stat, unit, value, case_id and the parameters.
pub fn write_extremes(path: &Path, ex: &[Extreme], units: &dyn Fn(&str) -> String, params: &[Column]) -> Result<(), EnvelopeError> {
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
            let mut r = vec![
                Cell::Text(e.metric.clone()),
                Cell::Text(e.stat.into()),
                Cell::Text(units(&e.metric)),
                Cell::Float(e.value),
                Cell::Id(e.case_id),
            ];
            r.extend(e.params.iter().cloned());
            r
        })
        .collect();
    let sch = super::dataset::schema(&cols, &format!("gearsim {}", crate::version()));
    Ok(write_part(path, &sch, &cols, &rows)?)
}

/// Grouped envelopes: the maximum (and the case count) of each metric per group of the
/// `by` parameters — the minimum of those the envelope lists in `minimum` (margins,
/// clearances) — written to `envelope_<name>.parquet`; returns the polars frames.
pub fn grouped(dir: &Path, study: &Study, metrics: &[String], out: &Path) -> Result<Vec<(String, DataFrame)>, EnvelopeError> {
    let mut frames = Vec::new();
    let legs: Vec<String> = study.base_config.as_ref().map(|c| c.system.legs.iter().map(|l| l.name.clone()).collect()).unwrap_or_default();
    for e in &study.file.envelopes {
        let per_leg: Vec<String> = if e.per_leg {
            legs.iter().flat_map(|l| e.metrics.iter().map(move |m| format!("{l}_{m}"))).filter(|m| metrics.contains(m)).collect()
        } else {
            Vec::new()
        };
        let ms: Vec<&String> = if e.per_leg {
            per_leg.iter().collect()
        } else if e.metrics.is_empty() {
            metrics.iter().collect()
        } else {
            e.metrics.iter().collect()
        };
        let by: Vec<Expr> = e.by.iter().map(|b| col(b.as_str())).collect();
        // A metric's statistic: min for those listed (per leg, by the name without the leg).
        let least = |m: &str| {
            e.minimum.iter().any(|n| {
                n == m
                    || (e.per_leg && legs.iter().any(|l| m.strip_prefix(l.as_str()).and_then(|r| r.strip_prefix('_')) == Some(n.as_str())))
            })
        };
        let stat = |m: &str| if least(m) { "min" } else { "max" };
        let reduce = |x: Expr, m: &str| if least(m) { x.min() } else { x.max() };
        let mut aggs: Vec<Expr> =
            ms.iter().map(|m| reduce(col(m.as_str()).fill_nan(lit(NULL)), m).alias(format!("{}_{m}", stat(m)))).collect();
        aggs.push(len().cast(DataType::UInt64).alias("cases"));
        // Per part, then the per-part groups merged (a max of maxima, a sum of counts), so
        // memory stays that of one part.
        let mut partial = Vec::new();
        for part in super::dataset::parts(dir) {
            let df = scan_part(&part)?
                .filter(col("status").eq(lit("ok")))
                .group_by(by.clone())
                .agg(aggs.clone())
                .collect()
                .map_err(pl(&part))?;
            partial.push(df.lazy());
        }
        if partial.is_empty() {
            continue;
        }
        let mut merge: Vec<Expr> = ms.iter().map(|m| reduce(col(format!("{}_{m}", stat(m)).as_str()), m)).collect();
        merge.push(col("cases").sum());
        let mut df = concat(partial, UnionArgs::default())
            .map_err(pl(dir))?
            .group_by(by)
            .agg(merge)
            .sort(e.by.iter().map(|s| s.as_str()).collect::<Vec<_>>(), SortMultipleOptions::default())
            .collect()
            .map_err(pl(dir))?;
        if e.per_leg {
            // One row per group and leg: the leg's columns renamed to the metric's.
            let mut long = Vec::new();
            for l in &legs {
                let mut sel: Vec<Expr> = e.by.iter().map(|b| col(b.as_str())).collect();
                sel.push(lit(l.as_str()).alias("leg"));
                for m in &e.metrics {
                    let st = if e.minimum.contains(m) { "min" } else { "max" };
                    let c = format!("{st}_{l}_{m}");
                    if df.get_column_names().iter().any(|n| n.as_str() == c) {
                        sel.push(col(c.as_str()).alias(format!("{st}_{m}")));
                    } else {
                        sel.push(lit(NULL).cast(DataType::Float64).alias(format!("{st}_{m}")));
                    }
                }
                sel.push(col("cases"));
                long.push(df.clone().lazy().select(sel));
            }
            let mut keys: Vec<&str> = e.by.iter().map(|s| s.as_str()).collect();
            keys.push("leg");
            df = concat(long, UnionArgs::default())
                .map_err(pl(dir))?
                .sort(keys, SortMultipleOptions::default())
                .collect()
                .map_err(pl(dir))?;
        }
        let path = out.join(format!("envelope_{}.parquet", e.name));
        let tmp = path.with_extension("parquet.partial");
        let f = std::fs::File::create(&tmp).map_err(|source| EnvelopeError::Io { file: tmp.clone(), source })?;
        ParquetWriter::new(f).finish(&mut df).map_err(pl(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(|source| EnvelopeError::Io { file: path.clone(), source })?;
        frames.push((e.name.clone(), df));
    }
    Ok(frames)
}

/// A study plot ([`super::spec::PlotSpec`]): the maximum of `y` over the cases with status
/// `ok` at each (x, series) pair, as lines against x, one per series level, into
/// `plot_<name>.png` and `.svg`.
pub fn plot(dir: &Path, p: &super::spec::PlotSpec, unit: &str, x_label: &str) -> Result<Vec<PathBuf>, EnvelopeError> {
    let mut keys = vec![col(p.x.as_str())];
    if let Some(s) = &p.series {
        keys.push(col(s.as_str()).cast(DataType::String).alias("series"));
    }
    let df = plotted_cases(dir, p)?
        .group_by(keys)
        .agg([col(p.y.as_str()).fill_nan(lit(NULL)).max().alias("y")])
        .sort([p.x.as_str()], SortMultipleOptions::default())
        .collect()
        .map_err(pl(dir))?;
    let floats = |name: &str| float_column(&df, name, dir);
    let (xs, ys) = (floats(p.x.as_str())?, floats("y")?);
    let labels = series_labels(&df, p, xs.len(), dir)?;
    let mut levels: Vec<String> = labels.clone();
    levels.sort();
    levels.dedup();
    let series: Vec<(String, Vec<f64>, Vec<f64>)> = levels
        .iter()
        .map(|l| {
            let k: Vec<usize> = (0..xs.len()).filter(|&i| &labels[i] == l).collect();
            let name = level_name(l);
            (name, k.iter().map(|&i| xs[i]).collect(), k.iter().map(|&i| ys[i]).collect())
        })
        .collect();
    let panel = crate::output::plot::Panel {
        y_label: format!("max {} ({unit})", p.y),
        series: series.iter().map(|(l, x, y)| (l.clone(), x.as_slice(), y.clone())).collect(),
    };
    let stem = dir.join(format!("plot_{}", p.name));
    let title = match &p.series {
        Some(s) => format!("{} against {} by {s}", p.y, p.x),
        None => format!("{} against {}", p.y, p.x),
    };
    crate::output::plot::panels(&stem, &title, x_label, &[panel], (900, 600))?;
    Ok(vec![stem.with_extension("png"), stem.with_extension("svg")])
}

/// The boundary y = 0 across a grid given as rows (x, c, y) sorted by x and then c: at each
/// x, the first c where y turns from negative to non-negative, interpolated linearly.
pub fn crossings(xs: &[f64], cs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < xs.len() {
        let x = xs[k];
        let end = (k..xs.len()).find(|&j| xs[j] != x).unwrap_or(xs.len());
        if let Some(c) = (k..end.saturating_sub(1)).find_map(|a| {
            let b = a + 1;
            (ys[a] < 0.0 && ys[b] >= 0.0).then(|| cs[a] + (cs[b] - cs[a]) * (-ys[a]) / (ys[b] - ys[a]))
        }) {
            out.push((x, c));
        }
        k = end;
    }
    out
}

/// A column of a plot's frame as numbers (null: NaN).
fn float_column(df: &DataFrame, name: &str, dir: &Path) -> Result<Vec<f64>, EnvelopeError> {
    let c = df.column(name).map_err(pl(dir))?.cast(&DataType::Float64).map_err(pl(dir))?;
    let c = c.f64().map_err(pl(dir))?;
    Ok((0..c.len()).map(|i| c.get(i).unwrap_or(f64::NAN)).collect())
}

/// Each row's series level (its `series` column as text), or one unnamed level.
fn series_labels(df: &DataFrame, p: &super::spec::PlotSpec, rows: usize, dir: &Path) -> Result<Vec<String>, EnvelopeError> {
    Ok(match &p.series {
        Some(_) => {
            let c = df.column("series").map_err(pl(dir))?.str().map_err(pl(dir))?.clone();
            (0..c.len()).map(|i| c.get(i).unwrap_or("").to_string()).collect()
        }
        None => vec![String::new(); rows],
    })
}

/// The cases a plot draws: status `ok`, and its `only` parameters at their values.
fn plotted_cases(dir: &Path, p: &super::spec::PlotSpec) -> Result<LazyFrame, EnvelopeError> {
    let mut f = scan(dir)?.filter(col("status").eq(lit("ok")));
    for (name, v) in &p.only {
        f = f.filter(col(name.as_str()).cast(DataType::Float64).eq(lit(*v)));
    }
    Ok(f)
}

/// A series level as a legend entry: a component file by its stem, a number as itself.
fn level_name(l: &str) -> String {
    if l.ends_with(".toml") {
        std::path::Path::new(l).file_stem().map_or(l.to_string(), |s| s.to_string_lossy().into_owned())
    } else {
        l.to_string()
    }
}

/// A boundary plot ([`super::spec::PlotKind::Boundary`]): at each (x, across, series)
/// point the least `y` over the cases with status `ok`; along `across` at each x, the first
/// change of sign of y from negative to positive, interpolated linearly, is the boundary
/// (for a damping ratio against a damper coefficient: the critical damping). A line per
/// series level into `plot_<name>.png` and `.svg`; an x with no crossing in the swept
/// range has no point.
pub fn boundary_plot(dir: &Path, p: &super::spec::PlotSpec, x_label: &str, across_label: &str) -> Result<Vec<PathBuf>, EnvelopeError> {
    let across = p.across.as_deref().expect("checked");
    let mut keys = vec![col(p.x.as_str()), col(across)];
    if let Some(s) = &p.series {
        keys.push(col(s.as_str()).cast(DataType::String).alias("series"));
    }
    let mut sort = vec![p.x.as_str(), across];
    if p.series.is_some() {
        sort.insert(0, "series");
    }
    let df = plotted_cases(dir, p)?
        .group_by(keys)
        .agg([col(p.y.as_str()).fill_nan(lit(NULL)).min().alias("y")])
        .sort(sort, SortMultipleOptions::default())
        .collect()
        .map_err(pl(dir))?;
    let floats = |name: &str| float_column(&df, name, dir);
    let (xs, cs, ys) = (floats(p.x.as_str())?, floats(across)?, floats("y")?);
    let labels = series_labels(&df, p, xs.len(), dir)?;
    let mut levels: Vec<String> = labels.clone();
    levels.dedup();
    let mut series = Vec::new();
    for l in &levels {
        let rows: Vec<usize> = (0..xs.len()).filter(|&i| &labels[i] == l).collect();
        let pick = |v: &[f64]| rows.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        let (bx, by): (Vec<f64>, Vec<f64>) = crossings(&pick(&xs), &pick(&cs), &pick(&ys)).into_iter().unzip();
        let name = level_name(l);
        series.push((if name.is_empty() { format!("{} = 0", p.y) } else { name }, bx, by));
    }
    let panel = crate::output::plot::Panel {
        y_label: format!("{across_label} at {} = 0", p.y),
        series: series.iter().map(|(l, x, y)| (l.clone(), x.as_slice(), y.clone())).collect(),
    };
    let stem = dir.join(format!("plot_{}", p.name));
    let title = format!(
        "Boundary {} = 0: {across} against {}{} (unstable below)",
        p.y,
        p.x,
        p.series.as_ref().map_or(String::new(), |s| format!(" by {s}"))
    );
    crate::output::plot::panels(&stem, &title, x_label, &[panel], (900, 600))?;
    Ok(vec![stem.with_extension("png"), stem.with_extension("svg")])
}

/// A metric column read back in case-id order (for sensitivity indices).
pub fn metric_by_case(dir: &Path, metric: &str) -> Result<Vec<f64>, EnvelopeError> {
    let df = scan(dir)?
        .select([col("case_id"), col(metric), col("status")])
        .sort(["case_id"], SortMultipleOptions::default())
        .collect()
        .map_err(pl(dir))?;
    let v = df.column(metric).map_err(pl(dir))?.f64().map_err(pl(dir))?.clone();
    let s = df.column("status").map_err(pl(dir))?.str().map_err(pl(dir))?.clone();
    Ok((0..v.len()).map(|i| if s.get(i) == Some("ok") { v.get(i).unwrap_or(f64::NAN) } else { f64::NAN }).collect())
}

/// A frame as plain aligned text lines: a header of full column names, then one line per
/// row, numbers right-aligned in a common width (for a terminal; Parquet holds the data).
pub fn format_table(df: &DataFrame) -> Vec<String> {
    let cols = df.columns();
    let cells: Vec<Vec<String>> = cols
        .iter()
        .map(|c| {
            (0..df.height())
                .map(|i| match c.get(i) {
                    Ok(AnyValue::Float64(v)) => format_number(v),
                    Ok(AnyValue::Float32(v)) => format_number(v as f64),
                    Ok(AnyValue::Null) => "-".to_string(),
                    Ok(AnyValue::String(s)) => s.to_string(),
                    Ok(v) => v.to_string(),
                    Err(_) => "?".to_string(),
                })
                .collect()
        })
        .collect();
    let widths: Vec<usize> = cols
        .iter()
        .zip(&cells)
        .map(|(c, v)| v.iter().map(|s| s.chars().count()).chain([c.name().chars().count()]).max().unwrap_or(1))
        .collect();
    let mut out = vec![cols.iter().zip(&widths).map(|(c, w)| format!("{:>w$}", c.name().as_str())).collect::<Vec<_>>().join("  ")];
    for i in 0..df.height() {
        out.push(cells.iter().zip(&widths).map(|(v, w)| format!("{:>w$}", v[i])).collect::<Vec<_>>().join("  "));
    }
    out
}

fn format_number(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:.4e}")
    } else {
        format!("{v:.6}").trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The boundary of y = c − c*(x) on a grid is c*(x) exactly where it is linear in c;
    /// an x where y never turns positive has no point, and a row already positive at the
    /// lowest c has none either (no crossing inside the swept range).
    #[test]
    fn crossings_interpolate_the_zero_at_each_x() {
        let cstar = |x: f64| 10.0 + 2.0 * x;
        let (mut xs, mut cs, mut ys) = (vec![], vec![], vec![]);
        for x in [1.0, 2.0, 50.0, -20.0] {
            for c in [0.0, 20.0, 40.0, 60.0] {
                xs.push(x);
                cs.push(c);
                ys.push(c - cstar(x));
            }
        }
        let got = crossings(&xs, &cs, &ys);
        assert_eq!(got.len(), 2);
        for (x, c) in got {
            assert!((c - cstar(x)).abs() < 1e-12, "at {x}: {c}");
        }
    }
}
