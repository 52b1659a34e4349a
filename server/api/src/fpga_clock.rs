//! The clock the FPGA views render by (`raybeat_fpga::view`), published by a session on
//! every tick. For a song it gives the frame of any time after now (the stored frames with
//! a copy of the session's rig applied), so the boards render the song time at which each
//! frame will be shown; for live input it is the newest frame, and the view's stats show
//! the lag that leaves.

use raybeat_core::frame::ParamFrame;
use raybeat_core::rig::Rig;
use raybeat_fpga::FrameAhead;
use raybeat_store::FrameCursor;
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

/// A song's clock at one tick.
pub struct SongClock {
    pub cursor: Mutex<FrameCursor>,
    /// The song time (with the stream's lead) at `at`.
    pub t: f64,
    pub at: Instant,
    pub playing: bool,
    pub fps: f32,
    /// The session's rig after this tick's frame, and its overrides.
    pub rig: Rig,
    pub overrides: BTreeMap<String, f32>,
}

impl FrameAhead for SongClock {
    fn frame_at(&self, at: Instant) -> ParamFrame {
        let t = if self.playing { self.t + at.saturating_duration_since(self.at).as_secs_f64() } else { self.t };
        let mut frame = match self.cursor.lock() {
            Ok(mut c) => frame_or_silence(Some(&mut c), t, self.fps),
            Err(_) => frame_or_silence(None, t, self.fps),
        };
        self.rig.clone().resolve(&mut frame, &self.overrides);
        frame
    }

    fn advancing(&self) -> bool {
        self.playing
    }
}

/// The song's frame at `t`, or silence at the right index where it is not analysed that far.
pub fn frame_or_silence(cursor: Option<&mut FrameCursor>, t: f64, fps: f32) -> ParamFrame {
    match cursor.and_then(|c| c.frame_at(t, fps)) {
        Some(f) => f,
        None => {
            let mut f = ParamFrame::silent(t);
            f.index = (t.max(0.0) * fps as f64) as u64;
            f.time = f.index as f64 / fps as f64;
            f
        }
    }
}
