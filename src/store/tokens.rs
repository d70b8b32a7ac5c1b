//! API tokens, kept as their lookup (the first characters after `qc_`, indexed) and the
//! SHA-256 hex of the whole token. Checking one is a single indexed read; its
//! `last_used_at` is written at most once a minute.

use super::StoreError;
use super::ids::{CourseId, PersonId, TeamId, TokenId};
use crate::access::Scopes;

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
    pub(super) needs_touch: bool,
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

pub(super) struct TokenRow {
    pub(super) id: TokenId,
    pub(super) name: String,
    pub(super) lookup: String,
    pub(super) hash: String,
    pub(super) person_id: Option<PersonId>,
    pub(super) username: Option<String>,
    pub(super) team_id: Option<TeamId>,
    pub(super) team_name: Option<String>,
    pub(super) course: Option<CourseId>,
    pub(super) scopes: String,
    pub(super) created_at: String,
    pub(super) expires_at: Option<String>,
    pub(super) last_used_at: Option<String>,
    pub(super) revoked_at: Option<String>,
    pub(super) expired: bool,
    pub(super) stale: bool,
}

impl TokenRow {
    pub(super) fn holder(&self) -> Result<TokenHolder, StoreError> {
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

    pub(super) fn scopes(&self) -> Result<Scopes, StoreError> {
        Scopes::parse(&self.scopes)
            .map_err(|name| StoreError::Corrupt(format!("token {}: scope {name}", self.id)))
    }

    pub(super) fn info(self) -> Result<TokenInfo, StoreError> {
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
