//! The names of [`IsotropyKind`] and [`Arrangement`] as users write them (`FromStr`, `Display`): `"local"`,
//! `"screw"`, `"screw-a"`, `"screw-b"`; `"parallel"`, `"serial"`. Matching ignores ASCII case and reads `_` as
//! `-` ([`screw_core::names::parse_name`]).
//!
//! ```
//! use isocomp::synthesis::{Arrangement, IsotropyKind};
//! assert_eq!("screw_a".parse::<IsotropyKind>(), Ok(IsotropyKind::ScrewA));
//! assert_eq!(Arrangement::Serial.to_string(), "serial");
//! assert!("stiff".parse::<Arrangement>().is_err());
//! ```

use crate::synthesis::{Arrangement, IsotropyKind};
use screw_core::names::{parse_name, UnknownName};
use std::fmt;
use std::str::FromStr;

impl IsotropyKind {
    /// The canonical name: `"local"`, `"screw"`, `"screw-a"` or `"screw-b"`.
    ///
    /// ```
    /// assert_eq!(isocomp::synthesis::IsotropyKind::ScrewB.name(), "screw-b");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            IsotropyKind::Local => "local",
            IsotropyKind::Screw => "screw",
            IsotropyKind::ScrewA => "screw-a",
            IsotropyKind::ScrewB => "screw-b",
        }
    }
}

impl fmt::Display for IsotropyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for IsotropyKind {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        parse_name(
            "kind",
            s,
            &[
                ("local", IsotropyKind::Local),
                ("screw", IsotropyKind::Screw),
                ("screw-a", IsotropyKind::ScrewA),
                ("screwa", IsotropyKind::ScrewA),
                ("screw-b", IsotropyKind::ScrewB),
                ("screwb", IsotropyKind::ScrewB),
            ],
            &["local", "screw", "screw-a", "screw-b"],
        )
    }
}

impl Arrangement {
    /// The canonical name: `"parallel"` or `"serial"`.
    ///
    /// ```
    /// assert_eq!(isocomp::synthesis::Arrangement::Parallel.name(), "parallel");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Arrangement::Parallel => "parallel",
            Arrangement::Serial => "serial",
        }
    }
}

impl fmt::Display for Arrangement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Arrangement {
    type Err = UnknownName;

    /// `"parallel"` or `"serial"` (also `"series"`).
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        parse_name(
            "arrangement",
            s,
            &[
                ("parallel", Arrangement::Parallel),
                ("serial", Arrangement::Serial),
                ("series", Arrangement::Serial),
            ],
            &["parallel", "serial"],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_round_trips() {
        for k in IsotropyKind::ALL {
            assert_eq!(k.to_string().parse::<IsotropyKind>(), Ok(k));
            assert_eq!(k.name().to_uppercase().replace('-', "_").parse(), Ok(k));
        }
        for a in [Arrangement::Parallel, Arrangement::Serial] {
            assert_eq!(a.to_string().parse::<Arrangement>(), Ok(a));
        }
        let e = "screw-c".parse::<IsotropyKind>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "kind \"screw-c\": expected one of 'local', 'screw', 'screw-a', 'screw-b'"
        );
    }
}
