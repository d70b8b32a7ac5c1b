//! API tokens, kept as their lookup (the first characters after `qc_`, indexed) and the
//! SHA-256 hex of the whole token. Checking one is a single indexed read; its
//! `last_used_at` is written at most once a minute.

use super::ids::{CourseId, PersonId, TeamId, TokenId};
use super::{NOW, Store, StoreError, TOUCH_EVERY, conflict_on_unique, minus};
use crate::access::Scopes;
use crate::auth::hashes_match;
use sqlx::sqlite::SqliteRow;
use sqlx::{FromRow, Row};

/// Whom a new token acts for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TokenOwner {
    /// A person, within the token's scopes and the person's roles.
    Person(PersonId),
    /// One team of one course (a bench computer's token).
    Team(TeamId),
}

/// A token to store: its lookup and hash come from [`crate::auth::ApiToken`].
#[derive(Debug, Clone)]
pub struct NewToken<'a> {
    pub name: &'a str,
    pub lookup: &'a str,
    pub hash: &'a str,
    pub owner: TokenOwner,
    /// The course a person's token is for (a team token's is its team's).
    pub course: Option<&'a CourseId>,
    pub scopes: Scopes,
    /// RFC 3339; `None`: the course's `term_ends_at` (no expiry when neither is set).
    pub expires_at: Option<&'a str>,
    pub created_by: Option<&'a PersonId>,
}

/// Whom a stored token acts for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TokenHolder {
    Person { id: PersonId, username: String },
    Team { id: TeamId, name: String },
}

/// A stored token as listed: never the secret, nor its hash.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TokenInfo {
    pub id: TokenId,
    pub name: String,
    /// Shown as `qc_<lookup>…` to tell tokens apart.
    pub lookup: String,
    pub holder: TokenHolder,
    pub course: Option<CourseId>,
    pub scopes: Scopes,
    pub created_at: String,
    pub expires_at: Option<String>,
    pub last_used_at: Option<String>,
    pub revoked_at: Option<String>,
}

/// What a valid token grants.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TokenGrant {
    pub token: TokenId,
    pub name: String,
    pub holder: TokenHolder,
    pub course: Option<CourseId>,
    pub scopes: Scopes,
    /// Whether `last_used_at` is older than a minute: [`Store::touch_token`] writes only then.
    needs_touch: bool,
}

#[cfg(test)]
impl TokenGrant {
    /// A grant as the store would give it, for tests of its users.
    pub(crate) fn for_test(token: TokenId, holder: TokenHolder, scopes: Scopes) -> Self {
        Self {
            token,
            name: "test".into(),
            holder,
            course: None,
            scopes,
            needs_touch: false,
        }
    }
}

/// The outcome of [`Store::authenticate_token`]. Callers answer every refusal alike; the
/// kind is for the audit log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TokenCheck {
    Valid(TokenGrant),
    /// No token has that lookup and hash.
    Unknown,
    Revoked {
        token: TokenId,
        name: String,
    },
    Expired {
        token: TokenId,
        name: String,
    },
}

impl TokenCheck {
    /// The grant of a valid token.
    #[must_use]
    pub fn grant(self) -> Option<TokenGrant> {
        match self {
            Self::Valid(grant) => Some(grant),
            _ => None,
        }
    }
}

struct TokenRow {
    id: TokenId,
    name: String,
    lookup: String,
    hash: String,
    person_id: Option<PersonId>,
    username: Option<String>,
    team_id: Option<TeamId>,
    team_name: Option<String>,
    course: Option<CourseId>,
    scopes: String,
    created_at: String,
    expires_at: Option<String>,
    last_used_at: Option<String>,
    revoked_at: Option<String>,
    expired: bool,
    stale: bool,
}

impl FromRow<'_, SqliteRow> for TokenRow {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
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

impl TokenRow {
    fn holder(&self) -> Result<TokenHolder, StoreError> {
        match (
            &self.person_id,
            &self.username,
            &self.team_id,
            &self.team_name,
        ) {
            (Some(id), Some(username), None, None) => Ok(TokenHolder::Person {
                id: id.clone(),
                username: username.clone(),
            }),
            (None, None, Some(id), Some(name)) => Ok(TokenHolder::Team {
                id: id.clone(),
                name: name.clone(),
            }),
            _ => Err(StoreError::Corrupt(format!(
                "token {} has no holder",
                self.id
            ))),
        }
    }

    fn scopes(&self) -> Result<Scopes, StoreError> {
        Scopes::parse(&self.scopes)
            .map_err(|name| StoreError::Corrupt(format!("token {}: scope {name}", self.id)))
    }

    fn info(self) -> Result<TokenInfo, StoreError> {
        Ok(TokenInfo {
            holder: self.holder()?,
            scopes: self.scopes()?,
            id: self.id,
            name: self.name,
            lookup: self.lookup,
            course: self.course,
            created_at: self.created_at,
            expires_at: self.expires_at,
            last_used_at: self.last_used_at,
            revoked_at: self.revoked_at,
        })
    }
}

/// `?` binds the staleness bound (`minus(TOUCH_EVERY)`).
fn token_select() -> String {
    format!(
        "select k.id, k.name, k.lookup, k.hash, p.id as person_id, p.username, \
           t.id as team_id, t.name as team_name, c.id as course, k.scopes, k.created_at, \
           k.expires_at, k.last_used_at, k.revoked_at, \
           coalesce(k.expires_at <= {NOW}, 0) as expired, \
           coalesce(k.last_used_at < strftime('%Y-%m-%dT%H:%M:%fZ', 'now', ?), 1) as stale \
         from api_tokens k left join people p on p.seq = k.person_seq \
         left join teams t on t.seq = k.team_seq left join courses c on c.seq = k.course_seq"
    )
}

impl Store {
    /// Stores a token. Its expiry is `expires_at`, else the course's end of term.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the person, team or course does not exist;
    /// [`StoreError::Invalid`] for an expiry that is no RFC 3339 time;
    /// [`StoreError::Conflict`] when the lookup is taken (generate another token).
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
        let done = sqlx::query(&format!(
            "insert into api_tokens (id, name, lookup, hash, person_seq, team_seq, course_seq, \
               scopes, created_by, created_at, expires_at) \
             select ?, ?, ?, ?, p.seq, t.seq, c.seq, ?, \
               (select seq from people where id = ?), {NOW}, coalesce(?, c.term_ends_at) \
             from (select 1) \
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
        .execute(&self.write)
        .await
        .map_err(conflict_on_unique(|| "token lookup".into()))?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        self.get_token(&id).await
    }

    /// One token as listed.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_token(&self, id: &TokenId) -> Result<TokenInfo, StoreError> {
        let row: TokenRow = sqlx::query_as(&format!("{} where k.id = ?", token_select()))
            .bind(minus(TOUCH_EVERY))
            .bind(id)
            .fetch_one(&self.read)
            .await?;
        row.info()
    }

    /// The token of that lookup, if its hash matches (compared in constant time) and it
    /// is neither revoked nor expired.
    ///
    /// # Errors
    /// Database errors, or a damaged row.
    pub async fn authenticate_token(
        &self,
        lookup: &str,
        hash: &str,
    ) -> Result<TokenCheck, StoreError> {
        let row: Option<TokenRow> =
            sqlx::query_as(&format!("{} where k.lookup = ?", token_select()))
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

    /// Records that a granted token was used: writes `last_used_at` only when the last
    /// write is over a minute old. Returns whether it wrote.
    ///
    /// # Errors
    /// Database errors.
    pub async fn touch_token(&self, grant: &TokenGrant) -> Result<bool, StoreError> {
        if !grant.needs_touch {
            return Ok(false);
        }
        sqlx::query(&format!(
            "update api_tokens set last_used_at = {NOW} where id = ?"
        ))
        .bind(&grant.token)
        .execute(&self.write)
        .await?;
        Ok(true)
    }

    /// Tokens, newest first: every token, or those of one course.
    ///
    /// # Errors
    /// Database errors, or a damaged row.
    pub async fn list_tokens(
        &self,
        course: Option<&CourseId>,
    ) -> Result<Vec<TokenInfo>, StoreError> {
        let rows: Vec<TokenRow> = sqlx::query_as(&format!(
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

    /// A person's own tokens, newest first.
    ///
    /// # Errors
    /// Database errors, or a damaged row.
    pub async fn tokens_of(&self, person: &PersonId) -> Result<Vec<TokenInfo>, StoreError> {
        let rows: Vec<TokenRow> = sqlx::query_as(&format!(
            "{} where p.id = ? order by k.seq desc",
            token_select()
        ))
        .bind(minus(TOUCH_EVERY))
        .bind(person)
        .fetch_all(&self.read)
        .await?;
        rows.into_iter().map(TokenRow::info).collect()
    }

    /// Revokes a token (again is harmless: the first revocation's time stays).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such token.
    pub async fn revoke_token(&self, id: &TokenId) -> Result<TokenInfo, StoreError> {
        let done = sqlx::query(&format!(
            "update api_tokens set revoked_at = coalesce(revoked_at, {NOW}) where id = ?"
        ))
        .bind(id)
        .execute(&self.write)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        self.get_token(id).await
    }
}
