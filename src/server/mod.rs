//! Serving the application over HTTP/1.1: accepting connections within a cap, guarding
//! each one's request heads, and stopping in bounded time.
//!
//! `axum::serve` has no header timeout (hyper's needs a timer it does not set), no
//! connection cap and no way to stop connections at a deadline, and hyper answers the
//! request heads it refuses (414, 431, 400) with empty bodies. So the server accepts
//! connections itself and serves each with hyper's HTTP/1 connection directly:
//!
//! - at most [`ConnectionLimits::max_connections`] connections are served at once; the
//!   next client waits in the listen backlog until one ends;
//! - every connection's bytes pass through a [`guard`], which times request heads (from
//!   their first byte, [`ConnectionLimits::header_timeout`]) and kept-alive connections
//!   waiting for their next request ([`ConnectionLimits::idle_timeout`]), refuses heads
//!   over the size limits, and answers those refusals, and hyper's own, as problem
//!   documents;
//! - request bodies and handlers are timed by the router (see [`crate::api::router`]);
//! - [`Stage::Draining`] stops accepting and asks every connection to close once its
//!   request is answered (idle ones close at once); [`Stage::Closing`] drops every
//!   connection still open, answered or not.
//!
//! Durations are [`Duration`]s (whole seconds on the command line); sizes are bytes.

mod guard;
mod reply;

use axum::Router;
use axum::extract::ConnectInfo;
use hyper::body::Incoming;
use hyper_util::rt::TokioIo;
use std::convert::Infallible;
use std::future::Future;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore, watch};
use tokio::task::JoinSet;
use tower::ServiceExt;

/// Default most connections served at once.
pub const DEFAULT_MAX_CONNECTIONS: usize = 512;
/// Default time a client has to send a request's line and headers, from its first byte.
pub const DEFAULT_HEADER_TIMEOUT: Duration = Duration::from_secs(10);
/// Default longest pause between two pieces of a request body.
pub const DEFAULT_BODY_TIMEOUT: Duration = Duration::from_secs(30);
/// Default time a kept-alive connection may wait for its next request.
pub const DEFAULT_IDLE_TIMEOUT: Duration = Duration::from_secs(60);
/// Default largest request line and headers [bytes].
pub const DEFAULT_MAX_HEADER_BYTES: usize = 64 << 10;
/// The smallest header limit accepted [bytes].
pub const MIN_HEADER_BYTES: usize = 8 << 10;
/// Longest request line [bytes] (smaller when the header limit is): far below hyper's
/// own 64 KiB limit on the target, so the guard answers first.
pub const MAX_REQUEST_LINE_BYTES: usize = 16 << 10;
/// Most header fields of a request (hyper's own limit, which the guard answers first).
pub const MAX_HEADERS: usize = 100;
/// Longest the server spends finishing a refused connection: sending its problem and
/// reading what the client still sends, so closing does not reset the answer away.
pub const LINGER: Duration = Duration::from_secs(2);

/// Connection-level limits and timeouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConnectionLimits {
    pub max_connections: usize,
    pub header_timeout: Duration,
    pub body_timeout: Duration,
    pub idle_timeout: Duration,
    pub max_header_bytes: usize,
}

impl Default for ConnectionLimits {
    fn default() -> Self {
        Self {
            max_connections: DEFAULT_MAX_CONNECTIONS,
            header_timeout: DEFAULT_HEADER_TIMEOUT,
            body_timeout: DEFAULT_BODY_TIMEOUT,
            idle_timeout: DEFAULT_IDLE_TIMEOUT,
            max_header_bytes: DEFAULT_MAX_HEADER_BYTES,
        }
    }
}

impl ConnectionLimits {
    /// Longest request line [bytes].
    #[must_use]
    pub fn max_request_line_bytes(&self) -> usize {
        MAX_REQUEST_LINE_BYTES.min(self.max_header_bytes)
    }
}

/// What the server's connections are asked to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Serving,
    /// Accept nothing more; close each connection once its request is answered.
    Draining,
    /// Drop every connection still open.
    Closing,
}

/// hyper's read buffer [bytes]: its default, or room for the largest head the guard lets
/// through, so hyper never refuses a head the guard accepted.
fn read_buffer_bytes(limits: &ConnectionLimits) -> usize {
    const HYPER_DEFAULT: usize = 8192 + 4096 * 100;
    HYPER_DEFAULT.max(limits.max_header_bytes + (16 << 10))
}

/// Serves `router` on `listener` until `stage` leaves [`Stage::Serving`], then until
/// every connection has closed, or until [`Stage::Closing`] drops the rest.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    limits: ConnectionLimits,
    mut stage: watch::Receiver<Stage>,
) {
    let slots = Arc::new(Semaphore::new(limits.max_connections.max(1)));
    let mut connections = JoinSet::new();
    loop {
        let accepted = tokio::select! {
            biased;
            () = until(&mut stage, |s| s != Stage::Serving) => break,
            accepted = accept(&listener, &slots) => accepted,
        };
        while connections.try_join_next().is_some() {}
        let Some((stream, peer, slot)) = accepted else {
            continue;
        };
        connections.spawn(connection(
            stream,
            peer,
            router.clone(),
            limits,
            stage.clone(),
            slot,
        ));
    }
    drop(listener);
    let open = connections.len();
    if open > 0 {
        tracing::info!(open, "waiting for open connections to finish");
    }
    tokio::select! {
        () = async { while connections.join_next().await.is_some() {} } => {}
        () = until(&mut stage, |s| s == Stage::Closing) => {
            let dropped = connections.len();
            if dropped > 0 {
                tracing::warn!(dropped, "closing connections still open at the deadline");
            }
            connections.shutdown().await;
        }
    }
}

/// Resolves once the stage satisfies `reached` (or the server is gone).
async fn until(stage: &mut watch::Receiver<Stage>, reached: impl Fn(Stage) -> bool) {
    let _ = stage.wait_for(|s| reached(*s)).await;
}

/// Waits for a free slot, then for a client. `None` after an accept error (logged; a
/// short pause keeps a full file table from spinning the loop).
async fn accept(
    listener: &TcpListener,
    slots: &Arc<Semaphore>,
) -> Option<(TcpStream, SocketAddr, OwnedSemaphorePermit)> {
    let slot = slots.clone().acquire_owned().await.ok()?;
    match listener.accept().await {
        Ok((stream, peer)) => Some((stream, peer, slot)),
        Err(e) => {
            tracing::warn!(error = %e, "cannot accept a connection");
            tokio::time::sleep(Duration::from_millis(100)).await;
            None
        }
    }
}

/// Serves one connection until it ends, closing it gracefully once the server drains.
/// Holding `_slot` keeps its place in the connection cap.
async fn connection(
    stream: TcpStream,
    peer: SocketAddr,
    router: Router,
    limits: ConnectionLimits,
    mut stage: watch::Receiver<Stage>,
    _slot: OwnedSemaphorePermit,
) {
    let _ = stream.set_nodelay(true);
    let io = TokioIo::new(guard::Guard::new(stream, &limits));
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        // The guard times heads; hyper's own timer would also close idle connections.
        .header_read_timeout(None)
        .max_buf_size(read_buffer_bytes(&limits));
    let conn = builder.serve_connection(io, PeerService { router, peer });
    let mut conn = std::pin::pin!(conn);
    let mut draining = false;
    loop {
        tokio::select! {
            served = conn.as_mut() => {
                if let Err(e) = served {
                    tracing::debug!(%peer, error = %e, "connection ended with an error");
                }
                return;
            }
            () = until(&mut stage, |s| s != Stage::Serving), if !draining => {
                draining = true;
                conn.as_mut().graceful_shutdown();
            }
        }
    }
}

/// The router as one connection's hyper service, giving handlers the peer's address
/// (`ConnectInfo<SocketAddr>`, as `axum::serve` does).
#[derive(Clone)]
struct PeerService {
    router: Router,
    peer: SocketAddr,
}

impl hyper::service::Service<hyper::Request<Incoming>> for PeerService {
    type Response = axum::response::Response;
    type Error = Infallible;
    type Future = Pin<Box<dyn Future<Output = Result<Self::Response, Infallible>> + Send>>;

    fn call(&self, mut request: hyper::Request<Incoming>) -> Self::Future {
        request.extensions_mut().insert(ConnectInfo(self.peer));
        let router = self.router.clone();
        Box::pin(router.oneshot(request.map(axum::body::Body::new)))
    }
}
