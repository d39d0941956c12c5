//! The writer thread: after `begin`, the [`mcap::Writer`] (chunking, zstd, CRCs, file I/O) runs
//! on its own thread, and the recording thread only encodes messages into a batch buffer.
//!
//! Batches travel through a bounded ring of reused buffers (two `sync_channel`s: full batches
//! out, empty buffers back), so after warm-up the recording thread allocates nothing. The writer
//! thread makes exactly the `write_to_known_channel` / `flush` calls the recording thread would
//! have made, in the same order, so the file is byte-identical to a synchronous recording. A
//! full ring blocks the recording thread until the writer catches up (back-pressure, never loss).
//!
//! Errors of the writer thread are kept and reported by the next call of the recording thread
//! (or by `finish`), naming the topic whose message failed.

use std::io::{Seek, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use mcap::records::MessageHeader;

use super::channels::MsgSink;
use crate::{MessageTap, RecordError};

/// Buffers in flight between the two threads (besides the one being filled).
const RING: usize = 8;
/// A batch is handed over once it holds this many bytes (about 25 samples of a 6-DOF arm).
const BATCH_BYTES: usize = 32 * 1024;
/// Initial capacity of each buffer: a batch plus one large sample.
const BUFFER_CAPACITY: usize = BATCH_BYTES + 16 * 1024;

/// How long the writer thread sleeps when it finds the ring empty. A batch of 32 KiB is about
/// 25 ms of a 6-DOF arm at 1 kHz, so the writer keeps up; it drains the ring without sleeping.
const POLL: Duration = Duration::from_micros(500);

/// Framing of one batch: a tag byte, then its payload.
const TAG_MESSAGE: u8 = 1;
const TAG_FLUSH: u8 = 2;
/// tag, channel id, sequence, log time, data length.
const MESSAGE_HEAD: usize = 1 + 2 + 4 + 8 + 4;

struct Batch {
    bytes: Vec<u8>,
    /// Reply on the ack channel once the batch is written (for synchronous flushes).
    ack: bool,
}

/// What the writer thread hands back when it stops: the writer, and the first error, if any.
type Outcome<W> = (mcap::Writer<W>, Option<RecordError>);

/// The recording thread's end of the pipe to the writer thread.
pub(super) struct WriterThread<W: Write + Seek> {
    to_writer: Option<SyncSender<Batch>>,
    free: Receiver<Vec<u8>>,
    acks: Receiver<()>,
    failed: Arc<AtomicBool>,
    handle: Option<JoinHandle<Outcome<W>>>,
    current: Vec<u8>,
}

impl<W: Write + Seek + Send + 'static> WriterThread<W> {
    /// Moves `writer` onto a new thread. `topics` maps channel ids to topic names for errors.
    /// Every message written is then handed to `tap`, on this thread.
    pub(super) fn spawn(
        writer: mcap::Writer<W>,
        target: &str,
        topics: Vec<(u16, &'static str)>,
        mut tap: Option<Box<dyn MessageTap>>,
    ) -> Result<Self, RecordError> {
        let (to_writer, from_main) = sync_channel::<Batch>(RING);
        let (give_back, free) = sync_channel::<Vec<u8>>(RING + 1);
        let (ack_tx, acks) = sync_channel::<()>(1);
        for _ in 0..RING {
            // Cannot fail: the channel has room for every buffer.
            let _ = give_back.send(Vec::with_capacity(BUFFER_CAPACITY));
        }
        let failed = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&failed);
        let owned_target = target.to_owned();
        let handle = std::thread::Builder::new()
            .name("mcap-writer".to_owned())
            .spawn(move || {
                let mut writer = writer;
                let mut error = None;
                while let Some(mut batch) = next_batch(&from_main) {
                    if error.is_none() {
                        let replayed = replay(
                            &mut writer,
                            &owned_target,
                            &topics,
                            &batch.bytes,
                            tap.as_deref_mut(),
                        );
                        if let Err(e) = replayed {
                            error = Some(e);
                            flag.store(true, Ordering::Release);
                        }
                    }
                    batch.bytes.clear();
                    // The recording thread may have stopped listening (finish, drop): fine.
                    let _ = give_back.try_send(batch.bytes);
                    if batch.ack {
                        let _ = ack_tx.send(());
                    }
                }
                (writer, error)
            })
            .map_err(|source| RecordError::Io {
                op: "start the writer thread for",
                path: target.into(),
                source,
            })?;
        Ok(Self {
            to_writer: Some(to_writer),
            free,
            acks,
            failed,
            handle: Some(handle),
            current: Vec::with_capacity(BUFFER_CAPACITY),
        })
    }
}

impl<W: Write + Seek> WriterThread<W> {
    /// Whether the writer thread has met an error (reported by [`join`](Self::join)).
    pub(super) fn failed(&self) -> bool {
        self.failed.load(Ordering::Acquire)
    }

    /// Queues a flush (close the chunk, flush the sink) after the messages queued so far.
    pub(super) fn push_flush(&mut self) {
        self.current.push(TAG_FLUSH);
    }

    /// Hands the current batch over if it is full.
    pub(super) fn maybe_send(&mut self) -> bool {
        self.current.len() < BATCH_BYTES || self.send(false)
    }

    /// Hands the current batch over; with `wait`, returns once the writer has written it.
    /// `false` when the writer thread is gone.
    pub(super) fn send(&mut self, wait: bool) -> bool {
        let Some(tx) = self.to_writer.as_ref() else {
            return false;
        };
        let next = match self.free.try_recv() {
            Ok(buf) => buf,
            // Every buffer is in flight: wait for the writer to return one.
            Err(_) => match self.free.recv() {
                Ok(buf) => buf,
                Err(_) => return false,
            },
        };
        let bytes = std::mem::replace(&mut self.current, next);
        if tx.send(Batch { bytes, ack: wait }).is_err() {
            return false;
        }
        !wait || self.acks.recv().is_ok()
    }

    /// Hands over what is queued, stops the thread and takes the writer back, with the writer
    /// thread's first error. `None` for the writer only if the thread panicked.
    pub(super) fn join(mut self) -> (Option<mcap::Writer<W>>, Option<RecordError>) {
        if !self.current.is_empty() {
            self.send(false);
        }
        self.to_writer = None; // ends the thread's loop
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok((writer, error))) => (Some(writer), error),
            _ => (
                None,
                Some(RecordError::Mcap {
                    target: "<writer thread>".to_owned(),
                    what: "the writer thread".to_owned(),
                    source: mcap::McapError::Io(std::io::Error::other(
                        "the MCAP writer thread panicked",
                    )),
                }),
            ),
        }
    }
}

impl<W: Write + Seek> MsgSink for WriterThread<W> {
    fn write_message(&mut self, header: &MessageHeader, data: &[u8]) -> mcap::McapResult<()> {
        let b = &mut self.current;
        b.push(TAG_MESSAGE);
        b.extend_from_slice(&header.channel_id.to_le_bytes());
        b.extend_from_slice(&header.sequence.to_le_bytes());
        b.extend_from_slice(&header.log_time.to_le_bytes());
        b.extend_from_slice(&(data.len() as u32).to_le_bytes());
        b.extend_from_slice(data);
        Ok(())
    }
}

impl<W: Write + Seek> Drop for WriterThread<W> {
    /// Without [`join`](Self::join) (a dropped recorder) the thread is stopped and its writer
    /// dropped there, which makes the mcap crate's best-effort finish.
    fn drop(&mut self) {
        self.to_writer = None;
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The next batch, polling: the writer thread sleeps [`POLL`] when the ring is empty instead of
/// blocking in `recv`. A blocked receiver would be woken by every hand-over, and the scheduler
/// tends to run a woken thread on the waker's core, preempting the control loop; a sleeping one
/// is never woken by the recording thread. `None` once the recording thread has hung up.
fn next_batch(from_main: &Receiver<Batch>) -> Option<Batch> {
    loop {
        match from_main.try_recv() {
            Ok(batch) => return Some(batch),
            Err(TryRecvError::Empty) => std::thread::sleep(POLL),
            Err(TryRecvError::Disconnected) => return None,
        }
    }
}

/// Writes one batch: the calls the recording thread queued, in order.
fn replay<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    target: &str,
    topics: &[(u16, &'static str)],
    mut bytes: &[u8],
    mut tap: Option<&mut (dyn MessageTap + 'static)>,
) -> Result<(), RecordError> {
    let err = |what: &str, source| RecordError::Mcap {
        target: target.to_owned(),
        what: what.to_owned(),
        source,
    };
    while let Some((&tag, rest)) = bytes.split_first() {
        if tag == TAG_FLUSH {
            w.flush().map_err(|e| err("flush", e))?;
            bytes = rest;
            continue;
        }
        let Some((header, data, rest)) = parse_message(bytes) else {
            let bad = std::io::Error::other("malformed batch between the recorder's threads");
            return Err(err("a batch", mcap::McapError::Io(bad)));
        };
        w.write_to_known_channel(&header, data).map_err(|e| {
            let topic = topics
                .iter()
                .find(|(id, _)| *id == header.channel_id)
                .map_or("a message", |(_, t)| t);
            err(topic, e)
        })?;
        if let Some(tap) = tap.as_deref_mut() {
            tap.message(header.channel_id, header.log_time, data);
        }
        bytes = rest;
    }
    Ok(())
}

/// Splits one framed message off the front of `bytes`: header, data, the rest.
fn parse_message(bytes: &[u8]) -> Option<(MessageHeader, &[u8], &[u8])> {
    let head = bytes.get(..MESSAGE_HEAD)?;
    let le = |at: usize, n: usize| -> Option<u64> {
        let mut out = [0u8; 8];
        out.get_mut(..n)?.copy_from_slice(head.get(at..at + n)?);
        Some(u64::from_le_bytes(out))
    };
    let log_time = le(7, 8)?;
    let header = MessageHeader {
        channel_id: le(1, 2)? as u16,
        sequence: le(3, 4)? as u32,
        log_time,
        publish_time: log_time,
    };
    let len = le(15, 4)? as usize;
    let rest = bytes.get(MESSAGE_HEAD..)?;
    Some((header, rest.get(..len)?, rest.get(len..)?))
}
