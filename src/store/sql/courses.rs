//! The queries of [`crate::store::courses`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use crate::store::courses::*;
use crate::store::ids::{CourseId, TeamId};
use crate::store::{StoreError, conflict_on_unique};
use sqlx::{FromRow, Row};

impl FromRow<'_, DbRow> for Course {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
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

impl FromRow<'_, DbRow> for Team {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            id: row.try_get("id")?,
            course: row.try_get("course")?,
            name: row.try_get("name")?,
            created_at: row.try_get("created_at")?,
        })
    }
}

/// The columns [`Course`] reads; `released` is computed at the time of the query.
fn course_columns() -> String {
    format!(
        "id, code, title, term, term_ends_at, results_release_at, show_team_names, \
         created_at, coalesce(results_release_at <= {NOW}, false) as released"
    )
}
const TEAM_COLUMNS: &str = "t.id, c.id as course, t.name, t.created_at";

impl Backend {
    pub async fn has_accounts(&self) -> Result<bool, StoreError> {
        Ok(query_scalar("select exists (select 1 from people)")
            .fetch_one(&self.read)
            .await?)
    }

    pub async fn create_course(&self, course: &NewCourse<'_>) -> Result<Course, StoreError> {
        let term_ends_at = match course.term_ends_at {
            Some(t) => Some(self.normalize_time(t).await?),
            None => None,
        };
        query_as(&format!(
            "insert into courses (id, code, title, term, term_ends_at, created_at) \
             values (?, ?, ?, ?, ?, {NOW}) returning {}",
            course_columns()
        ))
        .bind(CourseId::new())
        .bind(course.code)
        .bind(course.title)
        .bind(course.term)
        .bind(term_ends_at)
        .fetch_one(&mut *self.write.acquire().await?)
        .await
        .map_err(conflict_on_unique(|| format!("course {}", course.code)))
    }

    pub async fn course_by_code(&self, code: &str) -> Result<Course, StoreError> {
        Ok(query_as(&format!(
            "select {} from courses where code = ?",
            course_columns()
        ))
        .bind(code)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn get_course(&self, id: &CourseId) -> Result<Course, StoreError> {
        Ok(query_as(&format!(
            "select {} from courses where id = ?",
            course_columns()
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn create_team(&self, course: &CourseId, name: &str) -> Result<Team, StoreError> {
        let id = TeamId::new();
        query(&format!(
            "insert into teams (id, course_seq, name, created_at) \
             select ?, seq, ?, {NOW} from courses where id = ?"
        ))
        .bind(&id)
        .bind(name)
        .bind(course)
        .execute(&mut *self.write.acquire().await?)
        .await
        .map_err(conflict_on_unique(|| format!("team {name}")))?;
        self.get_team(&id).await
    }

    pub async fn get_team(&self, id: &TeamId) -> Result<Team, StoreError> {
        Ok(query_as(&format!(
            "select {TEAM_COLUMNS} from teams t join courses c on c.seq = t.course_seq \
             where t.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn team_by_name(&self, course: &CourseId, name: &str) -> Result<Team, StoreError> {
        Ok(query_as(&format!(
            "select {TEAM_COLUMNS} from teams t join courses c on c.seq = t.course_seq \
             where c.id = ? and t.name = ?"
        ))
        .bind(course)
        .bind(name)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn list_teams(&self, course: &CourseId) -> Result<Vec<Team>, StoreError> {
        Ok(query_as(&format!(
            "select {TEAM_COLUMNS} from teams t join courses c on c.seq = t.course_seq \
             where c.id = ? order by t.name"
        ))
        .bind(course)
        .fetch_all(&self.read)
        .await?)
    }

    pub async fn rename_team(&self, team: &TeamId, name: &str) -> Result<(), StoreError> {
        let done = query("update teams set name = ? where id = ?")
            .bind(name)
            .bind(team)
            .execute(&mut *self.write.acquire().await?)
            .await
            .map_err(conflict_on_unique(|| format!("team {name}")))?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }
}

impl Backend {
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
        let done =
            query("update courses set results_release_at = ?, show_team_names = ? where id = ?")
                .bind(release_at)
                .bind(show_team_names)
                .bind(course)
                .execute(&mut *self.write.acquire().await?)
                .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        self.get_course(course).await
    }

    pub async fn assign_runs(
        &self,
        course: &CourseId,
        team: &TeamId,
        author: &crate::store::PersonId,
    ) -> Result<(u64, u64), StoreError> {
        let mut tx = self.write.begin().await?;
        let (course_seq, team_seq, author_seq): (i64, i64, i64) = query_as(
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
            moved[i] = query(&format!(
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
