//! People (accounts), their enrollments in courses, rosters and memberships.

use super::ids::{CourseId, PersonId, TeamId};
use super::{NOW, Store, StoreError, conflict_on_unique};
use crate::access::Role;
use sqlx::sqlite::SqliteRow;
use sqlx::{FromRow, Row, SqliteConnection};
use std::time::Duration;

/// A stored person. The password hash is never part of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Person {
    pub id: PersonId,
    pub username: String,
    pub display_name: String,
    pub site_admin: bool,
    /// Whether a password was set (through a set-password link).
    pub has_password: bool,
    pub created_at: String,
}

impl FromRow<'_, SqliteRow> for Person {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            id: row.try_get("id")?,
            username: row.try_get("username")?,
            display_name: row.try_get("display_name")?,
            site_admin: row.try_get("site_admin")?,
            has_password: row.try_get("has_password")?,
            created_at: row.try_get("created_at")?,
        })
    }
}

/// One line of a course's roster.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosterEntry {
    pub person: Person,
    pub role: Role,
    /// A student's team, `(id, name)`.
    pub team: Option<(TeamId, String)>,
    pub enrolled_at: String,
}

/// One course a person is enrolled in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Membership {
    pub course: CourseId,
    pub course_code: String,
    pub role: Role,
    pub team: Option<TeamId>,
    /// Whether the course's release instant has passed (as of the query).
    pub released: bool,
    pub show_team_names: bool,
}

/// Everything a person may act as: what the request's actor is made from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Memberships {
    pub person: PersonId,
    pub username: String,
    pub display_name: String,
    pub site_admin: bool,
    pub courses: Vec<Membership>,
}

/// A person to enroll in a course (created when the username is new), with the hash of
/// a set-password link for them.
#[derive(Debug, Clone)]
pub struct NewMember<'a> {
    pub username: &'a str,
    pub display_name: &'a str,
    pub role: Role,
    /// A student's team, created when the course has none of that name.
    pub team: Option<&'a str>,
    /// The SHA-256 hex of a set-password link, stored when the person has no password.
    pub link_hash: &'a str,
    pub link_lifetime: Duration,
}

impl<'a> NewMember<'a> {
    /// The member a roster line names, with the hash of its set-password link.
    #[must_use]
    pub fn of_roster(
        line: &'a crate::access::roster::RosterLine,
        link_hash: &'a str,
        link_lifetime: Duration,
    ) -> Self {
        Self {
            username: &line.username,
            display_name: &line.name,
            role: line.role,
            team: line.team.as_deref(),
            link_hash,
            link_lifetime,
        }
    }
}

pub(super) const PERSON_COLUMNS: &str = "p.id, p.username, p.display_name, p.site_admin, \
    p.password_hash is not null as has_password, p.created_at";

struct RosterRow {
    person: Person,
    role: Role,
    team_id: Option<TeamId>,
    team_name: Option<String>,
    enrolled_at: String,
}

impl FromRow<'_, SqliteRow> for RosterRow {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            person: Person::from_row(row)?,
            role: row.try_get("role")?,
            team_id: row.try_get("team_id")?,
            team_name: row.try_get("team_name")?,
            enrolled_at: row.try_get("enrolled_at")?,
        })
    }
}

struct MembershipRow {
    course: CourseId,
    course_code: String,
    role: Role,
    team: Option<TeamId>,
    released: bool,
    show_team_names: bool,
}

impl FromRow<'_, SqliteRow> for MembershipRow {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            course: row.try_get("course")?,
            course_code: row.try_get("course_code")?,
            role: row.try_get("role")?,
            team: row.try_get("team")?,
            released: row.try_get("released")?,
            show_team_names: row.try_get("show_team_names")?,
        })
    }
}

/// The `seq` of a course inside a transaction.
async fn course_seq(tx: &mut SqliteConnection, course: &CourseId) -> Result<i64, StoreError> {
    Ok(sqlx::query_scalar("select seq from courses where id = ?")
        .bind(course)
        .fetch_one(&mut *tx)
        .await?)
}

/// The `seq` of a course's team called `name`, created when missing.
async fn team_seq(
    tx: &mut SqliteConnection,
    course_seq: i64,
    name: &str,
) -> Result<i64, StoreError> {
    let existing: Option<i64> =
        sqlx::query_scalar("select seq from teams where course_seq = ? and name = ?")
            .bind(course_seq)
            .bind(name)
            .fetch_optional(&mut *tx)
            .await?;
    if let Some(seq) = existing {
        return Ok(seq);
    }
    Ok(sqlx::query_scalar(&format!(
        "insert into teams (id, course_seq, name, created_at) values (?, ?, ?, {NOW}) \
         returning seq"
    ))
    .bind(TeamId::new())
    .bind(course_seq)
    .bind(name)
    .fetch_one(&mut *tx)
    .await?)
}

/// Refuses a team for staff: a team is a student's.
fn check_team(role: Role, team: Option<&str>) -> Result<(), StoreError> {
    if role.is_staff() && team.is_some() {
        return Err(StoreError::Invalid(format!(
            "a {} belongs to no team",
            role.name()
        )));
    }
    Ok(())
}

impl Store {
    /// Creates a person (no password, no enrollment).
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when the username exists, in any letter case.
    pub async fn create_person(
        &self,
        username: &str,
        display_name: &str,
    ) -> Result<Person, StoreError> {
        let id = PersonId::new();
        sqlx::query(&format!(
            "insert into people (id, username, display_name, created_at) values (?, ?, ?, {NOW})"
        ))
        .bind(&id)
        .bind(username)
        .bind(display_name)
        .execute(&self.write)
        .await
        .map_err(conflict_on_unique(|| format!("username {username}")))?;
        self.get_person(&id).await
    }

    /// The person of that id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_person(&self, id: &PersonId) -> Result<Person, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {PERSON_COLUMNS} from people p where p.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?)
    }

    /// The person of that username, compared case-insensitively.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn person_by_username(&self, username: &str) -> Result<Person, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {PERSON_COLUMNS} from people p where p.username = ?"
        ))
        .bind(username)
        .fetch_one(&self.read)
        .await?)
    }

    /// A person and their password hash (a PHC string, `None` before one is set), for a
    /// login to verify.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when no person has that username.
    pub async fn login_credentials(
        &self,
        username: &str,
    ) -> Result<(Person, Option<String>), StoreError> {
        let person = self.person_by_username(username).await?;
        let hash: Option<String> =
            sqlx::query_scalar("select password_hash from people where id = ?")
                .bind(&person.id)
                .fetch_one(&self.read)
                .await?;
        Ok((person, hash))
    }

    /// Makes a person a site administrator (or not).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn set_site_admin(&self, person: &PersonId, admin: bool) -> Result<(), StoreError> {
        let done = sqlx::query("update people set site_admin = ? where id = ?")
            .bind(admin)
            .bind(person)
            .execute(&self.write)
            .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    /// Enrolls a person in a course with a role, and for a student a team of that course.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when already enrolled; [`StoreError::NotFound`] when the
    /// person, course or team (of that course) does not exist; [`StoreError::Invalid`]
    /// for a staff member with a team.
    pub async fn enroll(
        &self,
        person: &PersonId,
        course: &CourseId,
        role: Role,
        team: Option<&TeamId>,
    ) -> Result<(), StoreError> {
        check_team(role, team.map(TeamId::as_str))?;
        let done = sqlx::query(&format!(
            "insert into enrollments (person_seq, course_seq, role, team_seq, created_at) \
             select p.seq, c.seq, ?, t.seq, {NOW} from people p, courses c \
             left join teams t on t.id = ? and t.course_seq = c.seq \
             where p.id = ? and c.id = ? and (? is null or t.seq is not null)"
        ))
        .bind(role)
        .bind(team)
        .bind(person)
        .bind(course)
        .bind(team)
        .execute(&self.write)
        .await
        .map_err(conflict_on_unique(|| "enrollment".into()))?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    /// Ends a person's enrollment in a course, and their page sessions (their next
    /// request signs in anew, with what they still hold).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when they were not enrolled.
    pub async fn unenroll(&self, person: &PersonId, course: &CourseId) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(
            "delete from enrollments \
             where person_seq = (select seq from people where id = ?) \
               and course_seq = (select seq from courses where id = ?)",
        )
        .bind(person)
        .bind(course)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        super::sessions::delete_of(&mut tx, person).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Changes a person's role (and team) in a course, and ends their page sessions.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when they are not enrolled or the team is not one of the
    /// course's; [`StoreError::Invalid`] for a staff member with a team.
    pub async fn change_role(
        &self,
        person: &PersonId,
        course: &CourseId,
        role: Role,
        team: Option<&TeamId>,
    ) -> Result<(), StoreError> {
        check_team(role, team.map(TeamId::as_str))?;
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(
            "update enrollments set role = ?, \
               team_seq = (select seq from teams where id = ? and course_seq = enrollments.course_seq) \
             where person_seq = (select seq from people where id = ?) \
               and course_seq = (select seq from courses where id = ?) \
               and (? is null or exists (select 1 from teams \
                    where id = ? and course_seq = enrollments.course_seq))",
        )
        .bind(role)
        .bind(team)
        .bind(person)
        .bind(course)
        .bind(team)
        .bind(team)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        super::sessions::delete_of(&mut tx, person).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Enrolls every member in one transaction: all are stored, or none. People are
    /// created when their username is new; teams when the course has none of the name;
    /// a set-password link is stored for each person who has no password. Returns each
    /// member's person and whether their link was stored, in order.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] naming the username already enrolled in the course;
    /// [`StoreError::Invalid`] for a staff member with a team; [`StoreError::NotFound`]
    /// when there is no such course.
    pub async fn add_members(
        &self,
        course: &CourseId,
        members: &[NewMember<'_>],
    ) -> Result<Vec<(Person, bool)>, StoreError> {
        let mut tx = self.write.begin().await?;
        let course_seq = course_seq(&mut tx, course).await?;
        let mut added = Vec::with_capacity(members.len());
        for member in members {
            check_team(member.role, member.team)?;
            let existing: Option<(i64, PersonId, bool)> = sqlx::query_as(
                "select seq, id, password_hash is not null from people where username = ?",
            )
            .bind(member.username)
            .fetch_optional(&mut *tx)
            .await?;
            let (person_seq, person_id, has_password) = match existing {
                Some(found) => found,
                None => {
                    let id = PersonId::new();
                    let seq: i64 = sqlx::query_scalar(&format!(
                        "insert into people (id, username, display_name, created_at) \
                         values (?, ?, ?, {NOW}) returning seq"
                    ))
                    .bind(&id)
                    .bind(member.username)
                    .bind(member.display_name)
                    .fetch_one(&mut *tx)
                    .await?;
                    (seq, id, false)
                }
            };
            let team = match member.team {
                Some(name) => Some(team_seq(&mut tx, course_seq, name).await?),
                None => None,
            };
            sqlx::query(&format!(
                "insert into enrollments (person_seq, course_seq, role, team_seq, created_at) \
                 values (?, ?, ?, ?, {NOW})"
            ))
            .bind(person_seq)
            .bind(course_seq)
            .bind(member.role)
            .bind(team)
            .execute(&mut *tx)
            .await
            .map_err(conflict_on_unique(|| {
                format!("enrollment of {}", member.username)
            }))?;
            if !has_password {
                super::password_links::insert(
                    &mut tx,
                    member.link_hash,
                    person_seq,
                    member.link_lifetime,
                )
                .await?;
            }
            added.push((person_id, !has_password));
        }
        tx.commit().await?;
        let mut people = Vec::with_capacity(added.len());
        for (id, link) in added {
            people.push((self.get_person(&id).await?, link));
        }
        Ok(people)
    }

    /// A course's roster: staff first, then students by team, each by username.
    ///
    /// # Errors
    /// Database errors.
    pub async fn roster(&self, course: &CourseId) -> Result<Vec<RosterEntry>, StoreError> {
        let rows: Vec<RosterRow> = sqlx::query_as(&format!(
            "select {PERSON_COLUMNS}, e.role, t.id as team_id, t.name as team_name, \
             e.created_at as enrolled_at \
             from enrollments e join people p on p.seq = e.person_seq \
             join courses c on c.seq = e.course_seq left join teams t on t.seq = e.team_seq \
             where c.id = ? \
             order by case e.role when 'instructor' then 0 when 'ta' then 1 else 2 end, \
                      t.name, p.username"
        ))
        .bind(course)
        .fetch_all(&self.read)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| RosterEntry {
                person: r.person,
                role: r.role,
                team: r.team_id.zip(r.team_name),
                enrolled_at: r.enrolled_at,
            })
            .collect())
    }

    /// Every course a person is enrolled in, with role and team, and whether they are a
    /// site administrator.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn membership_of(&self, person: &PersonId) -> Result<Memberships, StoreError> {
        let found = self.get_person(person).await?;
        let rows: Vec<MembershipRow> = sqlx::query_as(
            "select c.id as course, c.code as course_code, e.role, t.id as team, \
               coalesce(c.results_release_at <= strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), 0) \
                 as released, c.show_team_names \
             from enrollments e join people p on p.seq = e.person_seq \
             join courses c on c.seq = e.course_seq left join teams t on t.seq = e.team_seq \
             where p.id = ? order by c.code",
        )
        .bind(person)
        .fetch_all(&self.read)
        .await?;
        Ok(Memberships {
            person: found.id,
            username: found.username,
            display_name: found.display_name,
            site_admin: found.site_admin,
            courses: rows
                .into_iter()
                .map(|r| Membership {
                    course: r.course,
                    course_code: r.course_code,
                    role: r.role,
                    team: r.team,
                    released: r.released,
                    show_team_names: r.show_team_names,
                })
                .collect(),
        })
    }
}
