//! `/api/ws`: one session per page. A receive loop owns the session state (what plays,
//! where, the rig); a separate send task writes to the socket. Frames go through a `watch`
//! (the newest replaces a stale one, so a slow client drops frames and never queues them or
//! slows anyone else); control messages go through a small bounded queue.
//!
//! Idle costs nothing: frames are computed only while a song plays (or live audio arrives);
//! a paused or idle session sends one frame when something changes and otherwise sleeps.
//! Every [`PING_EVERY`] the server pings; a client silent for three of those is gone.
//! Control messages queue up to [`MAX_QUEUED_BYTES`] per session; beyond that a client that
//! stopped reading loses them rather than growing the server.
//!
//! Clock: the page reports `audio.currentTime` (`position`); the server extrapolates from
//! the last report with a monotonic clock and re-anchors on every report, so the song clock
//! is the audio's and never a sum of frame deltas.

use raybeat_store::LibraryStatus;
use raybeat_store::FrameCursor;
use super::params::ParamsView;
use super::protocol::{ClientMsg, ServerMsg, PROTOCOL_VERSION};
use super::AppState;
use raybeat_core::frame::ParamFrame;
use raybeat_core::pipeline::LivePipeline;
use raybeat_render::uniforms::Globals;
use raybeat_render::RenderOptions;
use bytemuck::Zeroable;
use raybeat_core::rig::Rig;
use axum::extract::ws::{Message, Utf8Bytes, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::response::Response;
use futures_util::{SinkExt, StreamExt};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, watch};

/// Largest accepted message (a live PCM chunk of 1 s at 192 kHz is 768 kB).
const MAX_MESSAGE_BYTES: usize = 2 << 20;
/// How often the server pings a session (keeps the connection's idle timer from firing on
/// a paused page, and finds clients that vanished).
pub const PING_EVERY: Duration = Duration::from_secs(20);
/// Control messages queued for one session, in bytes, before further ones are dropped.
pub const MAX_QUEUED_BYTES: usize = 1 << 20;

#[utoipa::path(get, path = "/api/ws", responses((status = 101, description = "WebSocket upgrade; messages in docs/protocol.md")))]
pub async fn ws_handler(ws: WebSocketUpgrade, State(st): State<AppState>, auth: Option<axum::Extension<super::security::Authorized>>) -> Response {
    // Without the token (a --public-view watcher) a session may play and watch, not change parameters.
    let may_change = auth.is_none_or(|a| a.0 .0);
    ws.max_message_size(MAX_MESSAGE_BYTES).on_upgrade(move |socket| session(socket, st, may_change))
}

/// The bounded control queue of one session.
struct Outbox {
    /// Each message with the bytes it counts for.
    tx: mpsc::UnboundedSender<(Message, usize)>,
    queued: Arc<AtomicUsize>,
}

impl Outbox {
    /// Queues `msg` unless the session already has [`MAX_QUEUED_BYTES`] waiting.
    fn send(&self, msg: Message, len: usize) {
        if self.queued.fetch_add(len, Ordering::AcqRel) + len > MAX_QUEUED_BYTES {
            self.queued.fetch_sub(len, Ordering::AcqRel);
            return;
        }
        if self.tx.send((msg, len)).is_err() {
            self.queued.fetch_sub(len, Ordering::AcqRel);
        }
    }
}

enum Mode {
    Idle,
    /// `cursor`: the song's frames once it has some (stored, or its analysis in progress).
    Song { id: String, anchor_t: f64, anchor_at: Instant, playing: bool, cursor: Option<FrameCursor> },
    Live { pipeline: Box<LivePipeline>, latest: Option<ParamFrame> },
}

struct Session {
    st: AppState,
    mode: Mode,
    rig: Rig,
    overrides: BTreeMap<String, f32>,
    may_change: bool,
    ctl: Outbox,
    frames: watch::Sender<Option<Utf8Bytes>>,
}

/// How often a session hears the library's counts while they change.
const LIBRARY_EVERY: Duration = Duration::from_millis(500);
/// Most `analysis_progress` messages a second about songs other than the session's own.
const OTHER_PROGRESS_PER_S: u32 = 20;

/// At most `per_s` events in each second.
struct RateLimit {
    per_s: u32,
    window: Instant,
    used: u32,
}

impl RateLimit {
    fn new(per_s: u32) -> Self {
        RateLimit { per_s, window: Instant::now(), used: 0 }
    }
    fn allow(&mut self) -> bool {
        if self.window.elapsed() >= Duration::from_secs(1) {
            (self.window, self.used) = (Instant::now(), 0);
        }
        self.used += 1;
        self.used <= self.per_s
    }
}

fn now_ms() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs_f64() * 1000.0).unwrap_or(0.0)
}

fn to_text(msg: &ServerMsg) -> Utf8Bytes {
    // Serialising our own types cannot fail (no non-string map keys, no NaN: frames are sanitised).
    Utf8Bytes::from(serde_json::to_string(msg).unwrap_or_else(|e| format!(r#"{{"type":"error","code":"internal","message":"{e}"}}"#)))
}

impl Session {
    fn send_ctl(&self, msg: &ServerMsg) {
        // A full queue means the client stopped reading: drop control messages rather than grow.
        let text = to_text(msg);
        let len = text.len();
        self.ctl.send(Message::Text(text), len);
    }

    /// True while frames must be computed 60 times a second: a song playing, live audio.
    fn streaming(&self) -> bool {
        matches!(self.mode, Mode::Song { playing: true, .. } | Mode::Live { .. })
    }

    fn error(&self, code: &str, message: &str) {
        self.send_ctl(&ServerMsg::Error { code, message });
    }

    fn params_changed(&mut self, view: &ParamsView) {
        let (rig, overrides) = self.st.params.read().unwrap().rig();
        self.rig = rig;
        self.overrides = overrides;
        self.send_ctl(&ServerMsg::ParamsChanged { params: view });
    }

    fn song_position(&self) -> Option<(String, f64, bool)> {
        match &self.mode {
            Mode::Song { id, anchor_t, anchor_at, playing, .. } => {
                let t = if *playing { anchor_t + anchor_at.elapsed().as_secs_f64() } else { *anchor_t };
                Some((id.clone(), t, *playing))
            }
            _ => None,
        }
    }

    /// One tick: the frame for the current song time plus the lead, rig applied.
    fn tick(&mut self) {
        let fps = self.st.library.cfg.analyzer.fps;
        let (song, mut frame, playing) = match &mut self.mode {
            Mode::Idle => return,
            Mode::Live { latest, .. } => match latest.take() {
                Some(f) => ("live".to_string(), f, true),
                None => return,
            },
            Mode::Song { .. } => {
                let (id, t, playing) = self.song_position().expect("song mode");
                let t = t + self.st.config.lead_s;
                let library = &self.st.library;
                let Mode::Song { cursor, .. } = &mut self.mode else { return };
                if cursor.is_none() {
                    *cursor = library.frames(&id);
                }
                // Not analysed this far yet (or not at all): silence at the right index.
                let frame = super::fpga_clock::frame_or_silence(cursor.as_mut(), t, fps);
                (id, frame, playing)
            }
        };
        self.rig.resolve(&mut frame, &self.overrides);
        let globals = match raybeat_core::scene::catalog().get(&frame.scene) {
            Some(def) => Globals::new(&frame, def, 1, 1, &RenderOptions::default()),
            None => Globals::zeroed(),
        };
        let floats: &[f32] = bytemuck::cast_slice(globals.as_bytes());
        let text = to_text(&ServerMsg::Frame { song: &song, playing, sent_at_ms: now_ms(), globals: floats, frame: &frame });
        self.publish_clock(&frame);
        self.frames.send_replace(Some(text));
    }

    /// The FPGA views' clock: for a song, the frames ahead of this one; else this frame.
    /// Built only while some FPGA view listens.
    fn publish_clock(&self, frame: &ParamFrame) {
        if self.st.latest_frame.receiver_count() == 0 {
            return;
        }
        let song = match &self.mode {
            Mode::Song { anchor_t, anchor_at, playing, cursor: Some(c), .. } => Some((*anchor_t, *anchor_at, *playing, c.frames().clone())),
            _ => None,
        };
        let clock: raybeat_fpga::Clock = match song {
            Some((anchor_t, anchor_at, playing, frames)) => {
                let now = Instant::now();
                let t = if playing { anchor_t + now.duration_since(anchor_at).as_secs_f64() } else { anchor_t } + self.st.config.lead_s;
                Arc::new(super::fpga_clock::SongClock {
                    cursor: std::sync::Mutex::new(FrameCursor::new(frames)),
                    t,
                    at: now,
                    playing,
                    fps: self.st.library.cfg.analyzer.fps,
                    rig: self.rig.clone(),
                    overrides: self.overrides.clone(),
                })
            }
            None => Arc::new(frame.clone()),
        };
        self.st.latest_frame.send_replace(clock);
    }

    fn handle_text(&mut self, text: &str) {
        let msg: ClientMsg = match serde_json::from_str(text) {
            Ok(m) => m,
            Err(e) => return self.error("bad_message", &format!("could not parse message: {e}")),
        };
        match msg {
            ClientMsg::Hello { v, .. } => {
                if v != PROTOCOL_VERSION {
                    self.error("version", &format!("server speaks protocol {PROTOCOL_VERSION}, client sent {v}"));
                }
                self.send_ctl(&ServerMsg::Hello { v: PROTOCOL_VERSION, server: concat!("raybeat ", env!("CARGO_PKG_VERSION")), fps: self.st.library.cfg.analyzer.fps, frame_version: raybeat_core::frame::FRAME_VERSION });
                let view = self.st.params.read().unwrap().view();
                self.params_changed(&view);
            }
            ClientMsg::Play { song, position } => {
                let row = if raybeat_store::valid_id(&song) { self.st.library.row(&song) } else { None };
                let Some(row) = row else {
                    return self.error("unknown_song", &format!("no song '{}'", super::error::clip(&song)));
                };
                if !position.is_finite() || position < 0.0 {
                    return self.error("bad_position", "position must be a finite number >= 0");
                }
                self.send_ctl(&ServerMsg::AnalysisProgress { song: &song, progress: row.status.progress(), status: row.status.label() });
                // Not analysed yet: it jumps the queue, and its frames come as they are made.
                self.st.library.prioritise(&song);
                self.mode = Mode::Song { id: song, anchor_t: position, anchor_at: Instant::now(), playing: true, cursor: None };
            }
            ClientMsg::Position { t } | ClientMsg::Seek { t } => {
                if !t.is_finite() || t < 0.0 {
                    return self.error("bad_position", "t must be a finite number >= 0");
                }
                match &mut self.mode {
                    Mode::Song { anchor_t, anchor_at, .. } => {
                        *anchor_t = t;
                        *anchor_at = Instant::now();
                    }
                    _ => self.error("not_playing", "position/seek need a song: send play first"),
                }
            }
            ClientMsg::Pause => {
                if let Some((_, t, _)) = self.song_position() {
                    if let Mode::Song { anchor_t, anchor_at, playing, .. } = &mut self.mode {
                        *anchor_t = t;
                        *anchor_at = Instant::now();
                        *playing = false;
                    }
                }
            }
            ClientMsg::SetParams { .. } if !self.may_change => {
                self.error("unauthorized", "this session has no access token: it may watch, not change parameters");
            }
            ClientMsg::SetParams { patch } => {
                let result = super::params::apply_patch(&self.st, patch);
                if let Err(e) = result {
                    self.error(&e.body.code, &e.body.message);
                }
                // The broadcast reaches this session too and rebuilds its rig.
            }
            ClientMsg::LiveStart { sample_rate } => {
                if !(8_000..=192_000).contains(&sample_rate) {
                    return self.error("bad_sample_rate", &format!("sample_rate {sample_rate} is outside 8000..192000"));
                }
                match LivePipeline::new(sample_rate, 1, self.st.library.cfg.analyzer.clone()) {
                    Ok(p) => self.mode = Mode::Live { pipeline: Box::new(p), latest: None },
                    Err(e) => self.error("live", &e.to_string()),
                }
            }
            ClientMsg::LiveStop => self.mode = Mode::Idle,
        }
    }

    fn handle_binary(&mut self, bytes: &[u8]) {
        let Mode::Live { pipeline, latest } = &mut self.mode else {
            return self.error("not_live", "binary PCM needs live_start first");
        };
        if !bytes.len().is_multiple_of(4) {
            return self.error("bad_pcm", "PCM chunks are little-endian f32: length must be a multiple of 4");
        }
        let samples: Vec<f32> = bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        if let Some(f) = pipeline.push(&samples).pop() {
            *latest = Some(f);
        }
    }
}

async fn session(socket: WebSocket, st: AppState, may_change: bool) {
    let (mut sink, mut stream) = socket.split();
    let (ctl_tx, mut ctl_rx) = mpsc::unbounded_channel::<(Message, usize)>();
    let queued = Arc::new(AtomicUsize::new(0));
    let (frames, mut frames_rx) = watch::channel::<Option<Utf8Bytes>>(None);

    let sent = queued.clone();
    let sender = tokio::spawn(async move {
        loop {
            let (msg, queued_len) = tokio::select! {
                biased;
                m = ctl_rx.recv() => match m { Some(m) => m, None => break },
                r = frames_rx.changed() => {
                    if r.is_err() { break; }
                    let text = frames_rx.borrow_and_update().clone();
                    match text { Some(t) => (Message::Text(t), 0), None => continue }
                }
            };
            let closing = matches!(msg, Message::Close(_));
            let r = sink.send(msg).await;
            sent.fetch_sub(queued_len, Ordering::AcqRel);
            if r.is_err() || closing {
                break; // the client left, or we closed
            }
        }
    });

    let (rig, overrides) = st.params.read().unwrap().rig();
    let mut params_rx = st.params_tx.subscribe();
    let mut progress_rx = st.library.progress_tx.subscribe();
    let ctl = Outbox { tx: ctl_tx, queued };
    let mut s = Session { st: st.clone(), mode: Mode::Idle, rig, overrides, may_change, ctl, frames };
    let mut ticker = tokio::time::interval(Duration::from_secs_f64(1.0 / s.st.library.cfg.analyzer.fps as f64));
    ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut pinger = tokio::time::interval_at(tokio::time::Instant::now() + PING_EVERY, PING_EVERY);
    let mut last_heard = Instant::now();
    let mut library_ticker = tokio::time::interval(LIBRARY_EVERY);
    library_ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let (mut library_dirty, mut last_library) = (false, None::<LibraryStatus>);
    let mut others = RateLimit::new(OTHER_PROGRESS_PER_S);

    loop {
        // Whether this turn changed what a paused session shows (one frame then, not 60 a second).
        let mut refresh = false;
        tokio::select! {
            _ = ticker.tick(), if s.streaming() => s.tick(),
            _ = pinger.tick() => {
                if last_heard.elapsed() > 3 * PING_EVERY {
                    break; // not even a pong for a minute: the client is gone
                }
                s.ctl.send(Message::Ping(Default::default()), 0);
            }
            m = stream.next() => {
                last_heard = Instant::now();
                match m {
                    Some(Ok(Message::Text(t))) => { s.handle_text(t.as_str()); refresh = true; }
                    Some(Ok(Message::Binary(b))) => s.handle_binary(&b),
                    Some(Ok(Message::Close(_))) | None => break,
                    Some(Err(e)) => {
                        // An over-long message: say so with 1009 instead of vanishing (1006).
                        if e.to_string().to_ascii_lowercase().contains("too long") {
                            let reason = format!("message over the {} MB limit", MAX_MESSAGE_BYTES >> 20);
                            s.ctl.send(Message::Close(Some(axum::extract::ws::CloseFrame { code: 1009, reason: reason.into() })), 0);
                            let _ = tokio::time::timeout(Duration::from_secs(1), sender).await;
                            return;
                        }
                        break;
                    }
                    Some(Ok(_)) => {} // ping/pong: answered by axum, counted as heard
                }
            },
            p = params_rx.recv() => {
                match p {
                    Ok(view) => s.params_changed(&view),
                    Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {
                        let view = s.st.params.read().unwrap().view();
                        s.params_changed(&view);
                    }
                    Err(_) => {}
                }
                refresh = true;
            },
            e = progress_rx.recv() => {
                library_dirty = true;
                if let Ok(e) = e {
                    let mine = matches!(&s.mode, Mode::Song { id, .. } if *id == e.song);
                    // Another song's news only when its state changes, and at most
                    // OTHER_PROGRESS_PER_S a second: a scan of 10,000 songs makes 10,000 of
                    // them, and the `library` message below sums them up.
                    let others_ok = e.status != "analyzing" && others.allow();
                    if mine || others_ok {
                        s.send_ctl(&ServerMsg::AnalysisProgress { song: &e.song, progress: e.progress, status: e.status });
                    }
                    if mine && e.status == "ready" {
                        // The stored frames replace those of the analysis in progress.
                        if let Mode::Song { cursor, .. } = &mut s.mode {
                            *cursor = None;
                        }
                        refresh = true;
                    }
                }
            }
            _ = library_ticker.tick(), if library_dirty => {
                library_dirty = false;
                let status: LibraryStatus = s.st.library.status();
                if last_library.as_ref() != Some(&status) {
                    s.send_ctl(&ServerMsg::Library { library: &status });
                    last_library = Some(status);
                }
            }
        }
        if refresh && matches!(s.mode, Mode::Song { playing: false, .. }) {
            s.tick();
        }
        if sender.is_finished() {
            break;
        }
    }
    sender.abort();
}
