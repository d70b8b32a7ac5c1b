//! Courses and their teams.

use super::ids::{CourseId, TeamId};

/// A course to create.
#[derive(Debug, Clone)]
pub struct NewCourse<'a> {
    /// Short unique code (`MECH-4410`).
    pub code: &'a str,
    pub title: &'a str,
    pub term: Option<&'a str>,
    /// RFC 3339; the course's tokens expire here unless created with another date.
    pub term_ends_at: Option<&'a str>,
}

/// A stored course.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Course {
    pub id: CourseId,
    pub code: String,
    pub title: String,
    pub term: Option<String>,
    pub term_ends_at: Option<String>,
    pub results_release_at: Option<String>,
    pub show_team_names: bool,
    pub created_at: String,
    /// Whether the release instant has passed (as of the query).
    pub released: bool,
}

/// A stored team.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Team {
    pub id: TeamId,
    pub course: CourseId,
    pub name: String,
    pub created_at: String,
}
