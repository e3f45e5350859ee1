//! SLCAN and VCU codec invariants (proptest): frames round-trip through
//! SLCAN, the SLCAN decoder survives any bytes in any chunks with a bounded
//! buffer, physical values round-trip within half a factor, and any payload
//! under a VCU id decodes to `Ok` or an error, never a panic.

use budde_wire::slcan::{CanFrame, CanId, MAX_LINE_LEN, SlcanDecoder, SlcanItem, encode_frame};
use budde_wire::vcu::{
    Imu, Odometry, VcuDbc, VcuDecodeError, VcuMessage, VcuMessageKind, VelocityRef,
};
use proptest::prelude::*;

fn dbc() -> &'static VcuDbc {
    VcuDbc::bundled().expect("the bundled DBC parses")
}

fn can_id() -> impl Strategy<Value = CanId> {
    prop_oneof![
        (0u16..=0x7FF).prop_map(|id| CanId::standard(id).expect("in range")),
        (0u32..=0x1FFF_FFFF).prop_map(|id| CanId::extended(id).expect("in range")),
    ]
}

fn can_frame() -> impl Strategy<Value = CanFrame> {
    (can_id(), prop::collection::vec(any::<u8>(), 0..=8))
        .prop_map(|(id, data)| CanFrame::new(id, &data).expect("at most 8 bytes"))
}

/// Splits `bytes` at the given (sorted, deduplicated) cut points.
fn chunks(bytes: &[u8], cuts: &[usize]) -> Vec<Vec<u8>> {
    let mut cuts: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut out = Vec::new();
    let mut from = 0;
    for cut in cuts {
        out.push(bytes[from..cut].to_vec());
        from = cut;
    }
    out.push(bytes[from..].to_vec());
    out
}

/// Bytes drawn mostly from the SLCAN alphabet, so the decoder's paths past
/// the first character are exercised too.
fn slcan_ish_bytes() -> impl Strategy<Value = Vec<u8>> {
    let alphabet: Vec<u8> = b"tTrR0123456789ABCDEFabcdefOCSzZV\r\r\r\x07\n".to_vec();
    prop::collection::vec(
        prop_oneof![4 => prop::sample::select(alphabet), 1 => any::<u8>()],
        0..400,
    )
}

/// A value in `[min, max]` at fraction `t` of the way.
fn lerp(min: f64, max: f64, t: f64) -> f64 {
    (min + t * (max - min)).clamp(min, max)
}

proptest! {
    /// Any frame, with or without a timestamp, comes back out of the decoder
    /// unchanged, whatever chunks its line arrives in.
    #[test]
    fn any_frame_round_trips_through_slcan(
        frame in can_frame(),
        timestamp_ms in prop::option::of(any::<u16>()),
        cuts in prop::collection::vec(any::<usize>(), 0..6),
    ) {
        let line = encode_frame(&frame, timestamp_ms);
        prop_assert!(line.len() <= MAX_LINE_LEN + 1);
        let mut decoder = SlcanDecoder::new();
        let mut items = Vec::new();
        for chunk in chunks(&line, &cuts) {
            items.extend(decoder.push(&chunk));
        }
        prop_assert_eq!(items, vec![SlcanItem::Frame { frame, timestamp_ms }]);
        prop_assert_eq!(decoder.bad_lines(), 0);
        prop_assert_eq!(decoder.buffered(), 0);
    }

    /// Arbitrary bytes in arbitrary chunks never panic, never hold more than
    /// the longest valid line, and decode the same as in one push.
    #[test]
    fn the_decoder_survives_any_bytes(
        bytes in prop_oneof![slcan_ish_bytes(), prop::collection::vec(any::<u8>(), 0..400)],
        cuts in prop::collection::vec(any::<usize>(), 0..20),
    ) {
        let mut chunked = SlcanDecoder::new();
        let mut items = Vec::new();
        for chunk in chunks(&bytes, &cuts) {
            items.extend(chunked.push(&chunk));
            prop_assert!(chunked.buffered() <= MAX_LINE_LEN);
        }
        let mut whole = SlcanDecoder::new();
        prop_assert_eq!(whole.push(&bytes), items);
        prop_assert_eq!(whole.bad_lines(), chunked.bad_lines());
        prop_assert_eq!(whole.buffered(), chunked.buffered());
        // After a final `\r` nothing is left over, and a good line decodes.
        chunked.push(b"\r");
        prop_assert_eq!(chunked.buffered(), 0);
        prop_assert_eq!(chunked.push(b"t1230\r").len(), 1);
    }

    /// Every signal of every DBC message: a physical value in its range
    /// comes back within half a factor.
    #[test]
    fn any_signal_value_in_range_round_trips(t in 0.0f64..=1.0) {
        for message in dbc().messages() {
            for signal in message.signals() {
                let value = lerp(signal.min(), signal.max(), t);
                let mut data = [0u8; 8];
                signal.write(&mut data, value).expect("fits");
                let back = signal.read(&data).expect("fits");
                prop_assert!(
                    (back - value).abs() <= signal.factor().abs() / 2.0 + 1e-9,
                    "{}.{}: {} -> {}", message.name(), signal.name(), value, back
                );
                let (lo, hi) = signal.raw_range();
                let raw = signal.read_raw(&data).expect("fits");
                prop_assert!(lo <= raw && raw <= hi);
            }
        }
    }

    /// The typed messages: values in range come back within half a factor,
    /// and the counter mod 16.
    #[test]
    fn typed_messages_round_trip(
        t in prop::array::uniform4(0.0f64..=1.0),
        counter in any::<u8>(),
    ) {
        let dbc = dbc();
        let sig = |kind: VcuMessageKind, name: &str| {
            let s = dbc.layout(kind).and_then(|m| m.signal(name)).expect("signal in the DBC");
            (s.min(), s.max(), s.factor() / 2.0 + 1e-9)
        };
        let (v0, v1, dv) = sig(VcuMessageKind::VelocityRef, "v_ref");
        let (w0, w1, dw) = sig(VcuMessageKind::VelocityRef, "omega_ref");
        let v = VelocityRef { v_ref_mps: lerp(v0, v1, t[0]), omega_ref_radps: lerp(w0, w1, t[1]), counter };
        let back = VelocityRef::decode(&v.encode(dbc), dbc).expect("round trip");
        prop_assert!((back.v_ref_mps - v.v_ref_mps).abs() <= dv);
        prop_assert!((back.omega_ref_radps - v.omega_ref_radps).abs() <= dw);
        prop_assert_eq!(back.counter, counter % 16);

        let (a0, a1, da) = sig(VcuMessageKind::Odometry, "v_meas");
        let (b0, b1, db) = sig(VcuMessageKind::Odometry, "yaw_rate_meas");
        let o = Odometry { v_meas_mps: lerp(a0, a1, t[2]), yaw_rate_meas_radps: lerp(b0, b1, t[3]), counter };
        let back = Odometry::decode(&o.encode(dbc), dbc).expect("round trip");
        prop_assert!((back.v_meas_mps - o.v_meas_mps).abs() <= da);
        prop_assert!((back.yaw_rate_meas_radps - o.yaw_rate_meas_radps).abs() <= db);

        let (p0, p1, dp) = sig(VcuMessageKind::Imu, "pitch");
        let (r0, r1, dr) = sig(VcuMessageKind::Imu, "roll");
        let (y0, y1, dy) = sig(VcuMessageKind::Imu, "yaw_rate");
        let (x0, x1, dx) = sig(VcuMessageKind::Imu, "accel_x");
        let i = Imu {
            pitch_rad: lerp(p0, p1, t[0]),
            roll_rad: lerp(r0, r1, t[1]),
            yaw_rate_radps: lerp(y0, y1, t[2]),
            accel_x_mps2: lerp(x0, x1, t[3]),
            counter,
        };
        let back = Imu::decode(&i.encode(dbc), dbc).expect("round trip");
        prop_assert!((back.pitch_rad - i.pitch_rad).abs() <= dp);
        prop_assert!((back.roll_rad - i.roll_rad).abs() <= dr);
        prop_assert!((back.yaw_rate_radps - i.yaw_rate_radps).abs() <= dy);
        prop_assert!((back.accel_x_mps2 - i.accel_x_mps2).abs() <= dx);
    }

    /// Out-of-range and non-finite inputs saturate at the range's ends and
    /// never wrap.
    #[test]
    fn out_of_range_values_saturate(v in prop_oneof![any::<f64>(), -1e6f64..1e6]) {
        let dbc = dbc();
        let frame = VelocityRef { v_ref_mps: v, omega_ref_radps: -v, counter: 0 }.encode(dbc);
        let back = VelocityRef::decode(&frame, dbc).expect("an encoded frame decodes");
        let s = dbc.layout(VcuMessageKind::VelocityRef).and_then(|m| m.signal("v_ref")).expect("v_ref");
        prop_assert!(s.min() <= back.v_ref_mps && back.v_ref_mps <= s.max());
        if v.is_finite() {
            // Same sign (or zero): a large positive value never wraps negative.
            prop_assert!(back.v_ref_mps * v >= 0.0);
        }
    }

    /// Any payload of any length under a VCU id decodes to `Ok` or an error,
    /// never a panic; an `Ok` re-encodes to a frame that decodes the same.
    #[test]
    fn any_payload_under_a_vcu_id_decodes_or_errs(
        kind in prop::sample::select(VcuMessageKind::ALL.to_vec()),
        data in prop::collection::vec(any::<u8>(), 0..=8),
        fix_checksum in any::<bool>(),
    ) {
        let dbc = dbc();
        let layout = dbc.layout(kind).expect("layout");
        let mut data = data;
        if fix_checksum && data.len() == usize::from(layout.dlc()) {
            let sum = layout.checksum(&data).expect("checksum signal");
            layout.signal("checksum").expect("checksum").write_raw(&mut data, i64::from(sum)).expect("fits");
        }
        let frame = CanFrame::new(layout.id(), &data).expect("at most 8 bytes");
        match VcuMessage::decode(&frame, dbc) {
            Ok(msg) => {
                prop_assert_eq!(msg.kind(), kind);
                let again = VcuMessage::decode(&msg.encode(dbc), dbc);
                prop_assert_eq!(again, Ok(msg));
            }
            Err(VcuDecodeError::BadChecksum { .. }) => prop_assert!(!fix_checksum || data.len() != 8),
            Err(VcuDecodeError::WrongDlc { got, .. }) => prop_assert_ne!(got, layout.dlc()),
            Err(VcuDecodeError::UnknownId(_) | VcuDecodeError::WrongId { .. }) => {
                prop_assert!(false, "the id is a VCU id");
            }
            Err(_) => {}
        }
    }

    /// Any 8 bytes under any id: the generic decode never panics.
    #[test]
    fn any_frame_decodes_or_errs(frame in can_frame()) {
        let _ = VcuMessage::decode(&frame, dbc());
    }
}
