//! The accept loop: HTTP/1.1 connections with a header-read timeout, an idle timeout and a
//! connection limit (docs/server.md has the numbers). axum's own `serve` has none of these,
//! so one slow client per file descriptor could hold the server (slowloris).
//!
//! * A connection must finish its request headers within `header_read_timeout`.
//! * A connection on which nothing is read or written for `idle_timeout` is closed (the
//!   WebSocket sessions ping every [`super::ws::PING_EVERY`], so a live page never is).
//! * At most `max_connections` are open. At the limit, the oldest connection that has not
//!   yet sent a whole request is closed to make room (a slowloris attacker's, never a
//!   page's); when every connection has, the new one is closed at once.

use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use std::collections::BTreeMap;
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use futures_util::task::AtomicWaker;
use std::sync::{Arc, Mutex, Weak};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tower::ServiceExt;

/// Connection timeouts and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetLimits {
    pub header_read_timeout: Duration,
    pub idle_timeout: Duration,
    pub max_connections: usize,
}

impl Default for NetLimits {
    fn default() -> Self {
        NetLimits { header_read_timeout: Duration::from_secs(10), idle_timeout: Duration::from_secs(60), max_connections: 4096 }
    }
}

/// Raises the soft open-file limit to the hard one (Debian's soft default of 1024 is below
/// what `max_connections` plus the server's own files may need). Returns the new soft limit.
pub fn raise_open_file_limit() -> Option<u64> {
    use rustix::process::{getrlimit, setrlimit, Resource};
    let mut l = getrlimit(Resource::Nofile);
    if let (Some(cur), Some(max)) = (l.current, l.maximum) {
        if cur < max {
            l.current = Some(max);
            let _ = setrlimit(Resource::Nofile, l);
        }
    }
    getrlimit(Resource::Nofile).current
}

/// What a connection's socket, its watchdog and the registry share.
struct ConnShared {
    id: u64,
    epoch: Instant,
    /// Milliseconds after `epoch` when a byte last moved either way.
    last: AtomicU64,
    /// Set once the connection has sent a whole request (its handler ran).
    requested: AtomicBool,
    killed: AtomicBool,
    read_waker: AtomicWaker,
    write_waker: AtomicWaker,
    registry: Weak<Registry>,
}

impl ConnShared {
    fn touch(&self) {
        self.last.store(self.epoch.elapsed().as_millis() as u64, Ordering::Relaxed);
    }
    fn quiet(&self) -> Duration {
        self.epoch.elapsed().saturating_sub(Duration::from_millis(self.last.load(Ordering::Relaxed)))
    }
    /// Makes every further read and write fail, so whoever owns the socket (hyper, or a
    /// WebSocket session after the upgrade) drops it.
    fn kill(&self) {
        self.killed.store(true, Ordering::Relaxed);
        self.read_waker.wake();
        self.write_waker.wake();
    }
    fn aborted() -> std::io::Error {
        std::io::Error::new(std::io::ErrorKind::ConnectionAborted, "closed by the server (idle, or room for another connection)")
    }
}

/// A socket that notes when it last moved a byte, can be closed from outside, and leaves
/// the registry when dropped (after an upgrade, the WebSocket session owns it).
struct Watched<T> {
    inner: T,
    shared: Arc<ConnShared>,
}

impl<T> Drop for Watched<T> {
    fn drop(&mut self) {
        if let Some(r) = self.shared.registry.upgrade() {
            r.leave(self.shared.id);
        }
    }
}

impl<T: AsyncRead + Unpin> AsyncRead for Watched<T> {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<std::io::Result<()>> {
        self.shared.read_waker.register(cx.waker());
        if self.shared.killed.load(Ordering::Relaxed) {
            return Poll::Ready(Err(ConnShared::aborted()));
        }
        let before = buf.filled().len();
        let r = Pin::new(&mut self.inner).poll_read(cx, buf);
        if buf.filled().len() > before {
            self.shared.touch();
        }
        r
    }
}

impl<T: AsyncWrite + Unpin> AsyncWrite for Watched<T> {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, data: &[u8]) -> Poll<std::io::Result<usize>> {
        self.shared.write_waker.register(cx.waker());
        if self.shared.killed.load(Ordering::Relaxed) {
            return Poll::Ready(Err(ConnShared::aborted()));
        }
        let r = Pin::new(&mut self.inner).poll_write(cx, data);
        if matches!(r, Poll::Ready(Ok(n)) if n > 0) {
            self.shared.touch();
        }
        r
    }
    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_flush(cx)
    }
    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

/// The open connections (HTTP and upgraded), oldest first (ids increase).
#[derive(Default)]
struct Registry {
    conns: Mutex<BTreeMap<u64, Weak<ConnShared>>>,
    next: AtomicU64,
}

impl Registry {
    /// Registers a new connection, making room at the limit; None when there is none.
    fn admit(self: &Arc<Self>, max: usize) -> Option<Arc<ConnShared>> {
        let mut conns = self.conns.lock().ok()?;
        if conns.len() >= max {
            let victim = conns.iter().find_map(|(id, c)| c.upgrade().filter(|c| !c.requested.load(Ordering::Relaxed)).map(|c| (*id, c)));
            let (vid, v) = victim?;
            conns.remove(&vid);
            v.kill();
        }
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        let shared = Arc::new(ConnShared {
            id,
            epoch: Instant::now(),
            last: AtomicU64::new(0),
            requested: AtomicBool::new(false),
            killed: AtomicBool::new(false),
            read_waker: AtomicWaker::new(),
            write_waker: AtomicWaker::new(),
            registry: Arc::downgrade(self),
        });
        conns.insert(id, Arc::downgrade(&shared));
        Some(shared)
    }

    fn leave(&self, id: u64) {
        if let Ok(mut c) = self.conns.lock() {
            c.remove(&id);
        }
    }

    fn len(&self) -> usize {
        self.conns.lock().map(|c| c.len()).unwrap_or(0)
    }
}

/// The connection limit actually used: the setting, kept below the open-file limit (with
/// room for the server's own files, pipes and the Verilator models).
pub fn effective_max_connections(setting: usize) -> usize {
    let files = raise_open_file_limit().unwrap_or(1024) as usize;
    setting.min(files.saturating_sub(128).max(16))
}

/// Serves `app` on `listener` until `shutdown` completes, then lets open requests finish
/// for a moment (WebSocket sessions end with the server).
pub async fn serve(listener: tokio::net::TcpListener, app: Router, limits: NetLimits, shutdown: impl Future<Output = ()> + Send + 'static) -> std::io::Result<()> {
    let registry = Arc::new(Registry::default());
    let max = effective_max_connections(limits.max_connections);
    // Told to every connection task at shutdown: finish the request in flight, then close.
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    let mut shutdown = std::pin::pin!(shutdown);
    loop {
        let (stream, _peer) = tokio::select! {
            r = listener.accept() => match r {
                Ok(s) => s,
                Err(e) => {
                    // Out of file descriptors (EMFILE) or a connection reset before accept:
                    // wait a little and go on; the listener is still good.
                    tracing::warn!("accept failed: {e}");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            _ = &mut shutdown => break,
        };
        let Some(shared) = registry.admit(max) else {
            tracing::debug!("connection limit {max} reached ({} open): refused", registry.len());
            drop(stream); // at the limit with nothing to evict: refuse by closing
            continue;
        };
        // Frames are small writes at 60 Hz: without TCP_NODELAY, Nagle's algorithm holds a
        // frame until the previous one is acknowledged (tens of ms with delayed ACKs).
        let _ = stream.set_nodelay(true);
        let io = TokioIo::new(Watched { inner: stream, shared: shared.clone() });
        let app = app.clone();
        let marker = shared.clone();
        let service = hyper::service::service_fn(move |req: hyper::Request<hyper::body::Incoming>| {
            marker.requested.store(true, Ordering::Relaxed);
            app.clone().oneshot(req.map(axum::body::Body::new))
        });
        let conn = hyper::server::conn::http1::Builder::new()
            .timer(TokioTimer::new())
            .header_read_timeout(limits.header_read_timeout)
            .serve_connection(io, service)
            .with_upgrades();
        let mut stop = stop_rx.clone();
        tokio::spawn(async move {
            let mut conn = std::pin::pin!(conn);
            tokio::select! {
                _ = conn.as_mut() => {}
                _ = async { let _ = stop.wait_for(|s| *s).await; } => {
                    conn.as_mut().graceful_shutdown();
                    let _ = tokio::time::timeout(Duration::from_secs(2), conn).await;
                }
            }
        });
        // The watchdog holds the connection weakly and ends with it.
        let watch = Arc::downgrade(&shared);
        drop(shared);
        let idle = limits.idle_timeout;
        tokio::spawn(async move {
            loop {
                let Some(c) = watch.upgrade() else { return };
                let quiet = c.quiet();
                if quiet >= idle {
                    return c.kill();
                }
                drop(c);
                tokio::time::sleep(idle - quiet).await;
            }
        });
    }
    drop(listener);
    let _ = stop_tx.send(true);
    let deadline = Instant::now() + Duration::from_secs(2);
    while registry.len() > 0 && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_the_limit_the_oldest_connection_without_a_request_makes_room() {
        let r = Arc::new(Registry::default());
        let a = r.admit(2).unwrap();
        let b = r.admit(2).unwrap();
        a.requested.store(true, Ordering::Relaxed); // a is a page; b only ever sent part of a header
        let c = r.admit(2).expect("b makes room");
        let ids: Vec<u64> = r.conns.lock().unwrap().keys().copied().collect();
        assert_eq!(ids, vec![a.id, c.id]);
        assert!(b.killed.load(Ordering::Relaxed), "b's socket now fails, so its owner drops it");
        c.requested.store(true, Ordering::Relaxed);
        assert!(r.admit(2).is_none(), "every connection has sent a request: the new one is refused");
        r.leave(a.id);
        assert!(r.admit(2).is_some());
    }
}
