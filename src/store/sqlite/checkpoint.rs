//! Folding the write-ahead log into the database file off the writer's path.
//!
//! In WAL mode SQLite copies committed pages from the log into the main file in a
//! *checkpoint*, and by default the commit that grows the log past 1,000 pages (4 MiB, a
//! few simulated runs) runs it inline: the copy and the two `fsync`s it needs under
//! `synchronous = NORMAL` then hold the single writer, and every queued write waits for
//! the disk. Here a connection of its own runs a `PASSIVE` checkpoint every
//! [`INTERVAL`] (one that never blocks the writer or readers), and the writer's inline
//! checkpoint is kept only as a backstop, at [`BACKSTOP_PAGES`], for when the disk falls
//! so far behind that the log would otherwise grow without bound.

use crate::store::StoreError;
use sqlx::sqlite::{SqliteConnectOptions, SqlitePool, SqlitePoolOptions};
use std::time::Duration;

/// How often the background connection folds the log into the database file.
pub const INTERVAL: Duration = Duration::from_millis(200);

/// Log size (pages of 4 KiB: 64 MiB) at which a commit checkpoints inline after all.
pub const BACKSTOP_PAGES: u32 = 16_384;

/// The writer's options: its inline checkpoint only at [`BACKSTOP_PAGES`].
pub(super) fn writer_options(options: SqliteConnectOptions) -> SqliteConnectOptions {
    options.pragma("wal_autocheckpoint", BACKSTOP_PAGES.to_string())
}

/// Opens the checkpoint connection and starts its loop, which ends when the returned
/// pool is closed.
///
/// # Errors
/// When the connection cannot be opened.
pub(super) async fn start(options: SqliteConnectOptions) -> Result<SqlitePool, StoreError> {
    let pool = SqlitePoolOptions::new()
        .max_connections(1)
        .connect_with(options)
        .await?;
    let looping = pool.clone();
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(INTERVAL);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            tick.tick().await;
            if looping.is_closed() {
                break;
            }
            if let Err(e) = sqlx::query("pragma wal_checkpoint(passive)")
                .execute(&looping)
                .await
            {
                if looping.is_closed() {
                    break;
                }
                tracing::warn!(error = %e, "background checkpoint failed; the next one retries");
            }
        }
    });
    Ok(pool)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::sqlite::Backend;

    use sqlx::Row;

    /// Rows of table `scratch` as the main file alone holds them (the log ignored).
    async fn rows_in_main_file(path: &std::path::Path) -> i64 {
        let options = SqliteConnectOptions::new()
            .filename(path)
            .immutable(true)
            .read_only(true);
        let pool = SqlitePoolOptions::new()
            .max_connections(1)
            .connect_with(options)
            .await
            .expect("open the main file");
        let n: i64 = sqlx::query("select count(*) from scratch")
            .fetch_one(&pool)
            .await
            .map_or(0, |row| row.get(0));
        pool.close().await;
        n
    }

    #[tokio::test]
    async fn commits_reach_the_database_file_without_an_inline_checkpoint() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("c.db");
        let store = Backend::open(path.to_str().expect("utf-8"))
            .await
            .expect("open");
        let backstop: i64 = sqlx::query("pragma wal_autocheckpoint")
            .fetch_one(&mut *store.write.acquire().await.unwrap())
            .await
            .expect("pragma")
            .get(0);
        assert_eq!(backstop, i64::from(BACKSTOP_PAGES));
        sqlx::query("create table scratch (x integer)")
            .execute(&mut *store.write.acquire().await.unwrap())
            .await
            .expect("create");
        for i in 0..3 {
            sqlx::query("insert into scratch (x) values (?)")
                .bind(i)
                .execute(&mut *store.write.acquire().await.unwrap())
                .await
                .expect("insert");
        }
        // Three small commits are far below the backstop: only the background connection
        // can have copied them into the file.
        let deadline = std::time::Instant::now() + Duration::from_secs(20);
        let mut seen = rows_in_main_file(&path).await;
        while seen < 3 && std::time::Instant::now() < deadline {
            tokio::time::sleep(INTERVAL).await;
            seen = rows_in_main_file(&path).await;
        }
        assert_eq!(seen, 3, "the background checkpoint never folded the log");
        store.close().await;
    }
}
