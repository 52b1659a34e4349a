//! WebSocket messages of `/api/ws`, protocol version [`PROTOCOL_VERSION`].
//! Documented in docs/protocol.md. Text frames carry JSON objects tagged by `type`;
//! binary frames from the client carry live PCM (little-endian f32, mono) after `live_start`.

use raybeat_core::frame::ParamFrame;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub const PROTOCOL_VERSION: u32 = 1;

/// Client to server.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ClientMsg {
    /// First message; `v` is the protocol version the client speaks.
    Hello { v: u32, #[serde(default)] client: Option<String> },
    /// Start (or switch to) a song at `position` seconds, playing.
    Play { song: String, #[serde(default)] position: f64 },
    /// The audio element's playback position, sent regularly (the server's clock).
    Position { t: f64 },
    Pause,
    /// Jump to `t` seconds, keeping the play/pause state.
    Seek { t: f64 },
    /// Same body as `PATCH /api/params`.
    SetParams { #[serde(flatten)] patch: super::params::ParamsPatch },
    /// Live input: binary PCM chunks follow, mono f32 LE at `sample_rate`.
    LiveStart { sample_rate: u32 },
    LiveStop,
}

/// Server to client.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMsg<'a> {
    Hello { v: u32, server: &'static str, fps: f32, frame_version: u32 },
    /// One ParamFrame, stamped in song time (`frame.time`); `sent_at_ms` is the server's
    /// wall clock (ms since the Unix epoch) when the frame left, for lag measurements.
    /// `globals` is the WGSL uniform block packed for this frame by `render::uniforms`
    /// (for a 1x1 target: the page fills in its own resolution and pixel angle), so the page
    /// and the headless renderer feed the shaders identical numbers.
    Frame { song: &'a str, playing: bool, sent_at_ms: f64, globals: &'a [f32], frame: &'a ParamFrame },
    ParamsChanged { params: &'a super::params::ParamsView },
    AnalysisProgress { song: &'a str, progress: f32, status: &'a str },
    Error { code: &'a str, message: &'a str },
}

/// Overrides in `set_params` use the same map type as REST.
pub type Overrides = BTreeMap<String, f32>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn client_messages_parse_from_documented_json() {
        let m: ClientMsg = serde_json::from_str(r#"{"type":"play","song":"demo","position":1.5}"#).unwrap();
        assert_eq!(m, ClientMsg::Play { song: "demo".into(), position: 1.5 });
        let m: ClientMsg = serde_json::from_str(r#"{"type":"position","t":3.0}"#).unwrap();
        assert_eq!(m, ClientMsg::Position { t: 3.0 });
        let m: ClientMsg = serde_json::from_str(r#"{"type":"live_start","sample_rate":48000}"#).unwrap();
        assert_eq!(m, ClientMsg::LiveStart { sample_rate: 48000 });
        assert!(serde_json::from_str::<ClientMsg>(r#"{"type":"warp"}"#).is_err());
        assert!(serde_json::from_str::<ClientMsg>(r#"{"type":"position"}"#).is_err());
    }
}
