//! What an API token may be used for. A page session carries every scope; a token only
//! those it was created with, and never more than its owner's role grants.

use std::fmt;

/// One scope of an API token, written as in `Authorization` documentation and the token
/// list: `runs:read`, `runs:write`, `course:admin`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scope {
    /// Read runs, samples, analyses, plots and comparisons.
    RunsRead,
    /// Simulate, upload, fit, sweep; delete and cancel where the role allows.
    RunsWrite,
    /// The course's administration: roster, teams, tokens, release date, audit.
    CourseAdmin,
}

impl Scope {
    pub const ALL: [Self; 3] = [Self::RunsRead, Self::RunsWrite, Self::CourseAdmin];

    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::RunsRead => "runs:read",
            Self::RunsWrite => "runs:write",
            Self::CourseAdmin => "course:admin",
        }
    }

    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    fn bit(self) -> u8 {
        match self {
            Self::RunsRead => 1,
            Self::RunsWrite => 2,
            Self::CourseAdmin => 4,
        }
    }
}

/// A set of scopes, stored as its names separated by spaces (`runs:read runs:write`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Scopes(u8);

impl Scopes {
    /// Every scope: what a page session carries.
    pub const ALL: Self = Self(7);
    /// Reading and writing runs: the default of a new token and of a team bench token.
    pub const RUNS: Self = Self(3);

    #[must_use]
    pub fn contains(self, scope: Scope) -> bool {
        self.0 & scope.bit() != 0
    }

    #[must_use]
    pub fn with(self, scope: Scope) -> Self {
        Self(self.0 | scope.bit())
    }

    #[must_use]
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The scopes named in `text` (separated by spaces or commas).
    ///
    /// # Errors
    /// The first name that is no scope.
    pub fn parse(text: &str) -> Result<Self, String> {
        text.split([' ', ','])
            .filter(|s| !s.is_empty())
            .try_fold(Self::default(), |set, name| {
                Scope::parse(name)
                    .map(|s| set.with(s))
                    .ok_or_else(|| name.to_string())
            })
    }

    pub fn iter(self) -> impl Iterator<Item = Scope> {
        Scope::ALL.into_iter().filter(move |s| self.contains(*s))
    }
}

impl fmt::Display for Scopes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.iter().map(Scope::name).collect();
        f.write_str(&names.join(" "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scope_sets_round_trip_through_their_text() {
        let set = Scopes::parse("runs:read,course:admin").expect("valid");
        assert!(set.contains(Scope::RunsRead) && set.contains(Scope::CourseAdmin));
        assert!(!set.contains(Scope::RunsWrite));
        assert_eq!(set.to_string(), "runs:read course:admin");
        assert_eq!(Scopes::parse(&Scopes::ALL.to_string()), Ok(Scopes::ALL));
        assert_eq!(
            Scopes::parse("runs:read runs:delete"),
            Err("runs:delete".into())
        );
        assert!(Scopes::parse("").expect("empty is valid").is_empty());
    }
}
