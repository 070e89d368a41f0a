//! Rows of several tables, each in instance order, as one stream in instance order, in
//! bounded memory: a k-way merge by index holding one pending chunk per source.
//!
//! Shards are strided (shard K of N holds the instances i ≡ K − 1 mod N, its table in
//! index order), so the rows of a merged run — `merge`'s CSV join, the CSV export of a
//! merged Parquet run, the paired differences of a run whose rows do not fit the memory
//! budget — come from N sources at once. The sources are push readers (a CSV line
//! iterator, a Parquet record-batch reader feeding a callback), so each runs on its own
//! scoped thread and hands its rows over through a bounded channel of [`CHUNK`]-row
//! chunks: memory is about N × ([`DEPTH`] + 2) chunks plus each reader's decoded batch,
//! whatever the number of rows.

use std::collections::BinaryHeap;
use std::sync::mpsc::{sync_channel, Receiver};

use crate::error::{Error, Result};

/// Rows per hand-over (count): large enough that the channel's synchronisation is a small
/// part of a row's cost, small enough that N chunks of 9 kB CSV lines stay a few MB.
pub const CHUNK: usize = 128;
/// Chunks a source may read ahead (count): one in the channel while the merge consumes
/// another keeps both threads busy.
pub const DEPTH: usize = 1;
/// Stack of a reader thread (bytes): the readers recurse little; a small stack keeps the
/// address space of a merge of many shards low under `ulimit -v`.
const READER_STACK_BYTES: usize = 1 << 20;

/// A push reader: calls its argument with every row, in index order, and returns what it
/// read or the first error.
pub type Source<'a, T> =
    Box<dyn FnOnce(&mut dyn FnMut(T) -> Result<()>) -> Result<u64> + Send + 'a>;

/// Why a reader stopped early: the merge no longer listens (it failed or finished).
fn hung_up() -> Error {
    Error::Other("the merge of the sorted sources stopped reading".into())
}

/// Calls `each` with the rows of every source in ascending `index` order (ties: the
/// earlier source first). Each source must itself be strictly ascending; one that is not
/// is refused with `name(source)` in the message. Returns the rows passed on.
pub fn merge_by_index<T: Send>(
    sources: Vec<Source<'_, T>>,
    index: fn(&T) -> u64,
    name: &dyn Fn(usize) -> String,
    each: &mut dyn FnMut(T) -> Result<()>,
) -> Result<u64> {
    if sources.len() == 1 {
        // One source: no thread, only the order check.
        let src = sources.into_iter().next().expect("one source");
        let mut last: Option<u64> = None;
        let mut rows = 0;
        src(&mut |t| {
            let i = index(&t);
            check_ascending(last, i, &name(0))?;
            last = Some(i);
            rows += 1;
            each(t)
        })?;
        return Ok(rows);
    }
    std::thread::scope(|scope| {
        let mut receivers: Vec<Receiver<Result<Vec<T>>>> = Vec::new();
        let mut handles = Vec::new();
        for src in sources {
            let (tx, rx) = sync_channel::<Result<Vec<T>>>(DEPTH);
            receivers.push(rx);
            let h = std::thread::Builder::new()
                .stack_size(READER_STACK_BYTES)
                .spawn_scoped(scope, move || {
                    let mut chunk = Vec::with_capacity(CHUNK);
                    let r = src(&mut |t| {
                        chunk.push(t);
                        if chunk.len() == CHUNK {
                            let full = std::mem::replace(&mut chunk, Vec::with_capacity(CHUNK));
                            tx.send(Ok(full)).map_err(|_| hung_up())?;
                        }
                        Ok(())
                    });
                    // A failed send means the merge stopped: nothing left to tell it.
                    let _ = match r {
                        Ok(_) if chunk.is_empty() => Ok(()),
                        Ok(_) => tx.send(Ok(chunk)),
                        Err(e) => tx.send(Err(e)),
                    };
                })
                .map_err(|e| Error::Other(format!("cannot start a table reader: {e}")))?;
            handles.push(h);
        }
        let r = merge_receivers(&receivers, index, name, each);
        // Dropping the receivers unblocks readers still sending (after an error).
        drop(receivers);
        for h in handles {
            if h.join().is_err() {
                return Err(Error::Other("a table reader panicked".into()));
            }
        }
        r
    })
}

fn check_ascending(last: Option<u64>, i: u64, name: &str) -> Result<()> {
    match last {
        Some(l) if i <= l => Err(Error::Other(format!(
            "{name}: instance {i} follows instance {l}: its rows are not in instance order"
        ))),
        _ => Ok(()),
    }
}

/// One source's chunk being consumed.
struct Pending<T> {
    rows: std::vec::IntoIter<T>,
    last: Option<u64>,
}

fn merge_receivers<T>(
    receivers: &[Receiver<Result<Vec<T>>>],
    index: fn(&T) -> u64,
    name: &dyn Fn(usize) -> String,
    each: &mut dyn FnMut(T) -> Result<()>,
) -> Result<u64> {
    use std::cmp::Reverse;
    // The next row of source s, or None when it has ended.
    let next = |p: &mut Pending<T>, s: usize| -> Result<Option<T>> {
        loop {
            if let Some(t) = p.rows.next() {
                let i = index(&t);
                check_ascending(p.last, i, &name(s))?;
                p.last = Some(i);
                return Ok(Some(t));
            }
            match receivers[s].recv() {
                Ok(chunk) => p.rows = chunk?.into_iter(),
                Err(_) => return Ok(None),
            }
        }
    };
    let mut pending: Vec<Pending<T>> = (0..receivers.len())
        .map(|_| Pending {
            rows: Vec::new().into_iter(),
            last: None,
        })
        .collect();
    let mut heads: Vec<Option<T>> = Vec::with_capacity(receivers.len());
    let mut heap = BinaryHeap::new();
    for (s, p) in pending.iter_mut().enumerate() {
        let h = next(p, s)?;
        if let Some(t) = &h {
            heap.push(Reverse((index(t), s)));
        }
        heads.push(h);
    }
    let mut rows = 0;
    while let Some(Reverse((_, s))) = heap.pop() {
        let t = heads[s].take().expect("a head for every heap entry");
        each(t)?;
        rows += 1;
        let h = next(&mut pending[s], s)?;
        if let Some(t) = &h {
            heap.push(Reverse((index(t), s)));
        }
        heads[s] = h;
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strided(k: u64, n: u64, total: u64) -> Source<'static, u64> {
        Box::new(move |each| {
            let mut rows = 0;
            for i in (k..total).step_by(n as usize) {
                each(i)?;
                rows += 1;
            }
            Ok(rows)
        })
    }

    /// Strided shards come out as 0, 1, 2, … exactly once each, for shard counts that do
    /// and do not divide the total, and chunks that do and do not divide a shard.
    #[test]
    fn strided_sources_merge_into_index_order() {
        for (n, total) in [(1, 10), (4, 1000), (5, 1003), (7, 3), (3, 0)] {
            let sources = (0..n).map(|k| strided(k, n, total)).collect();
            let mut got = Vec::new();
            let rows = merge_by_index(sources, |i| *i, &|s| format!("s{s}"), &mut |i| {
                got.push(i);
                Ok(())
            })
            .unwrap();
            assert_eq!(rows, total);
            assert_eq!(got, (0..total).collect::<Vec<_>>(), "n = {n}");
        }
    }

    /// A source out of order is refused by name; an error of a source or of the consumer
    /// stops the merge with that error (no hang: the readers are released).
    #[test]
    fn disorder_and_errors_stop_the_merge() {
        let bad: Source<'static, u64> = Box::new(|each| {
            for i in [0, 2, 4, 3] {
                each(i)?;
            }
            Ok(4)
        });
        let e = merge_by_index(
            vec![strided(1, 2, 10), bad],
            |i| *i,
            &|s| format!("shard {}", s + 1),
            &mut |_| Ok(()),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("shard 2") && e.contains("instance 3 follows instance 4"),
            "{e}"
        );
        let failing: Source<'static, u64> = Box::new(|_| Err(Error::Other("disk on fire".into())));
        let e = merge_by_index(
            vec![strided(0, 2, 100_000), failing],
            |i| *i,
            &|s| s.to_string(),
            &mut |_| Ok(()),
        )
        .unwrap_err();
        assert!(e.to_string().contains("disk on fire"));
        let mut seen = 0;
        let e = merge_by_index(
            vec![strided(0, 2, 1_000_000), strided(1, 2, 1_000_000)],
            |i| *i,
            &|s| s.to_string(),
            &mut |_| {
                seen += 1;
                if seen == 500 {
                    return Err(Error::Other("consumer full".into()));
                }
                Ok(())
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("consumer full"));
    }
}
