//! Celestrak GP data in the CCSDS OMM keyword set, as JSON (an array of objects) or CSV (a
//! header line and one object per line). Numbers may be JSON numbers or strings (Space-Track
//! writes strings).

use std::collections::HashMap;

use serde_json::value::RawValue;

use crate::record::{CatalogError, CatalogObject, RecordError, RecordProblem, finish_object};
use crate::time::parse_utc;

/// A field value as found in the file.
enum Field<'a> {
    Number(f64),
    Text(&'a str),
    /// A JSON value of another type (named: "a boolean", "an array", "an object").
    Wrong(&'static str),
}

fn number(field: &str, v: Option<Field<'_>>) -> Result<Option<f64>, RecordProblem> {
    let bad = |message: String| RecordProblem::Omm {
        field: field.to_string(),
        message,
    };
    match v {
        None => Ok(None),
        Some(Field::Number(x)) => Ok(Some(x)),
        Some(Field::Text(s)) if s.trim().is_empty() => Ok(None),
        Some(Field::Text(s)) => s
            .trim()
            .parse::<f64>()
            .map(Some)
            .map_err(|_| bad(format!("expected a number, found {s:?}"))),
        Some(Field::Wrong(kind)) => Err(bad(format!("expected a number, found {kind}"))),
    }
    .and_then(|x| match x {
        Some(x) if !x.is_finite() => Err(bad(format!("{x:e} is not a finite number"))),
        other => Ok(other),
    })
}

fn required(field: &str, v: Option<Field<'_>>) -> Result<f64, RecordProblem> {
    number(field, v)?.ok_or_else(|| RecordProblem::Omm {
        field: field.to_string(),
        message: "missing".to_string(),
    })
}

fn integer(field: &str, v: Option<Field<'_>>, default: u64) -> Result<u64, RecordProblem> {
    match number(field, v)? {
        None => Ok(default),
        Some(x) if x >= 0.0 && x.fract() == 0.0 && x < 1e15 => Ok(x as u64),
        Some(x) => Err(RecordProblem::Omm {
            field: field.to_string(),
            message: format!(
                "expected a non-negative integer, found {}",
                crate::record::short_number(x)
            ),
        }),
    }
}

fn field_text(v: Option<Field<'_>>) -> Option<String> {
    match v {
        Some(Field::Text(s)) if !s.trim().is_empty() => Some(s.trim().to_string()),
        Some(Field::Number(x)) => Some(x.to_string()),
        _ => None,
    }
}

/// Builds elements from OMM fields looked up by keyword.
fn elements_from_fields<'a>(
    get: impl Fn(&str) -> Option<Field<'a>>,
) -> Result<sgp4::Elements, RecordProblem> {
    let wrong_epoch = match get("EPOCH") {
        Some(Field::Wrong(kind)) => Some(kind),
        Some(Field::Number(_)) => Some("a number"),
        _ => None,
    };
    if let Some(kind) = wrong_epoch {
        return Err(RecordProblem::Omm {
            field: "EPOCH".into(),
            message: format!(
                "expected a date-time string (e.g. \"2021-10-02T04:00:00\"), found {kind}"
            ),
        });
    }
    let epoch_text = field_text(get("EPOCH")).ok_or_else(|| RecordProblem::Omm {
        field: "EPOCH".into(),
        message: "missing".into(),
    })?;
    let epoch = parse_utc(&epoch_text).map_err(|e| RecordProblem::Omm {
        field: "EPOCH".into(),
        message: e.to_string(),
    })?;
    let classification = match field_text(get("CLASSIFICATION_TYPE")).as_deref() {
        None | Some("U") => sgp4::Classification::Unclassified,
        Some("C") => sgp4::Classification::Classified,
        Some("S") => sgp4::Classification::Secret,
        Some(other) => {
            return Err(RecordProblem::Omm {
                field: "CLASSIFICATION_TYPE".into(),
                message: format!("unknown classification {other:?}"),
            });
        }
    };
    Ok(sgp4::Elements {
        object_name: field_text(get("OBJECT_NAME")),
        international_designator: field_text(get("OBJECT_ID")),
        norad_id: integer("NORAD_CAT_ID", get("NORAD_CAT_ID"), u64::MAX).and_then(|n| {
            if n == u64::MAX {
                Err(RecordProblem::Omm {
                    field: "NORAD_CAT_ID".into(),
                    message: "missing".into(),
                })
            } else {
                Ok(n)
            }
        })?,
        classification,
        datetime: epoch.naive_utc(),
        mean_motion_dot: number("MEAN_MOTION_DOT", get("MEAN_MOTION_DOT"))?.unwrap_or(0.0),
        mean_motion_ddot: number("MEAN_MOTION_DDOT", get("MEAN_MOTION_DDOT"))?.unwrap_or(0.0),
        drag_term: number("BSTAR", get("BSTAR"))?.unwrap_or(0.0),
        element_set_number: integer("ELEMENT_SET_NO", get("ELEMENT_SET_NO"), 999)?,
        inclination: required("INCLINATION", get("INCLINATION"))?,
        right_ascension: required("RA_OF_ASC_NODE", get("RA_OF_ASC_NODE"))?,
        eccentricity: required("ECCENTRICITY", get("ECCENTRICITY"))?,
        argument_of_perigee: required("ARG_OF_PERICENTER", get("ARG_OF_PERICENTER"))?,
        mean_anomaly: required("MEAN_ANOMALY", get("MEAN_ANOMALY"))?,
        mean_motion: required("MEAN_MOTION", get("MEAN_MOTION"))?,
        revolution_number: integer("REV_AT_EPOCH", get("REV_AT_EPOCH"), 0)?,
        ephemeris_type: integer("EPHEMERIS_TYPE", get("EPHEMERIS_TYPE"), 0)?.min(255) as u8,
    })
}

fn record_label(name: Option<String>, norad: Option<String>) -> Option<String> {
    name.or(norad.map(|n| format!("NORAD {n}")))
}

/// Parses OMM JSON: an array of objects (or one object).
pub(crate) fn parse_json(
    text: &str,
    source: &str,
) -> Result<Vec<Result<CatalogObject, RecordError>>, CatalogError> {
    let json_err = |e: serde_json::Error| CatalogError::Json {
        source_name: source.to_string(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    };
    let raws: Vec<&RawValue> = if text.trim_start().starts_with('{') {
        vec![serde_json::from_str::<&RawValue>(text).map_err(json_err)?]
    } else {
        serde_json::from_str::<Vec<&RawValue>>(text).map_err(json_err)?
    };
    // Line numbers from byte offsets, counted incrementally (records come in order).
    let base = text.as_ptr() as usize;
    let mut line = 1;
    let mut counted_to = 0;
    let mut out = Vec::with_capacity(raws.len());
    for raw in raws {
        let offset = (raw.get().as_ptr() as usize)
            .saturating_sub(base)
            .min(text.len());
        line += text.as_bytes()[counted_to..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        counted_to = offset;
        let result =
            match serde_json::from_str::<serde_json::Map<String, serde_json::Value>>(raw.get()) {
                Err(e) => Err(RecordError {
                    source: source.to_string(),
                    line,
                    object: None,
                    problem: RecordProblem::Omm {
                        field: "(record)".into(),
                        message: format!("expected an object of OMM keywords: {e}"),
                    },
                }),
                Ok(map) => {
                    let get = |k: &str| match map.get(k) {
                        Some(serde_json::Value::Number(n)) => n.as_f64().map(Field::Number),
                        Some(serde_json::Value::String(s)) => Some(Field::Text(s.as_str())),
                        Some(serde_json::Value::Bool(_)) => Some(Field::Wrong("a boolean")),
                        Some(serde_json::Value::Array(_)) => Some(Field::Wrong("an array")),
                        Some(serde_json::Value::Object(_)) => Some(Field::Wrong("an object")),
                        Some(serde_json::Value::Null) | None => None,
                    };
                    let label = record_label(
                        field_text(get("OBJECT_NAME")),
                        field_text(get("NORAD_CAT_ID")),
                    );
                    elements_from_fields(get)
                        .and_then(|el| finish_object(el, None, line))
                        .map_err(|problem| RecordError {
                            source: source.to_string(),
                            line,
                            object: label,
                            problem,
                        })
                }
            };
        out.push(result);
    }
    Ok(out)
}

/// Parses OMM CSV with a header line.
pub(crate) fn parse_csv(
    text: &str,
    source: &str,
) -> Result<Vec<Result<CatalogObject, RecordError>>, CatalogError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| CatalogError::Csv {
            source_name: source.to_string(),
            line: 1,
            message: e.to_string(),
        })?
        .clone();
    let index: HashMap<String, usize> = headers
        .iter()
        .enumerate()
        .map(|(i, h)| (h.trim().to_ascii_uppercase(), i))
        .collect();
    for must in ["NORAD_CAT_ID", "EPOCH", "MEAN_MOTION"] {
        if !index.contains_key(must) {
            return Err(CatalogError::Csv {
                source_name: source.to_string(),
                line: 1,
                message: format!("header has no {must} column"),
            });
        }
    }
    let mut out = Vec::new();
    for record in reader.records() {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line() as usize);
                return Err(CatalogError::Csv {
                    source_name: source.to_string(),
                    line,
                    message: e.to_string(),
                });
            }
        };
        let line = record.position().map_or(0, |p| p.line() as usize);
        if record.iter().all(|f| f.is_empty()) {
            continue;
        }
        let get = |k: &str| index.get(k).and_then(|&i| record.get(i)).map(Field::Text);
        let label = record_label(
            field_text(get("OBJECT_NAME")),
            field_text(get("NORAD_CAT_ID")),
        );
        let result = if record.len() != headers.len() {
            Err(RecordProblem::Omm {
                field: "(record)".into(),
                message: format!(
                    "{} fields, but the header has {}",
                    record.len(),
                    headers.len()
                ),
            })
        } else {
            elements_from_fields(get).and_then(|el| finish_object(el, None, line))
        };
        out.push(result.map_err(|problem| RecordError {
            source: source.to_string(),
            line,
            object: label,
            problem,
        }));
    }
    Ok(out)
}
