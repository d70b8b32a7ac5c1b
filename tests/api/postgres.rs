//! A PostgreSQL server for the tests: the one `QUARTERCAR_TEST_POSTGRES` names (a URL of
//! a running server whose user may create databases), else a throwaway cluster started
//! once per test binary in a temporary folder (run as the `postgres` user when the tests
//! run as root, since `initdb` refuses root), stopped by a watchdog when the test process
//! ends. Each test gets a database of its own.
//!
//! `QUARTERCAR_TEST_BACKEND=postgres` runs the API suite on PostgreSQL (see
//! [`crate::helpers::spawn_app_with`]).

use std::os::unix::fs::chown;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Whether the API suite runs on PostgreSQL.
pub fn selected() -> bool {
    std::env::var("QUARTERCAR_TEST_BACKEND").is_ok_and(|b| b == "postgres")
}

/// The URL of the server's maintenance database, or why there is no server.
pub fn server() -> Result<&'static str, &'static str> {
    static SERVER: OnceLock<Result<String, String>> = OnceLock::new();
    SERVER
        .get_or_init(|| match std::env::var("QUARTERCAR_TEST_POSTGRES") {
            Ok(url) => Ok(url),
            Err(_) => start_cluster(),
        })
        .as_deref()
        .map_err(String::as_str)
}

/// A fresh, empty database on the server; its URL.
///
/// # Panics
/// When there is no server or the database cannot be created.
pub async fn fresh_database() -> String {
    let base = server().unwrap_or_else(|why| panic!("no PostgreSQL server: {why}"));
    database_on(base).await
}

/// A fresh, empty database on the server whose maintenance database `base` names; its URL.
///
/// # Panics
/// When the database cannot be created.
pub async fn database_on(base: &str) -> String {
    let name = format!("qc_{}", uuid::Uuid::new_v4().simple());
    // A cluster just started may still refuse connections for a moment.
    let deadline = Instant::now() + Duration::from_secs(30);
    let admin = loop {
        match sqlx::PgPool::connect(base).await {
            Ok(pool) => break pool,
            Err(e) if Instant::now() > deadline => panic!("connect to PostgreSQL: {e}"),
            Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
        }
    };
    sqlx::query(&format!("create database {name}"))
        .execute(&admin)
        .await
        .expect("create a test database");
    admin.close().await;
    let mut url = reqwest::Url::parse(base).expect("a URL");
    url.set_path(&format!("/{name}"));
    url.to_string()
}

/// The folder of PostgreSQL's programs: on `PATH`, else Debian's newest.
fn bin_dir() -> Option<PathBuf> {
    if Command::new("initdb").arg("--version").output().is_ok() {
        return Some(PathBuf::new());
    }
    let mut versions: Vec<PathBuf> = std::fs::read_dir("/usr/lib/postgresql")
        .ok()?
        .filter_map(|e| Some(e.ok()?.path().join("bin")))
        .filter(|bin| bin.join("initdb").exists())
        .collect();
    versions.sort();
    versions.pop()
}

/// `program` with `args`, as the `postgres` user when running as root.
fn as_server_user(program: &Path, args: &[&str]) -> Command {
    if is_root() {
        let mut c = Command::new("runuser");
        c.args(["-u", "postgres", "--"]).arg(program).args(args);
        c
    } else {
        let mut c = Command::new(program);
        c.args(args);
        c
    }
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.trim_ascii() == b"0")
}

/// Starts the shared cluster; its URL.
fn start_cluster() -> Result<String, String> {
    Cluster::start().map(|c| c.url("postgres"))
}

/// A throwaway cluster listening only on a Unix socket in a temporary folder, which a test
/// may stop and start again; a watchdog stops it and removes the folder once the test
/// process is gone (looked up in /proc: the server's user may not signal it).
pub struct Cluster {
    bin: PathBuf,
    dir: PathBuf,
}

impl Cluster {
    /// Creates and starts a cluster.
    pub fn start() -> Result<Self, String> {
        let bin = bin_dir().ok_or("PostgreSQL is not installed (no initdb)")?;
        let dir = tempfile::Builder::new()
            .prefix("quartercar-pg-")
            .tempdir()
            .map_err(|e| e.to_string())?
            .keep();
        if is_root() {
            let uid = Command::new("id")
                .args(["-u", "postgres"])
                .output()
                .map_err(|e| e.to_string())?;
            let uid: u32 = String::from_utf8_lossy(&uid.stdout)
                .trim()
                .parse()
                .map_err(|_| "no user postgres to run the cluster as".to_string())?;
            chown(&dir, Some(uid), None).map_err(|e| e.to_string())?;
        }
        let cluster = Self { bin, dir };
        let init = as_server_user(
            &cluster.bin.join("initdb"),
            &[
                "-D",
                &cluster.data(),
                "-A",
                "trust",
                "-U",
                "postgres",
                "--no-sync",
            ],
        )
        .output()
        .map_err(|e| format!("initdb: {e}"))?;
        if !init.status.success() {
            return Err(format!(
                "initdb failed: {}",
                String::from_utf8_lossy(&init.stderr)
            ));
        }
        cluster.start_again()?;
        let script = format!(
            "while [ -d /proc/{} ]; do sleep 1; done; {} -D {} -m immediate stop; rm -rf {}",
            std::process::id(),
            cluster.bin.join("pg_ctl").display(),
            cluster.data(),
            cluster.dir.display()
        );
        as_server_user(Path::new("sh"), &["-c", &script])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .map_err(|e| format!("start the watchdog: {e}"))?;
        Ok(cluster)
    }

    fn data(&self) -> String {
        self.dir.join("data").display().to_string()
    }

    /// The URL of `database` on this cluster.
    pub fn url(&self, database: &str) -> String {
        format!(
            "postgres://postgres@localhost/{database}?host={}",
            self.dir.display()
        )
    }

    fn pg_ctl(&self, args: &[&str]) -> Result<(), String> {
        let data = self.data();
        let mut all = vec!["-D", data.as_str()];
        all.extend_from_slice(args);
        let out = as_server_user(&self.bin.join("pg_ctl"), &all)
            .output()
            .map_err(|e| format!("pg_ctl: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "pg_ctl {args:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            ))
        }
    }

    /// Starts the server (again) and waits until it accepts connections.
    pub fn start_again(&self) -> Result<(), String> {
        let log = self.dir.join("log").display().to_string();
        let options = format!(
            "-k {} -c listen_addresses= -c fsync=off -c synchronous_commit=off \
             -c max_connections=300",
            self.dir.display()
        );
        self.pg_ctl(&["-l", &log, "-w", "-t", "60", "-o", &options, "start"])
    }

    /// Stops the server the way an operator's restart does: active connections are
    /// closed, and it shuts down cleanly.
    pub fn stop(&self) -> Result<(), String> {
        self.pg_ctl(&["-m", "fast", "-w", "-t", "60", "stop"])
    }
}
