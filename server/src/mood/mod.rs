//! mood subsystem. PLACEHOLDER until the `mood` branch lands: the tracker reports the
//! "unknown" mood and the default visual configuration; nothing is estimated here yet.
use crate::frame::ParamFrame;

#[derive(serde::Serialize, Debug, Clone)]
pub struct SongMood {
    pub label: String,
}

pub struct MoodTracker;

impl MoodTracker {
    pub fn new(_sample_rate: u32) -> Self {
        MoodTracker
    }
    pub fn push(&mut self, _mono: &[f32]) {}
    pub fn apply(&mut self, _frame: &mut ParamFrame) {}
}

pub fn analyze_song(_audio: &crate::audio::decode::DecodedAudio) -> crate::Result<SongMood> {
    Err(crate::Error::Unavailable("mood estimation is not built yet".into()))
}
