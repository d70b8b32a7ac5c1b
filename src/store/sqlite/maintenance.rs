//! Keeping the database file safe: an online, consistent copy, and a check for damage.
//! Both open an existing database without migrating or changing it, so they can run
//! beside a serving process (WAL mode lets a reader work next to the writer).

use super::location;
use crate::store::{BUSY_TIMEOUT, StoreError};
use sqlx::sqlite::SqlitePoolOptions;
use sqlx::{Row, SqlitePool};
use std::path::Path;

/// One connection to an existing database, its pragmas as they are.
async fn attach(database: &str) -> Result<SqlitePool, StoreError> {
    if crate::store::is_postgres(database) {
        return Err(StoreError::Invalid(
            "db backup and db check read a SQLite file; a PostgreSQL database is backed up \
             with pg_dump and checked by its server"
                .into(),
        ));
    }
    let options = location(database)?
        .create_if_missing(false)
        .busy_timeout(BUSY_TIMEOUT);
    Ok(SqlitePoolOptions::new()
        .max_connections(1)
        .connect_with(options)
        .await?)
}

/// Writes a consistent copy of `database` to `target` (`VACUUM INTO`: one read
/// transaction, so the copy is a snapshot even while a server writes), never over an
/// existing file.
///
/// # Errors
/// [`StoreError::TargetExists`] when `target` exists; database errors.
pub async fn backup(database: &str, target: &Path) -> Result<(), StoreError> {
    if target.exists() {
        return Err(StoreError::TargetExists {
            path: target.to_path_buf(),
        });
    }
    let into = target
        .to_str()
        .ok_or_else(|| StoreError::Corrupt(format!("{} is not UTF-8", target.display())))?;
    let pool = attach(database).await?;
    let done = sqlx::query("vacuum into ?").bind(into).execute(&pool).await;
    pool.close().await;
    done?;
    Ok(())
}

/// The problems SQLite finds in `database`: its structure (`integrity_check`) and its
/// references (`foreign_key_check`). Empty when it is sound.
///
/// # Errors
/// Database errors, such as a file too damaged to be read.
pub async fn check(database: &str) -> Result<Vec<String>, StoreError> {
    let pool = attach(database).await?;
    let found = async {
        let mut problems: Vec<String> = sqlx::query_scalar("pragma integrity_check")
            .fetch_all(&pool)
            .await?
            .into_iter()
            .filter(|line: &String| line != "ok")
            .collect();
        for row in sqlx::query("pragma foreign_key_check")
            .fetch_all(&pool)
            .await?
        {
            let table: String = row.try_get(0)?;
            let rowid: Option<i64> = row.try_get(1)?;
            let parent: String = row.try_get(2)?;
            problems.push(format!(
                "row {} of {table} refers to a missing row of {parent}",
                rowid.map_or_else(|| "?".to_string(), |r| r.to_string())
            ));
        }
        Ok::<_, StoreError>(problems)
    }
    .await;
    pool.close().await;
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::Store;

    #[tokio::test]
    async fn a_backup_is_sound_and_never_overwrites() {
        let dir = tempfile::tempdir().unwrap();
        let db = dir.path().join("q.db");
        let db = db.to_str().unwrap();
        Store::open(db).await.unwrap().close().await;
        let target = dir.path().join("copy.db");
        backup(db, &target).await.unwrap();
        assert!(check(target.to_str().unwrap()).await.unwrap().is_empty());
        assert!(matches!(
            backup(db, &target).await,
            Err(StoreError::TargetExists { .. })
        ));
        assert!(
            check(dir.path().join("none.db").to_str().unwrap())
                .await
                .is_err()
        );
    }
}
