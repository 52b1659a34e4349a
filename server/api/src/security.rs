//! Who may drive the server, checked on every request before any handler runs
//! (docs/security.md has the threat model):
//!
//! * **Host**: a loopback-bound server answers only to loopback names (and the names added
//!   with `--allow-host`), so a page on another site cannot reach it by DNS rebinding.
//! * **Origin**: a request that changes something (POST, PUT, PATCH, DELETE) or opens a
//!   WebSocket, sent by a browser from another origin, is refused: another site's page
//!   cannot upload, delete, change parameters or join the stream (`--allow-origin` adds origins).
//! * **Token**: a server bound to a non-loopback address requires an access token (printed
//!   with the URL at start, or given with `--token`) as `Authorization: Bearer`, the
//!   `raybeat_token` cookie, or `?token=` once (the page load turns it into the cookie).
//!   `--public-view` lets anyone watch (GET, HEAD, the streams) while changes still need it.
//! * Every response carries `nosniff`, a Content-Security-Policy, no-referrer and frame denial.

use super::error::ApiError;
use super::AppState;
use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{Html, IntoResponse, Response};
use std::net::SocketAddr;

/// The cookie the page keeps the token in.
pub const TOKEN_COOKIE: &str = "raybeat_token";

/// The page's policy: its own scripts and connections only; inline styles (the page sets
/// element styles); media and images from itself, data: and blob: (the spectrum canvas).
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; media-src 'self' blob:; connect-src 'self'; worker-src 'self' blob:; object-src 'none'; base-uri 'none'; frame-ancestors 'none'; form-action 'self'";

/// Access settings (from `raybeat serve` flags).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Access {
    /// When set, every request must carry it (except watching, with `public_view`).
    pub token: Option<String>,
    /// Host names accepted besides the loopback names and the bound address; `*` accepts any.
    pub allowed_hosts: Vec<String>,
    /// Origins (`http://name:port`) accepted besides the request's own.
    pub allowed_origins: Vec<String>,
    /// Without the token, GET and HEAD are allowed (the page, lists, audio, the streams);
    /// changes still need it.
    pub public_view: bool,
    /// The address the server is bound to (its IP is an accepted host name).
    pub bind: SocketAddr,
}

impl Access {
    /// The defaults for a server bound to `bind`: on a loopback address no token; on any
    /// other address `token`, or a freshly generated one.
    pub fn for_addr(bind: SocketAddr, token: Option<String>) -> Access {
        let token = token.or_else(|| (!bind.ip().is_loopback()).then(generate_token));
        Access { token, allowed_hosts: Vec::new(), allowed_origins: Vec::new(), public_view: false, bind }
    }

    /// True when `host` (a Host header value, port included or not) may be served.
    pub fn host_allowed(&self, host: &str) -> bool {
        let name = host_name(host).to_ascii_lowercase();
        if self.allowed_hosts.iter().any(|h| h == "*" || h.eq_ignore_ascii_case(&name)) {
            return true;
        }
        let loopback = name == "localhost" || name.ends_with(".localhost") || name.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback());
        if loopback {
            return true;
        }
        if !self.bind.ip().is_loopback() {
            // Bound to the network: the names a LAN uses are not known in advance. The token
            // is the defence there (a rebinding page does not have the cookie), so without an
            // explicit --allow-host list any name is served.
            return self.allowed_hosts.is_empty() || name.parse::<std::net::IpAddr>().is_ok_and(|ip| ip == self.bind.ip());
        }
        false
    }

    /// True when `origin` is the request's own (`host`) or an allowed one.
    pub fn origin_allowed(&self, origin: &str, host: Option<&str>) -> bool {
        let origin = origin.trim_end_matches('/');
        if self.allowed_origins.iter().any(|o| o == "*" || o.trim_end_matches('/').eq_ignore_ascii_case(origin)) {
            return true;
        }
        let Some(host) = host else { return false };
        let own = |scheme: &str| origin.eq_ignore_ascii_case(&format!("{scheme}://{host}"));
        own("http") || own("https")
    }

    /// True when the request carries the token (or none is required).
    fn token_ok(&self, headers: &HeaderMap, query_token: Option<&str>) -> bool {
        let Some(token) = &self.token else { return true };
        let bearer = headers
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "))
            .map(str::trim);
        let cookie = cookie_value(headers, TOKEN_COOKIE);
        let found = [bearer, cookie.as_deref(), query_token].into_iter().flatten().any(|t| same_secret(t, token));
        found
    }
}

/// The host name of a Host header value (`name`, `name:port`, `[v6]:port`).
fn host_name(host: &str) -> &str {
    if let Some(rest) = host.strip_prefix('[') {
        return rest.split(']').next().unwrap_or(rest);
    }
    match host.rsplit_once(':') {
        Some((name, port)) if port.bytes().all(|b| b.is_ascii_digit()) => name,
        _ => host,
    }
}

/// Comparison whose time does not depend on where the strings first differ.
fn same_secret(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

fn cookie_value(headers: &HeaderMap, name: &str) -> Option<String> {
    headers.get_all(header::COOKIE).iter().filter_map(|v| v.to_str().ok()).flat_map(|v| v.split(';')).find_map(|kv| {
        let (k, v) = kv.trim().split_once('=')?;
        (k == name).then(|| v.to_string())
    })
}

fn query_param<'a>(query: Option<&'a str>, name: &str) -> Option<&'a str> {
    query?.split('&').find_map(|kv| kv.strip_prefix(name)?.strip_prefix('='))
}

/// 24 random bytes from the kernel, hex: an unguessable token.
pub fn generate_token() -> String {
    use std::io::Read;
    let mut b = [0u8; 24];
    // Linux always has /dev/urandom; without it the server would have no secret to give,
    // so starting is refused rather than using a guessable one.
    std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut b)).expect("reading /dev/urandom for the access token");
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// Whether the request was let through with the token (a session without it may watch but
/// not change parameters): put in the request's extensions by [`guard`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Authorized(pub bool);

fn changes_state(req: &Request) -> bool {
    let upgrade = req.headers().get(header::UPGRADE).and_then(|v| v.to_str().ok()).is_some_and(|v| v.eq_ignore_ascii_case("websocket"));
    upgrade || !matches!(*req.method(), Method::GET | Method::HEAD | Method::OPTIONS)
}

fn refuse(api: bool, status: StatusCode, code: &str, message: String) -> Response {
    if api {
        ApiError::new(status, code, message).into_response()
    } else {
        (status, Html(format!("<!doctype html><title>raybeat</title><h1>raybeat</h1><p>{message}</p>"))).into_response()
    }
}

/// The middleware: Host, Origin and token checks, then the handler, then the headers.
pub async fn guard(State(st): State<AppState>, mut req: Request, next: Next) -> Response {
    let access = &st.config.access;
    let api = req.uri().path().starts_with("/api");
    let host = req.headers().get(header::HOST).and_then(|v| v.to_str().ok()).map(str::to_string).or_else(|| req.uri().authority().map(|a| a.to_string()));
    // A browser always sends Host; a request without one is not a rebinding page.
    if let Some(h) = &host {
        if !access.host_allowed(h) {
            return refuse(api, StatusCode::FORBIDDEN, "forbidden_host", format!("this server does not answer to the host name '{}' (setting --allow-host)", super::error::clip(h)));
        }
    }
    if changes_state(&req) {
        if let Some(origin) = req.headers().get(header::ORIGIN) {
            let origin = origin.to_str().unwrap_or("");
            if !access.origin_allowed(origin, host.as_deref()) {
                return refuse(api, StatusCode::FORBIDDEN, "forbidden_origin", format!("requests from the origin '{}' may not change this server (setting --allow-origin)", super::error::clip(origin)));
            }
        }
    }
    let query_token = query_param(req.uri().query(), "token").map(str::to_string);
    let authorized = access.token_ok(req.headers(), query_token.as_deref());
    let read_only = matches!(*req.method(), Method::GET | Method::HEAD | Method::OPTIONS);
    if !authorized && !(access.public_view && read_only) {
        return refuse(api, StatusCode::UNAUTHORIZED, "unauthorized", "this server needs its access token: open the URL it printed at start (with ?token=…), or send Authorization: Bearer".into());
    }
    // A page opened with ?token= keeps it as a cookie and reloads without it in the address
    // bar (so it is not copied or sent as a referrer).
    let page_with_token = access.token.is_some() && authorized && !api && req.method() == Method::GET;
    if let (Some(t), true) = (&query_token, page_with_token) {
        let path = req.uri().path().to_string();
        let cookie = format!("{TOKEN_COOKIE}={t}; Path=/; HttpOnly; SameSite=Strict");
        let mut res = (StatusCode::SEE_OTHER, [(header::LOCATION, path)]).into_response();
        if let Ok(v) = HeaderValue::from_str(&cookie) {
            res.headers_mut().insert(header::SET_COOKIE, v);
        }
        return with_headers(res);
    }
    req.extensions_mut().insert(Authorized(authorized));
    with_headers(next.run(req).await)
}

fn with_headers(mut res: Response) -> Response {
    let h = res.headers_mut();
    h.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    h.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(CONTENT_SECURITY_POLICY));
    h.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    h.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loopback() -> Access {
        Access::for_addr("127.0.0.1:8080".parse().unwrap(), None)
    }

    #[test]
    fn a_loopback_server_answers_only_to_loopback_names() {
        let a = loopback();
        assert!(a.token.is_none());
        for ok in ["127.0.0.1:8080", "localhost:8080", "localhost", "[::1]:8080", "app.localhost:1"] {
            assert!(a.host_allowed(ok), "{ok}");
        }
        for bad in ["evil.example", "evil.example:8080", "192.168.1.5:8080", "127.0.0.1.evil.example"] {
            assert!(!a.host_allowed(bad), "{bad}");
        }
        let mut b = loopback();
        b.allowed_hosts.push("studio.lan".into());
        assert!(b.host_allowed("studio.lan:8080"));
    }

    #[test]
    fn a_network_server_gets_a_token_and_its_own_or_listed_origins() {
        let a = Access::for_addr("0.0.0.0:8080".parse().unwrap(), None);
        let t = a.token.clone().expect("a generated token");
        assert_eq!(t.len(), 48);
        assert_ne!(Access::for_addr("0.0.0.0:8080".parse().unwrap(), None).token, Some(t), "tokens are random");
        assert!(a.origin_allowed("http://192.168.1.5:8080", Some("192.168.1.5:8080")));
        assert!(!a.origin_allowed("http://evil.example", Some("192.168.1.5:8080")));
        assert!(!a.origin_allowed("null", Some("192.168.1.5:8080")));
        let mut b = a.clone();
        b.allowed_origins.push("http://evil.example".into());
        assert!(b.origin_allowed("http://evil.example/", None));
    }

    #[test]
    fn the_token_is_read_from_the_header_the_cookie_or_the_query() {
        let mut a = loopback();
        a.token = Some("s3cret".into());
        let mut h = HeaderMap::new();
        assert!(!a.token_ok(&h, None));
        assert!(a.token_ok(&h, Some("s3cret")));
        assert!(!a.token_ok(&h, Some("s3cre")));
        h.insert(header::COOKIE, HeaderValue::from_static("a=1; raybeat_token=s3cret"));
        assert!(a.token_ok(&h, None));
        let mut h = HeaderMap::new();
        h.insert(header::AUTHORIZATION, HeaderValue::from_static("Bearer s3cret"));
        assert!(a.token_ok(&h, None));
        assert_eq!(query_param(Some("x=1&token=abc"), "token"), Some("abc"));
    }
}
