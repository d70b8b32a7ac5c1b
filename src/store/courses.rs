//! Courses and their teams.

use super::ids::{CourseId, TeamId};
use super::{NOW, Store, StoreError, conflict_on_unique};
use sqlx::sqlite::SqliteRow;
use sqlx::{FromRow, Row};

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

impl FromRow<'_, SqliteRow> for Course {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            id: row.try_get("id")?,
            code: row.try_get("code")?,
            title: row.try_get("title")?,
            term: row.try_get("term")?,
            term_ends_at: row.try_get("term_ends_at")?,
            results_release_at: row.try_get("results_release_at")?,
            show_team_names: row.try_get("show_team_names")?,
            created_at: row.try_get("created_at")?,
            released: row.try_get("released")?,
        })
    }
}

/// A stored team.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Team {
    pub id: TeamId,
    pub course: CourseId,
    pub name: String,
    pub created_at: String,
}

impl FromRow<'_, SqliteRow> for Team {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            id: row.try_get("id")?,
            course: row.try_get("course")?,
            name: row.try_get("name")?,
            created_at: row.try_get("created_at")?,
        })
    }
}

const COURSE_COLUMNS: &str = "id, code, title, term, term_ends_at, results_release_at, \
    show_team_names, created_at, \
    coalesce(results_release_at <= strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), 0) as released";
const TEAM_COLUMNS: &str = "t.id, c.id as course, t.name, t.created_at";

impl Store {
    /// Whether any account exists: the server leaves personal mode once one does.
    ///
    /// # Errors
    /// Database errors.
    pub async fn has_accounts(&self) -> Result<bool, StoreError> {
        Ok(sqlx::query_scalar("select exists (select 1 from people)")
            .fetch_one(&self.read)
            .await?)
    }

    /// Creates a course.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when the code exists; [`StoreError::Invalid`] when the
    /// term's end is no RFC 3339 time.
    pub async fn create_course(&self, course: &NewCourse<'_>) -> Result<Course, StoreError> {
        let term_ends_at = match course.term_ends_at {
            Some(t) => Some(self.normalize_time(t).await?),
            None => None,
        };
        sqlx::query_as(&format!(
            "insert into courses (id, code, title, term, term_ends_at, created_at) \
             values (?, ?, ?, ?, ?, {NOW}) returning {COURSE_COLUMNS}"
        ))
        .bind(CourseId::new())
        .bind(course.code)
        .bind(course.title)
        .bind(course.term)
        .bind(term_ends_at)
        .fetch_one(&self.write)
        .await
        .map_err(conflict_on_unique(|| format!("course {}", course.code)))
    }

    /// The course of that code.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn course_by_code(&self, code: &str) -> Result<Course, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {COURSE_COLUMNS} from courses where code = ?"
        ))
        .bind(code)
        .fetch_one(&self.read)
        .await?)
    }

    /// The course of that id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_course(&self, id: &CourseId) -> Result<Course, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {COURSE_COLUMNS} from courses where id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?)
    }

    /// Creates a team of a course.
    ///
    /// # Errors
    /// [`StoreError::Conflict`] when the course has a team of that name;
    /// [`StoreError::NotFound`] when there is no such course.
    pub async fn create_team(&self, course: &CourseId, name: &str) -> Result<Team, StoreError> {
        let id = TeamId::new();
        sqlx::query(&format!(
            "insert into teams (id, course_seq, name, created_at) \
             select ?, seq, ?, {NOW} from courses where id = ?"
        ))
        .bind(&id)
        .bind(name)
        .bind(course)
        .execute(&self.write)
        .await
        .map_err(conflict_on_unique(|| format!("team {name}")))?;
        self.get_team(&id).await
    }

    /// The team of that id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_team(&self, id: &TeamId) -> Result<Team, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {TEAM_COLUMNS} from teams t join courses c on c.seq = t.course_seq \
             where t.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?)
    }

    /// The course's team of that name.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn team_by_name(&self, course: &CourseId, name: &str) -> Result<Team, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {TEAM_COLUMNS} from teams t join courses c on c.seq = t.course_seq \
             where c.id = ? and t.name = ?"
        ))
        .bind(course)
        .bind(name)
        .fetch_one(&self.read)
        .await?)
    }

    /// The course's teams by name.
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_teams(&self, course: &CourseId) -> Result<Vec<Team>, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {TEAM_COLUMNS} from teams t join courses c on c.seq = t.course_seq \
             where c.id = ? order by t.name"
        ))
        .bind(course)
        .fetch_all(&self.read)
        .await?)
    }

    /// Renames a team.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such team; [`StoreError::Conflict`]
    /// when its course has a team of the new name.
    pub async fn rename_team(&self, team: &TeamId, name: &str) -> Result<(), StoreError> {
        let done = sqlx::query("update teams set name = ? where id = ?")
            .bind(name)
            .bind(team)
            .execute(&self.write)
            .await
            .map_err(conflict_on_unique(|| format!("team {name}")))?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }
}

impl Store {
    /// Sets when the course's results are released (`None`: never) and whether team
    /// names show after release; returns the course as changed.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for no such course; [`StoreError::Invalid`] for a time
    /// that is not RFC 3339.
    pub async fn set_release(
        &self,
        course: &CourseId,
        release_at: Option<&str>,
        show_team_names: bool,
    ) -> Result<Course, StoreError> {
        let release_at = match release_at {
            Some(t) => Some(self.normalize_time(t).await?),
            None => None,
        };
        let done = sqlx::query(
            "update courses set results_release_at = ?, show_team_names = ? where id = ?",
        )
        .bind(release_at)
        .bind(show_team_names)
        .bind(course)
        .execute(&self.write)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        self.get_course(course).await
    }

    /// Hands every run and job that belongs to no course to `team` of `course`, written
    /// by `author`: how a year of personal-mode data joins a class. Returns how many runs
    /// and jobs moved.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the team is not one of the course's, or there is no
    /// such author.
    pub async fn assign_runs(
        &self,
        course: &CourseId,
        team: &TeamId,
        author: &super::PersonId,
    ) -> Result<(u64, u64), StoreError> {
        let mut tx = self.write.begin().await?;
        let (course_seq, team_seq, author_seq): (i64, i64, i64) = sqlx::query_as(
            "select c.seq, t.seq, p.seq from courses c join teams t on t.course_seq = c.seq \
             join people p on p.id = ? where c.id = ? and t.id = ?",
        )
        .bind(author)
        .bind(course)
        .bind(team)
        .fetch_one(&mut *tx)
        .await?;
        let mut moved = [0; 2];
        for (i, table) in ["runs", "jobs"].into_iter().enumerate() {
            moved[i] = sqlx::query(&format!(
                "update {table} set course_seq = ?, team_seq = ?, author_seq = ? \
                 where course_seq is null"
            ))
            .bind(course_seq)
            .bind(team_seq)
            .bind(author_seq)
            .execute(&mut *tx)
            .await?
            .rows_affected();
        }
        tx.commit().await?;
        Ok((moved[0], moved[1]))
    }
}
