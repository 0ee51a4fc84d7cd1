//! The HTTP side: the page's three assets, `booth.json` and the shipped plugins' wasm bytes.
//! Nothing here talks Zenoh; the browser does, through the router's REST plugin.

use std::future::Future;
use std::sync::Arc;

use axum::Router;
use axum::extract::{Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use thiserror::Error;

use crate::booth::BoothView;

const INDEX_HTML: &str = include_str!("../assets/index.html");
const VIEWER_JS: &str = include_str!("../assets/viewer.js");
const VIEWER_CSS: &str = include_str!("../assets/viewer.css");

/// Why the viewer could not serve.
#[derive(Debug, Error)]
pub enum ViewerError {
    /// The REST address is not an http(s) URL.
    #[error("REST address {url:?}: {problem}")]
    RestUrl {
        /// What was given.
        url: String,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// The listening socket failed.
    #[error("viewer on {addr}: {source}")]
    Serve {
        /// Where it listened.
        addr: String,
        /// What the socket said.
        #[source]
        source: std::io::Error,
    },
}

/// A plugin the page can switch a camera to.
#[derive(Debug, Clone)]
pub struct PluginFile {
    /// Its name (the page fetches `/plugins/{name}.wasm`).
    pub name: String,
    /// The module.
    pub wasm: &'static [u8],
}

/// What the viewer serves.
#[derive(Debug)]
pub struct Viewer {
    booth_json: String,
    plugins: Vec<PluginFile>,
}

impl Viewer {
    /// A viewer of `booth` offering `plugins` (listed in its `booth.json`); checks that the REST
    /// address is usable.
    pub fn new(mut booth: BoothView, plugins: Vec<PluginFile>) -> Result<Self, ViewerError> {
        let url = &booth.rest_url;
        let bad = |problem| Err(ViewerError::RestUrl { url: url.clone(), problem });
        let Some(host) = url.strip_prefix("http://").or_else(|| url.strip_prefix("https://")) else {
            return bad("expected http://HOST:PORT, e.g. http://127.0.0.1:8000");
        };
        if host.is_empty() || host.contains(['/', '?', '#', ' ']) {
            return bad("expected http://HOST:PORT with no path, e.g. http://127.0.0.1:8000");
        }
        booth.plugins = plugins.iter().map(|p| p.name.clone()).collect();
        let booth_json = serde_json::to_string_pretty(&booth).unwrap_or_default();
        Ok(Self { booth_json, plugins })
    }
}

fn asset(content_type: &'static str, body: &'static str) -> Response {
    ([(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "no-store")], body).into_response()
}

async fn plugin(State(v): State<Arc<Viewer>>, Path(file): Path<String>) -> Response {
    let found = file.strip_suffix(".wasm").and_then(|name| v.plugins.iter().find(|p| p.name == name));
    match found {
        Some(p) => ([(header::CONTENT_TYPE, "application/wasm")], p.wasm).into_response(),
        None => {
            (StatusCode::NOT_FOUND, format!("no plugin {file:?}; the viewer serves {}\n", names(&v))).into_response()
        }
    }
}

fn names(v: &Viewer) -> String {
    v.plugins.iter().map(|p| format!("{}.wasm", p.name)).collect::<Vec<_>>().join(", ")
}

/// The routes: `/`, `/viewer.js`, `/viewer.css`, `/booth.json`, `/plugins/{name}.wasm`.
pub fn app(viewer: Arc<Viewer>) -> Router {
    Router::new()
        .route("/", get(|| async { asset("text/html; charset=utf-8", INDEX_HTML) }))
        .route("/viewer.js", get(|| async { asset("text/javascript; charset=utf-8", VIEWER_JS) }))
        .route("/viewer.css", get(|| async { asset("text/css; charset=utf-8", VIEWER_CSS) }))
        .route(
            "/booth.json",
            get(|State(v): State<Arc<Viewer>>| async move {
                (
                    [(header::CONTENT_TYPE, "application/json"), (header::CACHE_CONTROL, "no-store")],
                    v.booth_json.clone(),
                )
            }),
        )
        .route("/plugins/{file}", get(plugin))
        .with_state(viewer)
}

/// Serves until `shutdown` resolves.
pub async fn serve(
    listener: tokio::net::TcpListener,
    viewer: Arc<Viewer>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), ViewerError> {
    let addr = listener.local_addr().map(|a| a.to_string()).unwrap_or_default();
    axum::serve(listener, app(viewer))
        .with_graceful_shutdown(shutdown)
        .await
        .map_err(|source| ViewerError::Serve { addr, source })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn view(url: &str) -> BoothView {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/booth.toml");
        let booth = ww_model::config::Booth::load(&path).unwrap();
        BoothView::of(&booth, &ww_model::keys::Keys::default(), url)
    }

    #[test]
    fn rest_addresses_must_be_plain_http_urls() {
        for bad in ["127.0.0.1:8000", "ftp://x", "http://", "http://host:8000/ww", "http://a b"] {
            let e = Viewer::new(view(bad), vec![]).unwrap_err();
            assert!(matches!(e, ViewerError::RestUrl { .. }), "{bad}: {e}");
        }
        assert!(Viewer::new(view("https://booth.example:8000"), vec![]).is_ok());
    }

    /// Over a real socket on 127.0.0.1:0: the page, its script, booth.json with the plugins,
    /// a plugin's bytes, and a 404 that lists what exists.
    #[test]
    fn serves_the_page_the_booth_and_the_plugins() {
        let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().unwrap();
        rt.block_on(async {
            let wasm: &'static [u8] = b"\0asm\x01\0\0\0";
            let viewer =
                Viewer::new(view("http://127.0.0.1:8000"), vec![PluginFile { name: "tiny".into(), wasm }]).unwrap();
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
            let addr = listener.local_addr().unwrap();
            let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
            let server = tokio::spawn(serve(listener, Arc::new(viewer), async {
                let _ = stop_rx.await;
            }));
            let get = |path: &'static str| async move {
                use tokio::io::{AsyncReadExt, AsyncWriteExt};
                let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
                let req = format!("GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
                s.write_all(req.as_bytes()).await.unwrap();
                let mut out = Vec::new();
                s.read_to_end(&mut out).await.unwrap();
                out
            };
            let timeout = std::time::Duration::from_secs(10);
            let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
            let page = text(tokio::time::timeout(timeout, get("/")).await.unwrap());
            assert!(page.starts_with("HTTP/1.1 200") && page.contains("viewer.js"), "{page}");
            let js = text(tokio::time::timeout(timeout, get("/viewer.js")).await.unwrap());
            assert!(js.contains("text/javascript") && js.contains("EventSource"), "{}", &js[..200.min(js.len())]);
            let booth = text(tokio::time::timeout(timeout, get("/booth.json")).await.unwrap());
            let body = booth.split("\r\n\r\n").nth(1).unwrap();
            let v: serde_json::Value = serde_json::from_str(body).unwrap();
            assert_eq!(v["plugins"], serde_json::json!(["tiny"]));
            assert_eq!(v["cameras"].as_array().unwrap().len(), 3);
            let bytes = tokio::time::timeout(timeout, get("/plugins/tiny.wasm")).await.unwrap();
            assert!(bytes.ends_with(wasm) && text(bytes.clone()).contains("application/wasm"));
            let missing = text(tokio::time::timeout(timeout, get("/plugins/other.wasm")).await.unwrap());
            assert!(missing.starts_with("HTTP/1.1 404") && missing.contains("tiny.wasm"), "{missing}");
            stop_tx.send(()).unwrap();
            tokio::time::timeout(timeout, server).await.unwrap().unwrap().unwrap();
        });
    }
}
