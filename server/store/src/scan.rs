//! Folder scans: every audio file under a folder (recursively, as music libraries nest
//! artist/album folders) compared with the library's rows. Unchanged files (same size and
//! modification time) cost one `stat`; a file whose size or time changed is hashed, and
//! re-analysed only when its bytes changed; a new file is added; a row whose file is gone
//! is removed.

use crate::library::{hash_file, stat, Library};
use crate::row::{SongKind, SongRow, Status};
use raybeat_core::audio::decode::Container;
use raybeat_core::{Error, Result};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Folders deeper than this are not entered (a link loop or a pathological tree).
const MAX_DEPTH: usize = 16;

#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ScanReport {
    pub files: usize,
    pub added: usize,
    pub changed: usize,
    pub removed: usize,
    pub unchanged: usize,
}

/// Audio files under `dir`: every container the decoder reads (so every format an upload
/// may be stored as is found again), hidden files and folders and upload temporaries
/// skipped, symbolic links not followed.
pub fn audio_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), 0usize)];
    let top = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    drop(top);
    while let Some((d, depth)) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let name = e.file_name();
            if name.to_string_lossy().starts_with('.') {
                continue;
            }
            let Ok(ft) = e.file_type() else { continue };
            let p = e.path();
            if ft.is_dir() && depth < MAX_DEPTH {
                stack.push((p, depth + 1));
            } else if ft.is_file() && p.extension().and_then(|x| x.to_str()).and_then(Container::from_extension).is_some() {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Scans `dir` into the library as songs of `kind`.
pub fn scan(lib: &Library, dir: &Path, kind: SongKind) -> Result<ScanReport> {
    lib.set_scanning(true);
    let r = scan_inner(lib, dir, kind);
    lib.set_scanning(false);
    r
}

fn scan_inner(lib: &Library, dir: &Path, kind: SongKind) -> Result<ScanReport> {
    let files = audio_files(dir)?;
    let mut known = lib.rows_under(dir, kind);
    let mut report = ScanReport { files: files.len(), ..Default::default() };
    let (mut added, mut changed, mut touched) = (Vec::new(), Vec::new(), Vec::new());
    let mut seen = HashSet::new();
    for p in files {
        let Ok((size, mtime)) = stat(&p) else { continue };
        seen.insert(p.clone());
        match known.remove(&p) {
            None => {
                let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("song").to_string();
                let mut row = SongRow::new(stem.clone(), kind, p.clone(), stem);
                row.container = p.extension().and_then(|e| e.to_str()).and_then(Container::from_extension);
                (row.size, row.mtime_ns) = (size, mtime);
                added.push(row);
            }
            Some(mut row) if row.size != size || row.mtime_ns != mtime => {
                // Same bytes under a new time (a copy, a touch) keep their analysis.
                let hash = hash_file(&p).ok();
                let same = hash.is_some() && hash == row.hash;
                (row.size, row.mtime_ns) = (size, mtime);
                if same {
                    touched.push(row);
                    report.unchanged += 1;
                } else {
                    row.hash = hash;
                    if row.status == Status::Failed {
                        row.status = Status::Queued;
                    }
                    changed.push(row);
                }
            }
            Some(_) => report.unchanged += 1,
        }
    }
    let gone: Vec<String> = known.into_values().map(|r| r.id).collect();
    report.changed = changed.len();
    (report.added, report.removed) = lib.apply_scan(added, changed, touched, gone)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use raybeat_core::audio::analyzer::AnalyzerConfig;
    use raybeat_core::audio::decode::{encode_wav_i16, probe_file, DecodeLimits, DecodedAudio};

    /// A scan lists the folder without the index lock. An upload that lands between the
    /// listing and the scan's apply step is, to that scan, a new file (if listed) and a row
    /// without a listed file ("gone"). Neither may cost the upload its row or duplicate it.
    #[test]
    fn findings_made_stale_by_an_upload_lose_and_duplicate_nothing_while_really_gone_rows_go() {
        let dir = tempfile::tempdir().unwrap();
        let lib = Library::open(crate::StoreConfig::new(dir.path().to_path_buf(), AnalyzerConfig::default())).unwrap();
        let audio = DecodedAudio { sample_rate: 22_050, channels: 1, interleaved: vec![0.1; 22_050] };
        let upload = |name: &str| {
            let incoming = dir.path().join(format!("{name}.part"));
            std::fs::write(&incoming, encode_wav_i16(&audio)).unwrap();
            let probe = probe_file(&incoming, &DecodeLimits::server_default()).unwrap();
            lib.add_upload(name, &probe, &incoming).unwrap()
        };
        let kept = upload("kept");
        let stale_new = SongRow::new("kept".into(), SongKind::Upload, kept.path.clone(), "kept".into());
        let (added, removed) = lib.apply_scan(vec![stale_new], vec![], vec![], vec![kept.id.clone()]).unwrap();
        assert_eq!((added, removed), (0, 0));
        let uploads: Vec<SongRow> = lib.rows().into_iter().filter(|r| r.kind == SongKind::Upload).collect();
        assert_eq!(uploads.len(), 1, "{:?}", uploads.iter().map(|r| &r.id).collect::<Vec<_>>());
        assert_eq!(uploads[0].id, kept.id);

        let deleted = upload("deleted");
        std::fs::remove_file(&deleted.path).unwrap();
        assert_eq!(lib.apply_scan(vec![], vec![], vec![], vec![deleted.id.clone()]).unwrap(), (0, 1));
        assert!(lib.row(&deleted.id).is_none(), "a row whose file is really gone is removed");
        assert!(lib.row(&kept.id).is_some());
    }
}
