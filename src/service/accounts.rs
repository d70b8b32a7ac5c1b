//! Signing in and out, setting a password through a one-time link, and a person's own
//! API tokens.
//!
//! Passwords are verified on a blocking thread (argon2id is deliberately slow). A login
//! for an unknown username verifies against a fixed hash all the same, so the answer's
//! time does not tell which usernames exist. Every login, failed login, logout and token
//! change is written to the audit log.

use super::{Actor, Service, ServiceError, blocking};
use crate::access::Scopes;
use crate::auth::{ApiToken, Secret, check_password_rules, hash_password, verify_password};
use crate::store::{NewAudit, NewToken, PersonId, StoreError, TokenId, TokenInfo, TokenOwner};
use std::sync::LazyLock;
use std::time::Duration;

/// How long a set-password link is valid.
pub const PASSWORD_LINK_LIFETIME: Duration = Duration::from_secs(7 * 24 * 3600);

/// The page a set-password link opens; the link's secret follows.
pub const SET_PASSWORD_PATH: &str = "/account/password?link=";

/// A PHC hash of no one's password, verified against when the username is unknown.
static DECOY_HASH: LazyLock<Option<String>> =
    LazyLock::new(|| hash_password("no account has this password").ok());

/// A new page session: its secret (the cookie's value, shown once) and its person.
pub struct NewSession {
    pub secret: Secret,
    pub person: PersonId,
}

/// A token just created: the secret, shown once, and what is stored of it.
pub struct CreatedToken {
    pub token: ApiToken,
    pub info: TokenInfo,
}

impl Service {
    async fn audit(&self, actor: &str, action: &str, target: Option<&str>) {
        let entry = NewAudit {
            actor,
            course: None,
            action,
            target,
            detail: None,
        };
        if let Err(e) = self.store.append_audit(&entry).await {
            tracing::error!(error = %e, action, "cannot write the audit log");
        }
    }

    /// Checks a username and password and opens a session lasting at most `lifetime`.
    ///
    /// # Errors
    /// [`ServiceError::BadCredentials`] for an unknown username, a person without a
    /// password yet, or a wrong password (alike); storage errors.
    pub async fn login(
        &self,
        username: &str,
        password: &str,
        lifetime: Duration,
    ) -> Result<NewSession, ServiceError> {
        let found = match self.store.login_credentials(username).await {
            Ok(found) => Some(found),
            Err(StoreError::NotFound) => None,
            Err(e) => return Err(e.into()),
        };
        let stored = found
            .as_ref()
            .and_then(|(_, hash)| hash.clone())
            .or_else(|| DECOY_HASH.clone());
        let password = password.to_string();
        let matches = blocking(move || {
            stored.is_some_and(|hash| verify_password(&password, &hash).unwrap_or(false))
        })
        .await?;
        let person = match found {
            Some((person, Some(_))) if matches => person,
            _ => {
                self.audit(username, "login_failed", None).await;
                return Err(ServiceError::BadCredentials);
            }
        };
        let secret = Secret::generate();
        self.store
            .create_session(&secret.sha256_hex(), &person.id, lifetime)
            .await?;
        self.audit(&person.username, "login", None).await;
        Ok(NewSession {
            secret,
            person: person.id,
        })
    }

    /// Ends the session whose cookie value is `secret`.
    ///
    /// # Errors
    /// Storage errors.
    pub async fn logout(&self, actor: &Actor, secret: &str) -> Result<(), ServiceError> {
        self.store
            .delete_session(&crate::auth::sha256_hex(secret))
            .await?;
        self.audit(&actor.audit_label(), "logout", None).await;
        Ok(())
    }

    /// Sets a password through a one-time link; the person's sessions end.
    ///
    /// # Errors
    /// [`ServiceError::Invalid`]-like `bad_parameter` for a password outside the rules;
    /// `not_found` for an unknown, used or expired link.
    pub async fn set_password(&self, link: &str, password: &str) -> Result<(), ServiceError> {
        check_password_rules(password)
            .map_err(|e| ServiceError::parameter("password", e.to_string()))?;
        let not_found = || ServiceError::NotFound {
            what: "set-password link",
            id: None,
        };
        let secret = Secret::parse(link).ok_or_else(not_found)?;
        let password = password.to_string();
        let hash = blocking(move || hash_password(&password))
            .await?
            .map_err(|e| ServiceError::Internal(e.to_string()))?;
        let person = self
            .store
            .consume_password_link(&secret.sha256_hex(), &hash)
            .await
            .map_err(|e| match e {
                StoreError::NotFound => not_found(),
                other => other.into(),
            })?;
        let username = self.store.get_person(&person).await?.username;
        self.audit(&username, "password_set", None).await;
        Ok(())
    }

    /// The caller's own tokens.
    ///
    /// # Errors
    /// `forbidden` for a caller that is not a person; storage errors.
    pub async fn my_tokens(&self, actor: &Actor) -> Result<Vec<TokenInfo>, ServiceError> {
        let person = person_of(actor)?;
        Ok(self.store.tokens_of(person).await?)
    }

    /// Creates a token for the caller with `scopes` (never more than the caller's own
    /// credential carries), limited to the course `course_code` when given.
    ///
    /// # Errors
    /// `forbidden` for a caller that is not a person or scopes beyond the caller's;
    /// `bad_parameter` for an unknown course or expiry; storage errors.
    pub async fn create_my_token(
        &self,
        actor: &Actor,
        name: &str,
        scopes: Scopes,
        expires_at: Option<&str>,
    ) -> Result<CreatedToken, ServiceError> {
        let person = person_of(actor)?;
        if scopes.iter().any(|s| !actor.scopes().contains(s)) || scopes.is_empty() {
            return Err(ServiceError::parameter(
                "scopes",
                format!(
                    "a token carries one or more of the scopes you hold: {}",
                    actor.scopes()
                ),
            ));
        }
        let course = actor.memberships().first().map(|m| m.course.clone());
        let token = ApiToken::generate();
        let hash = token.sha256_hex();
        let info = self
            .store
            .create_token(&NewToken {
                name,
                lookup: token.lookup(),
                hash: &hash,
                owner: TokenOwner::Person(person.clone()),
                course: course.as_ref(),
                scopes,
                expires_at,
                created_by: Some(person),
            })
            .await
            .map_err(|e| match e {
                StoreError::Invalid(detail) => ServiceError::parameter("expires_at", detail),
                other => other.into(),
            })?;
        self.audit(
            &actor.audit_label(),
            "token_created",
            Some(info.id.as_str()),
        )
        .await;
        Ok(CreatedToken { token, info })
    }

    /// Revokes one of the caller's own tokens.
    ///
    /// # Errors
    /// `not_found` for a token that is not the caller's; storage errors.
    pub async fn revoke_my_token(
        &self,
        actor: &Actor,
        id: &TokenId,
    ) -> Result<TokenInfo, ServiceError> {
        let person = person_of(actor)?;
        let mine = self.store.tokens_of(person).await?;
        if !mine.iter().any(|t| &t.id == id) {
            return Err(ServiceError::NotFound {
                what: "token",
                id: None,
            });
        }
        let info = self.store.revoke_token(id).await?;
        self.tokens.forget(&info.id);
        self.audit(&actor.audit_label(), "token_revoked", Some(id.as_str()))
            .await;
        Ok(info)
    }
}

/// The person acting, for what only a person has (an account, own tokens).
fn person_of(actor: &Actor) -> Result<&PersonId, ServiceError> {
    match actor {
        Actor::Person(p) => Ok(&p.id),
        Actor::LocalOwner => Err(ServiceError::Forbidden(
            "a personal database has no accounts".into(),
        )),
        Actor::Bench(_) => Err(ServiceError::Forbidden(
            "a team bench token has no account".into(),
        )),
    }
}
