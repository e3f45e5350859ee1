//! Property tests of the smart tether's serial codec (docs/wire-tether.md):
//! messages round-trip within their resolution, no byte stream makes the
//! decoder panic or grow, and corruption costs only the frames it touches.

use budde_wire::tether::{
    CABLE_LENGTH_RESOLUTION_M, DownlinkDecoder, FORCE_RESOLUTION_N, FORCE_SETPOINT_RESOLUTION_N,
    FaultCode, MAX_FRAME_LEN, TetherCommand, TetherDecoder, TetherDownlink, TetherFrame,
    TetherMessage, TetherMode, TetherReport, TetherStats, TetherUplink, UplinkDecoder,
    decode_frame, encode, encode_into,
};
use proptest::prelude::*;

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::num::f64::ANY,
        -3.0e6..3.0e6,
        -100.0..100.0,
        -0.01..70.0,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
    ]
}

fn mode() -> impl Strategy<Value = TetherMode> {
    prop_oneof![Just(TetherMode::Normal), Just(TetherMode::Stop)]
}

fn report() -> impl Strategy<Value = TetherReport> {
    (value(), value(), any::<[bool; 6]>(), mode()).prop_map(|(force_n, cable_length_m, b, mode)| {
        TetherReport {
            force_n,
            cable_length_m,
            load_cell_ok: b[0],
            encoder_ok: b[1],
            at_full_travel: b[2],
            at_min_travel: b[3],
            handle_button_pressed: b[4],
            fault_latched: b[5],
            mode,
        }
    })
}

fn uplink() -> impl Strategy<Value = TetherUplink> {
    prop_oneof![
        4 => report().prop_map(TetherUplink::Report),
        1 => any::<u8>().prop_map(|c| TetherUplink::Fault(FaultCode::from_code(c))),
    ]
}

fn command() -> impl Strategy<Value = TetherCommand> {
    (mode(), value()).prop_map(|(mode, force_setpoint_n)| TetherCommand {
        mode,
        force_setpoint_n,
    })
}

/// `got` is `sent` on a grid of step `resolution` over `[min, max]`: within
/// half a step once clamped to the range; NaN goes as 0.
fn quantised(sent: f64, got: f64, resolution: f64, min: f64, max: f64) -> bool {
    if sent.is_nan() {
        return got == 0.0;
    }
    let clamped = sent.clamp(min, max);
    (got - clamped).abs() <= resolution / 2.0 + 1e-9 * clamped.abs().max(1.0)
        && (min..=max).contains(&got)
}

fn decode_one<M: TetherMessage>(frame: &[u8]) -> TetherFrame<M> {
    assert_eq!(frame.last(), Some(&0));
    let body = &frame[..frame.len() - 1];
    assert!(!body.contains(&0));
    assert!(body.len() <= MAX_FRAME_LEN);
    decode_frame(body).expect("a frame we encoded decodes")
}

/// Pushes `bytes` in chunks of the given sizes (cycled), checking the buffer
/// cap after each push.
fn push_chunked<M: TetherMessage>(
    dec: &mut TetherDecoder<M>,
    bytes: &[u8],
    chunks: &[usize],
) -> Vec<TetherFrame<M>> {
    let mut out = Vec::new();
    let mut rest = bytes;
    for &n in chunks.iter().cycle() {
        if rest.is_empty() {
            break;
        }
        let (chunk, after) = rest.split_at(n.min(rest.len()));
        out.extend(dec.push(chunk));
        assert!(dec.buffered_len() <= MAX_FRAME_LEN);
        rest = after;
    }
    out
}

fn total(s: TetherStats) -> u64 {
    s.frames_ok + s.crc_errors + s.framing_errors + s.unknown_ids + s.bad_lengths + s.bad_values
}

/// Frames a decoder must count: non-empty runs ended by 0x00, plus an
/// unterminated trailing run already past the cap.
fn runs(bytes: &[u8]) -> u64 {
    let mut parts: Vec<&[u8]> = bytes.split(|&b| b == 0).collect();
    let tail = parts.pop().unwrap_or_default();
    let ended = parts.iter().filter(|p| !p.is_empty()).count() as u64;
    ended + u64::from(tail.len() > MAX_FRAME_LEN)
}

fn noise() -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(
        prop_oneof![4 => any::<u8>(), 1 => Just(0u8), 1 => 1u8..12],
        0..4096,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn uplink_round_trips_within_resolution(msg in uplink(), seq in any::<u8>()) {
        let got = decode_one::<TetherUplink>(&encode(&msg, seq));
        prop_assert_eq!(got.seq, seq);
        match (msg, got.msg) {
            (TetherUplink::Report(sent), TetherUplink::Report(r)) => {
                prop_assert!(quantised(sent.force_n, r.force_n, FORCE_RESOLUTION_N, -2_147_483.648, 2_147_483.647),
                    "force {} -> {}", sent.force_n, r.force_n);
                prop_assert!(quantised(sent.cable_length_m, r.cable_length_m, CABLE_LENGTH_RESOLUTION_M, 0.0, 65.535),
                    "cable {} -> {}", sent.cable_length_m, r.cable_length_m);
                // Everything but the two quantised fields is exact.
                let r = TetherReport { force_n: sent.force_n, cable_length_m: sent.cable_length_m, ..r };
                prop_assert_eq!(format!("{r:?}"), format!("{sent:?}"));
                // Re-encoding a decoded report is exact.
                let again = decode_one::<TetherUplink>(&encode(&got.msg, seq));
                prop_assert_eq!(again, got);
            }
            (sent, msg) => prop_assert_eq!(sent, msg),
        }
    }

    #[test]
    fn downlink_round_trips_within_resolution(cmd in command(), seq in any::<u8>()) {
        let got = decode_one::<TetherDownlink>(&encode(&TetherDownlink::Command(cmd), seq));
        prop_assert_eq!(got.seq, seq);
        let TetherDownlink::Command(c) = got.msg;
        prop_assert_eq!(c.mode, cmd.mode);
        prop_assert!(quantised(cmd.force_setpoint_n, c.force_setpoint_n, FORCE_SETPOINT_RESOLUTION_N, 0.0, 655.35),
            "setpoint {} -> {}", cmd.force_setpoint_n, c.force_setpoint_n);
    }

    #[test]
    fn arbitrary_bytes_in_any_chunking_never_panic(
        bytes in noise(),
        chunks in proptest::collection::vec(1usize..80, 1..16),
    ) {
        let mut whole = UplinkDecoder::new();
        let at_once = whole.push(&bytes);
        prop_assert!(whole.buffered_len() <= MAX_FRAME_LEN);
        let mut chunked = UplinkDecoder::new();
        let in_chunks = push_chunked(&mut chunked, &bytes, &chunks);
        prop_assert_eq!(&in_chunks, &at_once);
        prop_assert_eq!(chunked.stats(), whole.stats());
        prop_assert_eq!(total(whole.stats()), runs(&bytes));

        let mut down = DownlinkDecoder::new();
        push_chunked(&mut down, &bytes, &chunks);
        prop_assert_eq!(total(down.stats()), runs(&bytes));
    }

    #[test]
    fn corruption_costs_only_the_frames_it_touches(
        msgs in proptest::collection::vec(uplink(), 1..40),
        seq0 in any::<u8>(),
        hits in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 0..6),
        chunks in proptest::collection::vec(1usize..40, 1..8),
    ) {
        let mut bytes = Vec::new();
        let mut ends = Vec::new(); // index one past each frame's delimiter
        for (i, msg) in msgs.iter().enumerate() {
            encode_into(msg, seq0.wrapping_add(i as u8), &mut bytes);
            ends.push(bytes.len());
        }
        let mut hit = vec![false; bytes.len()];
        for (at, xor) in &hits {
            let i = at.index(bytes.len());
            bytes[i] ^= xor;
            hit[i] = true;
        }
        // Frame k is bytes[start..end] with its delimiter at end - 1. It must
        // survive unless one of its bytes was hit or the delimiter before it
        // was (which merges the two frames).
        let mut expected = Vec::new();
        let mut start = 0;
        for (k, &end) in ends.iter().enumerate() {
            let touched = hit[start..end].iter().any(|&h| h);
            let joined = start > 0 && hit[start - 1];
            if !touched && !joined {
                let seq = seq0.wrapping_add(k as u8);
                expected.push(decode_one::<TetherUplink>(&encode(&msgs[k], seq)));
            }
            start = end;
        }

        let mut dec = UplinkDecoder::new();
        let got = push_chunked(&mut dec, &bytes, &chunks);
        // Every expected frame, in order (a corrupted frame passing the CRC
        // by chance may add one more).
        let mut rest = got.iter();
        for want in &expected {
            prop_assert!(rest.any(|g| g == want), "missing {:?}", want);
        }
        prop_assert!(dec.stats().frames_ok >= expected.len() as u64);
        if hits.is_empty() {
            prop_assert_eq!(got.len(), msgs.len());
            prop_assert_eq!(dec.stats().seq_gaps, 0);
            prop_assert_eq!(total(dec.stats()), msgs.len() as u64);
        }
    }
}
