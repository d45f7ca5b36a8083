//! The transfer model a scenario is scored with, as it is written in a scenario file.
//!
//! `{"name": "paper", ...}`, `{"name": "min-time", ...}` or `{"name": "phasing", ...}`; the
//! other keys are the fields of [`PaperModel`] / [`MinTimeModel`] / [`PhasingModel`] (missing ones take the model's documented defaults,
//! unknown ones are an error). JSON has no infinity, so an infinite value (a Δv cap or budget
//! that is off) is written as the string `"inf"`; `"infinity"` and `"+inf"` are read too.

use std::sync::Arc;

pub use kessler_transfers::{MAX_GRID_POINTS, ModelParamError};
use kessler_transfers::{MinTimeModel, PaperModel, PhasingModel, TransferModel};
use serde::de::{self, IntoDeserializer, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};

/// A transfer model and its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModelSpec {
    Paper(PaperModel),
    MinTime(MinTimeModel),
    /// SPEC §10's model of budgeted campaigns.
    Phasing(PhasingModel),
}

impl Default for ModelSpec {
    /// The reference experiment's model (SPEC §5): `paper` with its defaults.
    fn default() -> Self {
        Self::Paper(PaperModel::default())
    }
}

impl ModelSpec {
    /// `paper` or `min-time`, as in the file.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Paper(_) => "paper",
            Self::MinTime(_) => "min-time",
            Self::Phasing(_) => "phasing",
        }
    }

    /// The model with default parameters by name (`paper`, `min-time`).
    pub fn default_named(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::Paper(PaperModel::default())),
            "min-time" => Some(Self::MinTime(MinTimeModel::default())),
            "phasing" => Some(Self::Phasing(PhasingModel::default())),
            _ => None,
        }
    }

    /// The model, ready for a [`kessler_transfers::LegOracle`].
    pub fn build(&self) -> Arc<dyn TransferModel> {
        match self {
            Self::Paper(m) => Arc::new(*m),
            Self::MinTime(m) => Arc::new(*m),
            Self::Phasing(m) => Arc::new(*m),
        }
    }

    /// Checks every parameter (the model's own [`TransferModel::validate`]).
    pub fn validate(&self) -> Result<(), ModelParamError> {
        match self {
            Self::Paper(m) => m.validate(),
            Self::MinTime(m) => m.validate(),
            Self::Phasing(m) => m.validate(),
        }
    }

    /// The JSON object of the file (`name` first, infinities as `"inf"`).
    pub fn to_json_value(&self) -> Value {
        let fields = match self {
            Self::Paper(m) => serde_json::to_value(m),
            Self::MinTime(m) => serde_json::to_value(m),
            Self::Phasing(m) => serde_json::to_value(m),
        };
        let mut out = Map::new();
        out.insert("name".into(), Value::String(self.name().into()));
        if let Ok(Value::Object(fields)) = fields {
            for (k, v) in fields {
                // serde_json writes every non-finite float as null; validated models have no
                // NaN or −∞, so a null is +∞ (the models have no optional fields).
                let v = if v.is_null() {
                    Value::String("inf".into())
                } else {
                    v
                };
                out.insert(k, v);
            }
        }
        Value::Object(out)
    }

    /// Reads the JSON object of the file; the message says what is wrong (unknown model name,
    /// unknown or mistyped field, parameter out of range).
    pub fn from_json_value(value: &Value) -> Result<Self, String> {
        let Value::Object(map) = value else {
            return Err("must be an object such as {\"name\": \"paper\"}".into());
        };
        let mut map = map.clone();
        let name = match map.remove("name") {
            Some(Value::String(s)) => s,
            Some(other) => return Err(format!("\"name\" must be a string, got {other}")),
            None => {
                return Err("missing \"name\" (\"paper\", \"min-time\" or \"phasing\")".into());
            }
        };
        let fields = || {
            de::value::MapDeserializer::<_, serde_json::Error>::new(
                map.clone().into_iter().map(|(k, v)| (k, Lenient(v))),
            )
        };
        let spec = match name.as_str() {
            "paper" => Self::Paper(PaperModel::deserialize(fields()).map_err(|e| e.to_string())?),
            "min-time" => {
                Self::MinTime(MinTimeModel::deserialize(fields()).map_err(|e| e.to_string())?)
            }
            "phasing" => {
                Self::Phasing(PhasingModel::deserialize(fields()).map_err(|e| e.to_string())?)
            }
            other => {
                return Err(format!(
                    "unknown model {other:?} (expected \"paper\", \"min-time\" or \"phasing\")"
                ));
            }
        };
        spec.validate().map_err(|e| e.to_string())?;
        Ok(spec)
    }
}

impl Serialize for ModelSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_json_value().serialize(s)
    }
}

impl<'de> Deserialize<'de> for ModelSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Self::from_json_value(&v).map_err(de::Error::custom)
    }
}

fn is_inf_word(s: &str) -> bool {
    matches!(
        s.to_ascii_lowercase().as_str(),
        "inf" | "+inf" | "infinity" | "+infinity"
    )
}

/// A JSON value that also reads the string `"inf"` as +∞ (only as a number: `"inf"` given to
/// an integer field is still a type error).
struct Lenient(Value);

impl<'de> Deserializer<'de> for Lenient {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::String(s) if is_inf_word(&s) => visitor.visit_f64(f64::INFINITY),
            other => other.deserialize_any(visitor),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct enum
        identifier ignored_any
    }
}

impl<'de> IntoDeserializer<'de, serde_json::Error> for Lenient {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn infinity_round_trips_as_a_string() {
        let m = ModelSpec::MinTime(MinTimeModel {
            dv_leg_max_km_s: f64::INFINITY,
            service_time_s: 60.0,
            ..MinTimeModel::default()
        });
        let v = m.to_json_value();
        assert_eq!(v["name"], "min-time");
        assert_eq!(v["dv_leg_max_km_s"], "inf");
        assert_eq!(v["dv_budget_km_s"], "inf");
        assert_eq!(v["service_time_s"], 60.0);
        assert_eq!(ModelSpec::from_json_value(&v).unwrap(), m);
        let text = serde_json::to_string(&m).unwrap();
        assert_eq!(serde_json::from_str::<ModelSpec>(&text).unwrap(), m);
    }

    #[test]
    fn missing_fields_take_defaults_and_bad_ones_are_named() {
        let m = ModelSpec::from_json_value(&json!({"name": "paper"})).unwrap();
        assert_eq!(m, ModelSpec::Paper(PaperModel::default()));
        let m = ModelSpec::from_json_value(&json!({"name": "min-time", "dv_leg_max_km_s": 2.5}))
            .unwrap();
        let ModelSpec::MinTime(mt) = m else {
            panic!("{m:?}")
        };
        assert_eq!(mt.dv_leg_max_km_s, 2.5);
        assert_eq!(mt.max_revs, MinTimeModel::default().max_revs);

        let err = |v: Value| ModelSpec::from_json_value(&v).unwrap_err();
        assert!(err(json!({"name": "fast"})).contains("unknown model \"fast\""));
        assert!(err(json!({"tau_min_s": 1})).contains("missing \"name\""));
        let e = err(json!({"name": "paper", "tau_mni_s": 1}));
        assert!(e.contains("unknown field `tau_mni_s`"), "{e}");
        let e = err(json!({"name": "min-time", "max_revs": "inf"}));
        assert!(e.contains("invalid type"), "{e}");
        let e = err(json!({"name": "paper", "tau_step_s": 0}));
        assert!(e.contains("tau_step_s = 0"), "{e}");
        let e = err(json!({"name": "min-time", "wait_max_s": "inf"}));
        assert!(e.contains("wait_max_s = inf"), "{e}");
        let e = err(json!({"name": "min-time", "dv_leg_max_km_s": -1}));
        assert!(e.contains("dv_leg_max_km_s"), "{e}");
    }
}
