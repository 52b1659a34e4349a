//! The library's SQLite database (`<data>/library.sqlite`, WAL): one row per song, its
//! analysis summary and its frame blocks. Every change is one transaction, so a `kill -9`
//! at any moment leaves either the old or the new state of a song, never half of one.
//! `PRAGMA user_version` is the schema version; [`MIGRATIONS`] brings older files forward.

use crate::columns::StoredBlock;
use crate::row::{ResultColumns, SongKind, SongRow, Status};
use raybeat_core::audio::decode::Container;
use raybeat_core::SongSummary;
use rusqlite::{params, Connection, OptionalExtension};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Schema migrations, in order: `MIGRATIONS[i]` takes a file from version i to i + 1.
const MIGRATIONS: &[&str] = &[
    // 1: songs, analyses, frame blocks
    "CREATE TABLE songs (
        id TEXT PRIMARY KEY,
        kind TEXT NOT NULL,
        path TEXT NOT NULL UNIQUE,
        size INTEGER NOT NULL,
        mtime_ns INTEGER NOT NULL,
        hash TEXT,
        title TEXT NOT NULL,
        artist TEXT, album TEXT, track INTEGER,
        container TEXT, duration_s REAL, sample_rate INTEGER, channels INTEGER,
        status TEXT NOT NULL,
        error TEXT,
        added_at INTEGER NOT NULL,
        analysis_key TEXT,
        tempo_bpm REAL, tempo_confidence REAL, key TEXT, camelot TEXT, mood TEXT,
        energy REAL, valence REAL, beats INTEGER, onsets INTEGER
    );
    CREATE TABLE analyses (
        song_id TEXT PRIMARY KEY REFERENCES songs(id) ON DELETE CASCADE,
        analysis_key TEXT NOT NULL,
        summary BLOB NOT NULL
    );
    CREATE TABLE frame_blocks (
        song_id TEXT NOT NULL REFERENCES songs(id) ON DELETE CASCADE,
        block INTEGER NOT NULL,
        first_index INTEGER NOT NULL,
        frames INTEGER NOT NULL,
        raw_len INTEGER NOT NULL,
        data BLOB NOT NULL,
        PRIMARY KEY (song_id, block)
    ) WITHOUT ROWID;",
];

pub const SCHEMA_VERSION: u32 = MIGRATIONS.len() as u32;

pub type DbResult<T> = Result<T, DbError>;

#[derive(Debug)]
pub struct DbError(pub String);

impl std::fmt::Display for DbError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "library database: {}", self.0)
    }
}

impl std::error::Error for DbError {}

impl From<rusqlite::Error> for DbError {
    fn from(e: rusqlite::Error) -> Self {
        DbError(e.to_string())
    }
}

impl From<DbError> for raybeat_core::Error {
    fn from(e: DbError) -> Self {
        raybeat_core::Error::Internal(e.to_string())
    }
}

pub struct Db {
    conn: Mutex<Connection>,
    pub path: PathBuf,
}

const COLUMNS: &str = "id, kind, path, size, mtime_ns, hash, title, artist, album, track, container, duration_s, sample_rate, channels, \
     status, error, added_at, analysis_key, tempo_bpm, tempo_confidence, key, camelot, mood, energy, valence, beats, onsets";

fn row_from(r: &rusqlite::Row<'_>) -> rusqlite::Result<SongRow> {
    let kind: String = r.get(1)?;
    let status: String = r.get(14)?;
    let container: Option<String> = r.get(10)?;
    let tempo_bpm: Option<f64> = r.get(18)?;
    Ok(SongRow {
        id: r.get(0)?,
        kind: SongKind::parse(&kind).unwrap_or(SongKind::Library),
        path: PathBuf::from(r.get::<_, String>(2)?),
        size: r.get::<_, i64>(3)? as u64,
        mtime_ns: r.get(4)?,
        hash: r.get(5)?,
        title: r.get(6)?,
        artist: r.get(7)?,
        album: r.get(8)?,
        track: r.get::<_, Option<i64>>(9)?.map(|t| t as u32),
        container: container.as_deref().and_then(Container::from_extension),
        duration_s: r.get(11)?,
        sample_rate: r.get::<_, Option<i64>>(12)?.map(|v| v as u32),
        channels: r.get::<_, Option<i64>>(13)?.map(|v| v as u16),
        status: Status::parse(&status),
        error: r.get(15)?,
        added_at: r.get(16)?,
        analysis_key: r.get(17)?,
        result: match tempo_bpm {
            None => None,
            Some(bpm) => Some(ResultColumns {
                tempo_bpm: bpm as f32,
                tempo_confidence: r.get::<_, Option<f64>>(19)?.unwrap_or(0.0) as f32,
                key: r.get(20)?,
                camelot: r.get(21)?,
                mood: r.get(22)?,
                energy: r.get::<_, Option<f64>>(23)?.map(|v| v as f32),
                valence: r.get::<_, Option<f64>>(24)?.map(|v| v as f32),
                beats: r.get::<_, Option<i64>>(25)?.unwrap_or(0) as u32,
                onsets: r.get::<_, Option<i64>>(26)?.unwrap_or(0) as u32,
            }),
        },
    })
}

impl Db {
    /// Opens (or creates) the database and brings its schema to [`SCHEMA_VERSION`]. A file
    /// from a newer raybeat is refused rather than changed.
    pub fn open(path: &Path) -> DbResult<Db> {
        let conn = Connection::open(path).map_err(|e| DbError(format!("{}: {e}", path.display())))?;
        conn.busy_timeout(std::time::Duration::from_secs(5))?;
        // WAL: readers never wait for the writer, and a commit is one append. NORMAL sync
        // under WAL keeps every committed transaction through a process kill (only a power
        // cut can lose the last ones, never corrupt the file).
        conn.pragma_update(None, "journal_mode", "WAL")?;
        conn.pragma_update(None, "synchronous", "NORMAL")?;
        conn.pragma_update(None, "foreign_keys", "ON")?;
        let version: u32 = conn.pragma_query_value(None, "user_version", |r| r.get(0))?;
        if version > SCHEMA_VERSION {
            return Err(DbError(format!("{} has schema version {version}; this raybeat reads up to {SCHEMA_VERSION}", path.display())));
        }
        for (v, sql) in MIGRATIONS.iter().enumerate().skip(version as usize) {
            let tx = conn.unchecked_transaction()?;
            tx.execute_batch(sql)?;
            tx.pragma_update(None, "user_version", v as u32 + 1)?;
            tx.commit()?;
        }
        Ok(Db { conn: Mutex::new(conn), path: path.to_path_buf() })
    }

    fn conn(&self) -> std::sync::MutexGuard<'_, Connection> {
        self.conn.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn all_songs(&self) -> DbResult<Vec<SongRow>> {
        let conn = self.conn();
        let mut st = conn.prepare(&format!("SELECT {COLUMNS} FROM songs"))?;
        let rows = st.query_map([], row_from)?.collect::<Result<Vec<_>, _>>()?;
        Ok(rows)
    }

    /// Inserts or replaces a song's row (its analysis stays unless the row is deleted).
    pub fn put_song(&self, s: &SongRow) -> DbResult<()> {
        put_row(&self.conn(), s)
    }

    /// Inserts or replaces many rows in one transaction (a scan that found thousands of
    /// files: a commit per row would be a sync per row).
    pub fn put_songs(&self, rows: &[SongRow]) -> DbResult<()> {
        let mut conn = self.conn();
        let tx = conn.transaction()?;
        for s in rows {
            put_row(&tx, s)?;
        }
        tx.commit()?;
        Ok(())
    }

    pub fn delete_song(&self, id: &str) -> DbResult<()> {
        self.conn().execute("DELETE FROM songs WHERE id = ?1", params![id])?;
        Ok(())
    }

    /// Stores an analysis: the row (status, result columns), the summary and every frame
    /// block, replacing the song's previous ones, in one transaction.
    pub fn save_analysis(&self, row: &SongRow, summary: &SongSummary, blocks: &[std::sync::Arc<StoredBlock>]) -> DbResult<()> {
        let json = serde_json::to_vec(summary).map_err(|e| DbError(e.to_string()))?;
        let packed = zstd::bulk::compress(&json, 3).map_err(|e| DbError(e.to_string()))?;
        let mut conn = self.conn();
        let tx = conn.transaction()?;
        let exists: Option<String> = tx.query_row("SELECT id FROM songs WHERE id = ?1", params![row.id], |r| r.get(0)).optional()?;
        if exists.is_none() {
            return Ok(()); // deleted while it was analysed
        }
        tx.execute("DELETE FROM frame_blocks WHERE song_id = ?1", params![row.id])?;
        {
            let mut ins = tx.prepare("INSERT INTO frame_blocks (song_id, block, first_index, frames, raw_len, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6)")?;
            for (i, b) in blocks.iter().enumerate() {
                ins.execute(params![row.id, i as i64, b.first_index as i64, b.frames, b.raw_len, b.data])?;
            }
        }
        tx.execute(
            "INSERT INTO analyses (song_id, analysis_key, summary) VALUES (?1, ?2, ?3)
             ON CONFLICT(song_id) DO UPDATE SET analysis_key = excluded.analysis_key, summary = excluded.summary",
            params![row.id, row.analysis_key, (json.len() as u32).to_le_bytes().iter().copied().chain(packed).collect::<Vec<u8>>()],
        )?;
        put_row(&tx, row)?;
        tx.commit()?;
        Ok(())
    }

    /// The song's frame blocks, in order.
    pub fn load_blocks(&self, id: &str) -> DbResult<Vec<StoredBlock>> {
        let conn = self.conn();
        let mut st = conn.prepare("SELECT first_index, frames, raw_len, data FROM frame_blocks WHERE song_id = ?1 ORDER BY block")?;
        let rows = st
            .query_map(params![id], |r| {
                Ok(StoredBlock { first_index: r.get::<_, i64>(0)? as u64, frames: r.get(1)?, raw_len: r.get(2)?, data: r.get(3)? })
            })?
            .collect::<Result<Vec<_>, _>>()?;
        Ok(rows)
    }

    /// The song's stored analysis summary (beats, onsets, mood timeline), if any.
    pub fn load_summary(&self, id: &str) -> DbResult<Option<SongSummary>> {
        let blob: Option<Vec<u8>> = self.conn().query_row("SELECT summary FROM analyses WHERE song_id = ?1", params![id], |r| r.get(0)).optional()?;
        let Some(blob) = blob else { return Ok(None) };
        if blob.len() < 4 {
            return Err(DbError(format!("the summary of '{id}' is truncated")));
        }
        let raw_len = u32::from_le_bytes(blob[..4].try_into().expect("4 bytes")) as usize;
        let json = zstd::bulk::decompress(&blob[4..], raw_len.min(256 << 20)).map_err(|e| DbError(format!("the summary of '{id}': {e}")))?;
        serde_json::from_slice(&json).map(Some).map_err(|e| DbError(format!("the summary of '{id}': {e}")))
    }

    /// `PRAGMA integrity_check`: "ok" for a sound file.
    pub fn integrity_check(&self) -> DbResult<String> {
        Ok(self.conn().query_row("PRAGMA integrity_check", [], |r| r.get(0))?)
    }

    /// Bytes of frame data stored (compressed), and the number of blocks.
    pub fn frame_bytes(&self) -> DbResult<(u64, u64)> {
        Ok(self.conn().query_row("SELECT COALESCE(SUM(LENGTH(data)), 0), COUNT(*) FROM frame_blocks", [], |r| Ok((r.get::<_, i64>(0)? as u64, r.get::<_, i64>(1)? as u64)))?)
    }
}

/// The row's INSERT ... ON CONFLICT UPDATE, on a connection or inside a transaction.
fn put_row(conn: &Connection, s: &SongRow) -> DbResult<()> {
    conn.execute(
            &format!("INSERT INTO songs ({COLUMNS}) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21,?22,?23,?24,?25,?26,?27)
         ON CONFLICT(id) DO UPDATE SET kind=excluded.kind, path=excluded.path, size=excluded.size, mtime_ns=excluded.mtime_ns, hash=excluded.hash,
           title=excluded.title, artist=excluded.artist, album=excluded.album, track=excluded.track, container=excluded.container,
           duration_s=excluded.duration_s, sample_rate=excluded.sample_rate, channels=excluded.channels, status=excluded.status,
           error=excluded.error, added_at=excluded.added_at, analysis_key=excluded.analysis_key, tempo_bpm=excluded.tempo_bpm,
           tempo_confidence=excluded.tempo_confidence, key=excluded.key, camelot=excluded.camelot, mood=excluded.mood,
           energy=excluded.energy, valence=excluded.valence, beats=excluded.beats, onsets=excluded.onsets"),
        params![
            s.id,
            s.kind.as_str(),
            s.path.to_string_lossy(),
            s.size as i64,
            s.mtime_ns,
            s.hash,
            s.title,
            s.artist,
            s.album,
            s.track,
            s.container.map(|c| c.extension()),
            s.duration_s,
            s.sample_rate,
            s.channels,
            s.status.as_str(),
            s.error,
            s.added_at,
            s.analysis_key,
            s.result.as_ref().map(|r| r.tempo_bpm as f64),
            s.result.as_ref().map(|r| r.tempo_confidence as f64),
            s.result.as_ref().and_then(|r| r.key.clone()),
            s.result.as_ref().and_then(|r| r.camelot.clone()),
            s.result.as_ref().and_then(|r| r.mood.clone()),
            s.result.as_ref().and_then(|r| r.energy.map(|v| v as f64)),
            s.result.as_ref().and_then(|r| r.valence.map(|v| v as f64)),
            s.result.as_ref().map(|r| r.beats),
            s.result.as_ref().map(|r| r.onsets),
        ],
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_file_gets_the_schema_and_a_newer_one_is_refused_unchanged() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("library.sqlite");
        let db = Db::open(&path).unwrap();
        assert!(db.all_songs().unwrap().is_empty());
        drop(db);
        // Opening again runs no migration twice.
        let db = Db::open(&path).unwrap();
        assert_eq!(db.integrity_check().unwrap(), "ok");
        drop(db);
        let conn = Connection::open(&path).unwrap();
        conn.pragma_update(None, "user_version", SCHEMA_VERSION + 1).unwrap();
        drop(conn);
        let err = Db::open(&path).err().expect("a newer schema is refused").to_string();
        assert!(err.contains(&format!("schema version {}", SCHEMA_VERSION + 1)), "{err}");
        let conn = Connection::open(&path).unwrap();
        let v: u32 = conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
        assert_eq!(v, SCHEMA_VERSION + 1, "the newer file is left as it was");
    }

    #[test]
    fn a_song_round_trips_with_its_analysis_and_deleting_it_removes_its_frames() {
        let dir = tempfile::tempdir().unwrap();
        let db = Db::open(&dir.path().join("library.sqlite")).unwrap();
        let mut row = SongRow::new("a-song".into(), SongKind::Library, "/music/a song.flac".into(), "A Song".into());
        row.artist = Some("Someone".into());
        row.track = Some(3);
        row.status = Status::Ready;
        row.analysis_key = Some("k".into());
        row.result = Some(ResultColumns { tempo_bpm: 128.0, tempo_confidence: 0.9, key: Some("A minor".into()), camelot: Some("8A".into()), mood: Some("sad".into()), energy: Some(0.3), valence: Some(0.2), beats: 300, onsets: 400 });
        db.put_song(&row).unwrap();
        let summary = SongSummary { beats: vec![0.5, 1.0], downbeats: vec![0.5], onsets: vec![0.5], tempo_bpm: 120.0, confidence: 0.8, duration_s: 2.0, sample_rate: 44100, channels: 2, mood: None, frames: 2 };
        let block = std::sync::Arc::new(StoredBlock { first_index: 0, frames: 2, raw_len: 3, data: vec![1, 2, 3] });
        db.save_analysis(&row, &summary, std::slice::from_ref(&block)).unwrap();
        assert_eq!(db.all_songs().unwrap(), vec![row.clone()]);
        assert_eq!(db.load_summary("a-song").unwrap(), Some(summary));
        assert_eq!(db.load_blocks("a-song").unwrap(), vec![(*block).clone()]);
        db.delete_song("a-song").unwrap();
        assert!(db.load_blocks("a-song").unwrap().is_empty(), "frames go with their song");
        assert_eq!(db.load_summary("a-song").unwrap(), None);
    }
}
