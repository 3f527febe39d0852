//! A node's JSON report (`NAME.KIND.json`, see [`crate::NodeContext::report_path`]).

use std::path::Path;

use crate::RuntimeError;

/// Writes `report` as pretty JSON to `path`; the error names the file.
pub fn write_report<T: serde::Serialize>(path: &Path, report: &T) -> Result<(), RuntimeError> {
    let text = serde_json::to_string_pretty(report).expect("a report serializes");
    std::fs::write(path, text).map_err(|e| RuntimeError::Report {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
