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

/// `sensor_msgs/msg/JointState`. Empty `velocity`/`effort` iterators give empty arrays.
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
}
