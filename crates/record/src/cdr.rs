//! A minimal XCDR1 (plain CDR) little-endian encoder for the few ROS 2 messages we write.
//!
//! Layout rules (OMG CDR as used by ROS 2 / Fast-CDR):
//! - a 4-byte encapsulation header `00 01 00 00` (CDR, little endian), then the body;
//! - each primitive is aligned to its own size, **relative to the first byte after the header**;
//! - a string is a `u32` length counting the terminating NUL, the bytes, then the NUL;
//! - a sequence is a `u32` element count followed by the elements, each aligned as usual
//!   (so an empty `float64[]` adds no padding after its count).

/// Encapsulation header: representation `CDR_LE` (0x0001), options 0.
const ENCAPSULATION_CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Appends CDR to a reusable buffer.
pub(crate) struct CdrWriter<'a> {
    buf: &'a mut Vec<u8>,
}

impl<'a> CdrWriter<'a> {
    /// Clears `buf` and writes the encapsulation header.
    pub(crate) fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.clear();
        buf.extend_from_slice(&ENCAPSULATION_CDR_LE);
        Self { buf }
    }

    fn align(&mut self, n: usize) {
        let body_len = self.buf.len() - ENCAPSULATION_CDR_LE.len();
        let pad = (n - body_len % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    pub(crate) fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub(crate) fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub(crate) fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// Strings longer than `u32::MAX - 1` bytes are truncated (never happens for URDFs or names).
    pub(crate) fn string(&mut self, s: &str) {
        let bytes = s.as_bytes();
        let len = bytes.len().min(u32::MAX as usize - 1);
        self.u32(len as u32 + 1);
        self.buf
            .extend_from_slice(bytes.get(..len).unwrap_or_default());
        self.buf.push(0);
    }

    pub(crate) fn sequence_len(&mut self, n: usize) {
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }

    pub(crate) fn string_sequence<S: AsRef<str>>(&mut self, items: &[S]) {
        self.sequence_len(items.len());
        for s in items {
            self.string(s.as_ref());
        }
    }

    #[cfg(test)]
    pub(crate) fn f64_sequence(&mut self, items: impl ExactSizeIterator<Item = f64>) {
        self.sequence_len(items.len());
        for v in items {
            self.f64(v);
        }
    }

    /// `builtin_interfaces/Time` from nanoseconds.
    pub(crate) fn time(&mut self, t_ns: u64) {
        let sec = t_ns / 1_000_000_000;
        let nanosec = (t_ns % 1_000_000_000) as u32;
        self.i32(i32::try_from(sec).unwrap_or(i32::MAX));
        self.u32(nanosec);
    }

    /// `std_msgs/Header`.
    pub(crate) fn header(&mut self, t_ns: u64, frame_id: &str) {
        self.time(t_ns);
        self.string(frame_id);
    }
}

/// `std_msgs/msg/String`.
pub(crate) fn encode_string(buf: &mut Vec<u8>, data: &str) {
    let mut w = CdrWriter::new(buf);
    w.string(data);
}

/// `sensor_msgs/msg/JointState`. Empty `velocity`/`effort` iterators give empty arrays. The
/// reference encoder the [`JointStateTemplate`] is tested against.
#[cfg(test)]
pub(crate) fn encode_joint_state<S: AsRef<str>>(
    buf: &mut Vec<u8>,
    t_ns: u64,
    frame_id: &str,
    names: &[S],
    position: impl ExactSizeIterator<Item = f64>,
    velocity: impl ExactSizeIterator<Item = f64>,
    effort: impl ExactSizeIterator<Item = f64>,
) {
    let mut w = CdrWriter::new(buf);
    w.header(t_ns, frame_id);
    w.string_sequence(names);
    w.f64_sequence(position);
    w.f64_sequence(velocity);
    w.f64_sequence(effort);
}

/// A `sensor_msgs/msg/JointState` whose layout is fixed by its names and array lengths. It is
/// encoded once; each sample then overwrites only the stamp and the values in place, which gives
/// the same bytes as [`encode_joint_state`] without re-encoding the names.
pub(crate) struct JointStateTemplate {
    bytes: Vec<u8>,
    /// (byte offset of the first value, count) of `position`, `velocity`, `effort`.
    arrays: [(usize, usize); 3],
}

impl JointStateTemplate {
    /// Lays out a message with `names`, `frame_id` "" and arrays of the given lengths.
    pub(crate) fn new<S: AsRef<str>>(names: &[S], lengths: [usize; 3]) -> Self {
        let mut bytes = Vec::new();
        let mut arrays = [(0, 0); 3];
        let mut w = CdrWriter::new(&mut bytes);
        w.header(0, "");
        w.string_sequence(names);
        for (slot, n) in arrays.iter_mut().zip(lengths) {
            w.sequence_len(n);
            if n > 0 {
                w.align(8);
            }
            *slot = (w.buf.len(), n);
            for _ in 0..n {
                w.f64(0.0);
            }
        }
        Self { bytes, arrays }
    }

    /// Sets the header stamp (`builtin_interfaces/Time`, right after the encapsulation header).
    pub(crate) fn set_time(&mut self, t_ns: u64) {
        let sec = i32::try_from(t_ns / 1_000_000_000).unwrap_or(i32::MAX);
        let nanosec = (t_ns % 1_000_000_000) as u32;
        let at = ENCAPSULATION_CDR_LE.len();
        if let Some(b) = self.bytes.get_mut(at..at + 8) {
            b[..4].copy_from_slice(&sec.to_le_bytes());
            b[4..].copy_from_slice(&nanosec.to_le_bytes());
        }
    }

    /// Overwrites array `which` (0 position, 1 velocity, 2 effort) with `values`; extra values
    /// are ignored, missing ones keep their previous value (callers check the shape first).
    pub(crate) fn set(&mut self, which: usize, values: impl IntoIterator<Item = f64>) {
        let Some(&(at, n)) = self.arrays.get(which) else {
            return;
        };
        let Some(dst) = self.bytes.get_mut(at..at + 8 * n) else {
            return;
        };
        for (chunk, v) in dst.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_le_bytes());
        }
    }

    /// The encoded message.
    pub(crate) fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn string_matches_hand_layout() {
        let mut buf = Vec::new();
        encode_string(&mut buf, "ab");
        assert_eq!(buf, [0, 1, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]);
    }

    #[test]
    fn joint_state_alignment_is_relative_to_body() {
        let mut buf = Vec::new();
        encode_joint_state(
            &mut buf,
            1_500_000_000,
            "",
            &["j"],
            [2.0].into_iter(),
            std::iter::empty(),
            std::iter::empty(),
        );
        let mut expect: Vec<u8> = vec![0, 1, 0, 0];
        expect.extend(1i32.to_le_bytes()); // sec            body 0..4
        expect.extend(500_000_000u32.to_le_bytes()); // nanosec 4..8
        expect.extend(1u32.to_le_bytes()); // frame_id len (NUL only) 8..12
        expect.push(0); // 12
        expect.extend([0, 0, 0]); // pad to 16
        expect.extend(1u32.to_le_bytes()); // name count 16..20
        expect.extend(2u32.to_le_bytes()); // "j\0" len 20..24
        expect.extend([b'j', 0]); // 24..26
        expect.extend([0, 0]); // pad to 28
        expect.extend(1u32.to_le_bytes()); // position count 28..32
        expect.extend(2.0f64.to_le_bytes()); // 32..40 (8-aligned, no pad)
        expect.extend(0u32.to_le_bytes()); // velocity count
        expect.extend(0u32.to_le_bytes()); // effort count
        assert_eq!(buf, expect);
    }

    #[test]
    fn template_gives_the_bytes_of_a_full_encode() {
        let names = ["a", "bb", "ccc", "dddd", "e"];
        for lengths in [[5, 0, 0], [5, 5, 5], [0, 0, 0], [1, 2, 3]] {
            let mut tpl = JointStateTemplate::new(&names, lengths);
            for (k, t_ns) in [0u64, 1_500_000_001, 7_999_999_999_999]
                .into_iter()
                .enumerate()
            {
                let vals = |w: usize| {
                    (0..lengths[w]).map(move |i| (i as f64 + 0.25) * (k as f64 - 1.5) + w as f64)
                };
                tpl.set_time(t_ns);
                for w in 0..3 {
                    tpl.set(w, vals(w));
                }
                let mut full = Vec::new();
                encode_joint_state(&mut full, t_ns, "", &names, vals(0), vals(1), vals(2));
                assert_eq!(tpl.bytes(), &full[..], "lengths {lengths:?}, t {t_ns}");
            }
        }
    }
}
