//! Fuzz the `.all` reader (framing, resync) and the datagram decoder.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mut r) = wobble_formats::all::Reader::new(std::io::Cursor::new(data), "fuzz") {
        while let Ok(Some(_)) = r.next_datagram() {}
        assert!(r.buffer_capacity() <= data.len().max(8));
    }
    let _ = wobble_formats::all::decode_datagram(data, 0, false);
    let _ = wobble_formats::all::decode_datagram(data, 0, true);
});
