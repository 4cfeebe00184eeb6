//! Station tables written straight to JSON.
//!
//! A profile reply is mostly its stations (about 370 bytes each, 400+ on the baseline),
//! and serde_json escapes every field name of every station as it writes it: that was
//! more of a reply's cost than formatting its numbers. This writes the same bytes as the
//! derived `Serialize` of [`Station`] (the tests compare them), with the names as
//! literals and the numbers through serde_json's own formatter.

use std::ops::Range;

use serde::Serialize;

use super::dto::{Side, Station};

/// The JSON array of `stations`, byte for byte what `serde_json::to_vec` writes.
pub fn write(out: &mut Vec<u8>, stations: &[Station]) {
    out.push(b'[');
    // The last name written and where: runs of stations share a component.
    let mut last: Option<(&str, Range<usize>)> = None;
    for (i, s) in stations.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        station(out, s, &mut last);
    }
    out.push(b']');
}

fn station<'a>(out: &mut Vec<u8>, s: &'a Station, last: &mut Option<(&'a str, Range<usize>)>) {
    numbers(
        out,
        &[
            (b"{\"distance_from_bit\":", Some(s.distance_from_bit)),
            (b",\"distance_from_tool\":", Some(s.distance_from_tool)),
        ],
    );
    out.extend_from_slice(b",\"component\":");
    match last {
        Some((name, at)) if *name == &*s.component => {
            let at = at.clone();
            out.extend_from_within(at);
        }
        _ => {
            // Names are the one free text: serde_json escapes them.
            let start = out.len();
            if serde_json::to_writer(&mut *out, &*s.component).is_err() {
                out.truncate(start);
                out.extend_from_slice(b"\"\"");
            }
            *last = Some((&s.component, start..out.len()));
        }
    }
    match s.side {
        Some(Side::Below) => out.extend_from_slice(b",\"side\":\"below\""),
        Some(Side::Above) => out.extend_from_slice(b",\"side\":\"above\""),
        None => {}
    }
    numbers(
        out,
        &[
            (b",\"displacement\":", Some(s.displacement)),
            (b",\"phase\":", Some(s.phase)),
            (b",\"velocity\":", Some(s.velocity)),
            (b",\"acceleration\":", Some(s.acceleration)),
            (b",\"acceleration_g\":", Some(s.acceleration_g)),
            (b",\"axial_force\":", Some(s.axial_force)),
            // `skip_serializing_if = "Option::is_none"` fields: None writes nothing.
            (b",\"static_tension\":", s.static_tension),
            (b",\"normal_force\":", s.normal_force),
            (b",\"peak_displacement\":", s.peak_displacement),
            (b",\"mean_displacement\":", s.mean_displacement),
            (b",\"peak_velocity\":", s.peak_velocity),
        ],
    );
    out.push(b'}');
}

/// Numbers written at once by [`numbers`].
const BATCH: usize = 6;

/// Each `key` then its number as serde_json writes an f64 (`null` unless finite),
/// skipping the `None`s. The numbers are formatted a batch at a time before any is
/// copied out: copying a number's digits right after they were stored stalls on
/// store-to-load forwarding (16-byte loads over narrower stores); by the time the
/// batch's first number is copied its stores have retired. Same bytes as serde_json,
/// whose `write_f64` is this formatter (the tests compare them).
fn numbers(out: &mut Vec<u8>, fields: &[(&[u8], Option<f64>)]) {
    let mut buffers: [zmij::Buffer; BATCH] = std::array::from_fn(|_| zmij::Buffer::new());
    for batch in fields.chunks(BATCH) {
        let mut texts: [&[u8]; BATCH] = [b"null"; BATCH];
        for ((text, buffer), &(_, v)) in texts.iter_mut().zip(&mut buffers).zip(batch) {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                *text = buffer.format_finite(v).as_bytes();
            }
        }
        for (text, &(key, v)) in texts.iter().zip(batch) {
            if v.is_some() {
                field(out, key, text);
            }
        }
    }
}

/// Longest key or number [`field`] copies inline (keys are at most 22 bytes, numbers
/// 24); longer ones (none today) take `extend_from_slice`.
const SHORT: usize = 32;

/// Append `key` then `text`. As two `extend_from_slice` calls each is a call into
/// memmove for a few bytes of varying length: 8,300 calls per baseline reply, 2 % of
/// the server's time under load. Here they are fixed-size stores into zeroed room,
/// which is then cut to length.
fn field(out: &mut Vec<u8>, key: &[u8], text: &[u8]) {
    if key.len() > SHORT || text.len() > SHORT {
        out.extend_from_slice(key);
        out.extend_from_slice(text);
        return;
    }
    let at = out.len();
    out.extend_from_slice(&[0; 2 * SHORT]);
    let room = &mut out[at..at + 2 * SHORT];
    put(room, key);
    put(&mut room[key.len()..], text);
    out.truncate(at + key.len() + text.len());
}

/// Copy `src` (at most [`SHORT`] bytes) to the start of `dst` as two fixed-size copies
/// that overlap in the middle, the way memcpy itself copies a short run, but inline.
fn put(dst: &mut [u8], src: &[u8]) {
    fn two<const K: usize>(dst: &mut [u8], src: &[u8]) {
        let n = src.len();
        dst[..K].copy_from_slice(&src[..K]);
        dst[n - K..n].copy_from_slice(&src[n - K..]);
    }
    match src.len() {
        16..=SHORT => two::<16>(dst, src),
        8..=15 => two::<8>(dst, src),
        4..=7 => two::<4>(dst, src),
        n => dst[..n].copy_from_slice(src),
    }
}

/// `value` as JSON, where the first `"stations":[]` it writes (the caller emptied that
/// field) is filled with `stations` by [`write`]: the derived serialisation for
/// everything else, the fast one for the table. `capacity` pre-sizes the buffer.
pub fn with_stations(value: &impl Serialize, stations: &[Station], capacity: usize) -> Vec<u8> {
    const EMPTY: &[u8] = b"\"stations\":[]";
    // Everything but the table: a few kB.
    let mut head = Vec::with_capacity(8192);
    if serde_json::to_writer(&mut head, value).is_err() {
        return Vec::new();
    }
    let Some(at) = head.windows(EMPTY.len()).position(|w| w == EMPTY) else {
        // No table to fill (a caller's bug): the value as it is.
        return head;
    };
    let split = at + EMPTY.len() - 2;
    let mut out = Vec::with_capacity(capacity.max(head.len() + 512 * stations.len()));
    out.extend_from_slice(&head[..split]);
    write(&mut out, stations);
    out.extend_from_slice(&head[split + 2..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn station(k: usize) -> Station {
        let f = k as f64;
        Station {
            distance_from_bit: 10.0 * f + 0.1,
            distance_from_tool: -754.8249999999999 + 10.0 * f,
            component: [
                "2 x NMDC",
                "a \"quoted\" name\\ with\ttab",
                "Bohrstange ÄÖÜ ✓",
            ][k / 2 % 3]
                .into(),
            side: [None, Some(Side::Below), Some(Side::Above)][k % 3],
            displacement: 0.0025220498980711515 / (1.0 + f),
            phase: -148.57442512115105 + f,
            velocity: 0.3010836304071542,
            acceleration: 35.94352061332388 * 1e-300,
            acceleration_g: 3.665_219_072_091_272e21,
            axial_force: if k == 4 { f64::NAN } else { 38754.57596550499 },
            static_tension: k.is_multiple_of(2).then_some(-2077.5018720731464),
            normal_force: (k % 3 != 1).then_some(0.0),
            peak_displacement: (k == 5).then_some(1e-7),
            mean_displacement: (k == 5).then_some(-0.0),
            peak_velocity: (k == 5).then_some(f64::INFINITY),
        }
    }

    #[test]
    fn the_table_is_the_derived_serialisation_byte_for_byte() {
        for n in [0, 1, 7] {
            let stations: Vec<Station> = (0..n).map(station).collect();
            let mut fast = Vec::new();
            write(&mut fast, &stations);
            let derived = serde_json::to_vec(&stations).unwrap();
            assert_eq!(
                String::from_utf8(fast).unwrap(),
                String::from_utf8(derived).unwrap()
            );
        }
    }

    #[test]
    fn a_field_is_its_key_then_its_text_at_every_length() {
        let bytes: Vec<u8> = (0..40u8).map(|b| b'a' + b % 26).collect();
        for k in 0..=SHORT + 2 {
            for t in 0..=SHORT + 2 {
                let (key, text) = (&bytes[..k], &bytes[40 - t..]);
                let mut out = b"head".to_vec();
                field(&mut out, key, text);
                assert_eq!(out, [b"head", key, text].concat(), "key {k} text {t}");
            }
        }
    }

    #[derive(Serialize)]
    struct Reply {
        model: &'static str,
        stations: Vec<Station>,
        note: &'static str,
    }

    #[test]
    fn the_table_is_spliced_where_the_emptied_field_was() {
        let stations: Vec<Station> = (0..4).map(station).collect();
        let reply = |stations: Vec<Station>| Reply {
            model: "wave",
            stations,
            note: "\"stations\":[] in a later string stays",
        };
        let fast = with_stations(&reply(Vec::new()), &stations, 0);
        assert_eq!(fast, serde_json::to_vec(&reply(stations)).unwrap());
    }
}
