//! WebSocket messages of `/api/ws`, protocol version [`PROTOCOL_VERSION`].
//! Documented in docs/protocol.md. Text frames carry JSON objects tagged by `type`;
//! binary frames from the client carry live PCM (little-endian f32, mono) after `live_start`.

use raybeat_core::frame::ParamFrame;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub const PROTOCOL_VERSION: u32 = 1;

/// Client to server.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ClientMsg {
    /// First message; `v` is the protocol version the client speaks.
    Hello {
        v: u32,
        #[serde(default)]
        #[cfg_attr(test, ts(optional))]
        client: Option<String>,
    },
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
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMsg<'a> {
    Hello { v: u32, server: &'static str, fps: f32, frame_version: u32 },
    /// One ParamFrame, stamped in song time (`frame.time`); `sent_at_ms` is the server's
    /// wall clock (ms since the Unix epoch) when the frame left, for lag measurements.
    /// `globals` is the WGSL uniform block packed for this frame by `render::uniforms`
    /// (for a 1x1 target: the page fills in its own resolution and pixel angle), so the page
    /// and the headless renderer feed the shaders identical numbers.
    Frame {
        song: &'a str,
        playing: bool,
        sent_at_ms: f64,
        globals: &'a [f32],
        #[cfg_attr(test, ts(type = "ParamFrame"))]
        frame: &'a ParamFrame,
    },
    ParamsChanged { params: &'a super::params::ParamsView },
    /// A song's analysis moved on (`status`: queued, analyzing, ready, failed).
    AnalysisProgress { song: &'a str, progress: f32, status: &'a str },
    /// The library's counts, at most twice a second while they change.
    Library { library: &'a raybeat_store::LibraryStatus },
    Error { code: &'a str, message: &'a str },
}

/// Overrides in `set_params` use the same map type as REST.
pub type Overrides = BTreeMap<String, f32>;

/// Where the protocol types are committed for the page, and the command that rewrites them.
pub const PROTOCOL_TS_PATH: &str = "web/src/generated/protocol.ts";
pub const PROTOCOL_TS_REGENERATE: &str = "cargo test -p raybeat-api protocol_typescript";

#[cfg(test)]
mod tests {
    use super::*;

    /// The page's WebSocket messages and the REST bodies they share (ts-rs); ParamFrame and
    /// Mapping come from the core crate's generated file.
    fn protocol_typescript() -> String {
        use super::super::library::{SongInfo, SongPage};
        use raybeat_store::LibraryStatus;
        use super::super::params::{ParamsPatch, ParamsView};
        use ts_rs::{Config, TS};
        fn decl<T: TS>(cfg: &Config) -> String {
            format!("{}export {}\n\n", T::docs().unwrap_or_default(), T::decl(cfg))
        }
        let cfg = Config::new().with_large_int("number");
        let header = format!(
            "// Generated from server/api/src/{{protocol,params,library}}.rs (ts-rs) by `BLESS=1 {PROTOCOL_TS_REGENERATE}`; do not edit.\n\n\
             import type {{ Mapping, ParamFrame }} from './frame';\n\n\
             /** Version of the WebSocket protocol (`hello.v`). */\nexport const PROTOCOL_VERSION = {PROTOCOL_VERSION};\n\n"
        );
        raybeat_core::generated::typescript_file(&header, [
            decl::<ClientMsg>(&cfg),
            decl::<ServerMsg<'static>>(&cfg),
            decl::<ParamsView>(&cfg),
            decl::<ParamsPatch>(&cfg),
            decl::<SongInfo>(&cfg),
            decl::<LibraryStatus>(&cfg),
            decl::<SongPage>(&cfg),
        ])
    }

    /// web/src/generated/protocol.ts is what these definitions generate: the page's
    /// messages are never a hand-written mirror.
    #[test]
    fn protocol_typescript_matches_the_committed_file() {
        raybeat_core::generated::check_or_bless(PROTOCOL_TS_PATH, &protocol_typescript(), PROTOCOL_TS_REGENERATE);
    }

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
