//! Reading a measured or exported time series from CSV: a header row, an optional time column,
//! value columns. Every value is checked; errors name the row and column.

use std::path::Path;

use crate::error::CliError;

/// A series read from CSV.
#[derive(Debug, Clone)]
pub struct Series {
    /// Names of the value columns.
    pub names: Vec<String>,
    /// Time of each row, s (the row number when there is no time column).
    pub time: Vec<f64>,
    /// Value columns, each as long as `time`.
    pub columns: Vec<Vec<f64>>,
}

/// Reads `path`. `time_column`: name of the time column, which must exist; `None`: no time column
/// (the rows are numbered 0, 1, 2 …).
pub fn read_csv(path: &Path, time_column: Option<&str>) -> Result<Series, CliError> {
    let file = path.display().to_string();
    let bad = |m: String| CliError::Input(format!("{file}: {m}"));
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, head) = lines
        .next()
        .ok_or_else(|| bad("empty file: no header row".into()))?;
    let names: Vec<&str> = head.split(',').map(str::trim).collect();
    let time_col = match time_column {
        Some(t) => Some(names.iter().position(|n| *n == t).ok_or_else(|| {
            bad(format!(
                "no time column '{t}' (columns: {}); name it with --time-column",
                names.join(", ")
            ))
        })?),
        None => None,
    };
    let value_cols: Vec<usize> = (0..names.len()).filter(|&i| Some(i) != time_col).collect();
    if value_cols.is_empty() {
        return Err(bad("no value columns besides the time column".into()));
    }
    let mut series = Series {
        names: value_cols.iter().map(|&c| names[c].to_string()).collect(),
        time: Vec::new(),
        columns: vec![Vec::new(); value_cols.len()],
    };
    for (i, line) in lines {
        let row = i + 1;
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(bad(format!(
                "row {row}: {} cells, the header has {}",
                cells.len(),
                names.len()
            )));
        }
        let num = |c: usize| -> Result<f64, CliError> {
            let v: f64 = cells[c].parse().map_err(|_| {
                bad(format!(
                    "row {row}, column '{}': '{}' is not a number",
                    names[c], cells[c]
                ))
            })?;
            if !v.is_finite() {
                return Err(bad(format!(
                    "row {row}, column '{}': {} is not finite",
                    names[c], cells[c]
                )));
            }
            Ok(v)
        };
        let t = match time_col {
            Some(tc) => num(tc)?,
            None => series.time.len() as f64,
        };
        if let Some(&prev) = series.time.last()
            && t <= prev
        {
            return Err(bad(format!(
                "row {row}: time {t} s does not increase (previous row: {prev} s)"
            )));
        }
        series.time.push(t);
        for (k, &c) in value_cols.iter().enumerate() {
            series.columns[k].push(num(c)?);
        }
    }
    if series.time.is_empty() {
        return Err(bad("no data rows".into()));
    }
    Ok(series)
}
