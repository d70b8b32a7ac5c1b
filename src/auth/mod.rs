//! Credential primitives: API tokens, random secrets (session ids, set-password links),
//! password hashes, and the digests under which the store keeps them.
//!
//! Pure apart from the operating system's randomness: no database, no async. Nothing here
//! prints a secret: every type holding one has a redacting `Debug` and no `Display`; the
//! one way to the text is an explicit `expose_secret`, for the single time it is shown.

mod base62;
mod digest;
mod password;
mod secret;
mod token;

pub use digest::{hashes_match, sha256_hex};
pub use password::{
    MAX_PASSWORD_BYTES, MIN_PASSWORD_CHARS, PasswordError, check_password_rules, hash_password,
    verify_password,
};
pub use secret::Secret;
pub use token::{ApiToken, LOOKUP_LEN, ParsedToken, TOKEN_LEN, TOKEN_PREFIX, TokenFormatError};

/// Fills `bytes` from the operating system's randomness.
///
/// # Panics
/// When the operating system has no randomness to give: nothing secret can be made then,
/// and going on would be worse than stopping.
fn random_bytes<const N: usize>() -> [u8; N] {
    let mut bytes = [0u8; N];
    getrandom::fill(&mut bytes).expect("the operating system's random source is available");
    bytes
}
