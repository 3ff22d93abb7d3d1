//! The binary buffer and the GLB container.

/// The binary buffer being built: every view starts on a 4-byte boundary.
#[derive(Default)]
pub(super) struct Buffer {
    pub bytes: Vec<u8>,
}

impl Buffer {
    /// Appends `values` (little-endian `f32`) and returns `(byte offset, byte length)`.
    pub fn push_f32(&mut self, values: &[f32]) -> (usize, usize) {
        self.push(values.len() * 4, values.iter().map(|v| v.to_le_bytes()))
    }

    /// Appends `values` (little-endian `u16`) and returns `(byte offset, byte length)`.
    pub fn push_u16(&mut self, values: &[u16]) -> (usize, usize) {
        self.push(values.len() * 2, values.iter().map(|v| v.to_le_bytes()))
    }

    /// Appends `values` (little-endian `u32`) and returns `(byte offset, byte length)`.
    pub fn push_u32(&mut self, values: &[u32]) -> (usize, usize) {
        self.push(values.len() * 4, values.iter().map(|v| v.to_le_bytes()))
    }

    /// Pads to a 4-byte boundary, then appends `length` bytes given as little-endian words.
    fn push<const N: usize>(
        &mut self,
        length: usize,
        words: impl Iterator<Item = [u8; N]>,
    ) -> (usize, usize) {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let offset = self.bytes.len();
        self.bytes.reserve(length);
        for w in words {
            self.bytes.extend_from_slice(&w);
        }
        (offset, length)
    }
}

const MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

/// A GLB file: 12-byte header, the JSON chunk padded with blanks, the BIN chunk padded with zeros (GLB 2.0, §4.4).
///
/// Returns `None` when the file would exceed the 4 GiB a GLB length field can hold.
pub(super) fn container(json: &str, bin: &[u8]) -> Option<Vec<u8>> {
    let pad = |n: usize| (4 - n % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.len() + pad(bin.len());
    let total = 12 + 8 + json_len + if bin.is_empty() { 0 } else { 8 + bin_len };
    let u32_of = |n: usize| u32::try_from(n).ok();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&u32_of(total)?.to_le_bytes());
    out.extend_from_slice(&u32_of(json_len)?.to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json.as_bytes());
    out.resize(out.len() + pad(json.len()), b' ');
    if !bin.is_empty() {
        out.extend_from_slice(&u32_of(bin_len)?.to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(bin);
        out.resize(out.len() + pad(bin.len()), 0);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_are_padded_to_four_bytes_and_lengths_add_up() {
        let glb = container("{\"a\":1}", &[1, 2, 3, 4, 5]).unwrap();
        let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(&glb[..4], b"glTF");
        assert_eq!(word(4), 2);
        assert_eq!(word(8), glb.len());
        assert_eq!(word(12), 8); // 7 bytes of JSON and one blank
        assert_eq!(&glb[20..28], b"{\"a\":1} ");
        assert_eq!(word(28), 8);
        assert_eq!(&glb[32..36], b"BIN\0");
        assert_eq!(&glb[36..], &[1, 2, 3, 4, 5, 0, 0, 0]);
    }

    #[test]
    fn views_start_on_four_byte_boundaries() {
        let mut b = Buffer::default();
        assert_eq!(b.push_f32(&[1.0, 2.0]), (0, 8));
        b.bytes.push(7);
        assert_eq!(b.push_f32(&[3.0]), (12, 4));
        assert_eq!(b.bytes.len(), 16);
        // Three u16 are six bytes; the next view starts two bytes of padding later.
        assert_eq!(b.push_u16(&[1, 2, 0x0304]), (16, 6));
        assert_eq!(&b.bytes[16..22], &[1, 0, 2, 0, 4, 3]);
        assert_eq!(b.push_u32(&[0x0102_0304]), (24, 4));
        assert_eq!(&b.bytes[22..], &[0, 0, 4, 3, 2, 1]);
    }
}
