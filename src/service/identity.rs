//! Who a credential is: an API token or a page session's cookie value becomes the
//! [`Actor`] a request acts as, with each of the person's courses and whether its results
//! are released as of now.

use super::Service;
use crate::access::{Actor, Bench, Credential, Membership, Person, Role, Scopes};
use crate::auth::ApiToken;
use crate::store::{CourseId, PersonId, StoreError, TokenCheck, TokenGrant, TokenHolder};
use std::time::Duration;

/// Why a credential names no caller.
#[derive(Debug, thiserror::Error)]
pub enum IdentityError {
    /// Malformed, unknown, expired or revoked: the reason, for the `401` answer.
    #[error("{0}")]
    Refused(&'static str),
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl Service {
    /// The caller of an API token's text.
    ///
    /// # Errors
    /// [`IdentityError::Refused`] for a malformed, unknown, revoked or expired token.
    pub async fn token_actor(&self, text: &str) -> Result<Actor, IdentityError> {
        let parsed = ApiToken::parse(text)
            .map_err(|_| IdentityError::Refused("that is not a quartercar API token (`qc_…`)"))?;
        let hash = parsed.sha256_hex();
        let grant = match self.tokens.get(&hash) {
            Some(grant) => grant,
            None => self.verify_token(parsed.lookup(), hash).await?,
        };
        self.grant_actor(&grant).await
    }

    /// Asks the database about a token not verified lately, remembers it if valid, and
    /// records its use.
    async fn verify_token(&self, lookup: &str, hash: String) -> Result<TokenGrant, IdentityError> {
        let store = &self.store;
        let grant = match store.authenticate_token(lookup, &hash).await? {
            TokenCheck::Valid(grant) => grant,
            TokenCheck::Unknown => return Err(IdentityError::Refused("unknown API token")),
            TokenCheck::Revoked { .. } => {
                return Err(IdentityError::Refused("this API token was revoked"));
            }
            TokenCheck::Expired { .. } => {
                return Err(IdentityError::Refused("this API token has expired"));
            }
        };
        if let Err(e) = store.touch_token(&grant).await {
            tracing::warn!(error = %e, "cannot record a token's use");
        }
        self.tokens.insert(hash, grant.clone());
        Ok(grant)
    }

    /// The caller a valid token's grant acts as, with their memberships as of now.
    async fn grant_actor(&self, grant: &TokenGrant) -> Result<Actor, IdentityError> {
        let store = &self.store;
        match &grant.holder {
            TokenHolder::Person { id, .. } => Ok(self
                .person_actor(
                    id,
                    grant.scopes,
                    Credential::Token(grant.token.clone()),
                    grant.course.as_ref(),
                )
                .await?),
            TokenHolder::Team { id, .. } => {
                let team = store.get_team(id).await?;
                let course = store.get_course(&team.course).await?;
                Ok(Actor::Bench(Bench {
                    token: grant.token.clone(),
                    name: grant.name.clone(),
                    membership: Membership {
                        released: course.released,
                        show_team_names: course.show_team_names,
                        course: course.id,
                        course_code: course.code,
                        role: Role::Student,
                        team: Some(team.id),
                    },
                    scopes: grant.scopes,
                }))
            }
        }
    }

    /// The caller of a page session's cookie value, unless the session ended (absolute
    /// expiry, or unused for `idle`).
    ///
    /// # Errors
    /// [`IdentityError::Refused`] for an ended or unknown session.
    pub async fn cookie_actor(&self, secret: &str, idle: Duration) -> Result<Actor, IdentityError> {
        let hash = crate::auth::sha256_hex(secret);
        let session = self
            .store
            .session(&hash, idle)
            .await?
            .ok_or(IdentityError::Refused(
                "the session has ended: sign in again",
            ))?;
        Ok(self.session_actor(&session.person).await?)
    }

    /// A person signed in to the pages (every scope).
    ///
    /// # Errors
    /// Storage errors.
    pub async fn session_actor(&self, person: &PersonId) -> Result<Actor, StoreError> {
        self.person_actor(person, Scopes::ALL, Credential::Session, None)
            .await
    }

    /// A person as an actor: their memberships (only `course`'s for a token limited to one
    /// course) with each course's release state as of now.
    async fn person_actor(
        &self,
        id: &PersonId,
        scopes: Scopes,
        credential: Credential,
        course: Option<&CourseId>,
    ) -> Result<Actor, StoreError> {
        let found = self.store.membership_of(id).await?;
        let memberships = found
            .courses
            .into_iter()
            .filter(|m| course.is_none_or(|c| c == &m.course))
            .map(|m| Membership {
                course: m.course,
                course_code: m.course_code,
                role: m.role,
                team: m.team,
                released: m.released,
                show_team_names: m.show_team_names,
            })
            .collect();
        Ok(Actor::Person(Person {
            id: found.person,
            username: found.username,
            display_name: found.display_name,
            site_admin: found.site_admin,
            memberships,
            scopes,
            credential,
        }))
    }
}
