//! Reading one block of a log on demand, for a sample.
//!
//! `DriveLogReader` streams a file front to back and parses the header (with the whole
//! dense route) when it opens. A loader jumps between blocks of many logs, so reopening per
//! block would parse the header every time. Instead each worker keeps one reader per log
//! over a [`Feed`]: a file handle that the dataset repositions at a block's offset before
//! asking the reader for exactly that block's frames. The reader consumes a block without
//! reading past it, so it never sees the jump; if the bytes there are not the block
//! indexed at open, it fails with its own error, which is reported as a changed log.

use crate::error::{DatasetError, Result};
use crate::index::LogIndex;
use priboot_drivelog::{DriveFrame, DriveLogReader};
use std::cell::Cell;
use std::collections::HashMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::rc::Rc;

/// A file whose read position the owner can move between reads.
pub(crate) struct Feed {
    file: File,
    at: u64,
    /// Where the next read starts; the owner sets it, reads advance it.
    next: Rc<Cell<u64>>,
}

impl Read for Feed {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let want = self.next.get();
        if want != self.at {
            self.file.seek(SeekFrom::Start(want))?;
            self.at = want;
        }
        let n = self.file.read(buf)?;
        self.at += n as u64;
        self.next.set(self.at);
        Ok(n)
    }
}

struct OpenLog {
    reader: DriveLogReader<Feed>,
    next: Rc<Cell<u64>>,
}

/// Readers of one worker thread, one per log (at most `CAPACITY` open at once).
#[derive(Default)]
pub(crate) struct BlockReaders {
    open: HashMap<String, OpenLog>,
}

const CAPACITY: usize = 64;

impl BlockReaders {
    /// The frames of block `b` of `log` (those the index found intact).
    pub fn read_block(&mut self, log: &LogIndex, b: usize) -> Result<Vec<DriveFrame>> {
        let span = log.blocks[b];
        let changed = |detail: String| DatasetError::Changed {
            file: log.name.clone(),
            frame: span.first as u64,
            detail,
        };
        if !self.open.contains_key(&log.name) {
            if self.open.len() >= CAPACITY {
                // Which reader goes does not change any output, only what is reopened.
                let k = self.open.keys().next().expect("non-empty").clone();
                self.open.remove(&k);
            }
            let file = File::open(&log.path).map_err(|e| DatasetError::Io {
                path: log.name.clone(),
                detail: format!("cannot open: {e}"),
            })?;
            let next = Rc::new(Cell::new(0));
            let feed = Feed {
                file,
                at: 0,
                next: Rc::clone(&next),
            };
            // No length: the reader's byte count stops matching the file once blocks are
            // read out of order; sizes were checked against the file when it was indexed.
            let reader = DriveLogReader::new(feed, log.name.clone(), None)?;
            self.open.insert(log.name.clone(), OpenLog { reader, next });
        }
        let ol = self.open.get_mut(&log.name).expect("inserted above");
        ol.next.set(span.offset);
        let mut out = Vec::with_capacity(span.frames as usize);
        let mut failed = None;
        for _ in 0..span.frames {
            match ol.reader.next_frame() {
                Ok(Some(f)) => out.push(f),
                Ok(None) => {
                    failed = Some(changed("fewer frames than when indexed".into()));
                    break;
                }
                Err(e) => {
                    failed = Some(changed(e.to_string()));
                    break;
                }
            }
        }
        if failed.is_some() || !span.clean {
            // A reader that hit an error (or holds a damaged block's pending error) is
            // done; the next request reopens the log.
            self.open.remove(&log.name);
        }
        if let Some(e) = failed {
            return Err(e);
        }
        for (k, f) in out.iter().enumerate() {
            let want = &log.frames[span.first as usize + k];
            if f.snapshot.frame != want.frame || f.snapshot.ego.pose != want.pose {
                return Err(DatasetError::Changed {
                    file: log.name.clone(),
                    frame: span.first as u64 + k as u64,
                    detail: "frame differs from the one indexed".into(),
                });
            }
        }
        Ok(out)
    }
}
