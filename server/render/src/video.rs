//! Offline export: frames to a PNG sequence or piped to ffmpeg as raw RGBA (H.264 in mp4,
//! with the song's audio muxed in).

use raybeat_core::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// The ffmpeg program: `RAYBEAT_FFMPEG` if set, else `ffmpeg` on PATH.
pub fn ffmpeg_program() -> PathBuf {
    std::env::var_os("RAYBEAT_FFMPEG").map(PathBuf::from).unwrap_or_else(|| PathBuf::from("ffmpeg"))
}

/// Check that ffmpeg runs; a clear `Unavailable` error otherwise.
pub fn check_ffmpeg() -> Result<()> {
    let prog = ffmpeg_program();
    match Command::new(&prog).arg("-version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(Error::Unavailable(format!("{} -version failed ({s}); install the Debian package ffmpeg", prog.display()))),
        Err(e) => Err(Error::Unavailable(format!(
            "ffmpeg is needed for video output but {} could not be run ({e}); install the Debian package ffmpeg, or write a PNG sequence with --out DIR/",
            prog.display()
        ))),
    }
}

/// Encodes RGBA frames to an mp4 through an ffmpeg child process.
pub struct FfmpegWriter {
    child: Child,
    stdin: Option<ChildStdin>,
    path: PathBuf,
    frame_bytes: usize,
}

impl FfmpegWriter {
    /// `audio`: a file to mux and the second of it the video's first frame shows (a clip
    /// from `--start 40` gets the sound from 40 s, not from the song's beginning).
    pub fn start(path: &Path, width: u32, height: u32, fps: u32, audio: Option<(&Path, f64)>) -> Result<FfmpegWriter> {
        check_ffmpeg()?;
        let mut cmd = Command::new(ffmpeg_program());
        cmd.args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{width}x{height}"), "-r", &fps.to_string(), "-i", "-"]);
        if let Some((a, from_s)) = audio {
            // -ss before -i seeks the input: on a WAV that is exact to the sample.
            cmd.args(["-ss", &format!("{:.6}", from_s.max(0.0))]).arg("-i").arg(a).args(["-map", "0:v", "-map", "1:a", "-c:a", "aac", "-b:a", "192k", "-shortest"]);
        }
        // yuv420p needs even sizes: pad by one pixel where needed.
        cmd.args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast", "-crf", "18", "-pix_fmt", "yuv420p"])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(|e| Error::Unavailable(format!("could not start ffmpeg: {e}")))?;
        let stdin = child.stdin.take();
        Ok(FfmpegWriter { child, stdin, path: path.to_path_buf(), frame_bytes: (width * height * 4) as usize })
    }

    pub fn write_frame(&mut self, rgba: &[u8]) -> Result<()> {
        if rgba.len() != self.frame_bytes {
            return Err(Error::Internal(format!("frame of {} bytes, expected {}", rgba.len(), self.frame_bytes)));
        }
        let stdin = self.stdin.as_mut().ok_or_else(|| Error::Internal("ffmpeg input already closed".into()))?;
        stdin.write_all(rgba).map_err(|e| Error::Unavailable(format!("ffmpeg stopped reading frames: {e}")))
    }

    /// Close the input and wait for ffmpeg; its error output is returned on failure.
    pub fn finish(mut self) -> Result<()> {
        drop(self.stdin.take());
        let out = self.child.wait_with_output().map_err(|e| Error::Internal(format!("waiting for ffmpeg: {e}")))?;
        if !out.status.success() {
            return Err(Error::Internal(format!(
                "ffmpeg failed writing {} ({}): {}",
                self.path.display(),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        Ok(())
    }
}

/// Write 16-bit PCM WAV (interleaved f32 samples in -1..1), for muxing in-memory audio.
pub fn write_wav(path: &Path, samples: &[f32], channels: u16, sample_rate: u32) -> Result<()> {
    let data_len = (samples.len() * 2) as u32;
    let mut b = Vec::with_capacity(44 + data_len as usize);
    b.extend_from_slice(b"RIFF");
    b.extend_from_slice(&(36 + data_len).to_le_bytes());
    b.extend_from_slice(b"WAVEfmt ");
    b.extend_from_slice(&16u32.to_le_bytes());
    b.extend_from_slice(&1u16.to_le_bytes());
    b.extend_from_slice(&channels.to_le_bytes());
    b.extend_from_slice(&sample_rate.to_le_bytes());
    b.extend_from_slice(&(sample_rate * channels as u32 * 2).to_le_bytes());
    b.extend_from_slice(&(channels * 2).to_le_bytes());
    b.extend_from_slice(&16u16.to_le_bytes());
    b.extend_from_slice(b"data");
    b.extend_from_slice(&data_len.to_le_bytes());
    for s in samples {
        let v = (s.clamp(-1.0, 1.0) * 32767.0).round() as i16;
        b.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, b).map_err(|e| Error::user_file(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_ffmpeg_is_a_clear_unavailable_error() {
        // Only this test sets the variable, and it restores it; the check reads it once.
        let prev = std::env::var_os("RAYBEAT_FFMPEG");
        std::env::set_var("RAYBEAT_FFMPEG", "/nonexistent/ffmpeg-raybeat");
        let e = check_ffmpeg().unwrap_err();
        match prev {
            Some(v) => std::env::set_var("RAYBEAT_FFMPEG", v),
            None => std::env::remove_var("RAYBEAT_FFMPEG"),
        }
        assert!(matches!(e, Error::Unavailable(_)));
        assert!(e.to_string().contains("install the Debian package ffmpeg"), "{e}");
    }
}
