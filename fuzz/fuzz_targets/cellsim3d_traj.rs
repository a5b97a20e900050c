//! The CellSim3D trajectory reader never panics on any bytes, and what it reads writes back to
//! the same bytes (padding slots and the header's cell count aside, which the writer sets).
#![no_main]

use cellsim_io::cellsim3d_traj::{TrajReader, to_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(mut reader) = TrajReader::new(data) else {
        return;
    };
    let Ok(frames) = reader.read_all() else {
        return;
    };
    let header = reader.header();
    let bytes = to_bytes(header, &frames).expect("frames that were read can be written");
    let mut again = TrajReader::new(&bytes[..]).expect("a written header reads back");
    let back = again.read_all().expect("written frames read back");
    assert_eq!(back.len(), frames.len());
    for (a, b) in back.iter().zip(&frames) {
        assert_eq!(
            (a.step, a.frame, &a.ids, &a.types),
            (b.step, b.frame, &b.ids, &b.types)
        );
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
        assert_eq!(bits(&a.x), bits(&b.x));
        assert_eq!(bits(&a.y), bits(&b.y));
        assert_eq!(bits(&a.z), bits(&b.z));
    }
    assert_eq!(to_bytes(header, &back).unwrap(), bytes);
});
