//! The time-history writer: a [`Recorder`] that streams rows into a Parquet file in bounded
//! batches, one Float64 column per channel, named as the channel with its unit in the
//! field metadata (`unit`). It writes to a temporary name and renames on success, so no
//! reader ever sees a half-written file.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use super::OutputError;
use crate::record::Recorder;
use crate::system::Channel;

/// Rows per record batch (and per row group flush).
const BATCH_ROWS: usize = 8192;

/// Streams rows to `path`, keeping every `every`-th row.
pub struct TimeHistoryWriter {
    path: PathBuf,
    tmp: PathBuf,
    every: usize,
    seen: usize,
    schema: Option<SchemaRef>,
    writer: Option<ArrowWriter<File>>,
    columns: Vec<Vec<f64>>,
    error: Option<OutputError>,
    rows: usize,
    /// The last row seen and whether it was kept: the final instant is always written.
    last: Vec<f64>,
    last_kept: bool,
}

impl TimeHistoryWriter {
    pub fn new(path: &Path, every: usize) -> Self {
        let tmp = path.with_extension("parquet.partial");
        Self {
            path: path.to_path_buf(),
            tmp,
            every: every.max(1),
            seen: 0,
            schema: None,
            writer: None,
            columns: Vec::new(),
            error: None,
            rows: 0,
            last: Vec::new(),
            last_kept: true,
        }
    }

    fn flush(&mut self) {
        if self.error.is_some() || self.columns.first().is_none_or(|c| c.is_empty()) {
            return;
        }
        let (Some(schema), Some(w)) = (&self.schema, &mut self.writer) else { return };
        let arrays: Vec<ArrayRef> = self.columns.iter_mut().map(|c| Arc::new(Float64Array::from(std::mem::take(c))) as ArrayRef).collect();
        let result =
            RecordBatch::try_new(schema.clone(), arrays).map_err(|e| e.to_string()).and_then(|b| w.write(&b).map_err(|e| e.to_string()));
        if let Err(e) = result {
            self.error = Some(OutputError::write(&self.tmp, e));
        }
        for c in &mut self.columns {
            c.reserve(BATCH_ROWS);
        }
    }

    /// Finishes the file and renames it into place; the number of rows written.
    pub fn close(mut self) -> Result<usize, OutputError> {
        self.flush();
        if let Some(e) = self.error.take() {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(e);
        }
        if let Some(w) = self.writer.take() {
            w.close().map_err(|e| OutputError::write(&self.tmp, e))?;
            std::fs::rename(&self.tmp, &self.path).map_err(|e| OutputError::write(&self.path, e))?;
        }
        Ok(self.rows)
    }
}

impl Recorder for TimeHistoryWriter {
    fn begin(&mut self, channels: &[Channel]) {
        let fields: Vec<Field> = channels
            .iter()
            .map(|c| Field::new(&c.name, DataType::Float64, false).with_metadata(HashMap::from([("unit".to_string(), c.unit.to_string())])))
            .collect();
        let schema =
            Arc::new(Schema::new(fields).with_metadata(HashMap::from([("producer".to_string(), format!("gearsim {}", crate::version()))])));
        let props = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
        match File::create(&self.tmp)
            .map_err(|e| e.to_string())
            .and_then(|f| ArrowWriter::try_new(f, schema.clone(), Some(props)).map_err(|e| e.to_string()))
        {
            Ok(w) => self.writer = Some(w),
            Err(e) => self.error = Some(OutputError::write(&self.tmp, e)),
        }
        self.schema = Some(schema);
        self.columns = (0..channels.len()).map(|_| Vec::with_capacity(BATCH_ROWS)).collect();
    }

    fn record(&mut self, _t: f64, row: &[f64]) {
        self.last_kept = self.seen % self.every == 0;
        if self.last_kept {
            self.push(row);
        } else {
            self.last.clear();
            self.last.extend_from_slice(row);
        }
        self.seen += 1;
    }

    fn finish(&mut self) {
        if !self.last_kept {
            let row = std::mem::take(&mut self.last);
            self.push(&row);
            self.last_kept = true;
        }
    }

    /// A time history keeps what rows come.
    fn needs_between(&self, _: f64, _: &[f64], _: f64, _: &[f64]) -> bool {
        false
    }
}

impl TimeHistoryWriter {
    fn push(&mut self, row: &[f64]) {
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
        self.rows += 1;
        if self.columns[0].len() >= BATCH_ROWS {
            self.flush();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::Source;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    /// Rows written across several batches read back exactly, with the unit metadata, and
    /// no partial file is left behind.
    #[test]
    fn round_trips_through_a_real_parquet_reader() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("th.parquet");
        let ch = vec![
            Channel { name: "time".into(), unit: "s", source: Source::Time },
            Channel { name: "gear.main.oleo.stroke".into(), unit: "m", source: Source::Time },
        ];
        let mut w = TimeHistoryWriter::new(&path, 2);
        w.begin(&ch);
        for i in 0..20_000 {
            w.record(i as f64, &[i as f64 * 1e-3, (i as f64).sqrt()]);
        }
        w.finish();
        // Every other row, and the last one.
        assert_eq!(w.close().unwrap(), 10_001);
        assert!(!dir.path().join("th.parquet.partial").exists());
        let r = ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap()).unwrap();
        let schema = r.schema().clone();
        assert_eq!(schema.field(1).name(), "gear.main.oleo.stroke");
        assert_eq!(schema.field(1).metadata().get("unit").map(String::as_str), Some("m"));
        let mut n = 0;
        let mut last = 0.0;
        for b in r.build().unwrap() {
            let b = b.unwrap();
            let col = b.column(1).as_any().downcast_ref::<Float64Array>().unwrap();
            n += b.num_rows();
            last = col.value(col.len() - 1);
        }
        assert_eq!(n, 10_001);
        assert_eq!(last, (19_999f64).sqrt());
    }
}
