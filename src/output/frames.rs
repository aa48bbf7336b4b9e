//! PNG frames of the cells at each snapshot interval, drawn on a thread of their own: the
//! simulation threads only copy what a frame shows ([`Portrait`]) into a bounded queue.

use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use crate::error::Error;
use crate::output::pictures::{fields_picture, Portrait};

/// Frames waiting to be drawn before a cell that sends one waits: a bound on their memory.
const QUEUE: usize = 64;

/// Where a cell sends its frames, by file name.
#[derive(Debug, Clone)]
pub struct FrameQueue {
    tx: SyncSender<(String, Portrait)>,
}

impl FrameQueue {
    /// A queue and the end that [`draw`] reads.
    pub fn new() -> (FrameQueue, Receiver<(String, Portrait)>) {
        let (tx, rx) = sync_channel(QUEUE);
        (FrameQueue { tx }, rx)
    }

    pub fn send(&self, name: String, portrait: Portrait) -> Result<(), Error> {
        self.tx.send((name, portrait)).map_err(|e| Error::Internal {
            what: "the frame writer stopped before the cells did".to_owned(),
            source: e.to_string().into(),
        })
    }
}

/// Draws every frame received as a PNG file in `dir` (each written atomically), until every
/// [`FrameQueue`] is dropped or a write fails.
pub fn draw(dir: &Path, frames: Receiver<(String, Portrait)>) -> Result<(), Error> {
    frames
        .into_iter()
        .try_for_each(|(name, portrait)| fields_picture(&portrait).save_png(&dir.join(name)))
}
