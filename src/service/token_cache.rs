//! Recently verified API tokens, so a lab script's every request does not pay for a
//! database lookup: the grant of a token that was valid less than [`TOKEN_CACHE_TTL`] ago,
//! keyed by the SHA-256 of the token (only the exact token finds it).
//!
//! A token revoked through this server is forgotten at once; one revoked, expired or whose
//! person was removed by another process (`quartercar admin`) stops working within
//! [`TOKEN_CACHE_TTL`]. An entry's `last_used` is written when it is read from the
//! database again, so it stays within a minute and the TTL.

use crate::store::{TokenGrant, TokenId};
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How long a verified token is trusted without asking the database again.
pub const TOKEN_CACHE_TTL: Duration = Duration::from_secs(10);

/// Most tokens remembered; beyond, the cache starts again empty.
const MAX_ENTRIES: usize = 10_000;

/// Grants by the SHA-256 hex of their token, with when they were verified.
#[derive(Default)]
pub struct TokenCache {
    entries: Mutex<HashMap<String, (TokenGrant, Instant)>>,
}

impl TokenCache {
    /// The grant of the token whose hash is `hash`, if verified within the TTL.
    pub fn get(&self, hash: &str) -> Option<TokenGrant> {
        let entries = self.entries.lock().ok()?;
        let (grant, at) = entries.get(hash)?;
        (at.elapsed() < TOKEN_CACHE_TTL).then(|| grant.clone())
    }

    /// Remembers that the token of `hash` was just verified.
    pub fn insert(&self, hash: String, grant: TokenGrant) {
        if let Ok(mut entries) = self.entries.lock() {
            if entries.len() >= MAX_ENTRIES {
                entries.clear();
            }
            entries.insert(hash, (grant, Instant::now()));
        }
    }

    /// Forgets a token (it was revoked).
    pub fn forget(&self, token: &TokenId) {
        if let Ok(mut entries) = self.entries.lock() {
            entries.retain(|_, (grant, _)| grant.token != *token);
        }
    }

    /// Forgets every token (people or roles changed).
    pub fn clear(&self) {
        if let Ok(mut entries) = self.entries.lock() {
            entries.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::access::Scopes;
    use crate::store::{PersonId, TokenHolder};

    fn grant(token: &TokenId) -> TokenGrant {
        let holder = TokenHolder::Person {
            id: PersonId::new(),
            username: "ana".into(),
        };
        TokenGrant::for_test(token.clone(), holder, Scopes::RUNS)
    }

    #[test]
    fn a_verified_token_is_trusted_for_the_ttl_and_forgotten_on_revocation() {
        let cache = TokenCache::default();
        let (a, b) = (TokenId::new(), TokenId::new());
        cache.insert("hash-a".into(), grant(&a));
        cache.insert("hash-b".into(), grant(&b));
        assert_eq!(cache.get("hash-a").map(|g| g.token), Some(a.clone()));
        assert_eq!(cache.get("other"), None, "only the exact token's hash");
        cache.forget(&a);
        assert_eq!(cache.get("hash-a"), None, "revoked here: forgotten at once");
        assert!(cache.get("hash-b").is_some());
        // An entry verified longer ago than the TTL asks the database again.
        if let Some(old) = Instant::now().checked_sub(TOKEN_CACHE_TTL + Duration::from_secs(1)) {
            cache
                .entries
                .lock()
                .unwrap()
                .insert("hash-old".into(), (grant(&b), old));
            assert_eq!(cache.get("hash-old"), None);
        }
        cache.clear();
        assert_eq!(cache.get("hash-b"), None);
    }
}
