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

/// The owner columns of `runs` and `jobs`, and the placeholders that resolve an [`Owner`]'s
/// public ids to their rows (an id that names no row stores null).
pub(super) const OWNER_COLUMNS: &str = "course_seq, team_seq, author_seq";
pub(super) const OWNER_VALUES: &str = "(select seq from courses where id = ?), \
    (select seq from teams where id = ?), (select seq from people where id = ?)";

/// Adds ` and (…)` limiting the rows of `table` (the alias of `runs` or `jobs`, joined to
/// `courses co` and `teams tm`) to what `visibility` shows.
pub(super) fn push_visibility(
    q: &mut sqlx::QueryBuilder<'_, sqlx::Sqlite>,
    visibility: &Visibility,
    table: &str,
) {
    let Visibility::Some {
        courses,
        teams,
        published,
    } = visibility
    else {
        return;
    };
    q.push(" and (0");
    push_any_of(q, "co.id", courses.iter().map(CourseId::as_str), "");
    push_any_of(q, "tm.id", teams.iter().map(TeamId::as_str), "");
    push_any_of(
        q,
        "co.id",
        published.iter().map(CourseId::as_str),
        &format!(" and {table}.team_seq is null"),
    );
    q.push(")");
}

/// ` or (column in (ids…) extra)`, nothing for no ids.
fn push_any_of<'a>(
    q: &mut sqlx::QueryBuilder<'_, sqlx::Sqlite>,
    column: &str,
    ids: impl Iterator<Item = &'a str>,
    extra: &str,
) {
    let ids: Vec<String> = ids.map(str::to_string).collect();
    if ids.is_empty() {
        return;
    }
    q.push(format!(" or ({column} in ("));
    let mut list = q.separated(", ");
    for id in ids {
        list.push_bind(id);
    }
    q.push(format!("){extra})"));
}
