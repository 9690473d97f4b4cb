//! The case table as a hive-partitioned Parquet dataset in the `cases/` folder of a study's
//! results (`cases/shard=K/part-NNNNNN.parquet`; manifests and envelopes sit beside it),
//! one part per batch, each written under a temporary name and renamed into place, so a
//! reader never sees half a part and a finished part is a finished batch (the unit of
//! resume). Any reader scans the folder as one table (`shard` comes from the path).

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use crate::output::OutputError;

/// A column of the case table.
#[derive(Debug, Clone)]
pub struct Column {
    pub name: String,
    pub unit: String,
    pub kind: ColumnKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    Id,
    Float,
    Text,
}

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Id(u64),
    Float(f64),
    Text(String),
}

pub fn schema(columns: &[Column], producer: &str) -> SchemaRef {
    let fields: Vec<Field> = columns
        .iter()
        .map(|c| {
            let dt = match c.kind {
                ColumnKind::Id => DataType::UInt64,
                ColumnKind::Float => DataType::Float64,
                ColumnKind::Text => DataType::Utf8,
            };
            let mut meta = HashMap::new();
            if !c.unit.is_empty() {
                meta.insert("unit".to_string(), c.unit.clone());
            }
            Field::new(&c.name, dt, false).with_metadata(meta)
        })
        .collect();
    Arc::new(Schema::new(fields).with_metadata(HashMap::from([("producer".to_string(), producer.to_string())])))
}

/// The dataset folder of a study's results folder.
pub fn cases_dir(results: &Path) -> PathBuf {
    results.join("cases")
}

/// The path of part `batch` of shard `shard` under a results folder.
pub fn part_path(results: &Path, shard: usize, batch: usize) -> PathBuf {
    cases_dir(results).join(format!("shard={shard}")).join(format!("part-{batch:06}.parquet"))
}

/// Writes rows (each a cell per column) as one part, atomically.
pub fn write_part(path: &Path, schema: &SchemaRef, columns: &[Column], rows: &[Vec<Cell>]) -> Result<(), OutputError> {
    let dir = path.parent().expect("part has a folder");
    std::fs::create_dir_all(dir).map_err(|e| OutputError::write(dir, e))?;
    let arrays: Vec<ArrayRef> = columns
        .iter()
        .enumerate()
        .map(|(k, c)| -> ArrayRef {
            match c.kind {
                ColumnKind::Id => Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| if let Cell::Id(v) = r[k] { v } else { 0 }))),
                ColumnKind::Float => {
                    Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| if let Cell::Float(v) = r[k] { v } else { f64::NAN })))
                }
                ColumnKind::Text => {
                    Arc::new(StringArray::from_iter_values(rows.iter().map(|r| if let Cell::Text(s) = &r[k] { s.as_str() } else { "" })))
                }
            }
        })
        .collect();
    let tmp = path.with_extension("parquet.partial");
    let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| OutputError::write(path, e))?;
    let props = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
    let f = File::create(&tmp).map_err(|e| OutputError::write(&tmp, e))?;
    let mut w = ArrowWriter::try_new(f, schema.clone(), Some(props)).map_err(|e| OutputError::write(&tmp, e))?;
    w.write(&batch).map_err(|e| OutputError::write(&tmp, e))?;
    w.close().map_err(|e| OutputError::write(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| OutputError::write(path, e))
}

/// Every part file of a results folder (all shards), sorted by path.
pub fn parts(results: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(cases_dir(results)) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("shard=")) {
                if let Ok(rd2) = std::fs::read_dir(&p) {
                    for f in rd2.flatten() {
                        let fp = f.path();
                        if fp.extension().is_some_and(|x| x == "parquet") {
                            out.push(fp);
                        }
                    }
                }
            }
        }
    }
    out.sort();
    out
}

/// The `case_id` column of one part.
pub fn read_case_ids(path: &Path) -> Result<Vec<u64>, OutputError> {
    let f = File::open(path).map_err(|e| OutputError::write(path, e))?;
    let r = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| OutputError::write(path, e))?;
    let idx = r.schema().index_of("case_id").map_err(|e| OutputError::write(path, e))?;
    let mut ids = Vec::new();
    for b in r.build().map_err(|e| OutputError::write(path, e))? {
        let b = b.map_err(|e| OutputError::write(path, e))?;
        let col = b.column(idx).as_any().downcast_ref::<UInt64Array>().ok_or_else(|| OutputError::write(path, "case_id is not UInt64"))?;
        ids.extend(col.values().iter().copied());
    }
    Ok(ids)
}

/// What `study verify` found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Verification {
    pub parts: usize,
    pub missing: Vec<u64>,
    pub duplicated: Vec<u64>,
    pub unexpected: Vec<u64>,
}

impl Verification {
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty() && self.duplicated.is_empty() && self.unexpected.is_empty()
    }
}

/// Checks that every case id 0..total is present exactly once across the parts.
pub fn verify(dir: &Path, total: u64) -> Result<Verification, OutputError> {
    let parts = parts(dir);
    let mut count = vec![0u32; total as usize];
    let mut v = Verification { parts: parts.len(), ..Default::default() };
    for p in &parts {
        for id in read_case_ids(p)? {
            match count.get_mut(id as usize) {
                Some(c) => *c += 1,
                None => v.unexpected.push(id),
            }
        }
    }
    for (id, &c) in count.iter().enumerate() {
        if c == 0 {
            v.missing.push(id as u64);
        } else if c > 1 {
            v.duplicated.push(id as u64);
        }
    }
    Ok(v)
}
