//! The HTTP server and its routes: `/` (the page), `/app.js`, `/app.css` and `/ws` (the
//! WebSocket, [`crate::session`]). Nothing else is served: every response is generated or
//! embedded in the binary, never read from a path a URDF names.
//!
//! Checks on every request: the `Host` header must name this server (`IP:PORT` it is bound
//! to, or `localhost:PORT` when bound to loopback; any host when bound to an unspecified
//! address such as `0.0.0.0`), which keeps DNS-rebinding pages out; a WebSocket `Origin`, when
//! present (browsers always send one), must be `http://` followed by that same `Host`.
//! Clients that are not browsers send no `Origin` and are accepted. A request with more than
//! one `Host` header is refused (RFC 9112 says so; a foreign second one must not slip past the
//! first), and so is an absolute-form target (`GET http://other/ HTTP/1.1`) whose authority is
//! not this server's `Host`.
//!
//! Bounds on every connection ([`ServerLimits`], docs/view.md): at most `max_connections` open
//! at once (more are answered `503` and closed at once, so a flood cannot exhaust descriptors);
//! `header_timeout` to send a request's headers, which is also how long a kept-alive connection
//! may sit idle between requests; 64 KiB of headers. The page's WebSocket is pinged and closed
//! when nothing arrives for `ws_idle_timeout`, or when a message waits `ws_send_timeout` to be
//! taken ([`crate::session`]), so a client that connects and goes silent gives the one-page
//! slot up.

use crate::backend::Backend;
use crate::error::{Result, ViewError};
use crate::protocol as p;
use crate::state::ViewState;
use armlab::Model;
use armlab_robot::spec::TransportSpec;
use axum::extract::ws::WebSocketUpgrade;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use std::future::Future;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

const INDEX_HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");
const APP_CSS: &str = include_str!("page/app.css");
/// The page loads only its own script and style, and talks only to this server.
const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; \
                   connect-src 'self'; img-src 'self' data: blob:; base-uri 'none'; \
                   form-action 'none'; frame-ancestors 'none'";

/// How to serve.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// Address to bind (default 127.0.0.1, loopback only).
    pub host: IpAddr,
    /// TCP port (0 picks a free one).
    pub port: u16,
    /// The robot's name shown in the page: a built-in name or a URDF's file name, never a
    /// path.
    pub label: String,
    /// The marker body (default: the last body).
    pub marker_body: Option<String>,
    /// The arm to show live, if any.
    pub backend: Option<TransportSpec>,
    /// Whether the page may move the arm.
    pub allow_motion: bool,
    /// The bounds every connection is held to.
    pub limits: ServerLimits,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            host: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: 8080,
            label: "robot".into(),
            marker_body: None,
            backend: None,
            allow_motion: false,
            limits: ServerLimits::default(),
        }
    }
}

/// The bounds every connection to the viewer is held to (defaults in brackets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServerLimits {
    /// Time a client has to send a request's headers, also the longest a kept-alive
    /// connection may wait for its next request [10 s].
    pub header_timeout: Duration,
    /// Most connections open at once [64]; more are answered `503` and closed.
    pub max_connections: usize,
    /// The page's WebSocket is closed when nothing (no message, no pong) arrives for this
    /// long; the server pings it every third of it [30 s]. Browsers answer pings on their own.
    pub ws_idle_timeout: Duration,
    /// Longest a message to the page may wait to be taken before the WebSocket is closed [10 s].
    pub ws_send_timeout: Duration,
}

impl Default for ServerLimits {
    fn default() -> Self {
        ServerLimits {
            header_timeout: Duration::from_secs(10),
            max_connections: 64,
            ws_idle_timeout: Duration::from_secs(30),
            ws_send_timeout: Duration::from_secs(10),
        }
    }
}

/// The most header bytes a request may have (hyper's read buffer).
pub const MAX_HEADER_BYTES: usize = 64 * 1024;

/// What the routes share.
#[derive(Debug)]
pub struct App {
    pub(crate) state: Mutex<ViewState>,
    pub(crate) scene: Vec<u8>,
    pub(crate) backend: Option<Backend>,
    pub(crate) page_open: AtomicBool,
    pub(crate) limits: ServerLimits,
    addr: SocketAddr,
}

/// A bound, not yet serving, viewer.
#[derive(Debug)]
pub struct Viewer {
    listener: tokio::net::TcpListener,
    app: Arc<App>,
}

impl Viewer {
    /// Builds the scene and state and binds the port (`opts.port` 0 picks a free one). Needs a
    /// Tokio runtime. The backend, if any, starts connecting now.
    pub async fn bind(model: Model, opts: ViewOptions) -> Result<Viewer> {
        let model = Arc::new(model);
        if opts.backend.is_some() && model.nq() != armlab::robots::MOVER6_NUM_JOINTS {
            return Err(ViewError::Unavailable(format!(
                "--backend drives the Mover6's {} joints; robot '{}' has {}",
                armlab::robots::MOVER6_NUM_JOINTS,
                opts.label,
                model.nq()
            )));
        }
        let state = ViewState::new(
            model.clone(),
            opts.label.clone(),
            opts.marker_body.as_deref(),
        )?;
        let scene = crate::scene::encode(&crate::scene::visual_meshes(&model));
        let listener = tokio::net::TcpListener::bind((opts.host, opts.port))
            .await
            .map_err(|source| ViewError::Io {
                what: format!("binding {}", SocketAddr::new(opts.host, opts.port)),
                source,
            })?;
        let addr = listener.local_addr().map_err(|source| ViewError::Io {
            what: "reading the bound address".into(),
            source,
        })?;
        let backend = opts
            .backend
            .map(|spec| Backend::start(spec, opts.allow_motion));
        Ok(Viewer {
            listener,
            app: Arc::new(App {
                state: Mutex::new(state),
                scene,
                backend,
                page_open: AtomicBool::new(false),
                limits: opts.limits,
                addr,
            }),
        })
    }

    /// The bound address.
    pub fn local_addr(&self) -> SocketAddr {
        self.app.addr
    }

    /// The page's URL, `http://IP:PORT/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.app.addr)
    }

    /// Serves until `shutdown` completes: one task per connection (HTTP/1.1, upgraded to a
    /// WebSocket on `/ws`), held to [`ServerLimits`].
    pub async fn serve(self, shutdown: impl Future<Output = ()> + Send + 'static) -> Result<()> {
        use hyper_util::rt::{TokioIo, TokioTimer};
        let limits = self.app.limits;
        if limits.max_connections == 0
            || limits.header_timeout.is_zero()
            || limits.ws_idle_timeout < Duration::from_millis(3)
            || limits.ws_send_timeout.is_zero()
        {
            return Err(ViewError::Unavailable(format!(
                "server limits must be positive (the WebSocket idle timeout at least 3 ms): {limits:?}"
            )));
        }
        let router = Router::new()
            .route("/", get(index))
            .route("/app.js", get(app_js))
            .route("/app.css", get(app_css))
            .route("/ws", get(ws))
            .fallback(not_found)
            .with_state(self.app);
        let slots = Arc::new(tokio::sync::Semaphore::new(limits.max_connections));
        let (closing_tx, closing_rx) = tokio::sync::watch::channel(false);
        let mut shutdown = std::pin::pin!(shutdown);
        loop {
            let stream = tokio::select! {
                r = self.listener.accept() => match r {
                    Ok((s, _)) => s,
                    // Out of descriptors or a connection reset before it was taken: wait a
                    // little rather than spin, and go on.
                    Err(_) => {
                        tokio::time::sleep(Duration::from_millis(20)).await;
                        continue;
                    }
                },
                () = &mut shutdown => break,
            };
            let Ok(permit) = slots.clone().try_acquire_owned() else {
                // A fresh socket's send buffer is empty: this write does not wait.
                let _ = stream.try_write(BUSY_RESPONSE.as_bytes());
                continue;
            };
            let _ = stream.set_nodelay(true);
            let service = hyper_util::service::TowerToHyperService::new(router.clone());
            let mut closing = closing_rx.clone();
            tokio::spawn(async move {
                let _permit = permit;
                let conn = hyper::server::conn::http1::Builder::new()
                    .timer(TokioTimer::new())
                    .header_read_timeout(limits.header_timeout)
                    .max_buf_size(MAX_HEADER_BYTES)
                    .serve_connection(TokioIo::new(stream), service)
                    .with_upgrades();
                let mut conn = std::pin::pin!(conn);
                tokio::select! {
                    _ = conn.as_mut() => {}
                    _ = closing.changed() => {
                        conn.as_mut().graceful_shutdown();
                        let _ = tokio::time::timeout(limits.header_timeout, conn).await;
                    }
                }
            });
        }
        let _ = closing_tx.send(true);
        Ok(())
    }
}

/// What a connection past `max_connections` gets before it is closed.
const BUSY_RESPONSE: &str = "HTTP/1.1 503 Service Unavailable\r\ncontent-type: text/plain; charset=utf-8\r\ncontent-length: 36\r\nconnection: close\r\n\r\ntoo many connections to this viewer\n";

/// Binds, calls `ready` with the bound viewer (to print its URL), and serves until Ctrl-C, on
/// a Tokio runtime of its own: what `armlab view` runs.
pub fn serve_until_ctrl_c(
    model: Model,
    opts: ViewOptions,
    ready: impl FnOnce(&Viewer),
) -> Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|source| ViewError::Io {
            what: "starting the runtime".into(),
            source,
        })?;
    rt.block_on(async move {
        let v = Viewer::bind(model, opts).await?;
        ready(&v);
        v.serve(async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await
    })
}

/// The `Host` values that name this server, or `None` when any host is accepted.
fn allowed_hosts(addr: SocketAddr) -> Option<Vec<String>> {
    if addr.ip().is_unspecified() {
        return None;
    }
    let port = addr.port();
    let mut v = vec![addr.to_string()];
    if addr.ip().is_loopback() {
        v.extend([
            format!("localhost:{port}"),
            format!("127.0.0.1:{port}"),
            format!("[::1]:{port}"),
        ]);
    }
    Some(v)
}

/// Checks `Host` (exactly one, naming this server), an absolute-form target's authority, and
/// `Origin` when `websocket`; the refusal says why.
fn check_request(
    app: &App,
    headers: &HeaderMap,
    uri: &Uri,
    websocket: bool,
) -> std::result::Result<(), String> {
    let mut hosts = headers.get_all(header::HOST).iter();
    let host = hosts
        .next()
        .and_then(|h| h.to_str().ok())
        .ok_or("no Host header")?;
    if hosts.next().is_some() {
        return Err("more than one Host header".into());
    }
    let short = |t: &str| armlab::error::Excerpt(t).to_string();
    if let Some(ok) = allowed_hosts(app.addr) {
        if !ok.iter().any(|h| h.eq_ignore_ascii_case(host)) {
            return Err(format!(
                "Host '{}' is not this viewer ({})",
                short(host),
                app.addr
            ));
        }
    }
    if let Some(authority) = uri.authority() {
        if !authority.as_str().eq_ignore_ascii_case(host) {
            return Err(format!(
                "the request names '{}' but its Host is '{}'",
                short(authority.as_str()),
                short(host)
            ));
        }
    }
    if websocket {
        if let Some(origin) = headers.get(header::ORIGIN) {
            let origin = origin.to_str().map_err(|_| "unreadable Origin")?;
            if !origin.eq_ignore_ascii_case(&format!("http://{host}")) {
                return Err(format!(
                    "Origin '{}' is not this viewer's page (http://{}): cross-site WebSocket refused",
                    short(origin),
                    short(host)
                ));
            }
        }
    }
    Ok(())
}

fn forbidden(why: String) -> Response {
    (
        StatusCode::FORBIDDEN,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        why + "\n",
    )
        .into_response()
}

fn asset(
    app: &App,
    headers: &HeaderMap,
    uri: &Uri,
    content_type: &'static str,
    body: &'static str,
) -> Response {
    if let Err(why) = check_request(app, headers, uri, false) {
        return forbidden(why);
    }
    let mut r = (StatusCode::OK, body).into_response();
    let h = r.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CSP),
    );
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    r
}

async fn index(State(app): State<Arc<App>>, headers: HeaderMap, uri: Uri) -> Response {
    asset(&app, &headers, &uri, "text/html; charset=utf-8", INDEX_HTML)
}

async fn app_js(State(app): State<Arc<App>>, headers: HeaderMap, uri: Uri) -> Response {
    asset(
        &app,
        &headers,
        &uri,
        "text/javascript; charset=utf-8",
        APP_JS,
    )
}

async fn app_css(State(app): State<Arc<App>>, headers: HeaderMap, uri: Uri) -> Response {
    asset(&app, &headers, &uri, "text/css; charset=utf-8", APP_CSS)
}

async fn not_found() -> Response {
    (StatusCode::NOT_FOUND, "not found\n").into_response()
}

async fn ws(
    State(app): State<Arc<App>>,
    headers: HeaderMap,
    uri: Uri,
    up: WebSocketUpgrade,
) -> Response {
    if let Err(why) = check_request(&app, &headers, &uri, true) {
        return forbidden(why);
    }
    up.max_message_size(p::MAX_TRANSPORT_BYTES)
        .max_frame_size(p::MAX_TRANSPORT_BYTES)
        .on_upgrade(move |socket| crate::session::run(socket, app))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_accepts_its_names_only() {
        let a: SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let h = allowed_hosts(a).unwrap();
        assert!(h.contains(&"localhost:8080".to_string()));
        assert!(!h.contains(&"localhost:8081".to_string()));
        assert!(allowed_hosts("0.0.0.0:80".parse().unwrap()).is_none());
    }
}
