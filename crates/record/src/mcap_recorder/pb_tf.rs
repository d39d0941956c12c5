//! A hand-written protobuf encoder for `foxglove.FrameTransforms` that gives exactly the bytes
//! of the `foxglove` crate's prost encoding, with the constant parts (the frame ids) encoded
//! once.
//!
//! prost writes fields in tag order and, for proto3 scalars, skips a field equal to its default
//! (`0` for integers, `== 0.0` for doubles, so `-0.0` is skipped too and NaN is written); an
//! optional message is always written (key, length, body), even when empty. The tests compare
//! with prost on random, zero, negative-zero and NaN values.

use nalgebra::Isometry3;

/// Wire types.
const LEN: u64 = 2;
const I64: u64 = 1;
const VARINT: u64 = 0;

fn varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

fn varint_len(v: u64) -> usize {
    // 1 byte per started 7 bits, at least 1.
    (64 - (v | 1).leading_zeros() as usize).div_ceil(7)
}

fn key(buf: &mut Vec<u8>, field: u64, wire: u64) {
    varint(buf, (field << 3) | wire);
}

/// A length-delimited field's key + length prefix + the length itself (fields < 16).
fn len_field_size(body: usize) -> usize {
    1 + varint_len(body as u64) + body
}

fn double_size(v: f64) -> usize {
    if v != 0.0 {
        9
    } else {
        0
    }
}

fn double(buf: &mut Vec<u8>, field: u64, v: f64) {
    if v != 0.0 {
        key(buf, field, I64);
        buf.extend_from_slice(&v.to_le_bytes());
    }
}

/// Appends a length-delimited field (bytes, string or message body) as prost writes it: skipped
/// when empty, as proto3 skips a default `bytes` field.
pub(super) fn bytes_field(buf: &mut Vec<u8>, field: u64, bytes: &[u8]) {
    if !bytes.is_empty() {
        key(buf, field, LEN);
        varint(buf, bytes.len() as u64);
        buf.extend_from_slice(bytes);
    }
}

/// The `parent_frame_id` (2) and `child_frame_id` (3) fields of one transform.
pub(super) fn frame_ids(parent: &str, child: &str) -> Vec<u8> {
    let mut out = Vec::new();
    for (field, s) in [(2, parent), (3, child)] {
        if !s.is_empty() {
            key(&mut out, field, LEN);
            varint(&mut out, s.len() as u64);
            out.extend_from_slice(s.as_bytes());
        }
    }
    out
}

/// The `timestamp` field (1) of a transform: `foxglove.Timestamp {uint32 sec = 1; uint32 nsec = 2}`.
pub(super) fn timestamp_field(out: &mut Vec<u8>, t_ns: u64) {
    let sec = u32::try_from(t_ns / 1_000_000_000).unwrap_or(u32::MAX) as u64;
    let nsec = t_ns % 1_000_000_000;
    let body = [sec, nsec]
        .iter()
        .map(|&v| if v != 0 { 1 + varint_len(v) } else { 0 })
        .sum::<usize>();
    out.clear();
    key(out, 1, LEN);
    varint(out, body as u64);
    for (field, v) in [(1, sec), (2, nsec)] {
        if v != 0 {
            key(out, field, VARINT);
            varint(out, v);
        }
    }
}

/// Appends one `transforms` entry (field 1 of `FrameTransforms`): timestamp, ids, translation,
/// rotation.
pub(super) fn transform(buf: &mut Vec<u8>, ts_field: &[u8], ids: &[u8], iso: &Isometry3<f64>) {
    let t = &iso.translation.vector;
    let q = &iso.rotation.coords; // [i, j, k, w]
    let t_body = double_size(t.x) + double_size(t.y) + double_size(t.z);
    let q_body = double_size(q.x) + double_size(q.y) + double_size(q.z) + double_size(q.w);
    let body = ts_field.len() + ids.len() + len_field_size(t_body) + len_field_size(q_body);
    key(buf, 1, LEN);
    varint(buf, body as u64);
    buf.extend_from_slice(ts_field);
    buf.extend_from_slice(ids);
    key(buf, 4, LEN);
    varint(buf, t_body as u64);
    double(buf, 1, t.x);
    double(buf, 2, t.y);
    double(buf, 3, t.z);
    key(buf, 5, LEN);
    varint(buf, q_body as u64);
    double(buf, 1, q.x);
    double(buf, 2, q.y);
    double(buf, 3, q.z);
    double(buf, 4, q.w);
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::schemas::{FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3};
    use foxglove::Encode;
    use nalgebra::{Quaternion as NaQuat, Translation3, UnitQuaternion};

    fn prost_bytes(edges: &[(&str, &str)], isos: &[Isometry3<f64>], t_ns: u64) -> Vec<u8> {
        let ts = Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32);
        let msg = FrameTransforms {
            transforms: edges
                .iter()
                .zip(isos)
                .map(|((p, c), iso)| {
                    let t = &iso.translation.vector;
                    let q = &iso.rotation.coords;
                    FrameTransform {
                        timestamp: Some(ts),
                        parent_frame_id: (*p).to_owned(),
                        child_frame_id: (*c).to_owned(),
                        translation: Some(Vector3 {
                            x: t.x,
                            y: t.y,
                            z: t.z,
                        }),
                        rotation: Some(Quaternion {
                            x: q.x,
                            y: q.y,
                            z: q.z,
                            w: q.w,
                        }),
                    }
                })
                .collect(),
        };
        let mut buf = Vec::new();
        msg.encode(&mut buf).unwrap();
        buf
    }

    #[test]
    fn hand_encoding_equals_prost() {
        let edges = [("world", "base_link"), ("", "x"), ("base_link", ""), ("a_very_long_frame_name_for_a_two_byte_length_prefix_aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", "b")];
        let values = [0.0, -0.0, 1.0, -2.5, f64::NAN, 1e-300, 123456.789];
        let mut k = 0usize;
        for t_ns in [
            0u64,
            5,
            1_000_000_000,
            1_234_567_890_123,
            u64::from(u32::MAX) * 1_000_000_000 + 7,
        ] {
            let mut isos: Vec<Isometry3<f64>> = Vec::new();
            for i in 0..edges.len() {
                let base = k + 3 * i;
                let v = |j: usize| values[(base + j) % values.len()];
                let q = UnitQuaternion::new_unchecked(NaQuat::new(v(3), v(4), v(5), v(6)));
                isos.push(Isometry3::from_parts(
                    Translation3::new(v(0), v(1), v(2)),
                    q,
                ));
                k += 1;
            }
            let mut ts = Vec::new();
            timestamp_field(&mut ts, t_ns);
            let mut buf = Vec::new();
            for ((p, c), iso) in edges.iter().zip(&isos) {
                transform(&mut buf, &ts, &frame_ids(p, c), iso);
            }
            let expect = prost_bytes(&edges, &isos, t_ns);
            // NaN != NaN, so compare bytes, not decoded values.
            assert_eq!(buf, expect, "t_ns {t_ns}");
        }
    }

    #[test]
    fn varint_len_matches_varint() {
        for v in [
            0u64,
            1,
            127,
            128,
            16_383,
            16_384,
            u64::from(u32::MAX),
            u64::MAX,
        ] {
            let mut b = Vec::new();
            varint(&mut b, v);
            assert_eq!(b.len(), varint_len(v), "{v}");
        }
    }
}
