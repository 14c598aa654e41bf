//! Reading and writing motion tables: OpenSim `.mot`/`.sto` and CSV.
//!
//! Both readers check the same things and report them with `file:line`: every row has one
//! number per label, no value is NaN, infinite or beyond ±[`MAX_MAGNITUDE`], and time
//! increases strictly. The `.mot`/`.sto`
//! reader also checks the header's `nRows`/`nColumns` against what was read. Units are left as
//! they are in the file (the [`Table`] keeps the `inDegrees` flag); conversion to SI happens in
//! [`crate::motion::coordinates_from_table`].
//!
//! Not supported: OpenSim 4 `.sto` files whose columns hold vectors (`Vec3`, `SpatialVec`;
//! `DataType=` other than `double`), SIMM `.mot` headers without `endheader`, and CSV files with
//! quoted numbers containing commas.

use std::io::Write;
use std::path::Path;

use super::error::MotionError;
use super::table::Table;
use crate::io::MAX_MAGNITUDE;

/// Reads a table, choosing the reader by extension: `.csv` → [`read_csv`], `.mot`/`.sto` →
/// [`read_sto`] (case-insensitive). Any other extension is an error listing the supported ones.
pub fn read_table(path: impl AsRef<Path>) -> Result<Table, MotionError> {
    let path = path.as_ref();
    match TableFormat::of(path)? {
        TableFormat::Csv => read_csv(path),
        TableFormat::Sto => read_sto(path),
    }
}

/// The two table formats, told apart by the file's extension (case-insensitive).
enum TableFormat {
    /// `.csv`.
    Csv,
    /// OpenSim's `.sto` / `.mot`.
    Sto,
}

impl TableFormat {
    /// The format of `path`; any other extension is an error listing the supported ones.
    fn of(path: &Path) -> Result<Self, MotionError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "csv" => Ok(TableFormat::Csv),
            "mot" | "sto" => Ok(TableFormat::Sto),
            _ => Err(MotionError::Extension {
                file: path.display().to_string(),
                extension: ext,
            }),
        }
    }
}

/// A header count (`nRows`, `nColumns`: the value declared and its line, if any) must match
/// what the file holds.
fn check_count(
    file: &str,
    declared: Option<(usize, usize)>,
    what: &'static str,
    key: &'static str,
    found: usize,
) -> Result<(), MotionError> {
    if let Some((declared, line)) = declared
        && declared != found
    {
        return Err(MotionError::Count {
            file: file.to_string(),
            line,
            what,
            key,
            declared,
            found,
        });
    }
    Ok(())
}

fn read_text(path: &Path) -> Result<String, MotionError> {
    crate::io::read_input_text(path).map_err(|source| MotionError::Io {
        file: path.display().to_string(),
        source,
    })
}

/// Reads an OpenSim `.mot` or `.sto` file (see [`parse_sto`]).
pub fn read_sto(path: impl AsRef<Path>) -> Result<Table, MotionError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse_sto(&text, &path.display().to_string())
}

/// Reads a CSV file (see [`parse_csv`]).
pub fn read_csv(path: impl AsRef<Path>) -> Result<Table, MotionError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse_csv(&text, &path.display().to_string())
}

/// Parses the text of an OpenSim `.mot`/`.sto` file; `source` names it in errors.
///
/// Format: header lines up to a line `endheader`. Lines `key=value` are kept in
/// [`Table::header`] (`inDegrees=yes|no` also sets [`Table::in_degrees`]; `nRows` and
/// `nColumns`, which counts the time column, are checked against the data); other header lines
/// (the file's name on the first line, free text) are skipped. Then a line of column labels
/// (tab separated if it has a tab, otherwise whitespace separated), the first being `time`, then
/// rows of numbers separated by any whitespace. Blank lines are skipped.
pub fn parse_sto(text: &str, source: &str) -> Result<Table, MotionError> {
    let file = source.to_string();
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut table = Table {
        source: file.clone(),
        ..Table::default()
    };
    let mut n_rows: Option<(usize, usize)> = None;
    let mut n_cols: Option<(usize, usize)> = None;
    let mut ended = false;
    let mut count = 0;
    for (no, raw) in lines.by_ref() {
        count = no;
        let line = raw.trim();
        if line.eq_ignore_ascii_case("endheader") {
            ended = true;
            break;
        }
        let Some((k, v)) = line.split_once('=') else {
            continue;
        };
        let (k, v) = (k.trim().to_string(), v.trim().to_string());
        let bad = |hint: &str| MotionError::Header {
            file: file.clone(),
            line: no,
            key: k.clone(),
            value: v.clone(),
            hint: hint.to_string(),
        };
        match k.as_str() {
            "inDegrees" => {
                table.in_degrees = Some(match v.to_ascii_lowercase().as_str() {
                    "yes" | "true" => true,
                    "no" | "false" => false,
                    _ => return Err(bad("write inDegrees=yes or inDegrees=no")),
                })
            }
            "nRows" => {
                n_rows = Some((
                    v.parse().map_err(|_| bad("nRows must be a whole number"))?,
                    no,
                ))
            }
            "nColumns" => {
                n_cols = Some((
                    v.parse()
                        .map_err(|_| bad("nColumns must be a whole number"))?,
                    no,
                ))
            }
            "DataType" if !v.eq_ignore_ascii_case("double") => {
                return Err(bad(
                    "only columns of plain numbers (DataType=double) are supported; export the vectors as separate x, y, z columns",
                ));
            }
            _ => {}
        }
        table.header.push((k, v));
    }
    if !ended {
        return Err(MotionError::MissingEndHeader { file, lines: count });
    }
    // Column labels: the first non-blank line after endheader.
    let Some((label_line, labels)) = lines.by_ref().find(|(_, l)| !l.trim().is_empty()) else {
        return Err(MotionError::Labels {
            file,
            line: count + 1,
            problem: "no column-label line after 'endheader'".into(),
        });
    };
    let labels: Vec<String> = if labels.contains('\t') {
        labels
            .split('\t')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect()
    } else {
        labels.split_whitespace().map(str::to_string).collect()
    };
    check_labels(&file, label_line, &labels)?;
    check_count(
        &file,
        n_cols,
        "labels (time included)",
        "nColumns",
        labels.len(),
    )?;
    let ncol = labels.len() - 1;
    table.names = labels[1..].to_vec();
    table.data = vec![Vec::new(); ncol];
    let mut row = Vec::with_capacity(labels.len());
    for (no, raw) in lines {
        if raw.trim().is_empty() {
            continue;
        }
        row.clear();
        for (i, tok) in raw.split_ascii_whitespace().enumerate() {
            let v = match crate::io::parse_f64_fast(tok) {
                Some(v) => v,
                None => {
                    let label = labels
                        .get(i)
                        .map(String::as_str)
                        .unwrap_or("(beyond the labels)");
                    parse_number(&file, no, label, tok)?
                }
            };
            row.push(v);
        }
        push_row(&mut table, &labels, no, &row)?;
    }
    check_count(&file, n_rows, "data rows", "nRows", table.rows())?;
    require_rows(file, table)
}

/// A table with no data rows is an error: every reader ends with this check.
fn require_rows(file: String, table: Table) -> Result<Table, MotionError> {
    if table.rows() == 0 {
        return Err(MotionError::TooFewSamples {
            file,
            what: "a motion".into(),
            needed: 1,
            found: 0,
            hint: "the file has a header but no data rows".into(),
        });
    }
    Ok(table)
}

fn check_labels(file: &str, line: usize, labels: &[String]) -> Result<(), MotionError> {
    match labels.first() {
        None => {
            return Err(MotionError::Labels {
                file: file.into(),
                line,
                problem: "empty column-label line".into(),
            });
        }
        Some(t) if !t.eq_ignore_ascii_case("time") => {
            return Err(MotionError::Labels {
                file: file.into(),
                line,
                problem: format!("the first column label is '{t}'"),
            });
        }
        _ => {}
    }
    for (i, a) in labels.iter().enumerate() {
        if let Some(b) = labels[..i].iter().find(|b| *b == a) {
            return Err(MotionError::DuplicateColumn {
                file: file.into(),
                first: b.clone(),
                second: a.clone(),
                what: "the same label".into(),
            });
        }
    }
    Ok(())
}

fn parse_number(file: &str, line: usize, column: &str, tok: &str) -> Result<f64, MotionError> {
    let t = tok.trim();
    if t.is_empty() {
        return Err(MotionError::Parse {
            file: file.into(),
            line,
            column: column.into(),
            text: String::new(),
            hint: "the field is empty; fill the gap".into(),
        });
    }
    t.parse::<f64>().map_err(|_| MotionError::Parse {
        file: file.into(),
        line,
        column: column.into(),
        text: crate::io::excerpt(tok),
        hint: "write plain decimal numbers such as -1.25e-3 (with '.' as decimal separator)".into(),
    })
}

/// Appends one checked row (time first) to `table`.
fn push_row(
    table: &mut Table,
    labels: &[String],
    line: usize,
    row: &[f64],
) -> Result<(), MotionError> {
    if row.len() != labels.len() {
        return Err(MotionError::RowLength {
            file: table.source.clone(),
            line,
            expected: labels.len(),
            found: row.len(),
        });
    }
    for (label, &v) in labels.iter().zip(row) {
        if !v.is_finite() {
            return Err(MotionError::NonFinite {
                file: table.source.clone(),
                line,
                column: crate::io::excerpt(label),
                value: v,
            });
        }
        if v.abs() > MAX_MAGNITUDE {
            return Err(MotionError::Magnitude {
                file: table.source.clone(),
                line,
                column: crate::io::excerpt(label),
                value: v,
                limit: MAX_MAGNITUDE,
            });
        }
    }
    let t = row[0];
    if let (Some(&tp), Some(&lp)) = (table.time.last(), table.lines.last())
        && t <= tp
    {
        return Err(MotionError::Time {
            file: table.source.clone(),
            line,
            time: t,
            previous_line: lp,
            previous_time: tp,
        });
    }
    table.time.push(t);
    table.lines.push(line);
    for (col, &v) in table.data.iter_mut().zip(&row[1..]) {
        col.push(v);
    }
    Ok(())
}

/// Parses CSV text; `source` names it in errors.
///
/// Lines starting with `#` are comments, anywhere in the file. The first other line holds the
/// column labels, `time` first. There is no unit declaration, so [`Table::in_degrees`] is
/// `None` (SI with radians unless the column mapping says otherwise).
pub fn parse_csv(text: &str, source: &str) -> Result<Table, MotionError> {
    let file = source.to_string();
    // Blank out comment lines with spaces (same byte offsets) and map record byte offsets to file
    // lines: the csv crate counts neither its comment lines nor blank lines.
    let mut cleaned = text.as_bytes().to_vec();
    let mut starts = vec![0usize];
    let mut start = 0;
    for (i, &c) in text.as_bytes().iter().enumerate() {
        if c == b'\n' {
            starts.push(i + 1);
        }
        if c == b'\n' || i + 1 == text.len() {
            let end = if c == b'\n' { i } else { i + 1 };
            if text[start..end].trim_start().starts_with('#') {
                cleaned[start..end].fill(b' ');
            }
            start = i + 1;
        }
    }
    let line_of = |byte: u64| starts.partition_point(|&s| s as u64 <= byte);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(cleaned.as_slice());
    let mut table = Table {
        source: file.clone(),
        ..Table::default()
    };
    let mut labels: Option<Vec<String>> = None;
    let mut row = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| line_of(p.byte())).unwrap_or(0);
                return Err(MotionError::Csv {
                    file,
                    line,
                    message: e.to_string(),
                });
            }
        }
        let line = record.position().map(|p| line_of(p.byte())).unwrap_or(0);
        if record.iter().all(|f| f.is_empty()) {
            continue;
        }
        match &labels {
            None => {
                let l: Vec<String> = record.iter().map(str::to_string).collect();
                check_labels(&file, line, &l)?;
                table.names = l[1..].to_vec();
                table.data = vec![Vec::new(); l.len() - 1];
                labels = Some(l);
            }
            Some(l) => {
                row.clear();
                for (i, f) in record.iter().enumerate() {
                    let v = match crate::io::parse_f64_fast(f) {
                        Some(v) => v,
                        None => {
                            let label = l
                                .get(i)
                                .map(String::as_str)
                                .unwrap_or("(beyond the labels)");
                            parse_number(&file, line, label, f)?
                        }
                    };
                    row.push(v);
                }
                push_row(&mut table, l, line, &row)?;
            }
        }
    }
    if labels.is_none() {
        return Err(MotionError::Labels {
            file,
            line: 0,
            problem: "no header line (only comments or nothing)".into(),
        });
    }
    require_rows(file, table)
}

pub(crate) fn check_shape<C: AsRef<[f64]>>(
    file: &str,
    time: &[f64],
    labels: &[impl AsRef<str>],
    columns: &[C],
) -> Result<(), MotionError> {
    if labels.len() != columns.len() {
        return Err(MotionError::Settings {
            name: "columns",
            value: format!("{} labels, {} columns", labels.len(), columns.len()),
            hint: format!("writing {file}: give one label per column"),
        });
    }
    for (l, c) in labels.iter().zip(columns) {
        let c = c.as_ref();
        if c.len() != time.len() {
            return Err(MotionError::Settings {
                name: "columns",
                value: format!("column '{}' has {} values", l.as_ref(), c.len()),
                hint: format!(
                    "writing {file}: every column needs one value per time ({})",
                    time.len()
                ),
            });
        }
        // NaN marks a missing value (e.g. a frame whose recruitment failed) and is written as
        // `NaN`; infinities are refused.
        if let Some(i) = c.iter().position(|v| v.is_infinite()) {
            return Err(MotionError::Settings {
                name: "columns",
                value: format!("column '{}' row {} is {}", l.as_ref(), i, c[i]),
                hint: format!("writing {file}: infinite values cannot be written"),
            });
        }
    }
    Ok(())
}

/// Appends `v` as `format!("{v:?}")` lays it out (the shortest decimal that reads back to the
/// same `f64`), through `ryu`, which is several times faster than `core::fmt` for this. The
/// layouts differ only for `1e-5 ≤ |v| < 1e-4` (ryu writes `0.00001`, Rust `1e-5`) and for
/// non-finite values, which are left to `core::fmt`; when two shortest decimals are equally
/// close, ryu may pick the other last digit (both read back to `v`).
pub(crate) fn push_f64(buf: &mut String, v: f64) {
    if v.is_finite() && !(1e-5..1e-4).contains(&v.abs()) {
        buf.push_str(ryu::Buffer::new().format_finite(v));
    } else {
        use std::fmt::Write as _;
        let _ = write!(buf, "{v:?}");
    }
}

/// Checks the shape of a table about to be written and creates its file: the file's name (for
/// errors) and the writer.
fn create_table<C: AsRef<[f64]>>(
    path: &Path,
    time: &[f64],
    labels: &[impl AsRef<str>],
    columns: &[C],
) -> Result<(String, std::io::BufWriter<std::fs::File>), MotionError> {
    let file = path.display().to_string();
    check_shape(&file, time, labels, columns)?;
    Ok((file, create(path)?))
}

fn create(path: &Path) -> Result<std::io::BufWriter<std::fs::File>, MotionError> {
    std::fs::File::create(path)
        .map(std::io::BufWriter::new)
        .map_err(|source| MotionError::Io {
            file: path.display().to_string(),
            source,
        })
}

/// Writes an OpenSim `.sto` file that OpenSim (and [`read_sto`]) read back exactly.
///
/// Header: `name`, `version=1`, `nRows`, `nColumns` (time included), `inDegrees=yes|no`,
/// `endheader`; then tab-separated labels (`time` first) and rows. Numbers are written with the
/// shortest representation that reads back to the same `f64` (full precision). `in_degrees`
/// only declares the unit of the angles already in `columns`; nothing is converted.
pub fn write_sto<C: AsRef<[f64]>>(
    path: impl AsRef<Path>,
    name: &str,
    time: &[f64],
    labels: &[impl AsRef<str>],
    columns: &[C],
    in_degrees: bool,
) -> Result<(), MotionError> {
    let (file, mut w) = create_table(path.as_ref(), time, labels, columns)?;
    let io = |source| MotionError::Io {
        file: file.clone(),
        source,
    };
    let name = if name.trim().is_empty() {
        "recruit"
    } else {
        name.trim()
    };
    write!(
        w,
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={}\nendheader\ntime",
        time.len(),
        labels.len() + 1,
        if in_degrees { "yes" } else { "no" }
    )
    .map_err(io)?;
    for l in labels {
        write!(w, "\t{}", l.as_ref()).map_err(io)?;
    }
    writeln!(w).map_err(io)?;
    let mut line = String::new();
    for (i, &t) in time.iter().enumerate() {
        line.clear();
        push_f64(&mut line, t);
        for c in columns {
            line.push('\t');
            push_f64(&mut line, c.as_ref()[i]);
        }
        line.push('\n');
        w.write_all(line.as_bytes()).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// Writes a CSV file (`time` first, then the labels) that [`read_csv`] reads back exactly;
/// `comments` become leading `# ` lines.
pub fn write_csv<C: AsRef<[f64]>>(
    path: impl AsRef<Path>,
    comments: &[&str],
    time: &[f64],
    labels: &[impl AsRef<str>],
    columns: &[C],
) -> Result<(), MotionError> {
    let (file, mut w) = create_table(path.as_ref(), time, labels, columns)?;
    let io = |source| MotionError::Io {
        file: file.clone(),
        source,
    };
    for c in comments {
        for l in c.lines() {
            writeln!(w, "# {l}").map_err(io)?;
        }
    }
    let mut csvw = csv::Writer::from_writer(w);
    let csv_err = |e: csv::Error| MotionError::Csv {
        file: file.clone(),
        line: 0,
        message: e.to_string(),
    };
    let mut header = vec!["time".to_string()];
    header.extend(labels.iter().map(|l| l.as_ref().to_string()));
    csvw.write_record(&header).map_err(csv_err)?;
    // One reused field buffer (numbers never need quoting).
    let mut field = String::new();
    for (i, &t) in time.iter().enumerate() {
        field.clear();
        push_f64(&mut field, t);
        csvw.write_field(&field).map_err(csv_err)?;
        for c in columns {
            field.clear();
            push_f64(&mut field, c.as_ref()[i]);
            csvw.write_field(&field).map_err(csv_err)?;
        }
        csvw.write_record(None::<&[u8]>).map_err(csv_err)?;
    }
    csvw.flush().map_err(io)
}

/// Writes a [`Table`] as `.sto` (extension `.sto`/`.mot`) or CSV (`.csv`), declaring
/// `inDegrees` from [`Table::in_degrees`] (no when unknown).
pub fn write_table(path: impl AsRef<Path>, table: &Table) -> Result<(), MotionError> {
    let path = path.as_ref();
    match TableFormat::of(path)? {
        TableFormat::Csv => write_csv(path, &[], &table.time, &table.names, &table.data),
        TableFormat::Sto => {
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("recruit");
            write_sto(
                path,
                name,
                &table.time,
                &table.names,
                &table.data,
                table.in_degrees.unwrap_or(false),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::push_f64;

    #[test]
    fn numbers_are_written_as_debug_formats_them() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -2.5,
            100.0,
            0.1,
            1e-4,
            9.99e-5,
            1e-5,
            1.5e-7,
            1e15,
            1e16,
            1.2345e16,
            123456789.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Random bit patterns (all magnitudes) and random values of the usual sizes.
        let mut s = 0x9E37_79B9_7F4A_7C15_u64;
        for i in 0..200_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let v = if i % 2 == 0 {
                f64::from_bits(s)
            } else {
                (s >> 11) as f64 / (1u64 << 53) as f64 * 10f64.powi((i % 40) - 20)
            };
            values.push(v);
        }
        let mut buf = String::new();
        let mut same = 0;
        let total = values.len();
        for v in values {
            buf.clear();
            push_f64(&mut buf, v);
            let debug = format!("{v:?}");
            // Reads back to the same value (NaN to a NaN), as short as Debug's, same layout.
            let back: f64 = buf.parse().unwrap();
            assert!(
                back.to_bits() == v.to_bits() || (v.is_nan() && back.is_nan()),
                "{v:?} written {buf}"
            );
            assert_eq!(buf.len(), debug.len(), "{v:?} written {buf}");
            assert_eq!(
                buf.contains('e'),
                debug.contains('e'),
                "{v:?} written {buf}"
            );
            same += usize::from(buf == debug);
        }
        // Ties between two shortest decimals are rare (0.19 % of these when written).
        assert!(same * 100 >= total * 99, "{same} of {total} identical");
    }
}
