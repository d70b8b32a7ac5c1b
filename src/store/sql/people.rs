//! The queries of [`crate::store::people`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use crate::access::Role;
use crate::store::ids::{CourseId, PersonId, TeamId};
use crate::store::people::*;
use crate::store::{StoreError, conflict_on_unique};
use sqlx::{FromRow, Row};

impl FromRow<'_, DbRow> for Person {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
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

pub(super) const PERSON_COLUMNS: &str = "p.id, p.username, p.display_name, p.site_admin, \
    p.password_hash is not null as has_password, p.created_at";

impl FromRow<'_, DbRow> for RosterRow {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            person: Person::from_row(row)?,
            role: row.try_get("role")?,
            team_id: row.try_get("team_id")?,
            team_name: row.try_get("team_name")?,
            enrolled_at: row.try_get("enrolled_at")?,
        })
    }
}

impl FromRow<'_, DbRow> for MembershipRow {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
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
async fn course_seq(tx: &mut DbConnection, course: &CourseId) -> Result<i64, StoreError> {
    Ok(query_scalar("select seq from courses where id = ?")
        .bind(course)
        .fetch_one(&mut *tx)
        .await?)
}

/// The `seq` of a course's team called `name`, created when missing.
async fn team_seq(tx: &mut DbConnection, course_seq: i64, name: &str) -> Result<i64, StoreError> {
    let existing: Option<i64> =
        query_scalar("select seq from teams where course_seq = ? and name = ?")
            .bind(course_seq)
            .bind(name)
            .fetch_optional(&mut *tx)
            .await?;
    if let Some(seq) = existing {
        return Ok(seq);
    }
    Ok(query_scalar(&format!(
        "insert into teams (id, course_seq, name, created_at) values (?, ?, ?, {NOW}) \
         returning seq"
    ))
    .bind(TeamId::new())
    .bind(course_seq)
    .bind(name)
    .fetch_one(&mut *tx)
    .await?)
}

impl Backend {
    pub async fn create_person(
        &self,
        username: &str,
        display_name: &str,
    ) -> Result<Person, StoreError> {
        let id = PersonId::new();
        query(&format!(
            "insert into people (id, username, display_name, created_at) values (?, ?, ?, {NOW})"
        ))
        .bind(&id)
        .bind(username)
        .bind(display_name)
        .execute(&mut *self.write.acquire().await?)
        .await
        .map_err(conflict_on_unique(|| format!("username {username}")))?;
        self.get_person(&id).await
    }

    pub async fn get_person(&self, id: &PersonId) -> Result<Person, StoreError> {
        Ok(query_as(&format!(
            "select {PERSON_COLUMNS} from people p where p.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn person_by_username(&self, username: &str) -> Result<Person, StoreError> {
        Ok(query_as(&format!(
            "select {PERSON_COLUMNS} from people p where lower(p.username) = lower(?)"
        ))
        .bind(username)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn login_credentials(
        &self,
        username: &str,
    ) -> Result<(Person, Option<String>), StoreError> {
        let person = self.person_by_username(username).await?;
        let hash: Option<String> = query_scalar("select password_hash from people where id = ?")
            .bind(&person.id)
            .fetch_one(&self.read)
            .await?;
        Ok((person, hash))
    }

    pub async fn set_site_admin(&self, person: &PersonId, admin: bool) -> Result<(), StoreError> {
        let done = query("update people set site_admin = ? where id = ?")
            .bind(admin)
            .bind(person)
            .execute(&mut *self.write.acquire().await?)
            .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    pub async fn enroll(
        &self,
        person: &PersonId,
        course: &CourseId,
        role: Role,
        team: Option<&TeamId>,
    ) -> Result<(), StoreError> {
        check_team(role, team.map(TeamId::as_str))?;
        let done = query(&format!(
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
        .execute(&mut *self.write.acquire().await?)
        .await
        .map_err(conflict_on_unique(|| "enrollment".into()))?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    pub async fn unenroll(&self, person: &PersonId, course: &CourseId) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let done = query(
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

    pub async fn change_role(
        &self,
        person: &PersonId,
        course: &CourseId,
        role: Role,
        team: Option<&TeamId>,
    ) -> Result<(), StoreError> {
        check_team(role, team.map(TeamId::as_str))?;
        let mut tx = self.write.begin().await?;
        let done = query(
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
            let existing: Option<(i64, PersonId, bool)> = query_as(
                "select seq, id, password_hash is not null from people where lower(username) = lower(?)",
            )
            .bind(member.username)
            .fetch_optional(&mut *tx)
            .await?;
            let (person_seq, person_id, has_password) = match existing {
                Some(found) => found,
                None => {
                    let id = PersonId::new();
                    let seq: i64 = query_scalar(&format!(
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
            query(&format!(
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

    pub async fn roster(&self, course: &CourseId) -> Result<Vec<RosterEntry>, StoreError> {
        let rows: Vec<RosterRow> = query_as(&format!(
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

    pub async fn membership_of(&self, person: &PersonId) -> Result<Memberships, StoreError> {
        let found = self.get_person(person).await?;
        let rows: Vec<MembershipRow> = query_as(&format!(
            "select c.id as course, c.code as course_code, e.role, t.id as team, \
               coalesce(c.results_release_at <= {NOW}, false) \
                 as released, c.show_team_names \
             from enrollments e join people p on p.seq = e.person_seq \
             join courses c on c.seq = e.course_seq left join teams t on t.seq = e.team_seq \
             where p.id = ? order by c.code"
        ))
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
