//! Reading a measured or exported time series from CSV, with the `csv` crate: a header row, an
//! optional units row, an optional time column, value columns. Every value is checked; errors
//! name the file, the row and the column.
//!
//! What is accepted, so that files from spreadsheets, data loggers and `brash inspect --csv`
//! all read:
//!
//! * **Delimiter**: `,`, `;` or tab, detected from the header line (the most frequent of the
//!   three outside quotes), or given (`--delimiter`). With `;`, a decimal comma (`1,5`) reads
//!   as `1.5`.
//! * **Quoted fields** (`"HS1, weld toe"`), as RFC 4180 says.
//! * **Comments**: lines starting with `#`; blank lines.
//! * **Units**: in the header, in brackets after the name (`time [s]`, `HS1 [MPa]`, as
//!   `brash inspect --csv` writes them), or as a second row of units (`s, MPa, MPa`), taken as
//!   such when none of its cells is a number (empty cells: no unit). Columns are found by their name without the
//!   unit.
//! * **Size**: at most [`MAX_CSV_BYTES`], refused by the file's size before it is read.

#![warn(missing_docs)]

use std::path::Path;

/// The largest CSV file read, bytes (512 MiB: a 300 s series at a 0.1 ms interval with 40
/// columns is about 150 MB).
pub const MAX_CSV_BYTES: u64 = 512 << 20;

/// A series that cannot be read: the message names the file, the row (the file's line) and the
/// column, and says what is allowed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeriesError(pub String);

impl std::fmt::Display for SeriesError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SeriesError {}

/// A series read from CSV.
#[derive(Debug, Clone)]
pub struct Series {
    /// Names of the value columns (without their units).
    pub names: Vec<String>,
    /// Unit of each value column, as written in the file (`None` where none is given).
    pub units: Vec<Option<String>>,
    /// Time of each row, s (the row number when there is no time column).
    pub time: Vec<f64>,
    /// Value columns, each as long as `time`.
    pub columns: Vec<Vec<f64>>,
    /// The file's line of each row (1 = the first line), for messages.
    pub lines: Vec<u64>,
}

/// How to read a CSV file.
#[derive(Debug, Clone, Copy, Default)]
pub struct CsvOptions<'a> {
    /// Name of the time column, which must exist; `None`: no time column (rows numbered 0, 1 …).
    pub time_column: Option<&'a str>,
    /// The delimiter; `None`: detected from the header line.
    pub delimiter: Option<u8>,
}

/// Splits `name [unit]` (or `name (unit)`) into the name and the unit.
pub fn split_unit(header: &str) -> (String, Option<String>) {
    let h = header.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if h.ends_with(close)
            && let Some(at) = h.rfind(open)
        {
            let unit = h[at + 1..h.len() - 1].trim();
            let name = h[..at].trim();
            if !name.is_empty() && !unit.is_empty() {
                return (name.to_string(), Some(unit.to_string()));
            }
        }
    }
    (h.to_string(), None)
}

/// Parses a `--delimiter` value: one character, or `tab`.
pub fn parse_delimiter(s: &str) -> Result<u8, String> {
    match s {
        "tab" | "\\t" | "\t" => Ok(b'\t'),
        _ if s.len() == 1 && s.is_ascii() && s != "\"" && s != "#" => Ok(s.as_bytes()[0]),
        _ => Err(format!(
            "'{s}': the delimiter is one ASCII character other than '\"' and '#', or 'tab'"
        )),
    }
}

/// The delimiter of a file whose header line is `line`: the most frequent of `,`, `;` and tab
/// outside quotes (`,` when none occurs).
fn detect_delimiter(line: &str) -> u8 {
    let mut counts = [(b',', 0usize), (b';', 0), (b'\t', 0)];
    let mut quoted = false;
    for b in line.bytes() {
        if b == b'"' {
            quoted = !quoted;
        } else if !quoted && let Some(c) = counts.iter_mut().find(|c| c.0 == b) {
            c.1 += 1;
        }
    }
    counts
        .iter()
        .max_by_key(|c| (c.1, c.0 == b','))
        .map(|c| c.0)
        .filter(|_| counts.iter().any(|c| c.1 > 0))
        .unwrap_or(b',')
}

/// Seconds per unit of a time column's unit.
fn time_scale(unit: Option<&str>) -> Option<f64> {
    match unit {
        None | Some("s") => Some(1.0),
        Some("ms") => Some(1e-3),
        Some("min") => Some(60.0),
        _ => None,
    }
}

/// Reads `path`.
pub fn read_csv(path: &Path, options: &CsvOptions) -> Result<Series, SeriesError> {
    let file = path.display().to_string();
    let bad = |m: String| SeriesError(format!("{file}: {m}"));
    let size = std::fs::metadata(path)
        .map_err(|e| bad(e.to_string()))?
        .len();
    if size > MAX_CSV_BYTES {
        return Err(bad(format!(
            "{size} bytes: a CSV series is limited to {MAX_CSV_BYTES} bytes (512 MiB); split it or decimate it"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
    parse_csv(&file, &bytes, options)
}

/// Reads a series from the bytes of a CSV file named `file` (for messages).
pub fn parse_csv(file: &str, bytes: &[u8], options: &CsvOptions) -> Result<Series, SeriesError> {
    let bad = |m: String| SeriesError(format!("{file}: {m}"));
    let text = std::str::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "not UTF-8 text (byte {}): save it as UTF-8 CSV",
            e.valid_up_to()
        ))
    })?;
    let delimiter = options.delimiter.unwrap_or_else(|| {
        let header = text
            .lines()
            .find(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .unwrap_or("");
        detect_delimiter(header)
    });
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .comment(Some(b'#'))
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    // The csv crate's line numbers count from 1 and include comments and blank lines: the rows
    // named in messages are the file's lines.
    let mut records = reader.records().filter(|r| match r {
        Ok(r) => !(r.len() == 1 && r[0].is_empty()),
        Err(_) => true,
    });
    let line_of = |r: &csv::StringRecord| r.position().map(|p| p.line()).unwrap_or(0);
    let csv_err = |e: csv::Error| bad(format!("not CSV: {e}"));
    let head = records
        .next()
        .ok_or_else(|| bad("empty file: no header row".into()))?
        .map_err(csv_err)?;
    let (names, mut units): (Vec<String>, Vec<Option<String>>) =
        head.iter().map(split_unit).unzip();
    let time_col = match options.time_column {
        Some(t) => Some(names.iter().position(|n| n == t).ok_or_else(|| {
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
    let decimal_comma = delimiter == b';';
    let parse = |cell: &str| -> Option<f64> {
        cell.parse::<f64>().ok().or_else(|| {
            decimal_comma
                .then(|| cell.replace(',', ".").parse::<f64>().ok())
                .flatten()
        })
    };
    let mut series = Series {
        names: value_cols.iter().map(|&c| names[c].clone()).collect(),
        units: Vec::new(),
        time: Vec::new(),
        columns: vec![Vec::new(); value_cols.len()],
        lines: Vec::new(),
    };
    let mut time_unit_scale = None;
    let mut first = true;
    for record in records {
        let record = record.map_err(csv_err)?;
        let row = line_of(&record);
        if record.len() != names.len() {
            return Err(bad(format!(
                "row {row}: {} cells, the header has {}",
                record.len(),
                names.len()
            )));
        }
        if std::mem::take(&mut first)
            && record.iter().any(|cell| !cell.is_empty())
            && record.iter().all(|cell| parse(cell).is_none())
        {
            // A units row.
            for (c, unit) in units.iter_mut().enumerate() {
                if !record[c].is_empty() {
                    *unit = Some(record[c].to_string());
                }
            }
            continue;
        }
        let num = |c: usize| -> Result<f64, SeriesError> {
            let v = parse(&record[c]).ok_or_else(|| {
                bad(format!(
                    "row {row}, column '{}': '{}' is not a number",
                    names[c], &record[c]
                ))
            })?;
            if !v.is_finite() {
                return Err(bad(format!(
                    "row {row}, column '{}': {} is not finite",
                    names[c], &record[c]
                )));
            }
            Ok(v)
        };
        let t = match time_col {
            Some(tc) => {
                let scale = match time_unit_scale {
                    Some(s) => s,
                    None => {
                        let unit = units[tc].as_deref();
                        let s = time_scale(unit).ok_or_else(|| {
                            bad(format!(
                                "time column '{}': unit '{}' is not a time unit (allowed: s, ms, min)",
                                names[tc],
                                unit.unwrap_or("")
                            ))
                        })?;
                        time_unit_scale = Some(s);
                        s
                    }
                };
                num(tc)? * scale
            }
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
        series.lines.push(row);
        for (k, &c) in value_cols.iter().enumerate() {
            series.columns[k].push(num(c)?);
        }
    }
    if series.time.is_empty() {
        return Err(bad("no data rows".into()));
    }
    series.units = value_cols.iter().map(|&c| units[c].clone()).collect();
    Ok(series)
}

/// Pascals per unit of a stress unit (Pa, kPa, MPa, N/mm²), `None` for anything else.
pub fn stress_scale(unit: &str) -> Option<f64> {
    match unit {
        "Pa" => Some(1.0),
        "kPa" => Some(1e3),
        "MPa" | "N/mm2" | "N/mm²" => Some(1e6),
        "GPa" => Some(1e9),
        _ => None,
    }
}

/// Pascals per unit of column `k`: its own unit if the file gives one, else `flag_unit` (the
/// command line's `--unit`), else MPa. A file's unit and a different `--unit` disagree: refused.
pub fn column_stress_scale(
    file: &Path,
    series: &Series,
    k: usize,
    flag_unit: Option<&str>,
) -> Result<(f64, String), SeriesError> {
    let bad = |m: String| SeriesError(format!("{}: {m}", file.display()));
    let unit = match (series.units[k].as_deref(), flag_unit) {
        (Some(u), Some(f)) if u != f => {
            return Err(bad(format!(
                "column '{}' is in {u} (its header says so), but --unit {f} was given; leave --unit out",
                series.names[k]
            )));
        }
        (Some(u), _) => u.to_string(),
        (None, Some(f)) => f.to_string(),
        (None, None) => "MPa".to_string(),
    };
    let scale = stress_scale(&unit).ok_or_else(|| {
        bad(format!(
            "column '{}': unit '{unit}' is not a stress unit (allowed: Pa, kPa, MPa, N/mm2, GPa)",
            series.names[k]
        ))
    })?;
    Ok((scale, unit))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, time: Option<&str>) -> Result<Series, SeriesError> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        std::fs::write(&p, text).unwrap();
        read_csv(
            &p,
            &CsvOptions {
                time_column: time,
                delimiter: None,
            },
        )
    }

    #[test]
    fn units_in_the_header_or_in_a_row_and_the_delimiter_detected() {
        let a = read(
            "time [s],HS1 [MPa],\"HS2, toe\" (kPa)\n0,1,2\n1,3,4\n",
            Some("time"),
        )
        .unwrap();
        assert_eq!(a.names, ["HS1", "HS2, toe"]);
        assert_eq!(a.units, [Some("MPa".into()), Some("kPa".into())]);
        assert_eq!(a.columns[1], [2.0, 4.0]);
        let b = read(
            "# logger 7\ntime;HS1;HS2\ns;MPa;MPa\n\n0;1,5;2\n0,5;3;4\n",
            Some("time"),
        )
        .unwrap();
        assert_eq!(b.units, [Some("MPa".into()), Some("MPa".into())]);
        assert_eq!(b.time, [0.0, 0.5]);
        assert_eq!(b.columns[0], [1.5, 3.0]);
        let c = read("time\tHS1\n0\t1\n2\t3\n", Some("time")).unwrap();
        assert_eq!(c.columns[0], [1.0, 3.0]);
        let ms = read("time [ms],x\n0,1\n5,2\n", Some("time")).unwrap();
        assert_eq!(ms.time, [0.0, 0.005]);
    }

    #[test]
    fn bad_cells_are_named_by_their_line() {
        let e = read("# c\ntime,HS1\n0,1\n1,x\n", Some("time"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 4, column 'HS1': 'x' is not a number"),
            "{e}"
        );
        let e = read("time [h],x\n0,1\n", Some("time"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unit 'h' is not a time unit"), "{e}");
        assert_eq!(parse_delimiter("tab"), Ok(b'\t'));
        assert!(parse_delimiter(";;").is_err());
    }
}
