//! Public identifiers of runs, jobs, courses, teams, people and API tokens: opaque 128-bit random values written as 32
//! lower-case hex digits. They are what clients see and send; the internal `seq` numbers
//! that order rows never leave the store.

use serde::{Deserialize, Serialize};
use std::fmt;

macro_rules! opaque_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(String);

        super::column::text_column!($name);

        impl $name {
            /// A fresh random identifier.
            #[must_use]
            pub fn new() -> Self {
                Self(uuid::Uuid::new_v4().simple().to_string())
            }

            /// The identifier a client sent. Any text is accepted: an id that names no row
            /// is simply not found.
            #[must_use]
            pub fn from_client(text: &str) -> Self {
                Self(text.to_string())
            }

            #[must_use]
            pub fn as_str(&self) -> &str {
                &self.0
            }
        }

        impl Default for $name {
            fn default() -> Self {
                Self::new()
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&self.0)
            }
        }

        impl utoipa::PartialSchema for $name {
            fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
                String::schema()
            }
        }

        impl utoipa::ToSchema for $name {}
    };
}

opaque_id!(
    /// The public id of a run.
    RunId
);
opaque_id!(
    /// The public id of a job (a fit's or sweep's id is its job's).
    JobId
);

opaque_id!(
    /// The public id of a course.
    CourseId
);
opaque_id!(
    /// The public id of a team of a course.
    TeamId
);
opaque_id!(
    /// The public id of a person (an account).
    PersonId
);
opaque_id!(
    /// The public id of an API token (not the token: the token is a secret).
    TokenId
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_ids_are_32_hex_digits_and_distinct() {
        let (a, b) = (RunId::new(), RunId::new());
        assert_eq!(a.as_str().len(), 32);
        assert!(a.as_str().chars().all(|c| c.is_ascii_hexdigit()));
        assert_ne!(a, b);
    }
}
