//! Frame-interleaved views: the K boards (model processes) of one scene take the next
//! frame's registers in turn, like K boards on one video bus (docs/fpga.md, "Boards").
//!
//! * Frames are dispatched evenly, one every (measured frame latency / working boards), so
//!   they arrive steadily instead of in bursts of K.
//! * Each frame is rendered for the song time it will be shown at: the clock is asked for
//!   the music `ahead` seconds after now, `ahead` being the boards' measured latency, so a
//!   page that shows each frame at its song time shows the song as it is now.
//! * Frames go out in dispatch order: one that finishes after a newer one is dropped.
//! * Every client of the same scene and size shares one view; the view stops when its last
//!   client leaves, and its boards are then reaped like any idle model.

use super::registers::Registers;
use super::sdf::FpgaScene;
use super::service::{FpgaFrame, FpgaService};
use raybeat_core::{Error, ParamFrame, Result};
use serde::Serialize;
use std::collections::VecDeque;
use std::sync::{Arc, Weak};
use std::time::{Duration, Instant};
use tokio::sync::{broadcast, oneshot, watch};
use tokio::task::JoinSet;

/// What a view renders: the music's frame at a moment after now.
pub trait FrameAhead: Send + Sync {
    /// The frame of the music at the wall-clock moment `at` (an instant, not an offset, so
    /// that frames aimed at later moments never show earlier song times). A source that
    /// cannot look ahead (live input, a fixed frame) gives its newest frame; the stats then
    /// show the lag.
    fn frame_at(&self, at: Instant) -> ParamFrame;
    /// True while the music moves on without a new clock (a song playing): the view keeps
    /// rendering. False: the view renders once per new clock.
    fn advancing(&self) -> bool {
        false
    }
}

/// A fixed frame: no lookahead, one render per new frame.
impl FrameAhead for ParamFrame {
    fn frame_at(&self, _at: Instant) -> ParamFrame {
        self.clone()
    }
}

/// The newest clock, published by the server's streams (`api::ws`).
pub type Clock = Arc<dyn FrameAhead>;

/// One view: a scene at a size. Clients asking for the same key share its frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ViewKey {
    pub scene: FpgaScene,
    pub width: u32,
    pub height: u32,
}

/// A finished frame of a view and where it came from.
#[derive(Debug, Clone, Serialize)]
pub struct BoardFrame {
    #[serde(flatten)]
    pub frame: FpgaFrame,
    /// The board (model process) that made it, 0-based.
    pub board: usize,
    /// Boards working on the view when it was dispatched.
    pub boards: usize,
    /// Dispatch order within the view.
    pub seq: u64,
    /// The ParamFrame's index and song time the registers came from.
    pub index: u64,
    pub time: f64,
    /// How far after "now" the frame was asked for (the expected latency).
    pub ahead_ms: f64,
    /// Dispatch to finished, including the wait for the board.
    pub latency_ms: f64,
    /// Frames of this view dropped so far because a newer one was out first.
    pub dropped: u64,
}

/// What a view's clients hear.
#[derive(Debug, Clone)]
pub enum ViewEvent {
    Frame(Arc<BoardFrame>),
    Error(Arc<Error>),
}

/// Held by a view's clients; when the last one goes, the view's task stops.
pub struct ViewShared {
    tx: broadcast::Sender<ViewEvent>,
    _stop: oneshot::Sender<()>,
}

/// One client's handle on a view.
pub struct Subscription {
    _view: Arc<ViewShared>,
    rx: broadcast::Receiver<ViewEvent>,
}

impl Subscription {
    /// The view's next event; a client too slow for the view skips to the newest ones.
    pub async fn next(&mut self) -> ViewEvent {
        loop {
            match self.rx.recv().await {
                Ok(e) => return e,
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                // the sender lives in ViewShared, which this subscription holds
                Err(broadcast::error::RecvError::Closed) => return ViewEvent::Error(Arc::new(Error::Internal("the FPGA view ended".into()))),
            }
        }
    }
}

/// Frames the view's latency estimate (their median) looks back over. Three: one slow frame
/// does not move it, and two frames at a new speed (the machine got busier or quieter) do.
/// With 8, frames rendered while other work held the cores kept the estimate at twice the
/// latency for four frames after the work ended, and those frames showed the song 0.4 s
/// early (a fresh-clone test run).
const LATENCY_WINDOW: usize = 3;
/// Added to the expected latency when asking for the frame ahead: sending and drawing it.
const AHEAD_MARGIN: Duration = Duration::from_millis(30);
/// A board told `busy` (the process cap) sits out this long before it asks again.
const BENCH: Duration = Duration::from_secs(5);
/// After an error that will not clear by itself (no Verilator, a failed build), wait this
/// long before the next try rather than spin on it.
const ERROR_PAUSE: Duration = Duration::from_millis(500);

impl FpgaService {
    /// Watch `key`: the view of that scene and size, shared with its other clients, started
    /// on first use and driven by the newest `clock`. Busy (the process cap) and other
    /// errors arrive as [`ViewEvent::Error`].
    pub fn watch(self: &Arc<Self>, key: ViewKey, clock: watch::Receiver<Clock>) -> Result<Subscription> {
        super::registers::check_view_size(key.width, key.height)?;
        let mut views = self.views.lock().map_err(|_| Error::Internal("fpga views lock poisoned".into()))?;
        views.retain(|_, v| v.strong_count() > 0);
        if let Some(view) = views.get(&key).and_then(Weak::upgrade) {
            let rx = view.tx.subscribe();
            return Ok(Subscription { _view: view, rx });
        }
        let (tx, rx) = broadcast::channel(4);
        let (stop_tx, stop_rx) = oneshot::channel();
        let view = Arc::new(ViewShared { tx: tx.clone(), _stop: stop_tx });
        views.insert(key, Arc::downgrade(&view));
        tokio::spawn(run_view(Arc::clone(self), key, clock, tx, stop_rx));
        Ok(Subscription { _view: view, rx })
    }

    /// True while some client watches a view of `scene`.
    pub(crate) fn watched(&self, scene: FpgaScene) -> bool {
        self.views.lock().is_ok_and(|v| v.iter().any(|(k, w)| k.scene == scene && w.strong_count() > 0))
    }
}

/// What one dispatched frame came back with.
struct Done {
    board: usize,
    boards: usize,
    seq: u64,
    index: u64,
    time: f64,
    ahead: Duration,
    latency: Duration,
    result: Result<FpgaFrame>,
}

/// The view's dispatcher: keeps its boards busy with successive frames until `stop` fires.
async fn run_view(svc: Arc<FpgaService>, key: ViewKey, mut clock: watch::Receiver<Clock>, tx: broadcast::Sender<ViewEvent>, mut stop: oneshot::Receiver<()>) {
    let k = svc.boards().min(svc.max_processes()).max(1);
    let mut idle: Vec<usize> = (0..k).rev().collect();
    let mut benched: Vec<(usize, Instant)> = Vec::new();
    let mut inflight: JoinSet<Done> = JoinSet::new();
    let mut latencies: VecDeque<Duration> = VecDeque::new();
    let (mut seq, mut last_sent, mut dropped) = (0u64, 0u64, 0u64);
    let mut last_dispatch: Option<Instant> = None;
    // the wall-clock moment the newest dispatched frame was rendered for
    let mut last_aim: Option<Instant> = None;
    let mut hold_until = Instant::now();
    // a new clock since the last dispatch (the first clock counts as new)
    let mut fresh = true;
    let send = |e: ViewEvent| {
        let _ = tx.send(e);
    };
    loop {
        let now = Instant::now();
        benched.retain(|(b, until)| {
            let back = *until <= now;
            if back {
                idle.push(*b);
            }
            !back
        });
        let working = k - benched.len();
        let estimate = median(&latencies);
        let advancing = clock.borrow().advancing();
        // The first frame goes alone (it may wait for a build); after it, one frame every
        // latency / working boards, so the boards' frames come out evenly spaced.
        let next_at = match (last_dispatch, estimate) {
            (None, _) => now,
            (Some(t), Some(e)) => t + e / working.max(1) as u32,
            (Some(_), None) => now,
        }
        .max(hold_until);
        let may_dispatch = !idle.is_empty() && (estimate.is_some() || inflight.is_empty()) && (fresh || advancing);
        let wake = tokio::time::Instant::from_std(next_at.max(now));
        let bench_end = benched.iter().map(|(_, t)| *t).min();
        tokio::select! {
            _ = &mut stop => break,
            Some(done) = inflight.join_next(), if !inflight.is_empty() => {
                let done = match done {
                    Ok(d) => d,
                    Err(e) => {
                        send(ViewEvent::Error(Arc::new(Error::Internal(format!("fpga board task: {e}")))));
                        continue;
                    }
                };
                match done.result {
                    Ok(frame) => {
                        idle.push(done.board);
                        // A frame that waited for a build or a process start says nothing
                        // about the next one: its simulation time stands in.
                        let sim = Duration::from_secs_f64(frame.sim_ms / 1e3);
                        latencies.push_back(if done.latency < sim * 2 + Duration::from_millis(100) { done.latency } else { sim });
                        if latencies.len() > LATENCY_WINDOW {
                            latencies.pop_front();
                        }
                        if done.seq < last_sent {
                            dropped += 1; // a newer frame is already out: showing this one would go back in time
                            continue;
                        }
                        last_sent = done.seq;
                        send(ViewEvent::Frame(Arc::new(BoardFrame {
                            frame,
                            board: done.board,
                            boards: done.boards,
                            seq: done.seq,
                            index: done.index,
                            time: done.time,
                            ahead_ms: done.ahead.as_secs_f64() * 1e3,
                            latency_ms: done.latency.as_secs_f64() * 1e3,
                            dropped,
                        })));
                    }
                    Err(Error::Busy(msg)) => {
                        benched.push((done.board, Instant::now() + BENCH));
                        // only when no board of this view works is the client told
                        if benched.len() == k {
                            send(ViewEvent::Error(Arc::new(Error::Busy(msg))));
                        }
                    }
                    Err(e) => {
                        idle.push(done.board);
                        if matches!(e, Error::Unavailable(_) | Error::Internal(_)) {
                            hold_until = Instant::now() + ERROR_PAUSE;
                        }
                        send(ViewEvent::Error(Arc::new(e)));
                    }
                }
            }
            _ = tokio::time::sleep_until(wake), if may_dispatch => {
                let Some(board) = idle.pop() else { continue };
                // Never aim before the previous frame's moment: when the estimate falls, a
                // frame would otherwise show an earlier song time than the one before it.
                let now = Instant::now();
                let aim = (now + estimate.unwrap_or(Duration::ZERO) + AHEAD_MARGIN).max(last_aim.unwrap_or(now));
                last_aim = Some(aim);
                let ahead = aim - now;
                let frame = clock.borrow_and_update().frame_at(aim);
                fresh = false;
                let regs = Registers::from_frame(&frame, key.scene.name()).with_size(key.width, key.height);
                seq += 1;
                let (svc, scene, this_seq) = (Arc::clone(&svc), key.scene, seq);
                let dispatched = now;
                last_dispatch = Some(dispatched);
                inflight.spawn(async move {
                    let result = svc.render_on(scene, board, &regs).await;
                    Done { board, boards: working, seq: this_seq, index: frame.index, time: frame.time, ahead, latency: dispatched.elapsed(), result }
                });
            }
            changed = clock.changed(), if !fresh => {
                if changed.is_err() {
                    break; // the server is going away
                }
                fresh = true;
            }
            _ = tokio::time::sleep_until(tokio::time::Instant::from_std(bench_end.unwrap_or(now))), if bench_end.is_some() => {}
        }
    }
    // dropping the JoinSet aborts the frames in flight; their boards go idle
}

fn median(v: &VecDeque<Duration>) -> Option<Duration> {
    let mut s: Vec<Duration> = v.iter().copied().collect();
    s.sort();
    s.get(s.len() / 2).copied()
}
