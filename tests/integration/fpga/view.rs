//! Frame-interleaved views (issue 22): K boards take successive frames in turn, frames go
//! out in order with the board and song time that made them, clients of one view share it,
//! the process cap holds over all views with a `busy` error, and frames are rendered ahead
//! by the boards' latency so they show the song as it is when they arrive.

use raybeat_core::{Error, ParamFrame};
use raybeat_fpga::model::default_cache_dir;
use raybeat_fpga::sdf::FpgaScene;
use raybeat_fpga::{BoardFrame, Clock, FpgaService, FrameAhead, ViewEvent, ViewKey};
use super::verilator_or_skip;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// A song that plays from `t0`: its frame at song time t carries t (and index t x 60).
struct PlayingSong {
    t0: Instant,
}

impl PlayingSong {
    fn now(&self) -> f64 {
        self.t0.elapsed().as_secs_f64()
    }
}

impl FrameAhead for PlayingSong {
    fn frame_at(&self, at: Instant) -> ParamFrame {
        let t = at.saturating_duration_since(self.t0).as_secs_f64();
        let mut f = ParamFrame::silent(t);
        f.index = (t * 60.0) as u64;
        f
    }
    fn advancing(&self) -> bool {
        true
    }
}

/// Optimised models (about 7x faster frames than the unoptimised test build, for 25% more
/// build time): the timings below are about the service, not a slow model.
/// These tests time the boards: one at a time, so that they do not share two cores.
static ONE_AT_A_TIME: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

fn service(boards: usize, cap: usize) -> Arc<FpgaService> {
    Arc::new(FpgaService::with_model(default_cache_dir(), 4, false).with_boards(boards).with_max_processes(cap))
}

const SMALL: (u32, u32) = (160, 120);

fn key(scene: FpgaScene) -> ViewKey {
    ViewKey { scene, width: SMALL.0, height: SMALL.1 }
}

async fn next_frame(sub: &mut raybeat_fpga::Subscription, within: Duration) -> Arc<BoardFrame> {
    loop {
        match tokio::time::timeout(within, sub.next()).await.expect("a frame in time") {
            ViewEvent::Frame(f) => return f,
            ViewEvent::Error(e) => panic!("view error: {e}"),
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_boards_take_turns_frames_come_in_order_and_two_clients_share_them() {
    if !verilator_or_skip() {
        return;
    }
    let _one = ONE_AT_A_TIME.lock().await;
    let svc = service(2, 2);
    let song = Arc::new(PlayingSong { t0: Instant::now() });
    let (_tx, clock) = watch::channel(song.clone() as Clock);
    let mut a = svc.watch(key(FpgaScene::Box), clock.clone()).unwrap();
    // the first frame may wait for the model build
    let first = next_frame(&mut a, Duration::from_secs(400)).await;
    assert_eq!((first.frame.width, first.frame.height), SMALL);
    let mut b = svc.watch(key(FpgaScene::Box), clock.clone()).unwrap();
    let mut seen_a = Vec::new();
    let mut seen_b = Vec::new();
    for _ in 0..10 {
        seen_a.push(next_frame(&mut a, Duration::from_secs(60)).await);
    }
    for _ in 0..3 {
        seen_b.push(next_frame(&mut b, Duration::from_secs(60)).await);
    }
    assert!(svc.processes() <= 2, "{} processes for a view of 2 boards", svc.processes());
    let boards: std::collections::BTreeSet<usize> = seen_a.iter().map(|f| f.board).collect();
    assert_eq!(boards.len(), 2, "both boards made frames: {boards:?}");
    for w in seen_a.windows(2) {
        assert!(w[1].seq > w[0].seq, "frames go out in dispatch order: {} then {}", w[0].seq, w[1].seq);
        assert!(w[1].time >= w[0].time, "song time never goes back: {} then {}", w[0].time, w[1].time);
    }
    // the second client joined the same view: it hears the frames the first one hears
    let seqs_a: std::collections::BTreeSet<u64> = seen_a.iter().map(|f| f.seq).collect();
    assert!(seen_b.iter().all(|f| seqs_a.contains(&f.seq) || f.seq > seen_a.last().unwrap().seq), "one view, one sequence");
    assert_eq!(svc.processes(), 2, "two clients of one view share its two boards");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_are_rendered_for_the_song_time_at_which_they_arrive() {
    if !verilator_or_skip() {
        return;
    }
    let _one = ONE_AT_A_TIME.lock().await;
    let svc = service(1, 1);
    let song = Arc::new(PlayingSong { t0: Instant::now() });
    let (_tx, clock) = watch::channel(song.clone() as Clock);
    // the page's size: a latency of a few tenths of a second, long against the jitter
    let mut v = svc.watch(ViewKey { scene: FpgaScene::Box, width: 320, height: 240 }, clock).unwrap();
    next_frame(&mut v, Duration::from_secs(400)).await;
    // the latency estimate settles over a few frames
    for _ in 0..4 {
        next_frame(&mut v, Duration::from_secs(60)).await;
    }
    // Each frame's lag when it arrives, with the lookahead and as it would be without it
    // (rendered for its dispatch moment, `ahead` earlier in the song).
    let (mut with, mut without, mut latency) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..8 {
        let f = next_frame(&mut v, Duration::from_secs(60)).await;
        let now = song.now();
        assert!(f.ahead_ms > 0.0);
        with.push((now - f.time).abs());
        without.push(now - (f.time - f.ahead_ms / 1e3));
        latency.push(f.latency_ms / 1e3);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    // The lookahead aims at the median latency so far; what it cannot remove is how far a
    // frame's latency strays from that (a loaded machine makes frames slower one by one).
    let m = median(&mut latency.clone());
    let mut stray: Vec<f64> = latency.iter().map(|l| (l - m).abs()).collect();
    let stray = median(&mut stray);
    let (with, without) = (median(&mut with), median(&mut without));
    eprintln!("median lag at arrival {with:.3} s; without the lookahead {without:.3} s; median latency {m:.3} s, straying by {stray:.3} s");
    assert!(
        with < 0.5 * without || with <= 2.0 * stray + 0.03,
        "median |arrival song time - frame time| {with:.3} s against {without:.3} s without looking ahead (latency strays by {stray:.3} s)"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ten_views_at_once_never_exceed_the_cap_and_those_over_it_hear_busy_at_once() {
    if !verilator_or_skip() {
        return;
    }
    let _one = ONE_AT_A_TIME.lock().await;
    let svc = service(1, 2);
    let (_tx, clock) = watch::channel(Arc::new(ParamFrame::silent(0.0)) as Clock);
    // the models of these scenes are built first, so the 2 s below measures the service
    let scenes = [FpgaScene::Box, FpgaScene::parse("crosses").unwrap()];
    for s in scenes {
        let mut v = svc.watch(key(s), clock.clone()).unwrap();
        next_frame(&mut v, Duration::from_secs(400)).await;
    }
    // ten clients, two for each of five scenes: the two running models (within the cap)
    // serve four of them; the other three scenes would need processes beyond it
    let all = ["box", "crosses", "menger", "sierpinski", "shapes"];
    let t0 = Instant::now();
    let mut subs = Vec::new();
    for i in 0..10 {
        let s = FpgaScene::parse(all[i % all.len()]).unwrap();
        subs.push((s, svc.watch(key(s), clock.clone()).unwrap()));
    }
    let mut outcomes = Vec::new();
    let mut max_processes = 0;
    for (s, sub) in subs.iter_mut() {
        let left = Duration::from_secs(2).saturating_sub(t0.elapsed());
        let e = tokio::time::timeout(left, sub.next()).await;
        max_processes = max_processes.max(svc.processes());
        match e {
            Ok(ViewEvent::Frame(_)) => outcomes.push((*s, "frame")),
            Ok(ViewEvent::Error(e)) if matches!(*e, Error::Busy(_)) => outcomes.push((*s, "busy")),
            Ok(ViewEvent::Error(e)) => panic!("{s:?}: {e}"),
            Err(_) => panic!("{s:?}: neither a frame nor busy within 2 s (outcomes so far {outcomes:?})"),
        }
    }
    assert!(max_processes <= 2, "{max_processes} model processes with a cap of 2");
    let frames = outcomes.iter().filter(|(_, o)| *o == "frame").count();
    let busy = outcomes.iter().filter(|(_, o)| *o == "busy").count();
    assert_eq!((frames, busy), (4, 6), "box and crosses clients get frames, the rest hear busy: {outcomes:?}");
}
