//! A song's frames as compressed blocks ([`SongFrames`]), filled block by block while the
//! song is analysed (a client can play it meanwhile) and read through a [`FrameCursor`],
//! which keeps one decoded block: a session playing through a song decodes a block every
//! 17 s and builds one `ParamFrame` per tick.

use crate::columns::{Block, Encoder, StoredBlock};
use raybeat_core::frame::ParamFrame;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, RwLock};

#[derive(Debug, Default)]
pub struct SongFrames {
    blocks: RwLock<Vec<Arc<StoredBlock>>>,
    complete: AtomicBool,
}

impl SongFrames {
    /// Frames read back from the store (complete).
    pub fn from_blocks(blocks: Vec<StoredBlock>) -> Arc<SongFrames> {
        Arc::new(SongFrames { blocks: RwLock::new(blocks.into_iter().map(Arc::new).collect()), complete: AtomicBool::new(true) })
    }

    /// An empty track for an analysis in progress.
    pub fn growing() -> Arc<SongFrames> {
        Arc::new(SongFrames::default())
    }

    pub fn append(&self, block: StoredBlock) {
        self.blocks.write().unwrap().push(Arc::new(block));
    }

    pub fn mark_complete(&self) {
        self.complete.store(true, Ordering::Release);
    }

    pub fn is_complete(&self) -> bool {
        self.complete.load(Ordering::Acquire)
    }

    /// Frames available now.
    pub fn len(&self) -> u64 {
        self.blocks.read().unwrap().last().map(|b| b.first_index + b.frames as u64).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Compressed bytes held.
    pub fn bytes(&self) -> usize {
        self.blocks.read().unwrap().iter().map(|b| b.data.len()).sum()
    }

    pub fn blocks(&self) -> Vec<Arc<StoredBlock>> {
        self.blocks.read().unwrap().clone()
    }

    /// The block holding frame `k`, if it has been made.
    fn block_for(&self, k: u64) -> Option<(usize, Arc<StoredBlock>)> {
        let blocks = self.blocks.read().unwrap();
        let i = blocks.partition_point(|b| b.first_index + b.frames as u64 <= k);
        blocks.get(i).map(|b| (i, Arc::clone(b)))
    }
}

/// Reads frames by song time, keeping the last decoded block.
pub struct FrameCursor {
    frames: Arc<SongFrames>,
    cached: Option<(usize, Block)>,
}

impl FrameCursor {
    pub fn new(frames: Arc<SongFrames>) -> Self {
        FrameCursor { frames, cached: None }
    }

    pub fn frames(&self) -> &Arc<SongFrames> {
        &self.frames
    }

    /// The frame for song time `t` (frame k covers [k/fps, (k+1)/fps)); past the end of a
    /// complete song, its last frame; past what an analysis in progress has made, None.
    /// A corrupt block reads as None (the caller shows silence).
    pub fn frame_at(&mut self, t: f64, fps: f32) -> Option<ParamFrame> {
        let len = self.frames.len();
        if len == 0 {
            return None;
        }
        let mut k = (t.max(0.0) * fps as f64).floor() as u64;
        if k >= len {
            if !self.frames.is_complete() {
                return None;
            }
            k = len - 1;
        }
        if let Some((_, b)) = &self.cached {
            if (b.first_index..b.first_index + b.len() as u64).contains(&k) {
                return Some(b.frame((k - b.first_index) as usize));
            }
        }
        let (i, stored) = self.frames.block_for(k)?;
        let block = Block::decode(&stored).ok()?;
        let f = block.frame((k.saturating_sub(block.first_index)) as usize);
        self.cached = Some((i, block));
        Some(f)
    }
}

/// Turns a stream of frames into blocks, appended to a growing [`SongFrames`].
pub struct FrameWriter {
    enc: Encoder,
    out: Arc<SongFrames>,
}

impl FrameWriter {
    pub fn new(out: Arc<SongFrames>) -> Self {
        FrameWriter { enc: Encoder::new(), out }
    }

    pub fn push(&mut self, f: &ParamFrame) {
        if !self.enc.fits(f) {
            self.out.append(self.enc.finish());
        }
        self.enc.push(f);
    }

    /// Flushes the last block and marks the track complete.
    pub fn finish(mut self) -> Arc<SongFrames> {
        if !self.enc.is_empty() {
            self.out.append(self.enc.finish());
        }
        self.out.mark_complete();
        self.out
    }
}
