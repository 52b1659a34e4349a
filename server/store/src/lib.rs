//! raybeat-store: the song library on disk. Songs and their analyses live in SQLite under
//! the data folder (`db.rs`), frames as compressed column blocks (`columns.rs`,
//! `frames.rs`); `library.rs` is the runtime library (index, queue, workers) the API
//! serves, `scan.rs` and `watch.rs` keep it in step with the music folder, `query.rs`
//! searches and sorts it. docs/library.md has the design and the measured figures.

pub mod columns;
pub mod db;
pub mod frames;
pub mod library;
pub mod query;
pub mod row;
pub mod scan;
pub mod watch;

pub use frames::{FrameCursor, SongFrames};
pub use library::{analysis_key, default_workers, slug, valid_id, Library, LibraryStatus, ProgressEvent, StoreConfig};
pub use query::{Query, SortBy};
pub use row::{ResultColumns, SongKind, SongRow, Status};
pub use scan::{scan, ScanReport};
