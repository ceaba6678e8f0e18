//! The container's header, for the targets that fuzz its readers: magic (8 bytes), version
//! (4), payload length (8), then the payload's checksum (8).

/// Where the checksum starts.
const CHECKSUM_AT: usize = 20;
/// The header's size.
const HEADER_LEN: usize = 28;

/// The container's checksum: FNV-1a, 64 bits, over the payload.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `data` with its checksum made right (so that mutations of a real file reach the readers of
/// its sections), or `None` when it is shorter than a header.
pub fn sealed(data: &[u8]) -> Option<Vec<u8>> {
    if data.len() < HEADER_LEN {
        return None;
    }
    let mut sealed = data.to_vec();
    let sum = fnv1a(&sealed[HEADER_LEN..]);
    sealed[CHECKSUM_AT..HEADER_LEN].copy_from_slice(&sum.to_le_bytes());
    Some(sealed)
}
