//! The host names a request may address the server by: a defence against DNS rebinding.
//!
//! A page on another site cannot read this server's answers, unless its own host name
//! is made to resolve to this server's address (DNS rebinding): the browser then sends the
//! attacker's name in `Host`. So a request is answered only when its `Host` (or, without
//! one, the authority of an absolute request target) is, with any port:
//!
//! - `localhost` (with or without a trailing dot);
//! - an IP address literal (`127.0.0.1`, `[::1]`, `192.168.1.20`): a browser sends one only
//!   for a page it loaded from that address, and an address cannot be rebound, so every
//!   address the machine answers on (its LAN address, a Docker port mapping) works without
//!   configuration;
//! - a name given to `serve --allowed-hosts` (env `QUARTERCAR_ALLOWED_HOSTS`, comma
//!   separated, compared without case and port), or anything when the list holds `*`.
//!
//! Other requests get `421 unknown_host`, whose detail names the flag. A request with no
//! host at all (HTTP/1.0) cannot come from a browser and is answered.

use super::error::ApiError;
use axum::extract::{Request, State};
use axum::http::{StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::net::{Ipv4Addr, Ipv6Addr};
use std::sync::Arc;

/// The flag that adds host names, as named in problems and errors.
pub const FLAG: &str = "--allowed-hosts";

/// The configured host names, lower case, without ports.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct AllowedHosts {
    names: Vec<String>,
    any: bool,
}

/// Why an `--allowed-hosts` entry is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{FLAG}: `{0}` is not a host name (give names like `lab-server` or \
     `quartercar.example.edu`, without scheme or path, separated by commas)"
)]
pub struct BadHost(pub String);

impl AllowedHosts {
    /// Host names from the flag's entries (each may itself hold commas); empty entries are
    /// skipped and `*` allows every host.
    ///
    /// # Errors
    /// An entry that is not a host name (a URL, a path, a space).
    pub fn new<S: AsRef<str>>(entries: &[S]) -> Result<Self, BadHost> {
        let mut hosts = Self::default();
        for entry in entries.iter().flat_map(|e| e.as_ref().split(',')) {
            let entry = entry.trim();
            if entry.is_empty() {
                continue;
            }
            if entry == "*" {
                hosts.any = true;
                continue;
            }
            let name = normalise(strip_port(entry));
            let valid = is_ip_literal(&name)
                || (!name.is_empty()
                    && name
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'.'));
            if !valid {
                return Err(BadHost(entry.to_string()));
            }
            hosts.names.push(name);
        }
        Ok(hosts)
    }

    /// Whether any name was configured (or `*`).
    #[must_use]
    pub fn has_names(&self) -> bool {
        self.any || !self.names.is_empty()
    }

    /// Whether a request naming `host` (a `Host` value, port included) is answered.
    #[must_use]
    pub fn allows(&self, host: &str) -> bool {
        if self.any {
            return true;
        }
        let name = normalise(strip_port(host.trim()));
        name == "localhost" || is_ip_literal(&name) || self.names.contains(&name)
    }
}

/// The host without its `:port` (an IPv6 literal keeps its brackets).
fn strip_port(host: &str) -> &str {
    if host.starts_with('[') {
        return match host.find(']') {
            Some(end) => &host[..=end],
            None => host,
        };
    }
    match host.rsplit_once(':') {
        Some((name, port)) if port.bytes().all(|b| b.is_ascii_digit()) => name,
        _ => host,
    }
}

/// Lower case, without the trailing dot of a fully qualified name.
fn normalise(name: &str) -> String {
    name.strip_suffix('.').unwrap_or(name).to_ascii_lowercase()
}

/// An IPv4 address in dotted form, or an IPv6 address in brackets.
fn is_ip_literal(name: &str) -> bool {
    if let Some(inner) = name.strip_prefix('[').and_then(|n| n.strip_suffix(']')) {
        return inner.parse::<Ipv6Addr>().is_ok();
    }
    name.parse::<Ipv4Addr>().is_ok()
}

/// Answers `421 unknown_host` to a request naming a host not allowed.
pub async fn check(
    State(hosts): State<Arc<AllowedHosts>>,
    request: Request,
    next: Next,
) -> Response {
    let named = match request.headers().get(header::HOST) {
        Some(value) => Some(String::from_utf8_lossy(value.as_bytes()).into_owned()),
        None => request.uri().authority().map(|a| a.as_str().to_string()),
    };
    match named {
        Some(host) if !hosts.allows(&host) => unknown_host(&host).into_response(),
        _ => next.run(request).await,
    }
}

/// The problem of a request naming `host`.
fn unknown_host(host: &str) -> ApiError {
    let shown: String = host.chars().take(100).collect();
    let name = normalise(strip_port(&shown));
    ApiError::new(
        StatusCode::MISDIRECTED_REQUEST,
        "unknown_host",
        "Unknown host",
        format!(
            "this server does not answer to the host name `{name}`: requests must name it \
             by localhost, an IP address, or a name it was started with; if `{name}` is \
             this server, start it with `{FLAG} {name}` (env QUARTERCAR_ALLOWED_HOSTS)"
        ),
    )
    .with("host", shown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_and_address_literals_need_no_configuration() {
        let none = AllowedHosts::default();
        for host in [
            "localhost",
            "LOCALHOST:8080",
            "localhost.",
            "127.0.0.1",
            "127.0.0.1:39211",
            "[::1]",
            "[::1]:8080",
            "192.168.1.20:8080",
            "[fe80::1]:80",
        ] {
            assert!(none.allows(host), "{host}");
        }
        for host in [
            "evil.example",
            "evil.example:8080",
            "localhost.evil.example",
            "127.0.0.1.evil.example",
            "::1",
            "[not-an-address]",
            "",
        ] {
            assert!(!none.allows(host), "{host}");
        }
    }

    #[test]
    fn configured_names_are_matched_without_case_port_or_trailing_dot() {
        let hosts = AllowedHosts::new(&["Lab-Server, quartercar.example.edu", "", "  "]).unwrap();
        assert!(hosts.has_names());
        assert!(hosts.allows("lab-server:8080"));
        assert!(hosts.allows("QUARTERCAR.example.edu."));
        assert!(!hosts.allows("example.edu"));
        assert!(!hosts.allows("lab-server.evil.example"));
        assert!(
            AllowedHosts::new(&["*"])
                .unwrap()
                .allows("anything.example")
        );
        assert!(!AllowedHosts::new::<&str>(&[]).unwrap().has_names());
    }

    #[test]
    fn entries_that_are_not_host_names_are_refused() {
        for bad in ["http://lab:8080", "lab/path", "two words", "lab:port"] {
            assert!(AllowedHosts::new(&[bad]).is_err(), "{bad}");
        }
        // A port is tolerated (and ignored): any port is accepted anyway.
        assert!(AllowedHosts::new(&["lab:8080"]).unwrap().allows("lab:9000"));
    }
}
