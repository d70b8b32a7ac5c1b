//! The queries of [`crate::store::owner`]'s rows, compiled once per backend (see [`crate::store`]).

use super::dialect::*;
use crate::store::ids::{CourseId, TeamId};
use crate::store::owner::*;
use sqlx::QueryBuilder;

/// The owner columns of `runs` and `jobs`, and the placeholders that resolve an [`Owner`]'s
/// public ids to their rows (an id that names no row stores null).
pub(super) const OWNER_COLUMNS: &str = "course_seq, team_seq, author_seq";
pub(super) const OWNER_VALUES: &str = "(select seq from courses where id = ?), \
    (select seq from teams where id = ?), (select seq from people where id = ?)";

/// Adds ` and (…)` limiting the rows of `table` (the alias of `runs` or `jobs`, joined to
/// `courses co` and `teams tm`) to what `visibility` shows.
pub(super) fn push_visibility(q: &mut QueryBuilder<'_, Db>, visibility: &Visibility, table: &str) {
    let Visibility::Some {
        courses,
        teams,
        published,
    } = visibility
    else {
        return;
    };
    q.push(" and (false");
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
    q: &mut QueryBuilder<'_, Db>,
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
