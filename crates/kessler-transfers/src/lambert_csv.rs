//! The batch Lambert CSV format of `kessler lambert` (and of the pykep reference): its columns
//! and a strict parser. Malformed input (missing column, unparsable or non-finite number, wrong
//! field count) is an error naming the file and line.

use std::path::Path;

use glam::DVec3;

/// Why a Lambert CSV file was refused: `file:line: what is wrong`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct LambertCsvError(pub String);

/// Required input columns, in the order [`LambertCase`] is filled from them.
pub const INPUT_COLUMNS: [&str; 11] = [
    "case_id",
    "mu_km3_s2",
    "r1_x_km",
    "r1_y_km",
    "r1_z_km",
    "r2_x_km",
    "r2_y_km",
    "r2_z_km",
    "tof_s",
    "prograde",
    "max_revs",
];

pub const OUTPUT_COLUMNS: [&str; 9] = [
    "case_id",
    "revs",
    "v1_x_km_s",
    "v1_y_km_s",
    "v1_z_km_s",
    "v2_x_km_s",
    "v2_y_km_s",
    "v2_z_km_s",
    "error",
];

/// One parsed input row.
#[derive(Debug, Clone, PartialEq)]
pub struct LambertCase {
    pub case_id: String,
    pub mu_km3_s2: f64,
    pub r1_km: DVec3,
    pub r2_km: DVec3,
    pub tof_s: f64,
    pub prograde: bool,
    pub max_revs: u32,
}

/// `file:line: ` prefix for messages about one input line.
fn at(file: &Path, line: u64) -> String {
    format!("{}:{line}", file.display())
}

/// Parses the whole input; `file` is used in messages only.
pub fn parse_cases(bytes: &[u8], file: &Path) -> Result<Vec<LambertCase>, LambertCsvError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(bytes);
    let headers = match reader.headers() {
        Ok(h) => h.clone(),
        Err(e) => {
            return Err(LambertCsvError(format!(
                "{}: cannot read the header line: {e}",
                file.display()
            )));
        }
    };
    let index = column_index(&headers, file)?;
    let mut cases = Vec::new();
    for result in reader.records() {
        let record = checked_record(result, file)?;
        cases.push(parse_case(&record, &index, file)?);
    }
    Ok(cases)
}

/// Where each of [`INPUT_COLUMNS`] is in the header (each exactly once, in any order).
fn column_index(
    headers: &csv::StringRecord,
    file: &Path,
) -> Result<[usize; INPUT_COLUMNS.len()], LambertCsvError> {
    if headers.iter().all(str::is_empty) {
        return Err(LambertCsvError(format!(
            "{}: empty input: expected a header line with columns {}",
            file.display(),
            INPUT_COLUMNS.join(",")
        )));
    }
    let mut index = [0usize; INPUT_COLUMNS.len()];
    let mut missing = Vec::new();
    for (slot, name) in index.iter_mut().zip(INPUT_COLUMNS) {
        let mut found = headers.iter().enumerate().filter(|(_, h)| *h == name);
        match (found.next(), found.next()) {
            (Some((i, _)), None) => *slot = i,
            (Some(_), Some(_)) => {
                return Err(LambertCsvError(format!(
                    "{}: column {name} appears more than once",
                    file.display()
                )));
            }
            (None, _) => missing.push(name),
        }
    }
    if !missing.is_empty() {
        let mut msg = format!(
            "{}: missing column{} {} (required: {})",
            file.display(),
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", "),
            INPUT_COLUMNS.join(",")
        );
        if missing.contains(&"max_revs") && headers.iter().any(|h| h == "revs") {
            msg.push_str(
                "; this file has `revs` (the revolutions of one solution, as in the pykep \
                 reference): this command needs `max_revs`, the most revolutions to search",
            );
        }
        return Err(LambertCsvError(msg));
    }
    Ok(index)
}

/// The record, or the CSV error named by file and line.
fn checked_record(
    result: Result<csv::StringRecord, csv::Error>,
    file: &Path,
) -> Result<csv::StringRecord, LambertCsvError> {
    match result {
        Ok(r) => Ok(r),
        Err(e) => {
            let line = e.position().map_or(0, csv::Position::line);
            match e.kind() {
                csv::ErrorKind::UnequalLengths {
                    expected_len, len, ..
                } => Err(LambertCsvError(format!(
                    "{}: expected {expected_len} fields (as in the header), found {len}",
                    at(file, line)
                ))),
                _ => Err(LambertCsvError(format!(
                    "{}: invalid CSV: {e}",
                    at(file, line)
                ))),
            }
        }
    }
}

/// One input row; `index` says where each of [`INPUT_COLUMNS`] is.
fn parse_case(
    record: &csv::StringRecord,
    index: &[usize; INPUT_COLUMNS.len()],
    file: &Path,
) -> Result<LambertCase, LambertCsvError> {
    let line = record.position().map_or(0, csv::Position::line);
    let field = |k: usize| record.get(index[k]).unwrap_or("");
    let number = |k: usize| -> Result<f64, LambertCsvError> {
        let text = field(k);
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(LambertCsvError(format!(
                "{}: column {}: {text:?} is not a finite number",
                at(file, line),
                INPUT_COLUMNS[k]
            ))),
            Err(_) => Err(LambertCsvError(format!(
                "{}: column {}: cannot parse {text:?} as a number",
                at(file, line),
                INPUT_COLUMNS[k]
            ))),
        }
    };
    let vector = |k: usize| -> Result<DVec3, LambertCsvError> {
        Ok(DVec3::new(number(k)?, number(k + 1)?, number(k + 2)?))
    };
    let case_id = field(0).to_string();
    if case_id.is_empty() {
        return Err(LambertCsvError(format!(
            "{}: column case_id is empty",
            at(file, line)
        )));
    }
    let prograde = match field(9) {
        "1" | "true" => true,
        "0" | "false" => false,
        other => {
            return Err(LambertCsvError(format!(
                "{}: column prograde: {other:?} is not 0 or 1",
                at(file, line)
            )));
        }
    };
    let max_revs = field(10).parse::<u32>().map_err(|_| {
        LambertCsvError(format!(
            "{}: column max_revs: {:?} is not a non-negative integer",
            at(file, line),
            field(10)
        ))
    })?;
    Ok(LambertCase {
        case_id,
        mu_km3_s2: number(1)?,
        r1_km: vector(2)?,
        r2_km: vector(5)?,
        tof_s: number(8)?,
        prograde,
        max_revs,
    })
}
