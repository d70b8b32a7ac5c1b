//! `quartercar db backup PATH` and `quartercar db check`: an online, consistent copy of
//! the database (safe while the server runs), and a check for damage whose exit status
//! says whether it found any.

use crate::store::{backup, check};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct DbArgs {
    #[command(subcommand)]
    pub command: DbCommand,
    /// SQLite file path or sqlite:// URL of the database.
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
    }
}
