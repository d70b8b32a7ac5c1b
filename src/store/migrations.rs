//! The migrations of `migrations/`, embedded in the binary with `include_str!`.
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

/// `[(file name, SQL)]` of the files of `migrations/` named.
macro_rules! embed {
    ($($file:literal),* $(,)?) => {
        [$((
            $file,
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/migrations/", $file)),
        )),*]
    };
}

/// Every file of `migrations/`, oldest first.
const FILES: [(&str, &str); 7] = embed![
    "0001_runs.sql",
    "0002_jobs.sql",
    "0003_experiments.sql",
    "0004_job_kinds.sql",
    "0005_job_specs_once.sql",
    "0006_duplicate_keys.sql",
    "0007_class.sql",
];

/// The embedded migrations as a source for [`sqlx::migrate::Migrator::new`].
#[derive(Debug, Clone, Copy)]
pub struct Embedded;

impl Embedded {
    /// The migrations, oldest first.
    ///
    /// # Panics
    /// When a file name is not `<version>_<description>.sql` (the test of this module
    /// reads every one).
    #[must_use]
    pub fn migrations(self) -> Vec<Migration> {
        FILES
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
    async fn the_embedded_migrations_are_the_folder_as_sqlx_reads_it() {
        let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("migrations");
        let mut on_disk: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        on_disk.sort();
        let embedded: Vec<&str> = FILES.iter().map(|(file, _)| *file).collect();
        assert_eq!(
            embedded, on_disk,
            "every file of migrations/ is listed in FILES of src/store/migrations.rs"
        );

        // sqlx's reader of the folder is the one `sqlx::migrate!` runs at compile time.
        let read = Migrator::new(folder).await.unwrap();
        let embedded = Migrator::new(Embedded).await.unwrap();
        let read: Vec<_> = read.iter().map(facts).collect();
        let embedded: Vec<_> = embedded.iter().map(facts).collect();
        assert_eq!(embedded, read);
    }
}
