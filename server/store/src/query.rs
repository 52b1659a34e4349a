//! Search, sort and paging over the library's rows (in memory: 10,000 rows sort in about a
//! millisecond, so the database is the record and the index answers the queries).

use crate::row::{SongRow, Status};
use std::cmp::Ordering;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SortBy {
    Title,
    Artist,
    Album,
    Bpm,
    Key,
    Mood,
    Duration,
    Added,
}

impl SortBy {
    pub const NAMES: [&'static str; 8] = ["title", "artist", "album", "bpm", "key", "mood", "duration", "added"];

    pub fn parse(s: &str) -> Option<SortBy> {
        use SortBy::*;
        let all = [Title, Artist, Album, Bpm, Key, Mood, Duration, Added];
        Self::NAMES.iter().position(|n| *n == s).map(|i| all[i])
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Query {
    /// Words that must all appear (case-insensitive) in title, artist, album, key, Camelot
    /// code or mood.
    pub text: String,
    pub sort: SortBy,
    pub descending: bool,
    pub offset: usize,
    pub limit: usize,
}

/// The largest page a query may ask for.
pub const MAX_LIMIT: usize = 500;

impl Default for Query {
    fn default() -> Self {
        Query { text: String::new(), sort: SortBy::Title, descending: false, offset: 0, limit: 100 }
    }
}

/// Camelot order: 1A, 1B, 2A, ... 12B; None for anything else.
fn camelot_rank(code: &str) -> Option<u32> {
    let (num, letter) = code.split_at(code.len().checked_sub(1)?);
    let n: u32 = num.parse().ok()?;
    let l = match letter {
        "A" => 0,
        "B" => 1,
        _ => return None,
    };
    (1..=12).contains(&n).then_some(n * 2 + l)
}

fn mood_rank(m: &str) -> Option<u32> {
    ["happy", "sad", "angry"].iter().position(|x| *x == m).map(|i| i as u32)
}

fn text_key(s: &Option<String>) -> Option<String> {
    s.as_ref().map(|s| s.to_lowercase())
}

/// The sort value of a row: numbers and strings, None when unknown (sorted last).
#[derive(PartialEq, PartialOrd)]
enum Key {
    Num(f64),
    Text(String),
}

fn sort_key(r: &SongRow, by: SortBy) -> Option<Key> {
    let res = r.result.as_ref();
    match by {
        SortBy::Title => Some(Key::Text(r.title.to_lowercase())),
        SortBy::Artist => text_key(&r.artist).map(Key::Text),
        SortBy::Album => text_key(&r.album).map(Key::Text),
        SortBy::Bpm => res.map(|x| Key::Num(x.tempo_bpm as f64)),
        SortBy::Key => res.and_then(|x| x.camelot.as_deref()).and_then(camelot_rank).map(|n| Key::Num(n as f64)),
        SortBy::Mood => res.and_then(|x| x.mood.as_deref()).and_then(mood_rank).map(|n| Key::Num(n as f64)),
        SortBy::Duration => r.duration_s.map(Key::Num),
        SortBy::Added => Some(Key::Num(r.added_at as f64)),
    }
}

/// Whether every word of `words` (lower-case) appears in the row.
pub fn matches(r: &SongRow, words: &[String]) -> bool {
    if words.is_empty() {
        return true;
    }
    let res = r.result.as_ref();
    let fields = [Some(&r.title), r.artist.as_ref(), r.album.as_ref(), res.and_then(|x| x.key.as_ref()), res.and_then(|x| x.camelot.as_ref()), res.and_then(|x| x.mood.as_ref())];
    let hay: String = fields.iter().flatten().map(|s| s.to_lowercase()).collect::<Vec<_>>().join("\u{1f}");
    words.iter().all(|w| hay.contains(w.as_str()))
}

/// Runs `q` over `rows`: the number matching and the page asked for, in order.
pub fn run<'a>(rows: impl Iterator<Item = (&'a SongRow, &'a Status)>, q: &Query) -> (usize, Vec<(&'a SongRow, &'a Status)>) {
    let words: Vec<String> = q.text.split_whitespace().map(|w| w.to_lowercase()).collect();
    let mut hits: Vec<(Option<Key>, &SongRow, &Status)> = rows.filter(|(r, _)| matches(r, &words)).map(|(r, s)| (sort_key(r, q.sort), r, s)).collect();
    hits.sort_by(|a, b| {
        let primary = match (&a.0, &b.0) {
            (Some(x), Some(y)) => {
                let o = x.partial_cmp(y).unwrap_or(Ordering::Equal);
                if q.descending { o.reverse() } else { o }
            }
            // Unknown values last in either direction.
            (Some(_), None) => Ordering::Less,
            (None, Some(_)) => Ordering::Greater,
            (None, None) => Ordering::Equal,
        };
        primary.then_with(|| a.1.title.to_lowercase().cmp(&b.1.title.to_lowercase())).then_with(|| a.1.id.cmp(&b.1.id))
    });
    let total = hits.len();
    let page = hits.into_iter().skip(q.offset).take(q.limit.min(MAX_LIMIT)).map(|(_, r, s)| (r, s)).collect();
    (total, page)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::row::{ResultColumns, SongKind};

    fn row(id: &str, title: &str, bpm: Option<f32>, camelot: Option<&str>, mood: Option<&str>) -> SongRow {
        let mut r = SongRow::new(id.into(), SongKind::Library, format!("/m/{id}.mp3").into(), title.into());
        r.result = bpm.map(|b| ResultColumns {
            tempo_bpm: b,
            tempo_confidence: 1.0,
            key: None,
            camelot: camelot.map(String::from),
            mood: mood.map(String::from),
            energy: None,
            valence: None,
            beats: 0,
            onsets: 0,
        });
        r
    }

    #[test]
    fn sorting_puts_unknown_values_last_both_ways_and_keys_in_camelot_order() {
        let rows = [row("a", "Alpha", Some(128.0), Some("12B"), Some("sad")), row("b", "beta", None, None, None), row("c", "Gamma", Some(90.0), Some("2A"), Some("happy")), row("d", "delta", Some(174.0), Some("1B"), Some("angry"))];
        let st = Status::Ready;
        let ids = |sort, descending| {
            let q = Query { sort, descending, ..Query::default() };
            run(rows.iter().map(|r| (r, &st)), &q).1.iter().map(|(r, _)| r.id.clone()).collect::<Vec<_>>().join("")
        };
        assert_eq!(ids(SortBy::Bpm, false), "cadb");
        assert_eq!(ids(SortBy::Bpm, true), "dacb");
        assert_eq!(ids(SortBy::Key, false), "dcab");
        assert_eq!(ids(SortBy::Mood, false), "cadb");
        assert_eq!(ids(SortBy::Title, false), "abdc");
    }

    #[test]
    fn every_word_must_match_and_paging_counts_all_matches() {
        let mut rows: Vec<SongRow> = (0..250).map(|i| row(&format!("s{i:03}"), &format!("Song {i:03}"), Some(100.0), Some("8A"), Some("sad"))).collect();
        rows[7].artist = Some("Daft Punk".into());
        let st = Status::Ready;
        let q = Query { text: "punk SONG".into(), ..Query::default() };
        let (total, page) = run(rows.iter().map(|r| (r, &st)), &q);
        assert_eq!((total, page.len(), page[0].0.id.as_str()), (1, 1, "s007"));
        let q = Query { text: "8a".into(), offset: 200, limit: 100, ..Query::default() };
        let (total, page) = run(rows.iter().map(|r| (r, &st)), &q);
        assert_eq!((total, page.len()), (250, 50));
        assert_eq!(page[0].0.id, "s200");
    }
}
