//! How the store's own types are written to and read from a column of either backend, written out by
//! hand instead of derived: sqlx's derive macros would make its proc-macro crate, and with
//! it a second build of sqlx and of the bundled SQLite for the host, part of every build.
//!
//! [`text_column!`] stores a newtype over `String` as its text, [`name_column!`] stores a
//! closed vocabulary as the name its `name()` gives and reads it back with `parse()`; rows
//! are mapped by hand-written [`sqlx::FromRow`] impls beside each row type.

/// `Type`, `Encode` and `Decode` for both backends of a tuple struct over one `String`,
/// stored as that text.
macro_rules! text_column {
    ($name:ident) => {
        $crate::store::column::text_column!($name, sqlx::Sqlite);
        $crate::store::column::text_column!($name, sqlx::Postgres);
    };
    ($name:ident, $db:ty) => {
        impl sqlx::Type<$db> for $name {
            fn type_info() -> <$db as sqlx::Database>::TypeInfo {
                <String as sqlx::Type<$db>>::type_info()
            }

            fn compatible(ty: &<$db as sqlx::Database>::TypeInfo) -> bool {
                <String as sqlx::Type<$db>>::compatible(ty)
            }
        }

        impl<'q> sqlx::Encode<'q, $db> for $name {
            fn encode_by_ref(
                &self,
                buf: &mut <$db as sqlx::Database>::ArgumentBuffer<'q>,
            ) -> Result<sqlx::encode::IsNull, sqlx::error::BoxDynError> {
                <String as sqlx::Encode<'q, $db>>::encode_by_ref(&self.0, buf)
            }
        }

        impl<'r> sqlx::Decode<'r, $db> for $name {
            fn decode(
                value: <$db as sqlx::Database>::ValueRef<'r>,
            ) -> Result<Self, sqlx::error::BoxDynError> {
                Ok(Self(<String as sqlx::Decode<'r, $db>>::decode(value)?))
            }
        }
    };
}

/// `Type`, `Encode` and `Decode` for both backends of a fieldless enum with `fn name(self)
/// -> &'static str` and `fn parse(&str) -> Option<Self>`, stored as its name; any other
/// text in the column is a decoding error naming the value and the type.
macro_rules! name_column {
    ($name:ident) => {
        $crate::store::name_column!($name, sqlx::Sqlite);
        $crate::store::name_column!($name, sqlx::Postgres);
    };
    ($name:ident, $db:ty) => {
        impl sqlx::Type<$db> for $name {
            fn type_info() -> <$db as sqlx::Database>::TypeInfo {
                <&str as sqlx::Type<$db>>::type_info()
            }

            fn compatible(ty: &<$db as sqlx::Database>::TypeInfo) -> bool {
                <&str as sqlx::Type<$db>>::compatible(ty)
            }
        }

        impl<'q> sqlx::Encode<'q, $db> for $name {
            fn encode_by_ref(
                &self,
                buf: &mut <$db as sqlx::Database>::ArgumentBuffer<'q>,
            ) -> Result<sqlx::encode::IsNull, sqlx::error::BoxDynError> {
                <&str as sqlx::Encode<'q, $db>>::encode(self.name(), buf)
            }
        }

        impl<'r> sqlx::Decode<'r, $db> for $name {
            fn decode(
                value: <$db as sqlx::Database>::ValueRef<'r>,
            ) -> Result<Self, sqlx::error::BoxDynError> {
                let text = <&str as sqlx::Decode<'r, $db>>::decode(value)?;
                Self::parse(text).ok_or_else(|| {
                    format!("invalid value {text:?} for {}", stringify!($name)).into()
                })
            }
        }
    };
}

pub(crate) use {name_column, text_column};

#[cfg(test)]
mod tests {
    use crate::access::Role;
    use crate::store::{JobKind, JobStatus, RunId, RunKind};
    use sqlx::sqlite::SqlitePoolOptions;

    #[tokio::test]
    async fn names_and_ids_round_trip_through_a_column() {
        let pool = SqlitePoolOptions::new()
            .connect("sqlite::memory:")
            .await
            .unwrap();
        let id = RunId::new();
        let (kind, job, status, role, back, text): (
            RunKind,
            JobKind,
            JobStatus,
            Role,
            RunId,
            String,
        ) = sqlx::query_as("select ?, ?, ?, ?, ?, ?")
            .bind(RunKind::Experiment)
            .bind(JobKind::Sweep)
            .bind(JobStatus::Cancelled)
            .bind(Role::Ta)
            .bind(&id)
            .bind(JobStatus::Succeeded)
            .fetch_one(&pool)
            .await
            .unwrap();
        assert_eq!(
            (kind, job, status, role, &back),
            (
                RunKind::Experiment,
                JobKind::Sweep,
                JobStatus::Cancelled,
                Role::Ta,
                &id
            )
        );
        assert_eq!(text, "succeeded");

        let error = sqlx::query_scalar::<_, JobStatus>("select 'done'")
            .fetch_one(&pool)
            .await
            .unwrap_err();
        assert!(
            error
                .to_string()
                .contains(r#"invalid value "done" for JobStatus"#),
            "{error}"
        );
    }
}
