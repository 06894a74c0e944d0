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
    let key = s.trim().to_ascii_lowercase().replace('_', "-");
    table
        .iter()
        .find(|(name, _)| *name == key)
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
