//! A linearisation's files: `linearisation.json` (the state, input and output names, the
//! A, B, C, D matrices row by row, the modes with their participation) and
//! `modes.parquet` (a row per mode: frequencies, damping ratio, eigenvalue, the state
//! taking most part), each written under a temporary name and renamed.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;

use super::OutputError;
use crate::scenario::linearise::Linearisation;

/// Writes the linearisation into `dir`; the files written.
pub fn write(lin: &Linearisation, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::write(dir, e))?;
    let json = dir.join("linearisation.json");
    let tmp = json.with_extension("json.partial");
    let text = serde_json::to_string_pretty(lin).map_err(|e| OutputError::write(&json, e))?;
    std::fs::write(&tmp, text).map_err(|e| OutputError::write(&tmp, e))?;
    std::fs::rename(&tmp, &json).map_err(|e| OutputError::write(&json, e))?;
    let pq = dir.join("modes.parquet");
    let tmp = pq.with_extension("parquet.partial");
    let f = |name: &str, unit: &str, v: Vec<f64>| -> (Field, ArrayRef) {
        (
            Field::new(name, DataType::Float64, false).with_metadata([("unit".to_string(), unit.to_string())].into()),
            Arc::new(Float64Array::from(v)),
        )
    };
    let m = &lin.modes;
    let cols = vec![
        f("natural_frequency", "Hz", m.iter().map(|m| m.natural_frequency).collect()),
        f("damped_frequency", "Hz", m.iter().map(|m| m.damped_frequency).collect()),
        f("damping_ratio", "-", m.iter().map(|m| m.damping_ratio).collect()),
        f("real", "1/s", m.iter().map(|m| m.real).collect()),
        f("imag", "1/s", m.iter().map(|m| m.imag).collect()),
        (
            Field::new("dominant_state", DataType::Utf8, false),
            Arc::new(StringArray::from(
                m.iter().map(|m| m.participation.first().map_or(String::new(), |p| p.0.clone())).collect::<Vec<_>>(),
            )) as ArrayRef,
        ),
    ];
    let schema = Arc::new(Schema::new(cols.iter().map(|c| c.0.clone()).collect::<Vec<_>>()));
    let batch = RecordBatch::try_new(schema.clone(), cols.into_iter().map(|c| c.1).collect()).map_err(|e| OutputError::write(&pq, e))?;
    let file = std::fs::File::create(&tmp).map_err(|e| OutputError::write(&tmp, e))?;
    let mut w = ArrowWriter::try_new(file, schema, None).map_err(|e| OutputError::write(&tmp, e))?;
    w.write(&batch).map_err(|e| OutputError::write(&tmp, e))?;
    w.close().map_err(|e| OutputError::write(&tmp, e))?;
    std::fs::rename(&tmp, &pq).map_err(|e| OutputError::write(&pq, e))?;
    Ok(vec![json, pq])
}
