//! The real binary as a child process: `serve` on a free loopback port, killed when the
//! handle is dropped, and what the kernel says of its memory.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

pub struct Server {
    pub child: Child,
    pub base: String,
}

/// A failing test must not leave its server running.
impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub fn start(db: &Path, workers: usize) -> Server {
    start_with(db, workers, &[])
}

/// Starts the binary on `db` with `workers` and the further flags `args`.
pub fn start_with(db: &Path, workers: usize, args: &[&str]) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(["serve", "--bind", "127.0.0.1:0", "--database"])
        .arg(db)
        .args(["--workers", &workers.to_string()])
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .expect("it prints its address");
    let base = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    assert!(base.starts_with("http://127.0.0.1:"), "{base}");
    Server { child, base }
}

impl Server {
    /// The resident set size of the server process now and at its peak [kB]
    /// (`VmRSS`, `VmHWM` of `/proc/PID/status`).
    pub fn rss_kb(&self) -> (u64, u64) {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id()))
            .expect("the server's /proc status is readable");
        let field = |name: &str| {
            status
                .lines()
                .find_map(|l| l.strip_prefix(name))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
                .unwrap_or_else(|| panic!("no {name} in /proc status"))
        };
        (field("VmRSS:"), field("VmHWM:"))
    }
}
