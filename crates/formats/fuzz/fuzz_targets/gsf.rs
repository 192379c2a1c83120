//! Fuzz the GSF reader (framing, resync) and the record decoder.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mut r) = wobble_formats::gsf::Reader::new(std::io::Cursor::new(data), "fuzz") {
        while let Ok(Some(_)) = r.next_record() {}
        assert!(r.buffer_capacity() <= data.len().max(8));
    }
    let _ = wobble_formats::gsf::Decoder::new().decode(data, 0);
});
