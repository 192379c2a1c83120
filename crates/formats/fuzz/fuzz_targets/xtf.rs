//! Fuzz the XTF reader (file header, packet framing, resync) and the packet
//! decoder (ping header, R2Sonic `BTH0` sections).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mut r) = wobble_formats::xtf::Reader::new(std::io::Cursor::new(data), "fuzz") {
        while let Ok(Some(_)) = r.next_packet() {}
        assert!(r.buffer_capacity() <= data.len().max(8));
    }
    let _ = wobble_formats::xtf::decode_packet(data, 0);
    let _ = wobble_formats::xtf::decode_bth0(data, 0);
});
