//! Catalog loading: 2-line and 3-line TLE (CRLF or LF, `0 `-prefixed or plain name lines,
//! trailing blanks), Celestrak OMM JSON and OMM CSV. Every record is checked (length, ASCII,
//! both checksums, matching catalog numbers, SGP4 initialisation) and a bad record is reported
//! with the file, line number and object. With [`LoadOptions::skip_bad`] the good records load
//! and the bad ones are listed in [`Catalog::skipped`].

use std::fmt;
use std::path::Path;

use serde::Serialize;

use crate::NoradId;
use crate::omm;
pub use crate::record::{
    CatalogError, CatalogObject, MAX_EPOCH_YEAR, MIN_EPOCH_YEAR, RecordError, RecordProblem,
    SkippedRecord,
};
// `pub(crate)` so that the crate's other modules keep finding them here.
pub(crate) use crate::record::{finish_object, short_number};
use crate::tle::{TLE_LINE_LEN, checksum, decode_catalog_number};

/// The on-disk form of a catalog.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CatalogFormat {
    /// Two-line or three-line element sets (the two may be mixed).
    Tle,
    OmmJson,
    OmmCsv,
}

impl fmt::Display for CatalogFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Tle => "TLE",
            Self::OmmJson => "OMM JSON",
            Self::OmmCsv => "OMM CSV",
        })
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// Load the good records and list the bad ones instead of failing on the first.
    pub skip_bad: bool,
    /// Force a format instead of detecting it from the content.
    pub format: Option<CatalogFormat>,
}

/// A loaded catalog.
#[derive(Debug, Clone)]
pub struct Catalog {
    /// File path or other name of the source, as used in messages.
    pub source: String,
    pub format: CatalogFormat,
    pub objects: Vec<CatalogObject>,
    /// Records left out under [`LoadOptions::skip_bad`].
    pub skipped: Vec<SkippedRecord>,
}

impl Catalog {
    /// Loads a catalog file.
    /// The file is read in chunks and refused as soon as it cannot be a catalogue (a NUL
    /// byte, a line longer than [`MAX_LINE_BYTES`] outside JSON, more than
    /// [`MAX_CATALOG_BYTES`] in all), so that a device or a huge garbage file costs neither
    /// time nor memory.
    pub fn load(path: &Path, options: LoadOptions) -> Result<Self, CatalogError> {
        let source_name = path.display().to_string();
        let bytes = read_catalog_bytes(path, &source_name, options.format)?;
        Self::from_bytes(&bytes, &source_name, options)
    }

    /// Parses catalog content; `source_name` is used in messages.
    pub fn from_bytes(
        bytes: &[u8],
        source_name: &str,
        options: LoadOptions,
    ) -> Result<Self, CatalogError> {
        let not_text = |detail: String| CatalogError::NotText {
            source_name: source_name.to_string(),
            detail,
        };
        if let Some(pos) = bytes.iter().position(|&b| b == 0) {
            return Err(not_text(format!("NUL byte at offset {pos} (binary file?)")));
        }
        let text = std::str::from_utf8(bytes).map_err(|e| {
            not_text(format!(
                "invalid UTF-8 at byte offset {} (binary file?)",
                e.valid_up_to()
            ))
        })?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        Self::from_text(text, source_name, options)
    }

    /// Parses catalog text; `source_name` is used in messages.
    pub fn from_text(
        text: &str,
        source_name: &str,
        options: LoadOptions,
    ) -> Result<Self, CatalogError> {
        let format = options.format.unwrap_or_else(|| detect_format(text));
        let results = match format {
            CatalogFormat::Tle => parse_tle_text(text, source_name, !options.skip_bad),
            CatalogFormat::OmmJson => omm::parse_json(text, source_name)?,
            CatalogFormat::OmmCsv => omm::parse_csv(text, source_name)?,
        };
        let mut objects = Vec::with_capacity(results.len());
        let mut skipped = Vec::new();
        let mut first_line: std::collections::HashMap<NoradId, usize> =
            std::collections::HashMap::new();
        for r in results {
            // A catalogue holds each object once: a repeated number is a bad record (which
            // of two element sets to use is the user's call, not ours).
            let r = r.and_then(|o| match first_line.get(&o.norad) {
                Some(&first) => Err(RecordError {
                    source: source_name.to_string(),
                    line: o.line,
                    object: Some(o.label()),
                    problem: RecordProblem::Duplicate {
                        norad: o.norad,
                        first_line: first,
                    },
                }),
                None => {
                    first_line.insert(o.norad, o.line);
                    Ok(o)
                }
            });
            match r {
                Ok(o) => objects.push(o),
                Err(e) if options.skip_bad => skipped.push(e),
                Err(e) => return Err(CatalogError::Record(Box::new(e))),
            }
        }
        if objects.is_empty() {
            return Err(match skipped.first() {
                Some(first) => CatalogError::NoValidRecord {
                    source_name: source_name.to_string(),
                    count: skipped.len(),
                    first: Box::new(first.clone()),
                },
                None => CatalogError::Empty {
                    source_name: source_name.to_string(),
                },
            });
        }
        Ok(Self {
            source: source_name.to_string(),
            format,
            objects,
            skipped,
        })
    }

    /// SHA-256 (hex) of the objects' catalogue numbers and elements: two catalogues with the
    /// same digest give the same states, whatever their files are called. For the
    /// fingerprints of resumable runs.
    pub fn content_digest(&self) -> String {
        let mut bytes = Vec::new();
        for o in &self.objects {
            bytes.extend_from_slice(&o.norad.to_le_bytes());
            bytes.extend(serde_json::to_vec(&o.elements).unwrap_or_default());
        }
        kessler_io::digest_hex(&bytes)
    }

    /// The object with this catalog number (the first one if the file repeats it).
    pub fn find(&self, norad: NoradId) -> Option<&CatalogObject> {
        self.objects.iter().find(|o| o.norad == norad)
    }
}

/// Largest catalogue file read, bytes (the whole public catalogue as OMM JSON is ~30 MB).
pub const MAX_CATALOG_BYTES: u64 = 1 << 30;
/// Longest line of a TLE or OMM CSV file, bytes (TLE lines have 69 characters; an OMM CSV row
/// a few hundred).
pub const MAX_LINE_BYTES: usize = 4096;

/// The bytes of a catalog file, read in chunks and refused as soon as they cannot be a
/// catalogue (see [`Catalog::load`]); for callers that keep the bytes (to rebuild the catalog
/// in another process) and parse them with [`Catalog::from_bytes`].
pub fn read_catalog_bytes(
    path: &Path,
    source_name: &str,
    format: Option<CatalogFormat>,
) -> Result<Vec<u8>, CatalogError> {
    use std::io::Read;
    let io = |error| CatalogError::Io {
        source_name: source_name.to_string(),
        error,
    };
    let not_text = |detail: String| CatalogError::NotText {
        source_name: source_name.to_string(),
        detail,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
    let mut bytes = Vec::new();
    let mut chunk = vec![0u8; 1 << 16];
    // Line lengths are capped unless the content is JSON (which may be one long line).
    let mut json = format.map(|f| f == CatalogFormat::OmmJson);
    let mut line_len = 0usize;
    let mut line_no = 1usize;
    loop {
        let n = match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        let got = &chunk[..n];
        if let Some(pos) = got.iter().position(|&b| b == 0) {
            return Err(not_text(format!(
                "NUL byte at offset {} (binary file?)",
                bytes.len() + pos
            )));
        }
        if json.is_none()
            && let Some(&first) = bytes
                .iter()
                .chain(got)
                .find(|b| !b.is_ascii_whitespace() && **b != 0xEF && **b != 0xBB && **b != 0xBF)
        {
            json = Some(first == b'[' || first == b'{');
        }
        if json != Some(true) {
            for &b in got {
                if b == b'\n' {
                    line_len = 0;
                    line_no += 1;
                } else {
                    line_len += 1;
                    if line_len > MAX_LINE_BYTES {
                        return Err(not_text(format!(
                            "line {line_no} is longer than {MAX_LINE_BYTES} bytes (not a TLE or OMM CSV file)"
                        )));
                    }
                }
            }
        }
        if bytes.len() as u64 + n as u64 > MAX_CATALOG_BYTES {
            return Err(not_text(format!(
                "larger than {} MiB (not a catalogue?)",
                MAX_CATALOG_BYTES >> 20
            )));
        }
        bytes.extend_from_slice(got);
    }
    Ok(bytes)
}

/// Guesses the format from the content: JSON starts with `[` or `{`; OMM CSV has a header line
/// naming OMM fields; anything else is read as TLE.
pub fn detect_format(text: &str) -> CatalogFormat {
    let trimmed = text.trim_start();
    if trimmed.starts_with('[') || trimmed.starts_with('{') {
        return CatalogFormat::OmmJson;
    }
    let first_line = trimmed.lines().next().unwrap_or("");
    if first_line.contains(',')
        && (first_line.contains("NORAD_CAT_ID") || first_line.contains("MEAN_MOTION"))
    {
        return CatalogFormat::OmmCsv;
    }
    CatalogFormat::Tle
}

fn is_line1(l: &str) -> bool {
    l.as_bytes().starts_with(b"1 ")
}

fn is_line2(l: &str) -> bool {
    l.as_bytes().starts_with(b"2 ")
}

/// Splits into (1-based line number, line without trailing blanks or CR), skipping blank lines.
fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches([' ', '\t', '\r'])))
        .filter(|(_, l)| !l.trim().is_empty())
}

/// Parses every record of a TLE/3LE text; each record is Ok or the reason it is bad.
/// The records of TLE text in order; with `stop_at_error`, nothing after the first bad record
/// (a garbage file fails at its first line instead of after parsing all of it).
pub(crate) fn parse_tle_text(
    text: &str,
    source: &str,
    stop_at_error: bool,
) -> Vec<Result<CatalogObject, RecordError>> {
    let lines: Vec<(usize, &str)> = numbered_lines(text).collect();
    let mut out = Vec::with_capacity(lines.len() / 3 + 1);
    let mut pending_name: Option<(usize, &str)> = None;
    let mut i = 0;
    let err = |line: usize, object: Option<String>, problem: RecordProblem| RecordError {
        source: source.to_string(),
        line,
        object,
        problem,
    };
    while i < lines.len() {
        if stop_at_error && out.last().is_some_and(Result::is_err) {
            return out;
        }
        let (n, l) = lines[i];
        if is_line1(l) {
            let name = pending_name.take();
            let label = name
                .map(|(_, s)| clean_name(s).to_string())
                .or_else(|| l.get(2..7).map(|f| format!("NORAD {}", f.trim())));
            match lines.get(i + 1) {
                Some(&(n2, l2)) if is_line2(l2) => {
                    let start = name.map_or(n, |(nn, _)| nn);
                    out.push(parse_tle_record(
                        source,
                        start,
                        name.map(|(_, s)| clean_name(s)),
                        (n, l),
                        (n2, l2),
                    ));
                    i += 2;
                }
                _ => {
                    out.push(Err(err(n, label, RecordProblem::MissingLine2)));
                    i += 1;
                }
            }
        } else if is_line2(l) {
            let label = pending_name.take().map(|(_, s)| clean_name(s).to_string());
            out.push(Err(err(n, label, RecordProblem::OrphanLine2)));
            i += 1;
        } else {
            if let Some((pn, ps)) = pending_name.replace((n, l)) {
                out.push(Err(err(
                    pn,
                    None,
                    RecordProblem::MissingTleLines {
                        name: clean_name(ps).to_string(),
                    },
                )));
            }
            i += 1;
        }
    }
    if let Some((pn, ps)) = pending_name {
        out.push(Err(err(
            pn,
            None,
            RecordProblem::MissingTleLines {
                name: clean_name(ps).to_string(),
            },
        )));
    }
    out
}

/// Name line without the 3LE `0 ` prefix and padding.
fn clean_name(s: &str) -> &str {
    let s = s.trim();
    s.strip_prefix("0 ").map_or(s, str::trim)
}

fn check_line(which: u8, l: &str) -> Result<NoradId, RecordProblem> {
    if !l.is_ascii() {
        return Err(RecordProblem::NonAscii { which });
    }
    if l.len() != TLE_LINE_LEN {
        return Err(RecordProblem::LineLength {
            which,
            len: l.len(),
        });
    }
    let field = &l[2..7];
    let norad = decode_catalog_number(field).ok_or_else(|| RecordProblem::BadCatalogNumber {
        which,
        field: field.to_string(),
    })?;
    let found = l.as_bytes()[TLE_LINE_LEN - 1];
    let computed = checksum(l.as_bytes());
    if found != b'0' + computed {
        return Err(RecordProblem::Checksum {
            which,
            computed,
            found: found as char,
        });
    }
    if which == 1 {
        // Columns 21–32: the epoch's day of the year with its fraction (checked here because
        // the parser reports a bad day as a bad year).
        let day_text = l[20..32].trim();
        match day_text.parse::<f64>() {
            Ok(day) if (1.0..367.0).contains(&day) => {}
            Ok(day) => {
                return Err(RecordProblem::Field {
                    which,
                    detail: format!(
                        "epoch day of year {} (columns 21–32) outside 1–366",
                        short_number(day)
                    ),
                });
            }
            Err(_) => {
                return Err(RecordProblem::Field {
                    which,
                    detail: format!(
                        "epoch day of year {day_text:?} (columns 21–32) is not a number"
                    ),
                });
            }
        }
    }
    Ok(norad)
}

fn parse_tle_record(
    source: &str,
    start_line: usize,
    name: Option<&str>,
    (n1, l1): (usize, &str),
    (n2, l2): (usize, &str),
) -> Result<CatalogObject, RecordError> {
    let label = || {
        name.map(str::to_string)
            .or_else(|| l1.get(2..7).map(|f| format!("NORAD {}", f.trim())))
    };
    let fail = |line: usize, problem: RecordProblem| RecordError {
        source: source.to_string(),
        line,
        object: label(),
        problem,
    };
    let norad1 = check_line(1, l1).map_err(|p| fail(n1, p))?;
    let norad2 = check_line(2, l2).map_err(|p| fail(n2, p))?;
    if norad1 != norad2 {
        return Err(fail(
            n2,
            RecordProblem::CatalogNumberMismatch {
                line1: norad1,
                line2: norad2,
            },
        ));
    }
    let elements = sgp4::Elements::from_tle(name.map(str::to_string), l1.as_bytes(), l2.as_bytes())
        .map_err(|e| {
            // The crate's error keeps its fields private; its message names the line.
            let msg = e.to_string();
            let (which, line) = if msg.contains("line 2") {
                (2, n2)
            } else {
                (1, n1)
            };
            fail(
                line,
                RecordProblem::Field {
                    which,
                    detail: msg.trim_start_matches("TLE parse error: ").to_string(),
                },
            )
        })?;
    finish_object(elements, Some([l1.to_string(), l2.to_string()]), start_line)
        .map_err(|p| fail(n1, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    const ISS_NAME: &str = "ISS (ZARYA)             ";
    const ISS_L1: &str = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927";
    const ISS_L2: &str = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

    fn load(text: &str) -> Result<Catalog, CatalogError> {
        Catalog::from_text(text, "test.tle", LoadOptions::default())
    }

    fn record_error(text: &str) -> RecordError {
        match load(text) {
            Err(CatalogError::Record(e)) => *e,
            other => panic!("expected a record error, got {other:?}"),
        }
    }

    #[test]
    fn two_and_three_line_forms() {
        let two = format!("{ISS_L1}\n{ISS_L2}\n");
        let three = format!("{ISS_NAME}\r\n{ISS_L1}\r\n{ISS_L2}\r\n");
        let zero = format!("0 ISS (ZARYA)\n{ISS_L1}  \n{ISS_L2}\t\n\n");
        for t in [&two, &three, &zero] {
            let c = load(t).unwrap();
            assert_eq!(c.objects.len(), 1);
            assert_eq!(c.objects[0].norad, 25544);
        }
        assert_eq!(
            load(&three).unwrap().objects[0].name.as_deref(),
            Some("ISS (ZARYA)")
        );
        assert_eq!(
            load(&zero).unwrap().objects[0].name.as_deref(),
            Some("ISS (ZARYA)")
        );
        assert_eq!(load(&two).unwrap().objects[0].name, None);
    }

    #[test]
    fn flipped_digit_is_a_checksum_error_on_its_line() {
        let bad_l2 = ISS_L2.replacen("51.6416", "51.6417", 1);
        let e = record_error(&format!("{ISS_NAME}\n{ISS_L1}\n{bad_l2}\n"));
        assert_eq!(e.line, 3);
        assert_eq!(e.object.as_deref(), Some("ISS (ZARYA)"));
        assert!(
            matches!(e.problem, RecordProblem::Checksum { which: 2, .. }),
            "{e}"
        );
        assert!(
            e.to_string().starts_with("test.tle:3: ISS (ZARYA): "),
            "{e}"
        );
    }

    #[test]
    fn truncated_line2() {
        let e = record_error(&format!("{ISS_L1}\n{}\n", &ISS_L2[..40]));
        assert_eq!(e.line, 2);
        assert!(matches!(
            e.problem,
            RecordProblem::LineLength { which: 2, len: 40 }
        ));
    }

    #[test]
    fn mismatched_catalog_numbers() {
        let mut l2 = ISS_L2.replacen("25544", "25545", 1);
        // keep the checksum valid so the mismatch itself is what is reported
        let c = checksum(l2.as_bytes());
        l2.replace_range(68..69, &c.to_string());
        let e = record_error(&format!("{ISS_L1}\n{l2}\n"));
        assert_eq!(
            e.problem,
            RecordProblem::CatalogNumberMismatch {
                line1: 25544,
                line2: 25545
            }
        );
    }

    #[test]
    fn missing_last_line_of_3le() {
        let e = record_error(&format!(
            "{ISS_NAME}\n{ISS_L1}\n{ISS_L2}\nSECOND\n{ISS_L1}\n"
        ));
        assert_eq!(e.line, 5);
        assert_eq!(e.problem, RecordProblem::MissingLine2);
        assert_eq!(e.object.as_deref(), Some("SECOND"));
        let e = record_error(&format!("{ISS_NAME}\n{ISS_L1}\n{ISS_L2}\nTHIRD\n"));
        assert_eq!(e.line, 4);
        assert!(matches!(e.problem, RecordProblem::MissingTleLines { .. }));
    }

    #[test]
    fn empty_and_binary_files() {
        assert!(matches!(load(""), Err(CatalogError::Empty { .. })));
        assert!(matches!(load("\n \r\n\n"), Err(CatalogError::Empty { .. })));
        let bin = [0x7f, b'E', b'L', b'F', 0, 1, 2, 0xff];
        assert!(matches!(
            Catalog::from_bytes(&bin, "x", LoadOptions::default()),
            Err(CatalogError::NotText { .. })
        ));
        assert!(matches!(
            Catalog::from_bytes(&[0xff, 0xfe, b'a'], "x", LoadOptions::default()),
            Err(CatalogError::NotText { .. })
        ));
    }

    #[test]
    fn skip_bad_loads_the_rest() {
        let bad_l1 = ISS_L1.replacen("08264", "08265", 1);
        let text = format!("A\n{ISS_L1}\n{ISS_L2}\nB\n{bad_l1}\n{ISS_L2}\nC\n{ISS_L1}\n{ISS_L2}\n");
        assert!(load(&text).is_err());
        let c = Catalog::from_text(
            &text,
            "t",
            LoadOptions {
                skip_bad: true,
                ..Default::default()
            },
        )
        .unwrap();
        // C repeats A's catalog number: skipped as a duplicate.
        assert_eq!(c.objects.len(), 1);
        assert_eq!(c.skipped.len(), 2);
        assert_eq!(c.skipped[0].line, 5);
        assert_eq!(c.skipped[0].object.as_deref(), Some("B"));
        assert!(
            c.skipped[1].to_string().contains("appears again"),
            "{}",
            c.skipped[1]
        );
    }

    #[test]
    fn alpha5_catalog_number() {
        let mut l1 = ISS_L1.replacen("25544", "A0001", 1);
        let mut l2 = ISS_L2.replacen("25544", "A0001", 1);
        for l in [&mut l1, &mut l2] {
            let c = checksum(l.as_bytes());
            l.replace_range(68..69, &c.to_string());
        }
        let c = load(&format!("{l1}\n{l2}\n")).unwrap();
        assert_eq!(c.objects[0].norad, 100_001);
    }

    #[test]
    fn bad_field_names_its_line() {
        let mut l2 = ISS_L2.replacen("51.6416", "51.6x16", 1);
        let c = checksum(l2.as_bytes());
        l2.replace_range(68..69, &c.to_string());
        let e = record_error(&format!("N\n{ISS_L1}\n{l2}\n"));
        assert_eq!(e.line, 3);
        assert!(
            matches!(e.problem, RecordProblem::Field { which: 2, .. }),
            "{e}"
        );
    }

    /// The OMM formats, through the loader (their parsers have no entry of their own).
    mod omm_formats {
        use crate::catalog::{Catalog, CatalogError, CatalogFormat, LoadOptions};

        const JSON: &str = r#"[
{"OBJECT_NAME":"ISS (ZARYA)","OBJECT_ID":"1998-067A","EPOCH":"2008-09-20T12:25:40.104192",
 "MEAN_MOTION":15.72125391,"ECCENTRICITY":0.0006703,"INCLINATION":51.6416,"RA_OF_ASC_NODE":247.4627,
 "ARG_OF_PERICENTER":130.536,"MEAN_ANOMALY":325.0288,"EPHEMERIS_TYPE":0,"CLASSIFICATION_TYPE":"U",
 "NORAD_CAT_ID":25544,"ELEMENT_SET_NO":292,"REV_AT_EPOCH":56353,"BSTAR":-1.1606e-5,
 "MEAN_MOTION_DOT":-2.182e-5,"MEAN_MOTION_DDOT":0},
{"OBJECT_NAME":"BROKEN","NORAD_CAT_ID":"1","EPOCH":"2008-09-20T12:25:40",
 "MEAN_MOTION":"abc","ECCENTRICITY":0.1,"INCLINATION":1,"RA_OF_ASC_NODE":1,"ARG_OF_PERICENTER":1,"MEAN_ANOMALY":1}
]"#;

        #[test]
        fn json_records_and_errors_with_lines() {
            let e = Catalog::from_text(JSON, "gp.json", LoadOptions::default()).unwrap_err();
            match e {
                CatalogError::Record(r) => {
                    assert_eq!(r.line, 7);
                    assert_eq!(r.object.as_deref(), Some("BROKEN"));
                    assert!(r.to_string().contains("MEAN_MOTION"), "{r}");
                }
                other => panic!("{other:?}"),
            }
            let c = Catalog::from_text(
                JSON,
                "gp.json",
                LoadOptions {
                    skip_bad: true,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(c.format, CatalogFormat::OmmJson);
            assert_eq!(c.objects.len(), 1);
            assert_eq!(c.objects[0].norad, 25544);
            assert_eq!(c.skipped.len(), 1);
        }

        #[test]
        fn malformed_json_gives_position() {
            match Catalog::from_text("[{\"A\": 1},\n{\"B\" 2}]", "x.json", LoadOptions::default()) {
                Err(CatalogError::Json { line, .. }) => assert_eq!(line, 2),
                other => panic!("{other:?}"),
            }
        }

        #[test]
        fn csv_header_required_columns() {
            let e = Catalog::from_text(
                "OBJECT_NAME,MEAN_MOTION\nX,15\n",
                "x.csv",
                LoadOptions::default(),
            )
            .unwrap_err();
            assert!(e.to_string().contains("NORAD_CAT_ID"), "{e}");
        }
    }
}
