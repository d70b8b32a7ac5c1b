//! The role a person holds in one course.

use serde::{Deserialize, Serialize};

/// A person's role in a course, stored and served under its lower-case name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Works in one team: simulates, uploads and reads the team's runs.
    Student,
    /// Teaching assistant: reads and manages every team's runs, reads the roster.
    Ta,
    /// Runs the course: roster, teams, tokens, release date, audit.
    Instructor,
}

impl Role {
    pub const ALL: [Self; 3] = [Self::Student, Self::Ta, Self::Instructor];

    /// The stored and served name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Student => "student",
            Self::Ta => "ta",
            Self::Instructor => "instructor",
        }
    }

    /// The role of that name.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name)
    }

    /// Whether the role sees and manages every team of its course.
    #[must_use]
    pub fn is_staff(self) -> bool {
        matches!(self, Self::Ta | Self::Instructor)
    }
}

crate::store::name_column!(Role);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_only_staff_see_every_team() {
        for role in Role::ALL {
            assert_eq!(Role::parse(role.name()), Some(role));
            assert_eq!(
                serde_json::to_value(role).expect("serialises"),
                serde_json::Value::String(role.name().into())
            );
        }
        assert_eq!(Role::parse("admin"), None);
        assert!(!Role::Student.is_staff());
        assert!(Role::Ta.is_staff() && Role::Instructor.is_staff());
    }
}
