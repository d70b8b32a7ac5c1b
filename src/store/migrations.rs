//! The migrations of `migrations/sqlite/` and `migrations/postgres/`, embedded in the
//! binary with `include_str!`: one folder per backend, each with its own versions.
//!
//! They are listed here by file name rather than found by `sqlx::migrate!`, whose
//! proc-macro crate would build sqlx and the bundled SQLite a second time, for the host.
//! Each becomes the [`Migration`] sqlx's own directory reader makes of the file (version
//! and description from the name, SHA-384 checksum of the text), so a database migrated by
//! an earlier binary finds the checksums it stored. A test checks the list against the
//! folder, so a new file cannot be left out.

use sqlx::error::BoxDynError;
use sqlx::migrate::{Migration, MigrationSource, MigrationType};
use std::borrow::Cow;
use std::future::Future;
use std::pin::Pin;

/// `[(file name, SQL)]` of the files named of folder `migrations/<folder>/`.
macro_rules! embed {
    ($folder:literal: $($file:literal),* $(,)?) => {
        [$((
            $file,
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/migrations/", $folder, "/", $file)),
        )),*]
    };
}

/// Every file of `migrations/sqlite/`, oldest first. Their bytes never change: a database
/// migrated by an earlier binary holds their checksums.
const SQLITE: [(&str, &str); 13] = embed!["sqlite":
    "0001_runs.sql",
    "0002_jobs.sql",
    "0003_experiments.sql",
    "0004_job_kinds.sql",
    "0005_job_specs_once.sql",
    "0006_duplicate_keys.sql",
    "0007_class.sql",
    "0008_leases.sql",
    "0009_sweep_chunks.sql",
    "0010_idempotency_keys.sql",
    "0011_profiles.sql",
    "0012_upload_keys.sql",
    "0013_job_profiles.sql",
];

/// Every file of `migrations/postgres/`, oldest first.
const POSTGRES: [(&str, &str); 7] = embed!["postgres":
    "0001_schema.sql",
    "0002_leases.sql",
    "0003_sweep_chunks.sql",
    "0004_idempotency_keys.sql",
    "0005_profiles.sql",
    "0006_upload_keys.sql",
    "0007_job_profiles.sql",
];

/// The embedded migrations of a backend, as a source for [`sqlx::migrate::Migrator::new`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Embedded {
    Sqlite,
    Postgres,
}

impl Embedded {
    /// `[(file name, SQL)]`, oldest first.
    fn files(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::Sqlite => &SQLITE,
            Self::Postgres => &POSTGRES,
        }
    }

    /// The folder under `migrations/`.
    #[cfg(test)]
    fn folder(self) -> &'static str {
        match self {
            Self::Sqlite => "sqlite",
            Self::Postgres => "postgres",
        }
    }

    /// The migrations, oldest first.
    ///
    /// # Panics
    /// When a file name is not `<version>_<description>.sql` (the test of this module
    /// reads every one).
    #[must_use]
    pub fn migrations(self) -> Vec<Migration> {
        self.files()
            .iter()
            .map(|&(file, sql)| {
                let (version, description) = file
                    .strip_suffix(".sql")
                    .and_then(|stem| stem.split_once('_'))
                    .and_then(|(v, d)| Some((v.parse::<i64>().ok()?, d)))
                    .unwrap_or_else(|| panic!("{file} is no <version>_<description>.sql"));
                Migration::new(
                    version,
                    Cow::Owned(description.replace('_', " ")),
                    MigrationType::Simple,
                    Cow::Borrowed(sql),
                    sql.starts_with("-- no-transaction"),
                )
            })
            .collect()
    }
}

impl MigrationSource<'static> for Embedded {
    fn resolve(
        self,
    ) -> Pin<Box<dyn Future<Output = Result<Vec<Migration>, BoxDynError>> + Send + 'static>> {
        Box::pin(std::future::ready(Ok(self.migrations())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sqlx::migrate::Migrator;
    use std::path::Path;

    /// What the migrator compares and records of a migration.
    fn facts(m: &Migration) -> (i64, String, bool, bool, Vec<u8>, String) {
        (
            m.version,
            m.description.to_string(),
            m.migration_type == MigrationType::Simple,
            m.no_tx,
            m.checksum.to_vec(),
            m.sql.to_string(),
        )
    }

    #[tokio::test]
    async fn the_embedded_migrations_are_the_folders_as_sqlx_reads_them() {
        for source in [Embedded::Sqlite, Embedded::Postgres] {
            same_as_the_folder(source).await;
        }
    }

    async fn same_as_the_folder(source: Embedded) {
        let folder = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("migrations")
            .join(source.folder());
        let mut on_disk: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        on_disk.sort();
        let embedded: Vec<&str> = source.files().iter().map(|(file, _)| *file).collect();
        assert_eq!(
            embedded,
            on_disk,
            "every file of migrations/{} is listed in src/store/migrations.rs",
            source.folder()
        );

        // sqlx's reader of the folder is the one `sqlx::migrate!` runs at compile time.
        let read = Migrator::new(folder).await.unwrap();
        let embedded = Migrator::new(source).await.unwrap();
        let read: Vec<_> = read.iter().map(facts).collect();
        let embedded: Vec<_> = embedded.iter().map(facts).collect();
        assert_eq!(embedded, read);
    }
}
