//! The run manifest: what was run, with what, and what the trim found — enough to trace
//! and reproduce any figure. Written as pretty JSON (`manifest.json`).

use std::path::Path;

use serde::Serialize;

use super::OutputError;

/// One input file as read.
#[derive(Debug, Serialize)]
pub struct InputFile {
    pub path: String,
    pub text: String,
}

/// The manifest of one run.
#[derive(Debug, Serialize)]
pub struct Manifest<'a> {
    pub gearsim_version: &'static str,
    pub configuration: String,
    pub name: &'a str,
    pub description: &'a str,
    pub overrides: &'a [String],
    pub started_utc: String,
    pub wall_time_s: f64,
    pub inputs: Vec<InputFile>,
    /// The resolved configuration after includes and overrides, as simulated.
    pub resolved: &'a toml::Value,
    pub trim: &'a crate::scenario::trim::TrimReport,
    pub solver: &'a crate::scenario::Solver,
    pub status: &'a crate::scenario::RunStatus,
    pub steps: usize,
    pub derivative_evaluations: usize,
    /// Energy balance residual over the run as a fraction of the energy to absorb.
    pub energy_balance_error: f64,
    pub outputs: Vec<String>,
    /// The figures drawn from the time history (what `gearsim report` redraws).
    pub figures: &'a [crate::scenario::Figure],
}

impl Manifest<'_> {
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| OutputError::write(path, e))?;
        write_atomic(path, text.as_bytes())
    }
}

/// Writes to a temporary name and renames into place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = path.with_extension("partial");
    std::fs::write(&tmp, bytes).map_err(|e| OutputError::write(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| OutputError::write(path, e))
}

/// Seconds since the Unix epoch as an RFC 3339 UTC timestamp (no time-zone database needed).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil-from-days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + if m <= 2 { 1 } else { 0 };
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn timestamp_has_rfc3339_shape() {
        let s = super::utc_now();
        assert_eq!(s.len(), 20);
        assert!(s.ends_with('Z') && s.as_bytes()[10] == b'T');
    }
}
