//! The queries of [`crate::store::tokens`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use crate::auth::hashes_match;
use crate::store::ids::{CourseId, PersonId, TokenId};
use crate::store::tokens::*;
use crate::store::{StoreError, TOUCH_EVERY, conflict_on_unique, minus};
use sqlx::{FromRow, Row};

impl FromRow<'_, DbRow> for TokenRow {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            id: row.try_get("id")?,
            name: row.try_get("name")?,
            lookup: row.try_get("lookup")?,
            hash: row.try_get("hash")?,
            person_id: row.try_get("person_id")?,
            username: row.try_get("username")?,
            team_id: row.try_get("team_id")?,
            team_name: row.try_get("team_name")?,
            course: row.try_get("course")?,
            scopes: row.try_get("scopes")?,
            created_at: row.try_get("created_at")?,
            expires_at: row.try_get("expires_at")?,
            last_used_at: row.try_get("last_used_at")?,
            revoked_at: row.try_get("revoked_at")?,
            expired: row.try_get("expired")?,
            stale: row.try_get("stale")?,
        })
    }
}

/// `?` binds the staleness bound (`minus(TOUCH_EVERY)`).
fn token_select() -> String {
    format!(
        "select k.id, k.name, k.lookup, k.hash, p.id as person_id, p.username, \
           t.id as team_id, t.name as team_name, c.id as course, k.scopes, k.created_at, \
           k.expires_at, k.last_used_at, k.revoked_at, \
           coalesce(k.expires_at <= {NOW}, false) as expired, \
           coalesce(k.last_used_at < {NOW_PLUS}, true) as stale \
         from api_tokens k left join people p on p.seq = k.person_seq \
         left join teams t on t.seq = k.team_seq left join courses c on c.seq = k.course_seq"
    )
}

impl Backend {
    pub async fn create_token(&self, token: &NewToken<'_>) -> Result<TokenInfo, StoreError> {
        let expires_at = match token.expires_at {
            Some(t) => Some(self.normalize_time(t).await?),
            None => None,
        };
        let (person, team) = match &token.owner {
            TokenOwner::Person(p) => (Some(p), None),
            TokenOwner::Team(t) => (None, Some(t)),
        };
        let id = TokenId::new();
        let done = query(&format!(
            "insert into api_tokens (id, name, lookup, hash, person_seq, team_seq, course_seq, \
               scopes, created_by, created_at, expires_at) \
             select ?, ?, ?, ?, p.seq, t.seq, c.seq, ?, \
               (select seq from people where id = ?), {NOW}, coalesce(?, c.term_ends_at) \
             from (select 1) as one \
             left join people p on p.id = ? \
             left join teams t on t.id = ? \
             left join courses c on c.seq = coalesce(t.course_seq, \
               (select seq from courses where id = ?)) \
             where (? is null) = (p.seq is null) and (? is null) = (t.seq is null) \
               and (? is null or c.seq is not null)"
        ))
        .bind(&id)
        .bind(token.name)
        .bind(token.lookup)
        .bind(token.hash)
        .bind(token.scopes.to_string())
        .bind(token.created_by)
        .bind(expires_at)
        .bind(person)
        .bind(team)
        .bind(token.course)
        .bind(person)
        .bind(team)
        .bind(token.course)
        .execute(&mut *self.write.acquire().await?)
        .await
        .map_err(conflict_on_unique(|| "token lookup".into()))?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        self.get_token(&id).await
    }

    pub async fn get_token(&self, id: &TokenId) -> Result<TokenInfo, StoreError> {
        let row: TokenRow = query_as(&format!("{} where k.id = ?", token_select()))
            .bind(minus(TOUCH_EVERY))
            .bind(id)
            .fetch_one(&self.read)
            .await?;
        row.info()
    }

    pub async fn authenticate_token(
        &self,
        lookup: &str,
        hash: &str,
    ) -> Result<TokenCheck, StoreError> {
        let row: Option<TokenRow> = query_as(&format!("{} where k.lookup = ?", token_select()))
            .bind(minus(TOUCH_EVERY))
            .bind(lookup)
            .fetch_optional(&self.read)
            .await?;
        let Some(row) = row else {
            return Ok(TokenCheck::Unknown);
        };
        if !hashes_match(&row.hash, hash) {
            return Ok(TokenCheck::Unknown);
        }
        if row.revoked_at.is_some() {
            return Ok(TokenCheck::Revoked {
                token: row.id,
                name: row.name,
            });
        }
        if row.expired {
            return Ok(TokenCheck::Expired {
                token: row.id,
                name: row.name,
            });
        }
        Ok(TokenCheck::Valid(TokenGrant {
            holder: row.holder()?,
            scopes: row.scopes()?,
            token: row.id,
            name: row.name,
            course: row.course,
            needs_touch: row.stale,
        }))
    }

    pub async fn touch_token(&self, grant: &TokenGrant) -> Result<bool, StoreError> {
        if !grant.needs_touch {
            return Ok(false);
        }
        query(&format!(
            "update api_tokens set last_used_at = {NOW} where id = ?"
        ))
        .bind(&grant.token)
        .execute(&mut *self.write.acquire().await?)
        .await?;
        Ok(true)
    }

    pub async fn list_tokens(
        &self,
        course: Option<&CourseId>,
    ) -> Result<Vec<TokenInfo>, StoreError> {
        let rows: Vec<TokenRow> = query_as(&format!(
            "{} where ? is null or c.id = ? order by k.seq desc",
            token_select()
        ))
        .bind(minus(TOUCH_EVERY))
        .bind(course)
        .bind(course)
        .fetch_all(&self.read)
        .await?;
        rows.into_iter().map(TokenRow::info).collect()
    }

    pub async fn tokens_of(&self, person: &PersonId) -> Result<Vec<TokenInfo>, StoreError> {
        let rows: Vec<TokenRow> = query_as(&format!(
            "{} where p.id = ? order by k.seq desc",
            token_select()
        ))
        .bind(minus(TOUCH_EVERY))
        .bind(person)
        .fetch_all(&self.read)
        .await?;
        rows.into_iter().map(TokenRow::info).collect()
    }

    pub async fn revoke_token(&self, id: &TokenId) -> Result<TokenInfo, StoreError> {
        let done = query(&format!(
            "update api_tokens set revoked_at = coalesce(revoked_at, {NOW}) where id = ?"
        ))
        .bind(id)
        .execute(&mut *self.write.acquire().await?)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        self.get_token(id).await
    }
}
