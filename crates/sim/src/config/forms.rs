//! How three optional keys are written in TOML, which has no "none": `mechanics.cellsim3d_mesh`
//! (left out for none), `division.sphericity_tolerance` (`"off"` for none) and `run.max_cells`
//! (`0` for none). Each reads the spelling earlier files used for none as none.

use std::num::NonZeroUsize;

use serde::de::{self, Deserializer, Unexpected, Visitor};
use serde::{Deserialize, Serializer};

/// `mechanics.cellsim3d_mesh`: a folder, or none when the key is left out (and then it is not
/// written). An empty string, which earlier files could hold for none, reads as none.
pub(super) mod mesh_folder {
    use super::*;

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
        Ok(Some(String::deserialize(d)?).filter(|s| !s.is_empty()))
    }
}

/// `run.max_cells`: the largest colony that still divides, or none for no limit, written `0`
/// (the spelling every configuration file and checkpoint so far holds).
pub(super) mod cell_limit {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Option<NonZeroUsize>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u64(v.map_or(0, |n| n.get() as u64))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<NonZeroUsize>, D::Error> {
        Ok(NonZeroUsize::new(usize::deserialize(d)?))
    }
}

/// `division.sphericity_tolerance`: a number of at least 0, or `"off"` for no sphericity test.
/// A negative number (or NaN), which earlier files wrote for off, reads as off.
pub(super) mod tolerance {
    use super::*;

    /// The word for no test.
    pub const OFF: &str = "off";

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(t) => s.serialize_f64(*t),
            None => s.serialize_str(OFF),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        d.deserialize_any(Tolerance)
    }

    struct Tolerance;

    impl Visitor<'_> for Tolerance {
        type Value = Option<f64>;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(
                f,
                "a number of at least 0, or \"{OFF}\" for no sphericity test"
            )
        }

        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Option<f64>, E> {
            Ok((v >= 0.0).then_some(v))
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Option<f64>, E> {
            self.visit_f64(v as f64)
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Option<f64>, E> {
            self.visit_f64(v as f64)
        }

        fn visit_str<E: de::Error>(self, v: &str) -> Result<Option<f64>, E> {
            if v == OFF {
                Ok(None)
            } else {
                Err(E::invalid_value(Unexpected::Str(v), &self))
            }
        }
    }
}
