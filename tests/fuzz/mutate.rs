//! Mutations of a seed input, as a proptest strategy.

use proptest::prelude::*;

/// One edit of a byte string; positions are taken modulo its length.
#[derive(Debug, Clone)]
pub(crate) enum Edit {
    Flip { at: usize, bit: u8 },
    Set { at: usize, value: u8 },
    Truncate { at: usize },
    Insert { at: usize, bytes: Vec<u8> },
    Duplicate { at: usize, len: usize },
    Delete { at: usize, len: usize },
}

pub(crate) fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        4 => (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Edit::Flip { at, bit }),
        3 => (any::<usize>(), any::<u8>()).prop_map(|(at, value)| Edit::Set { at, value }),
        1 => any::<usize>().prop_map(|at| Edit::Truncate { at }),
        2 => (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..16)).prop_map(|(at, bytes)| Edit::Insert { at, bytes }),
        1 => (any::<usize>(), 1usize..64).prop_map(|(at, len)| Edit::Duplicate { at, len }),
        1 => (any::<usize>(), 1usize..64).prop_map(|(at, len)| Edit::Delete { at, len }),
    ];
    proptest::collection::vec(edit, 1..6)
}

/// `seed` with `edits` applied in order.
pub(crate) fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for edit in edits {
        if bytes.is_empty() {
            break;
        }
        let n = bytes.len();
        match edit {
            Edit::Flip { at, bit } => bytes[at % n] ^= 1 << bit,
            Edit::Set { at, value } => bytes[at % n] = *value,
            Edit::Truncate { at } => bytes.truncate(at % n),
            Edit::Insert { at, bytes: inserted } => {
                let at = at % n;
                bytes.splice(at..at, inserted.iter().copied());
            }
            Edit::Duplicate { at, len } => {
                let at = at % n;
                let run: Vec<u8> = bytes[at..(at + len).min(n)].to_vec();
                bytes.splice(at..at, run);
            }
            Edit::Delete { at, len } => {
                let at = at % n;
                bytes.drain(at..(at + len).min(n));
            }
        }
    }
    bytes
}
