//! Logging set-up, to standard error. `RUST_LOG` picks the levels as comma-separated
//! `target=level` directives and one bare default level (`warn`,
//! `quartercar=debug,tower_http=info`); unset, everything logs at `info`. A value that is
//! not such a list is reported and `info` is used.

use tracing::level_filters::LevelFilter;
use tracing_subscriber::filter::Targets;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

/// The filter `RUST_LOG` (given as `directives`) asks for, or why it is not one.
fn filter(directives: Option<&str>) -> Result<Targets, String> {
    let default = Targets::new().with_default(LevelFilter::INFO);
    match directives.map(str::trim) {
        None | Some("") => Ok(default),
        Some(text) => text
            .parse::<Targets>()
            .map_err(|e| format!("RUST_LOG={text:?} is not a list of target=level: {e}")),
    }
}

/// Installs the global subscriber once; later calls do nothing.
pub fn init() {
    let (targets, problem) = match filter(std::env::var("RUST_LOG").ok().as_deref()) {
        Ok(t) => (t, None),
        Err(e) => (Targets::new().with_default(LevelFilter::INFO), Some(e)),
    };
    let installed = tracing_subscriber::registry()
        .with(tracing_subscriber::fmt::layer().with_writer(std::io::stderr))
        .with(targets)
        .try_init();
    if let (Ok(()), Some(problem)) = (installed, problem) {
        tracing::warn!("{problem}; logging at info");
    }
}

#[cfg(test)]
mod tests {
    use super::filter;
    use tracing::Level;

    #[test]
    fn rust_log_directives_set_levels_per_target() {
        let f = filter(Some("warn,quartercar=debug")).expect("valid");
        assert!(f.would_enable("quartercar::api", &Level::DEBUG));
        assert!(!f.would_enable("tower_http::trace", &Level::INFO));
        assert!(f.would_enable("tower_http::trace", &Level::WARN));
        let unset = filter(None).expect("default");
        assert!(unset.would_enable("sqlx", &Level::INFO));
        assert!(!unset.would_enable("sqlx", &Level::DEBUG));
        assert!(filter(Some("quartercar=loud")).is_err());
    }
}
