//! Finding the 64-bit hashes that occur more than once among any number of them, in bounded
//! memory: an external merge sort.
//!
//! This module owns [`RepeatedHashes`], the duplicate-id check of [`super::stream`]. Hashes are
//! gathered in a buffer of a fixed number of entries; a full buffer is sorted and written to an
//! anonymous temporary file as one sorted run; at the end the runs are merged (a heap of one
//! cursor per run, each reading a small block at a time) and every hash seen twice or more is
//! kept. Memory is one buffer plus a block per run, whatever the number of hashes (a log of
//! 10^7 shots is 10 runs of 2^20 hashes); a log that fits in one buffer never touches the disk.
//! The result is the same set as sorting all the hashes in memory.

use crate::io::IoError;
use polars::prelude::PlHashSet;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::PathBuf;

/// Entries of one sorted run unless the caller asks for fewer (8 MiB of hashes).
pub const MAX_RUN: usize = 1 << 20;

/// Entries read from a run at a time while merging (64 KiB).
const BLOCK: usize = 1 << 13;

/// Hashes gathered one by one; [`RepeatedHashes::finish`] gives those seen more than once.
#[derive(Debug)]
pub struct RepeatedHashes {
    buffer: Vec<u64>,
    run_len: usize,
    /// The temporary file of sorted runs, once a buffer has filled.
    file: Option<File>,
    /// (first entry, entries) of each run in the file.
    runs: Vec<(u64, u64)>,
    written: u64,
}

impl RepeatedHashes {
    /// An empty set whose sorted runs hold `run_len` hashes each (at least 1).
    pub fn new(run_len: usize) -> Self {
        let run_len = run_len.max(1);
        Self {
            buffer: Vec::with_capacity(run_len.min(MAX_RUN)),
            run_len,
            file: None,
            runs: Vec::new(),
            written: 0,
        }
    }

    /// Adds one hash (a full buffer is sorted and written out as a run).
    pub fn push(&mut self, hash: u64) -> Result<(), IoError> {
        self.buffer.push(hash);
        if self.buffer.len() >= self.run_len {
            self.spill()?;
        }
        Ok(())
    }

    /// Number of sorted runs written to disk so far.
    pub fn runs(&self) -> usize {
        self.runs.len()
    }

    /// Sorts the buffer and appends it to the temporary file as one run.
    fn spill(&mut self) -> Result<(), IoError> {
        sort(&mut self.buffer);
        if self.file.is_none() {
            self.file = Some(temporary_file()?);
        }
        let file = self.file.as_ref().expect("created just above");
        let mut bytes = Vec::with_capacity(8 * BLOCK);
        for block in self.buffer.chunks(BLOCK) {
            bytes.clear();
            for h in block {
                bytes.extend_from_slice(&h.to_le_bytes());
            }
            file.write_all_at(&bytes, 8 * self.written)
                .map_err(temp_error)?;
            self.written += block.len() as u64;
        }
        let len = self.buffer.len() as u64;
        self.runs.push((self.written - len, len));
        self.buffer.clear();
        Ok(())
    }

    /// The hashes that were pushed more than once.
    pub fn finish(mut self) -> Result<PlHashSet<u64>, IoError> {
        if self.file.is_none() {
            sort(&mut self.buffer);
            return Ok(self
                .buffer
                .windows(2)
                .filter(|w| w[0] == w[1])
                .map(|w| w[0])
                .collect());
        }
        if !self.buffer.is_empty() {
            self.spill()?;
        }
        self.buffer = Vec::new();
        let file = self.file.take().expect("a run was written");
        let mut cursors: Vec<Cursor> = self
            .runs
            .iter()
            .map(|&(start, len)| Cursor {
                next: start,
                end: start + len,
                block: Vec::new(),
                at: 0,
            })
            .collect();
        let mut heap = BinaryHeap::with_capacity(cursors.len());
        for (k, c) in cursors.iter_mut().enumerate() {
            if let Some(h) = c.pop(&file)? {
                heap.push(Reverse((h, k)));
            }
        }
        let mut repeated = PlHashSet::default();
        let mut last: Option<u64> = None;
        while let Some(Reverse((h, k))) = heap.pop() {
            if last == Some(h) {
                repeated.insert(h);
            }
            last = Some(h);
            if let Some(next) = cursors[k].pop(&file)? {
                heap.push(Reverse((next, k)));
            }
        }
        Ok(repeated)
    }
}

/// One run being merged: the entries not yet read from the file, and a block of read ones.
struct Cursor {
    next: u64,
    end: u64,
    block: Vec<u64>,
    at: usize,
}

impl Cursor {
    /// The run's next hash, or None at its end.
    fn pop(&mut self, file: &File) -> Result<Option<u64>, IoError> {
        if self.at == self.block.len() {
            if self.next == self.end {
                return Ok(None);
            }
            let n = (self.end - self.next).min(BLOCK as u64) as usize;
            let mut bytes = vec![0u8; 8 * n];
            file.read_exact_at(&mut bytes, 8 * self.next)
                .map_err(temp_error)?;
            self.block = bytes
                .chunks_exact(8)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
                .collect();
            self.at = 0;
            self.next += n as u64;
        }
        self.at += 1;
        Ok(Some(self.block[self.at - 1]))
    }
}

/// Sorts hashes in place (in parallel for a large buffer).
fn sort(v: &mut [u64]) {
    use rayon::prelude::*;
    v.par_sort_unstable();
}

/// The folder of the temporary runs.
fn temp_dir() -> PathBuf {
    std::env::temp_dir()
}

fn temp_error(source: std::io::Error) -> IoError {
    IoError::Write {
        path: temp_dir().join("(ricochet's temporary file of shot-id hashes)"),
        source,
    }
}

/// An anonymous file in the temporary folder: `O_TMPFILE` (it has no name and vanishes with the
/// process, even one that is killed), else a named file removed at once.
fn temporary_file() -> Result<File, IoError> {
    use std::os::unix::fs::OpenOptionsExt;
    let dir = temp_dir();
    if let Ok(f) = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .mode(0o600)
        .custom_flags(libc::O_TMPFILE)
        .open(&dir)
    {
        return Ok(f);
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let path = dir.join(format!(".ricochet-ids-{}-{nanos}", std::process::id()));
    let f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(&path)
        .map_err(temp_error)?;
    std::fs::remove_file(&path).map_err(temp_error)?;
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The repeated hashes by sorting everything in memory.
    fn in_memory(v: &[u64]) -> PlHashSet<u64> {
        let mut s = v.to_vec();
        s.sort_unstable();
        s.windows(2)
            .filter(|w| w[0] == w[1])
            .map(|w| w[0])
            .collect()
    }

    #[test]
    fn runs_on_disk_find_the_repeats_of_a_sort_in_memory() {
        // A linear congruential sequence folded to 500 values: 2000 hashes with many repeats,
        // some three or more times, u64::MAX twice and 0 at the edges, 1e6 (outside the fold) once.
        let mut x: u64 = 12345;
        let mut v: Vec<u64> = (0..2000)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (x >> 33) % 500
            })
            .collect();
        v.extend([u64::MAX, 0, u64::MAX, 1_000_000]);
        let expected = in_memory(&v);
        assert!(expected.contains(&u64::MAX) && !expected.contains(&1_000_000));
        for run_len in [1, 2, 3, 7, 64, 1999, 2004, 5000] {
            let mut r = RepeatedHashes::new(run_len);
            for &h in &v {
                r.push(h).unwrap();
            }
            let spilled = r.runs();
            assert_eq!(spilled, v.len() / run_len, "run {run_len}");
            assert_eq!(r.finish().unwrap(), expected, "run {run_len}");
        }
    }

    #[test]
    fn distinct_hashes_have_no_repeat_and_empty_is_empty() {
        let mut r = RepeatedHashes::new(3);
        for h in 0..100u64 {
            r.push(h.wrapping_mul(0x9E37_79B9_7F4A_7C15)).unwrap();
        }
        assert!(r.finish().unwrap().is_empty());
        assert!(RepeatedHashes::new(3).finish().unwrap().is_empty());
    }
}
