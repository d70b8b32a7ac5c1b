//! Whom a stored run or job belongs to. In a personal database nothing belongs to anyone
//! (the local owner has it all); in a class every row records the course, the team and the
//! person that made it. A staff member's run has a course and no team: it is published to
//! the whole course.

use super::ids::{CourseId, PersonId, TeamId};

/// The course, team and author of a run or job.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Owner {
    pub course: Option<CourseId>,
    pub team: Option<TeamId>,
    pub author: Option<PersonId>,
}

/// The names a run's owner is shown under (course code, team name, author's display
/// name), where it has them.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct OwnerNames {
    pub course: Option<String>,
    pub team: Option<String>,
    pub author: Option<String>,
}

impl Owner {
    /// Nobody's: the local owner's row of a personal database.
    pub const NONE: Self = Self {
        course: None,
        team: None,
        author: None,
    };
}

/// Which runs a list may show: every run, or those of the courses, teams and published
/// course runs named.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Visibility {
    #[default]
    All,
    Some {
        /// Every run of these courses.
        courses: Vec<CourseId>,
        /// Every run of these teams.
        teams: Vec<TeamId>,
        /// The runs of these courses that belong to no team (published by staff).
        published: Vec<CourseId>,
    },
}
