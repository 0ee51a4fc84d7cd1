//! The camera agent on Zenoh (`ww agent`): frames in from a source, the pipeline, the ring,
//! and the agent's resources (DESIGN.md section 8):
//!
//! - `{p}/cam/{id}/feature` (bit-packed feature image), `{p}/cam/{id}/preview` (small PNG),
//!   `{p}/cam/{id}/status` (JSON, after every frame and once a second when idle);
//! - queryables `{p}/cam/{id}/score` (postcard requests and replies) and `{p}/cam/{id}/plugin`
//!   (info; a payload of wasm bytes hot-swaps the plugin);
//! - liveliness `{p}/alive/cam/{id}`.
//!
//! Threads: the frame loop (this thread), a scoring worker, a plugin-control worker; the source
//! pushes into a bounded queue. Nothing a peer sends can stop the loop: bad frames, malformed
//! queries and broken plugins are errors, counted and reported.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::sync::{Arc, Mutex, RwLock};
use std::time::{Duration, Instant};

use serde::Serialize;
use thiserror::Error;
use ww_model::config::AgentConfig;
use ww_model::config::Booth;
use ww_model::keys::Keys;
use ww_model::wire::{FeatureFrame, ScoreError, ScoreReply};
use ww_scoring::Scorer;
use zenoh::bytes::Encoding;
use zenoh::query::Query;
use zenoh::{Session, Wait};

use crate::pipeline::{Pipeline, Ring};
use crate::plugin::{
    Candidate, FrameOutcome, Limits, PluginCode, PluginEngine, PluginError, PluginInfo, StageConfig, SwapReport,
    shipped,
};
use crate::queue::FrameQueue;
use crate::service::ScoringService;
use crate::source::{Source, start_source};

/// Why the agent could not start.
#[derive(Debug, Error)]
pub enum AgentError {
    /// The camera is not in the booth.
    #[error(transparent)]
    Camera(#[from] ww_model::config::UnknownCamera),
    /// The plugin file could not be read.
    #[error("cannot read the plugin {path}")]
    PluginFile {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The plugin is unusable.
    #[error("plugin {name}: {source}")]
    Plugin {
        /// Its name or path.
        name: String,
        /// Why.
        #[source]
        source: PluginError,
    },
    /// A Zenoh declaration failed.
    #[error("zenoh: {context}: {message}")]
    Zenoh {
        /// What was being declared.
        context: String,
        /// What Zenoh said.
        message: String,
    },
    /// The frame source could not start.
    #[error("frame source: {0}")]
    Source(String),
}

fn zerr(context: impl Into<String>) -> impl FnOnce(zenoh::Error) -> AgentError {
    let context = context.into();
    move |e| AgentError::Zenoh { context, message: e.to_string() }
}

/// How to run an agent.
#[derive(Debug, Clone)]
pub struct AgentOptions {
    /// The camera's name in the booth.
    pub camera: String,
    /// Where frames come from.
    pub source: Source,
    /// A plugin file overriding the booth's `[agent] plugin`.
    pub plugin: Option<PathBuf>,
}

/// The plugin in the status JSON.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct PluginStatus {
    /// Its name.
    pub name: String,
    /// Its hash (hex).
    pub sha256: String,
    /// Faults since the start.
    pub faults: u64,
    /// Whether it was stopped after repeated faults.
    pub stopped: bool,
}

/// `{p}/cam/{id}/status` (JSON, documented in docs/agent.md).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AgentStatus {
    /// Schema version.
    pub version: u16,
    /// The camera.
    pub camera: String,
    /// Index of the newest processed frame.
    pub frame: Option<u64>,
    /// Its capture time, microseconds since the Unix epoch.
    pub capture_time_us: Option<u64>,
    /// Frames processed in the last second.
    pub fps: f64,
    /// Mean processing time per frame over the last second, ms.
    pub processing_ms: f64,
    /// The feature plugin.
    pub plugin: PluginStatus,
    /// Frames processed since the start.
    pub frames_processed: u64,
    /// Raw frames dropped because the agent was behind.
    pub frames_dropped: u64,
    /// Raw frames refused (undecodable, wrong size).
    pub frames_bad: u64,
    /// Scoring requests answered.
    pub score_requests: u64,
    /// Scoring requests answered with an error.
    pub score_errors: u64,
    /// The last problem, if any.
    pub last_error: Option<String>,
}

/// Counters shared by the agent's threads.
#[derive(Debug, Default)]
struct Counters {
    bad: AtomicU64,
    score_requests: AtomicU64,
    score_errors: AtomicU64,
    last_error: Mutex<Option<String>>,
}

impl Counters {
    fn error(&self, e: impl ToString) {
        *self.last_error.lock().unwrap_or_else(|e| e.into_inner()) = Some(e.to_string());
    }
}

struct SwapJob {
    candidate: Candidate,
    reply: mpsc::Sender<Result<SwapReport, PluginError>>,
}

/// Resolves the plugin: a file, or the booth's setting (a shipped name or a path).
fn plugin_bytes(booth: &Booth, file: Option<&PathBuf>) -> Result<(String, Vec<u8>), AgentError> {
    let name = &booth.file.agent.plugin;
    let path = match file {
        Some(p) => p.clone(),
        None => match shipped::by_name(name) {
            Some(bytes) => return Ok((name.clone(), bytes.to_vec())),
            None => booth.source.parent().unwrap_or(std::path::Path::new(".")).join(name),
        },
    };
    let bytes = std::fs::read(&path).map_err(|source| AgentError::PluginFile { path: path.clone(), source })?;
    Ok((path.display().to_string(), bytes))
}

/// Runs the agent until `stop` is set.
pub fn run(
    booth: &Booth,
    options: &AgentOptions,
    session: &Session,
    keys: &Keys,
    stop: &AtomicBool,
) -> Result<(), AgentError> {
    let camera = booth.camera(&options.camera)?.clone();
    let cfg = booth.file.agent.clone();
    let id = camera.name.clone();
    let view = booth.pinhole(&camera);
    let engine = PluginEngine::new(Limits { frame_deadline_ms: cfg.frame_deadline_ms, memory_mib: cfg.memory_mib })
        .map_err(|source| AgentError::Plugin { name: "engine".into(), source })?;
    let (plugin_name, bytes) = plugin_bytes(booth, options.plugin.as_ref())?;
    let code = engine.load(&bytes).map_err(|source| AgentError::Plugin { name: plugin_name.clone(), source })?;
    let params = cfg.params_blob(&code.info.name);
    let mut pipeline = Pipeline::new(
        &camera,
        view.clone(),
        engine.clone(),
        code,
        params,
        (cfg.distance_cap_px, cfg.edge_tolerance_px),
    )
    .map_err(|source| AgentError::Plugin { name: plugin_name.clone(), source })?;
    let stage_config = pipeline.stage_ref().config().clone();

    let ring = Arc::new(RwLock::new(Ring::new(cfg.ring_frames)));
    let queue = Arc::new(FrameQueue::new(cfg.queue_frames));
    let counters = Arc::new(Counters::default());
    let info = Arc::new(Mutex::new(pipeline.stage_ref().info().clone()));

    // Frames in.
    let _source = start_source(&options.source, session, keys, &id, queue.clone(), counters_hook(&counters), stop)
        .map_err(AgentError::Source)?;

    // Scoring.
    let (score_tx, score_rx) = mpsc::sync_channel::<Query>(32);
    let scorer = Scorer::new(&view);
    let service = ScoringService::new(&id, scorer, cfg.max_particles).with_idle_helpers(cfg.idle_helpers);
    let helpers = service.helpers();
    let score_worker = spawn_scoring(service, score_rx, ring.clone(), counters.clone(), keys.cam_score(&id));
    let c = counters.clone();
    let score_key = keys.cam_score(&id);
    let _score_q = session
        .declare_queryable(keys.cam_score(&id))
        .callback(move |query| {
            if let Err(mpsc::TrySendError::Full(query) | mpsc::TrySendError::Disconnected(query)) =
                score_tx.try_send(query)
            {
                c.score_errors.fetch_add(1, Ordering::Relaxed);
                let _ = query.reply_err("agent busy: scoring queue full").wait();
            }
        })
        .complete(true)
        .wait()
        .map_err(zerr(score_key))?;

    // Plugin control.
    let (swap_tx, swap_rx) = mpsc::channel::<SwapJob>();
    let (plugin_tx, plugin_rx) = mpsc::sync_channel::<Query>(4);
    let control = spawn_plugin_control(
        plugin_rx,
        engine.clone(),
        stage_config,
        cfg.clone(),
        swap_tx,
        info.clone(),
        keys.cam_plugin(&id),
    );
    let plugin_key = keys.cam_plugin(&id);
    let _plugin_q = session
        .declare_queryable(keys.cam_plugin(&id))
        .callback(move |query| {
            if let Err(mpsc::TrySendError::Full(q) | mpsc::TrySendError::Disconnected(q)) = plugin_tx.try_send(query) {
                let _ = q.reply_err("agent busy: a plugin swap is in progress").wait();
            }
        })
        .complete(true)
        .wait()
        .map_err(zerr(plugin_key))?;

    let _token = session.liveliness().declare_token(keys.alive_cam(&id)).wait().map_err(zerr("liveliness token"))?;
    let feature_pub = session.declare_publisher(keys.cam_feature(&id)).wait().map_err(zerr(keys.cam_feature(&id)))?;
    let preview_pub = session
        .declare_publisher(keys.cam_preview(&id))
        .encoding(Encoding::IMAGE_PNG)
        .wait()
        .map_err(zerr(keys.cam_preview(&id)))?;
    let status_pub = session
        .declare_publisher(keys.cam_status(&id))
        .encoding(Encoding::APPLICATION_JSON)
        .wait()
        .map_err(zerr(keys.cam_status(&id)))?;

    eprintln!(
        "agent {id}: ready ({} {}, {}x{} undistorted, {})",
        pipeline.stage_ref().info().name,
        pipeline.stage_ref().info().short_hash(),
        view.width_px,
        view.height_px,
        helper_note(helpers, cfg.idle_helpers)
    );
    let mut processed = 0u64;
    let mut window = (Instant::now(), 0u64, Duration::ZERO);
    let mut last_status = Instant::now();
    let mut rates = (0.0, 0.0);
    let mut bits = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        while let Ok(job) = swap_rx.try_recv() {
            let result = pipeline.stage().swap(job.candidate);
            match &result {
                Ok(_) => *info.lock().unwrap_or_else(|e| e.into_inner()) = pipeline.stage_ref().info().clone(),
                Err(e) => counters.error(format!("plugin swap refused: {e}")),
            }
            let _ = job.reply.send(result);
        }
        let Some(raw) = queue.pop(Duration::from_millis(50)) else {
            if last_status.elapsed() >= Duration::from_secs(1) {
                publish_status(&status_pub, &status(&id, &ring, &pipeline, &queue, &counters, processed, rates));
                last_status = Instant::now();
            }
            continue;
        };
        let start = Instant::now();
        let processed_frame = pipeline.process(&raw);
        queue.recycle(raw.pixels);
        let (frame, outcome) = match processed_frame {
            Ok(r) => r,
            Err(e) => {
                counters.bad.fetch_add(1, Ordering::Relaxed);
                counters.error(&e);
                continue;
            }
        };
        match &outcome {
            FrameOutcome::Ok => {}
            FrameOutcome::Fault { error, faulted, now_running } => {
                counters.error(format!(
                    "plugin {faulted} stopped: {error}; now running {}",
                    now_running.as_deref().unwrap_or("nothing")
                ));
                *info.lock().unwrap_or_else(|e| e.into_inner()) = pipeline.stage_ref().info().clone();
            }
            FrameOutcome::Stopped => {}
        }
        let frame = Arc::new(frame);
        let evicted = ring.write().unwrap_or_else(|e| e.into_inner()).push(frame.clone());
        if let Some(old) = evicted {
            pipeline.recycle(old);
        }
        processed += 1;
        window.1 += 1;
        window.2 += start.elapsed();
        if window.0.elapsed() >= Duration::from_secs(1) {
            let secs = window.0.elapsed().as_secs_f64();
            rates = (window.1 as f64 / secs, window.2.as_secs_f64() * 1000.0 / window.1.max(1) as f64);
            window = (Instant::now(), 0, Duration::ZERO);
        }
        // The tracker starts scoring this frame when the status says it is here: the status goes
        // out before the feature frame and the preview, which only viewers read.
        publish_status(&status_pub, &status(&id, &ring, &pipeline, &queue, &counters, processed, rates));
        let w = pipeline.view().width_px;
        let h = pipeline.view().height_px;
        let packed =
            FeatureFrame::pack(frame.index, frame.capture_time_us, w, h, &frame.feature, std::mem::take(&mut bits));
        let _ = feature_pub.put(packed.encode()).wait();
        bits = packed.bits;
        let preview_due = cfg.preview_every > 0 && frame.index.is_multiple_of(u64::from(cfg.preview_every));
        if let Some(png) = preview_due.then(|| preview(pipeline.undistorted(), w, h, cfg.preview_scale)).flatten() {
            let _ = preview_pub.put(png).wait();
        }
        last_status = Instant::now();
    }
    drop(_score_q);
    drop(_plugin_q);
    let _ = score_worker.join();
    let _ = control.join();
    Ok(())
}

fn counters_hook(counters: &Arc<Counters>) -> crate::source::BadFrameHook {
    let c = counters.clone();
    Arc::new(move |message: String| {
        c.bad.fetch_add(1, Ordering::Relaxed);
        c.error(message);
    })
}

fn status(
    id: &str,
    ring: &RwLock<Ring>,
    pipeline: &Pipeline,
    queue: &FrameQueue,
    c: &Counters,
    processed: u64,
    rates: (f64, f64),
) -> AgentStatus {
    let (frame, capture) = {
        let r = ring.read().unwrap_or_else(|e| e.into_inner());
        match r.get(ww_model::wire::FrameSelector::Latest) {
            Ok(f) => (Some(f.index), Some(f.capture_time_us)),
            Err(_) => (None, None),
        }
    };
    let stage = pipeline.stage_ref();
    AgentStatus {
        version: 1,
        camera: id.to_owned(),
        frame,
        capture_time_us: capture,
        fps: rates.0,
        processing_ms: rates.1,
        plugin: PluginStatus {
            name: stage.info().name.clone(),
            sha256: stage.info().sha256.clone(),
            faults: stage.faults_total,
            stopped: stage.is_stopped(),
        },
        frames_processed: processed,
        frames_dropped: queue.dropped(),
        frames_bad: c.bad.load(Ordering::Relaxed),
        score_requests: c.score_requests.load(Ordering::Relaxed),
        score_errors: c.score_errors.load(Ordering::Relaxed),
        last_error: c.last_error.lock().unwrap_or_else(|e| e.into_inner()).clone(),
    }
}

fn publish_status(publisher: &zenoh::pubsub::Publisher<'_>, s: &AgentStatus) {
    if let Ok(body) = serde_json::to_vec(s) {
        let _ = publisher.put(body).wait();
    }
}

/// The undistorted frame shrunk by `scale` (box filter) as a PNG.
fn preview(rgb: &[u8], w: u32, h: u32, scale: u32) -> Option<Vec<u8>> {
    let (pw, ph) = (w / scale, h / scale);
    let (w, s) = (w as usize, scale as usize);
    let mut out = vec![0u8; pw as usize * ph as usize * 3];
    for y in 0..ph as usize {
        for x in 0..pw as usize {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..s {
                    for dx in 0..s {
                        sum += u32::from(rgb[((y * s + dy) * w + x * s + dx) * 3 + c]);
                    }
                }
                out[(y * pw as usize + x) * 3 + c] = (sum / (s * s) as u32) as u8;
            }
        }
    }
    ww_sim::image::encode_png(pw, ph, 3, &out).ok()
}

/// What the startup line says of the scoring threads.
fn helper_note(running: usize, asked: usize) -> String {
    match (running, asked) {
        (_, 0) => "one scoring thread".into(),
        (r, a) if r == a => format!("scoring with {r} idle-priority helper thread{}", if r == 1 { "" } else { "s" }),
        (r, a) => format!("{r} of {a} idle-priority helper threads (this system refused idle priority)"),
    }
}

fn spawn_scoring(
    mut service: ScoringService,
    rx: Receiver<Query>,
    ring: Arc<RwLock<Ring>>,
    counters: Arc<Counters>,
    key: String,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        for query in rx {
            let payload = query.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
            let reply: ScoreReply = service.handle(&payload, &ring);
            counters.score_requests.fetch_add(1, Ordering::Relaxed);
            if let Err(e) = &reply.result {
                counters.score_errors.fetch_add(1, Ordering::Relaxed);
                if !matches!(e, ScoreError::FrameNotAvailable { .. }) {
                    counters.error(format!("scoring: {e}"));
                }
            }
            let _ = query.reply(key.as_str(), reply.encode()).wait();
        }
    })
}

#[derive(Serialize)]
struct PluginReply<'a> {
    ok: bool,
    name: Option<&'a str>,
    abi_version: Option<u32>,
    sha256: Option<&'a str>,
    params: Vec<String>,
    previous: Option<&'a str>,
    error: Option<String>,
}

fn info_reply<'a>(info: &'a PluginInfo, previous: Option<&'a str>) -> PluginReply<'a> {
    PluginReply {
        ok: true,
        name: Some(&info.name),
        abi_version: Some(info.abi_version),
        sha256: Some(&info.sha256),
        params: info.params.iter().map(|p| format!("{}={}", p.name, p.default)).collect(),
        previous,
        error: None,
    }
}

fn spawn_plugin_control(
    rx: Receiver<Query>,
    engine: Arc<PluginEngine>,
    stage: StageConfig,
    cfg: AgentConfig,
    swap_tx: mpsc::Sender<SwapJob>,
    info: Arc<Mutex<PluginInfo>>,
    key: String,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        for query in rx {
            let bytes = query.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
            let body = if bytes.is_empty() {
                let info = info.lock().unwrap_or_else(|e| e.into_inner()).clone();
                serde_json::to_vec(&info_reply(&info, None))
            } else {
                match swap(&engine, &stage, &cfg, &bytes, &swap_tx) {
                    Ok(report) => serde_json::to_vec(&info_reply(&report.current, Some(&report.previous.name))),
                    Err(e) => serde_json::to_vec(&PluginReply {
                        ok: false,
                        name: None,
                        abi_version: None,
                        sha256: None,
                        params: Vec::new(),
                        previous: None,
                        error: Some(e.to_string()),
                    }),
                }
            };
            let _ = query.reply(key.as_str(), body.unwrap_or_default()).encoding(Encoding::APPLICATION_JSON).wait();
        }
    })
}

/// Compiles and starts the new plugin here (the frame loop keeps serving), then hands it over.
/// It gets the booth's parameters for its own name.
fn swap(
    engine: &PluginEngine,
    stage: &StageConfig,
    cfg: &AgentConfig,
    bytes: &[u8],
    tx: &mpsc::Sender<SwapJob>,
) -> Result<SwapReport, PluginError> {
    let code: Arc<PluginCode> = engine.load(bytes)?;
    let config = StageConfig { params: cfg.params_blob(&code.info.name), ..stage.clone() };
    let candidate = Candidate::prepare(engine, code, &config)?;
    let (reply, result) = mpsc::channel();
    tx.send(SwapJob { candidate, reply })
        .map_err(|_| PluginError::Engine { message: "the agent is stopping".into() })?;
    result
        .recv_timeout(Duration::from_secs(10))
        .map_err(|_| PluginError::Engine { message: "the frame loop did not take the swap".into() })?
}
