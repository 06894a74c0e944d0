//! Names of the public enums as users write them (Python, the command line, configuration files): one table per
//! enum, beside the enum, read by `FromStr` and written by `Display`.
//!
//! Matching ignores ASCII case and reads `_` as `-`, so `"screw_a"`, `"Screw-A"` and `"screw-a"` are one name.
//!
//! ```
//! use screw_core::JointKind;
//! assert_eq!("Prismatic".parse::<JointKind>(), Ok(JointKind::Prismatic));
//! assert_eq!(JointKind::Revolute.to_string(), "revolute");
//! let err = "helical".parse::<JointKind>().unwrap_err();
//! assert_eq!(err.to_string(), "joint type \"helical\": expected one of 'revolute', 'prismatic'");
//! ```

use crate::JointKind;
use std::fmt;
use std::str::FromStr;

/// A name that is not in an enum's table: what was being named, what was found, the names accepted.
///
/// ```
/// let e = screw_core::names::UnknownName { what: "kind", found: "x".into(), expected: &["a", "b"] };
/// assert_eq!(e.to_string(), "kind \"x\": expected one of 'a', 'b'");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// What the name names (`"joint type"`, `"kind"`, `"arrangement"`, `"contact"`).
    pub what: &'static str,
    /// The name given.
    pub found: String,
    /// The canonical names accepted.
    pub expected: &'static [&'static str],
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list: Vec<String> = self.expected.iter().map(|n| format!("'{n}'")).collect();
        write!(
            f,
            "{} {:?}: expected one of {}",
            self.what,
            self.found,
            list.join(", ")
        )
    }
}

impl std::error::Error for UnknownName {}

/// The value named `s` in `table` (`(name, value)` rows, aliases allowed), matching without regard to ASCII
/// case and with `_` read as `-`; else [`UnknownName`] listing `expected`.
///
/// ```
/// use screw_core::names::parse_name;
/// let table = [("left", 0), ("right", 1), ("l", 0)];
/// assert_eq!(parse_name("side", "L", &table, &["left", "right"]), Ok(0));
/// assert!(parse_name("side", "up", &table, &["left", "right"]).is_err());
/// ```
pub fn parse_name<T: Copy>(
    what: &'static str,
    s: &str,
    table: &[(&str, T)],
    expected: &'static [&'static str],
) -> Result<T, UnknownName> {
    let key = s.trim();
    // Compared byte by byte (case folded, `_` read as `-`): no string is built, since the binding parses a
    // name on every call.
    let same = |name: &str| {
        name.len() == key.len()
            && name.bytes().zip(key.bytes()).all(|(n, k)| {
                let k = if k == b'_' {
                    b'-'
                } else {
                    k.to_ascii_lowercase()
                };
                n == k
            })
    };
    table
        .iter()
        .find(|(name, _)| same(name))
        .map(|(_, v)| *v)
        .ok_or_else(|| UnknownName {
            what,
            found: s.to_owned(),
            expected,
        })
}

impl JointKind {
    /// The canonical name: `"revolute"` or `"prismatic"`.
    ///
    /// ```
    /// assert_eq!(screw_core::JointKind::Prismatic.name(), "prismatic");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
}

impl fmt::Display for JointKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for JointKind {
    type Err = UnknownName;

    /// `"revolute"` (also `"R"`, and URDF's `"continuous"`) or `"prismatic"` (also `"P"`).
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        parse_name(
            "joint type",
            s,
            &[
                ("revolute", JointKind::Revolute),
                ("r", JointKind::Revolute),
                ("continuous", JointKind::Revolute),
                ("prismatic", JointKind::Prismatic),
                ("p", JointKind::Prismatic),
            ],
            &["revolute", "prismatic"],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const TABLE: [(&str, u8); 4] = [("screw-a", 0), ("local", 1), ("l", 1), ("screw", 2)];
    const NAMES: [&str; 3] = ["screw-a", "local", "screw"];

    proptest! {
        /// The byte-wise match is the documented rule: trim, fold ASCII case, read `_` as `-`, then equal.
        #[test]
        fn parse_name_is_trim_fold_and_underscore(s in "[ _]{0,2}[a-zA-Z_ -]{0,8}[ _]{0,2}") {
            let key = s.trim().to_ascii_lowercase().replace('_', "-");
            let expected = TABLE.iter().find(|(n, _)| *n == key).map(|(_, v)| *v);
            prop_assert_eq!(parse_name("kind", &s, &TABLE, &NAMES).ok(), expected);
        }
    }

    #[test]
    fn parse_name_spellings() {
        assert_eq!(parse_name("kind", " Screw_A ", &TABLE, &NAMES), Ok(0));
        assert_eq!(parse_name("kind", "LOCAL", &TABLE, &NAMES), Ok(1));
        for bad in ["screwa", "loca", "locals", "", "screw-a-"] {
            let err = parse_name("kind", bad, &TABLE, &NAMES).unwrap_err();
            assert_eq!((err.what, err.found.as_str()), ("kind", bad));
        }
    }
}
