//! Resolution of raw TOML values into typed parameters: defaults, range rules and error messages.
//!
//! Each scenario table is declared once with [`section!`], which generates the raw (serde) struct
//! with optional fields, the typed struct with documented units and defaults, the resolution that
//! applies the rules, and the listing that `protocell check` prints.

use serde::de::DeserializeOwned;
use serde::Deserialize;

use crate::error::Invalid;
use crate::physics::species::{PerSpecies, Species};

/// The range a numeric value must lie in. Every number must also be finite.
#[derive(Debug, Clone, Copy)]
pub enum Rule {
    Any,
    Positive,
    NonNegative,
    /// Inclusive bounds.
    Within(f64, f64),
}

impl Rule {
    /// The range in words, for the parameter reference.
    pub fn describe(self) -> String {
        use super::table_one::significant;
        match self {
            Rule::Any => "any".to_owned(),
            Rule::Positive => "> 0".to_owned(),
            Rule::NonNegative => "≥ 0".to_owned(),
            Rule::Within(lo, hi) => format!("{} to {}", significant(lo), significant(hi)),
        }
    }

    pub fn check(self, key: &str, v: f64) -> Result<(), Invalid> {
        let fail = |why: String| Err(Invalid::new(key, v, why));
        if !v.is_finite() {
            return fail("must be a finite number".into());
        }
        match self {
            Rule::Any => Ok(()),
            Rule::Positive if v <= 0.0 => fail("must be > 0".into()),
            Rule::NonNegative if v < 0.0 => fail("must be >= 0".into()),
            Rule::Within(lo, hi) if !(lo..=hi).contains(&v) => {
                fail(format!("must lie in [{lo}, {hi}]"))
            }
            _ => Ok(()),
        }
    }
}

/// A TOML number: integers are accepted where a float is expected.
#[derive(Debug, Clone, Copy)]
pub struct Num(f64);

impl Num {
    fn value(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Num, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Num;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Num, E> {
                Ok(Num(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// A typed parameter that can be resolved from an optional raw value.
pub trait Param: Sized {
    type Raw: DeserializeOwned;
    fn resolve(
        raw: Option<Self::Raw>,
        default: Self,
        key: &str,
        rule: Rule,
    ) -> Result<Self, Invalid>;
    fn show(&self) -> String;
    /// The values the key accepts under `rule`, in words.
    fn domain(rule: Rule) -> String {
        rule.describe()
    }
}

impl Param for f64 {
    type Raw = Num;
    fn resolve(raw: Option<Num>, default: f64, key: &str, rule: Rule) -> Result<f64, Invalid> {
        let v = raw.map_or(default, Num::value);
        rule.check(key, v).map(|()| v)
    }
    fn show(&self) -> String {
        format!("{self}")
    }
}

macro_rules! integer_param {
    ($($t:ty),*) => {$(
        impl Param for $t {
            type Raw = i64;
            fn resolve(raw: Option<i64>, default: $t, key: &str, rule: Rule) -> Result<$t, Invalid> {
                let Some(v) = raw else { return Ok(default) };
                let v = <$t>::try_from(v).map_err(|_| {
                    Invalid::new(key, v, concat!("must be a non-negative integer that fits in ", stringify!($t)))
                })?;
                rule.check(key, v as f64).map(|()| v)
            }
            fn show(&self) -> String {
                self.to_string()
            }
            fn domain(rule: Rule) -> String {
                match rule {
                    Rule::Any => "an integer ≥ 0".to_owned(),
                    rule => format!("an integer, {}", rule.describe()),
                }
            }
        }
    )*};
}
integer_param!(u32, u64);

impl Param for bool {
    type Raw = bool;
    fn resolve(raw: Option<bool>, default: bool, _: &str, _: Rule) -> Result<bool, Invalid> {
        Ok(raw.unwrap_or(default))
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn domain(_: Rule) -> String {
        "true, false".to_owned()
    }
}

impl Param for String {
    type Raw = String;
    fn resolve(
        raw: Option<String>,
        default: String,
        key: &str,
        _: Rule,
    ) -> Result<String, Invalid> {
        let v = raw.unwrap_or(default);
        let ok = !v.is_empty() && v.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if ok && !v.starts_with('.') {
            Ok(v)
        } else {
            Err(Invalid::new(
                key,
                format!("{v:?}"),
                "must be a non-empty name of letters, digits, '-', '_' or '.'",
            ))
        }
    }
    fn show(&self) -> String {
        format!("{self:?}")
    }
    fn domain(_: Rule) -> String {
        "a name of letters, digits, '-', '_', '.'".to_owned()
    }
}

/// A per-species table where any species may be omitted (it keeps its default).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpecies {
    pub r1: Option<Num>,
    pub r2: Option<Num>,
    pub g1: Option<Num>,
    pub g2: Option<Num>,
    pub g0: Option<Num>,
}

impl Param for PerSpecies<f64> {
    type Raw = RawSpecies;
    fn resolve(
        raw: Option<RawSpecies>,
        default: Self,
        key: &str,
        rule: Rule,
    ) -> Result<Self, Invalid> {
        let raw = raw.unwrap_or_default();
        let given = [raw.r1, raw.r2, raw.g1, raw.g2, raw.g0];
        let mut out = default.to_array();
        for (s, (v, g)) in Species::ALL.iter().zip(out.iter_mut().zip(given)) {
            *v = f64::resolve(g, *v, &format!("{key}.{}", s.name()), rule)?;
        }
        Ok(PerSpecies::from_array(out))
    }
    fn show(&self) -> String {
        let parts: Vec<String> =
            Species::ALL.iter().map(|&s| format!("{} = {}", s.name(), self.get(s))).collect();
        format!("{{ {} }}", parts.join(", "))
    }
    fn domain(rule: Rule) -> String {
        format!("each {}", rule.describe())
    }
}

/// One resolved key, as `protocell check` prints it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Entry {
    pub key: &'static str,
    pub value: String,
    pub unit: &'static str,
    /// The values the key accepts ([`Param::domain`]).
    pub domain: String,
    pub doc: &'static str,
}

/// Declares a scenario table: its raw form, its typed form and their resolution.
macro_rules! section {
    (
        $(#[doc = $sdoc:literal])*
        $name:ident, $raw:ident, $table:literal {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty = $default:expr ; $unit:literal, $rule:expr
            ),* $(,)?
        }
    ) => {
        #[derive(Debug, Default, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $raw {
            $( #[serde(default)] pub $field: Option<<$ty as $crate::scenario::param::Param>::Raw>, )*
        }

        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize)]
        pub struct $name {
            $(
                $(#[doc = $doc])*
                #[doc = ""]
                #[doc = concat!("Unit: ", $unit, ". Default: `", stringify!($default), "`.")]
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $name {
            /// Applies defaults and rules to the raw table.
            pub fn resolve(raw: $raw) -> Result<Self, $crate::error::Invalid> {
                use $crate::scenario::param::{Param, Rule::*};
                let d = Self::default();
                Ok(Self {
                    $( $field: Param::resolve(raw.$field, d.$field, concat!($table, ".", stringify!($field)), $rule)?, )*
                })
            }

            /// The resolved keys with units and documentation.
            pub fn entries(&self) -> Vec<$crate::scenario::param::Entry> {
                use $crate::scenario::param::{Param, Rule::*};
                vec![ $( $crate::scenario::param::Entry {
                    key: concat!($table, ".", stringify!($field)),
                    value: self.$field.show(),
                    unit: $unit,
                    domain: <$ty as Param>::domain($rule),
                    doc: concat!($($doc),*).trim_ascii(),
                }, )* ]
            }
        }
    };
}
pub(crate) use section;
