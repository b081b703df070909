//! [`HarmonicCount`]: `H` as a spec or a flag gives it, a number or `"auto"`.

use std::fmt;
use std::str::FromStr;

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;

/// `[harmonics] max` or `--harmonics`: a fixed `H`, or `auto` (raise `H` until the orbit is
/// resolved to `[harmonics] tolerance`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HarmonicCount {
    /// This `H`.
    Fixed(usize),
    /// Chosen by the resolution test.
    Auto,
}

/// What a harmonic count may be, for messages.
const EXPECTED: &str = "a harmonic count (an integer >= 1) or \"auto\"";

impl FromStr for HarmonicCount {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim() == "auto" {
            return Ok(Self::Auto);
        }
        s.trim()
            .parse::<usize>()
            .map(Self::Fixed)
            .map_err(|_| format!("`{s}` is not {EXPECTED}"))
    }
}

impl fmt::Display for HarmonicCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fixed(h) => write!(f, "{h}"),
            Self::Auto => f.write_str("auto"),
        }
    }
}

impl JsonSchema for HarmonicCount {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "HarmonicCount".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "H, the highest harmonic index kept, or \"auto\": raised until the orbit is resolved to [harmonics] tolerance.",
            "anyOf": [
                { "type": "integer", "minimum": 1 },
                { "enum": ["auto"] }
            ]
        })
    }
}

impl<'de> Deserialize<'de> for HarmonicCount {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct CountVisitor;

        impl Visitor<'_> for CountVisitor {
            type Value = HarmonicCount;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(EXPECTED)
            }

            fn visit_i64<E: de::Error>(self, v: i64) -> Result<HarmonicCount, E> {
                usize::try_from(v)
                    .map(HarmonicCount::Fixed)
                    .map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
            }

            fn visit_u64<E: de::Error>(self, v: u64) -> Result<HarmonicCount, E> {
                usize::try_from(v)
                    .map(HarmonicCount::Fixed)
                    .map_err(|_| E::invalid_value(de::Unexpected::Unsigned(v), &self))
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<HarmonicCount, E> {
                if v == "auto" {
                    Ok(HarmonicCount::Auto)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
        }

        deserializer.deserialize_any(CountVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_and_spec_values_read_alike() {
        assert_eq!("auto".parse(), Ok(HarmonicCount::Auto));
        assert_eq!("7".parse(), Ok(HarmonicCount::Fixed(7)));
        assert!("seven".parse::<HarmonicCount>().is_err());
        #[derive(Deserialize)]
        struct T {
            max: HarmonicCount,
        }
        let t: T = toml::from_str("max = \"auto\"").unwrap();
        assert_eq!(t.max, HarmonicCount::Auto);
        let t: T = toml::from_str("max = 12").unwrap();
        assert_eq!(t.max, HarmonicCount::Fixed(12));
        let e = toml::from_str::<T>("max = \"many\"").err().unwrap();
        assert!(e.to_string().contains("or \"auto\""), "{e}");
        assert!(toml::from_str::<T>("max = -3").is_err());
    }
}
