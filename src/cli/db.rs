//! `quartercar db backup PATH` and `quartercar db check`: an online, consistent copy of
//! the database (safe while the server runs), and a check for damage whose exit status
//! says whether it found any. `quartercar db copy --from A --to B`: every row of one
//! database into an empty other, between SQLite and PostgreSQL either way, verified.

use crate::store::{backup, check, copy_database, redacted};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct DbArgs {
    #[command(subcommand)]
    pub command: DbCommand,
    /// SQLite file path or sqlite:// URL of the database (backup, check; the source of a
    /// copy unless --from names one).
    #[arg(
        long,
        global = true,
        env = "QUARTERCAR_DATABASE",
        default_value = "./quartercar.db"
    )]
    pub database: String,
}

#[derive(Debug, clap::Subcommand)]
pub enum DbCommand {
    /// Write a consistent copy of the database to PATH (never over an existing file); the
    /// server may keep serving meanwhile.
    Backup {
        /// Where the copy goes.
        path: PathBuf,
    },
    /// Check the database's structure and references; exit status 1 on any problem.
    Check,
    /// Copy every row (runs, uploads with their original bytes, accounts, token and
    /// session hashes, jobs, audit) into an empty database, SQLite or PostgreSQL, and
    /// verify row counts and checksums before committing. The source may keep serving.
    Copy {
        /// The database copied: a SQLite path, sqlite:// or postgres:// URL (default:
        /// --database).
        #[arg(long)]
        from: Option<String>,
        /// The empty database written: a SQLite path, sqlite:// or postgres:// URL.
        #[arg(long)]
        to: String,
    },
}

pub(super) async fn run(args: &DbArgs) -> anyhow::Result<()> {
    let database = &args.database;
    match &args.command {
        DbCommand::Backup { path } => {
            backup(database, path)
                .await
                .map_err(|e| anyhow::anyhow!("backup of {database}: {e}"))?;
            eprintln!("quartercar: {database} copied to {}", path.display());
            Ok(())
        }
        DbCommand::Check => {
            let problems = check(database)
                .await
                .map_err(|e| anyhow::anyhow!("check of {database}: {e}"))?;
            if problems.is_empty() {
                println!("{database}: ok");
                return Ok(());
            }
            for problem in &problems {
                eprintln!("{database}: {problem}");
            }
            anyhow::bail!("{database}: {} problems found", problems.len())
        }
        DbCommand::Copy { from, to } => {
            let from = from.as_deref().unwrap_or(database);
            let tables = copy_database(from, to).await.map_err(|e| {
                anyhow::anyhow!("copy of {} to {}: {e}", redacted(from), redacted(to))
            })?;
            for (table, sum) in &tables {
                println!("{table}\t{} rows\tsha256 {}", sum.rows, sum.sha256);
            }
            let rows: usize = tables.iter().map(|(_, s)| s.rows).sum();
            eprintln!(
                "quartercar: {rows} rows of {} tables copied from {} to {} and verified",
                tables.len(),
                redacted(from),
                redacted(to)
            );
            Ok(())
        }
    }
}
