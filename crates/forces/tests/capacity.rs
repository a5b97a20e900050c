//! The growth and trimming of the per-node and per-cell lists: room in steps of a sixteenth,
//! slack given back past an eighth.

use cellsim_forces::{reserve_len, trim_slack};
use cellsim_mesh::NODES;

#[test]
fn reserve_len_grows_in_sixteenths_and_starts_exact() {
    let mut v: Vec<f64> = Vec::new();
    reserve_len(&mut v, NODES);
    assert_eq!(v.capacity(), NODES, "a first reservation is exact");
    let mut reallocations = 0;
    for cells in 1..=2_000 {
        let len = cells * NODES;
        let before = v.capacity();
        reserve_len(&mut v, len);
        v.resize(len, 0.0);
        if v.capacity() != before {
            reallocations += 1;
        }
        // Doubling would leave up to half unused (capacity up to 2 len).
        assert!(
            v.capacity() <= len + len / 16 + NODES,
            "{cells} cells: capacity {} for {len} entries",
            v.capacity()
        );
    }
    // One per cell while a sixteenth is less than a cell (16 cells), then geometric steps of a
    // sixteenth to 2,000 cells: about 16 + ln(2000 / 16) / ln(17 / 16) = 96 (doubling: 11).
    assert!(
        (70..=110).contains(&reallocations),
        "{reallocations} reallocations"
    );
}

#[test]
fn trim_slack_gives_back_what_a_shorter_refill_leaves() {
    let mut v: Vec<u32> = (0..1_000).collect();
    v.truncate(100);
    trim_slack(&mut v);
    assert!(
        v.capacity() >= 100 && v.capacity() <= 100 + 100 / 8 + 8,
        "{}",
        v.capacity()
    );
    // Within the allowance nothing moves: a list whose length drifts is not reallocated.
    let kept = v.capacity();
    let p = v.as_ptr();
    v.truncate(96);
    trim_slack(&mut v);
    assert_eq!((v.capacity(), v.as_ptr()), (kept, p));
    // Refilled past its room, then trimmed: at most an eighth (and 8) over.
    v.extend(0..400);
    trim_slack(&mut v);
    assert!(
        v.capacity() <= v.len() + v.len() / 8 + 8,
        "{}",
        v.capacity()
    );
}
