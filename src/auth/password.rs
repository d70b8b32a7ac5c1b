//! Password hashes: argon2id with OWASP's current minimum parameters (19 MiB of memory,
//! 2 passes, 1 lane), written as PHC strings (`$argon2id$v=19$m=19456,t=2,p=1$salt$hash`)
//! that carry their own parameters, so hashes made with other parameters keep verifying.
//!
//! Hashing or verifying takes tens of milliseconds of one core and 19 MiB: callers run
//! [`hash_password`] and [`verify_password`] on a blocking thread
//! (`tokio::task::spawn_blocking`), never on the async executor.
//!
//! Rules: at least [`MIN_PASSWORD_CHARS`] characters and at most [`MAX_PASSWORD_BYTES`]
//! bytes (the cap keeps anyone from making the server hash megabytes).

use argon2::password_hash::{PasswordHasher, PasswordVerifier};
use argon2::{Algorithm, Argon2, Params, Version};

/// The fewest characters (Unicode scalar values) a new password may have.
pub const MIN_PASSWORD_CHARS: usize = 10;
/// The most bytes (UTF-8) a password may have, new or presented.
pub const MAX_PASSWORD_BYTES: usize = 1024;

/// OWASP's argon2id parameters: m = 19 MiB, t = 2, p = 1.
const MEMORY_KIB: u32 = 19 * 1024;
const PASSES: u32 = 2;
const LANES: u32 = 1;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PasswordError {
    #[error("a password has at least {MIN_PASSWORD_CHARS} characters")]
    TooShort,
    #[error("a password has at most {MAX_PASSWORD_BYTES} bytes")]
    TooLong,
    /// The stored hash is not a PHC string this crate reads.
    #[error("the stored password hash cannot be read: {0}")]
    BadHash(String),
}

fn hasher() -> Argon2<'static> {
    let params =
        Params::new(MEMORY_KIB, PASSES, LANES, None).expect("OWASP's parameters are valid");
    Argon2::new(Algorithm::Argon2id, Version::V0x13, params)
}

/// Whether `password` may be set as a new password.
///
/// # Errors
/// The rule it breaks.
pub fn check_password_rules(password: &str) -> Result<(), PasswordError> {
    if password.len() > MAX_PASSWORD_BYTES {
        return Err(PasswordError::TooLong);
    }
    if password.chars().count() < MIN_PASSWORD_CHARS {
        return Err(PasswordError::TooShort);
    }
    Ok(())
}

/// The PHC string of a new password, with a fresh 128-bit salt. Blocking (see the module).
///
/// # Errors
/// When the password breaks a rule of [`check_password_rules`].
pub fn hash_password(password: &str) -> Result<String, PasswordError> {
    check_password_rules(password)?;
    let salt = super::random_bytes::<16>();
    let hash = hasher()
        .hash_password_with_salt(password.as_bytes(), &salt)
        .map_err(|e| PasswordError::BadHash(e.to_string()))?;
    Ok(hash.to_string())
}

/// Whether `password` is the one `phc` was made from. Blocking (see the module). A
/// password over [`MAX_PASSWORD_BYTES`] is never right, and is not hashed.
///
/// # Errors
/// When `phc` is not a readable hash (damaged data, not a wrong password).
pub fn verify_password(password: &str, phc: &str) -> Result<bool, PasswordError> {
    if password.len() > MAX_PASSWORD_BYTES {
        return Ok(false);
    }
    let parsed = argon2::password_hash::phc::PasswordHash::new(phc)
        .map_err(|e| PasswordError::BadHash(e.to_string()))?;
    match hasher().verify_password(password.as_bytes(), &parsed) {
        Ok(()) => Ok(true),
        Err(argon2::password_hash::Error::PasswordInvalid) => Ok(false),
        Err(e) => Err(PasswordError::BadHash(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hash_verifies_its_password_only_and_names_owasp_parameters() {
        let phc = hash_password("correct horse battery").expect("hashes");
        assert!(phc.starts_with("$argon2id$v=19$m=19456,t=2,p=1$"), "{phc}");
        assert_eq!(verify_password("correct horse battery", &phc), Ok(true));
        assert_eq!(verify_password("correct horse batterY", &phc), Ok(false));
        assert_eq!(verify_password("", &phc), Ok(false));
        assert_ne!(
            hash_password("correct horse battery").expect("hashes"),
            phc,
            "every hash has its own salt"
        );
    }

    #[test]
    fn length_rules_apply_to_new_passwords() {
        assert_eq!(hash_password("123456789"), Err(PasswordError::TooShort));
        assert_eq!(check_password_rules("ñandú-ñandú"), Ok(()));
        assert_eq!(
            check_password_rules(&"x".repeat(MAX_PASSWORD_BYTES + 1)),
            Err(PasswordError::TooLong)
        );
        assert_eq!(
            check_password_rules(&"x".repeat(MAX_PASSWORD_BYTES)),
            Ok(())
        );
    }

    #[test]
    fn a_damaged_hash_is_an_error_not_a_wrong_password() {
        assert!(matches!(
            verify_password("whatever12", "not a phc string"),
            Err(PasswordError::BadHash(_))
        ));
        assert_eq!(
            verify_password(&"x".repeat(MAX_PASSWORD_BYTES + 1), "not a phc string"),
            Ok(false)
        );
    }
}
