//! OMG CDR (XCDR1, little-endian), the wire format of ROS 2 messages (`message_encoding = "cdr"`):
//! a 4-byte encapsulation header `00 01 00 00` (CDR_LE), then the fields in order, each primitive
//! aligned to its own size (1, 4 or 8 bytes) relative to the first byte after the header; strings
//! as a u32 length counting a terminating NUL, the bytes, and the NUL; sequences as a u32 element
//! count and the elements; fixed arrays as the elements only.
//!
//! The reader checks every length against the bytes that remain before allocating, so a hostile
//! length field costs an error, not memory.

/// The encapsulation header of little-endian plain CDR.
pub(crate) const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Serialises one message.
#[derive(Debug)]
pub(crate) struct CdrWriter {
    bytes: Vec<u8>,
}

impl CdrWriter {
    /// An empty message with room for `capacity` payload bytes.
    pub(crate) fn with_capacity(capacity: usize) -> Self {
        let mut bytes = Vec::with_capacity(capacity + CDR_LE_HEADER.len());
        bytes.extend_from_slice(&CDR_LE_HEADER);
        Self { bytes }
    }

    /// The serialised message, header included.
    pub(crate) fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    fn align(&mut self, alignment: usize) {
        let offset = self.bytes.len() - CDR_LE_HEADER.len();
        let padding = (alignment - offset % alignment) % alignment;
        self.bytes.resize(self.bytes.len() + padding, 0);
    }

    pub(crate) fn u8(&mut self, value: u8) {
        self.bytes.push(value);
    }

    pub(crate) fn bool(&mut self, value: bool) {
        self.u8(u8::from(value));
    }

    pub(crate) fn u32(&mut self, value: u32) {
        self.align(4);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub(crate) fn i32(&mut self, value: i32) {
        self.align(4);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub(crate) fn u64(&mut self, value: u64) {
        self.align(8);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub(crate) fn f64(&mut self, value: f64) {
        self.align(8);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// A sequence or string length (ROS 2 messages never exceed u32 lengths; saturates otherwise,
    /// which the reader then rejects).
    fn length(&mut self, len: usize) {
        self.u32(u32::try_from(len).unwrap_or(u32::MAX));
    }

    pub(crate) fn string(&mut self, value: &str) {
        self.length(value.len() + 1);
        self.bytes.extend_from_slice(value.as_bytes());
        self.bytes.push(0);
    }

    pub(crate) fn f64_array(&mut self, values: &[f64]) {
        for &v in values {
            self.f64(v);
        }
    }

    pub(crate) fn f64_sequence(&mut self, values: &[f64]) {
        self.length(values.len());
        self.f64_array(values);
    }

    pub(crate) fn string_sequence(&mut self, values: &[String]) {
        self.length(values.len());
        for v in values {
            self.string(v);
        }
    }

    /// A `uint8[]` sequence whose bytes are the little-endian u16 values.
    pub(crate) fn u16_le_as_byte_sequence(&mut self, values: &[u16]) {
        self.length(values.len() * 2);
        self.bytes.reserve(values.len() * 2);
        for v in values {
            self.bytes.extend_from_slice(&v.to_le_bytes());
        }
    }

    /// Starts a sequence of `len` structures (their fields follow).
    pub(crate) fn sequence_length(&mut self, len: usize) {
        self.length(len);
    }
}

/// Deserialises one message; errors are one-line descriptions of what is wrong.
#[derive(Debug)]
pub(crate) struct CdrReader<'a> {
    payload: &'a [u8],
    position: usize,
}

pub(crate) type CdrResult<T> = std::result::Result<T, String>;

impl<'a> CdrReader<'a> {
    /// Checks the encapsulation header (only little-endian plain CDR is accepted).
    pub(crate) fn new(message: &'a [u8]) -> CdrResult<Self> {
        let Some((header, payload)) = message.split_first_chunk::<4>() else {
            return Err(format!("CDR message of {} bytes has no encapsulation header", message.len()));
        };
        if header[..2] != CDR_LE_HEADER[..2] {
            return Err(format!("unsupported CDR encapsulation {:02x} {:02x} (expected 00 01, little-endian CDR)", header[0], header[1]));
        }
        Ok(Self { payload, position: 0 })
    }

    fn take(&mut self, len: usize) -> CdrResult<&'a [u8]> {
        let end = self.position.checked_add(len).filter(|&end| end <= self.payload.len());
        let Some(end) = end else {
            return Err(format!("CDR message ends at byte {} but a field needs {len} more", self.payload.len()));
        };
        let bytes = &self.payload[self.position..end];
        self.position = end;
        Ok(bytes)
    }

    fn align(&mut self, alignment: usize) -> CdrResult<()> {
        let padding = (alignment - self.position % alignment) % alignment;
        self.take(padding).map(|_| ())
    }

    fn array<const N: usize>(&mut self) -> CdrResult<[u8; N]> {
        self.align(N)?;
        let bytes = self.take(N)?;
        let mut array = [0; N];
        array.copy_from_slice(bytes);
        Ok(array)
    }

    /// Whether no further field can follow (fewer bytes remain than the padding of the last
    /// one may take).
    pub(crate) fn at_end(&self) -> bool {
        self.payload.len().saturating_sub(self.position) < 4
    }

    pub(crate) fn u8(&mut self) -> CdrResult<u8> {
        Ok(self.take(1)?[0])
    }

    pub(crate) fn bool(&mut self) -> CdrResult<bool> {
        Ok(self.u8()? != 0)
    }

    pub(crate) fn u32(&mut self) -> CdrResult<u32> {
        self.array::<4>().map(u32::from_le_bytes)
    }

    pub(crate) fn i32(&mut self) -> CdrResult<i32> {
        self.array::<4>().map(i32::from_le_bytes)
    }

    pub(crate) fn u64(&mut self) -> CdrResult<u64> {
        self.array::<8>().map(u64::from_le_bytes)
    }

    pub(crate) fn f64(&mut self) -> CdrResult<f64> {
        self.array::<8>().map(f64::from_le_bytes)
    }

    /// A sequence length, checked against the bytes left for elements of `min_element_bytes`.
    pub(crate) fn sequence_length(&mut self, min_element_bytes: usize) -> CdrResult<usize> {
        let len = self.u32()? as usize;
        let left = self.payload.len() - self.position;
        if len.saturating_mul(min_element_bytes) > left {
            return Err(format!("CDR sequence of {len} elements does not fit in the {left} bytes left"));
        }
        Ok(len)
    }

    pub(crate) fn string(&mut self) -> CdrResult<String> {
        let len = self.sequence_length(1)?;
        let bytes = self.take(len)?;
        let text = match bytes.split_last() {
            Some((0, text)) => text,
            _ => return Err("CDR string is not NUL-terminated".into()),
        };
        String::from_utf8(text.to_vec()).map_err(|_| "CDR string is not UTF-8".to_string())
    }

    pub(crate) fn f64_array<const N: usize>(&mut self) -> CdrResult<[f64; N]> {
        let mut values = [0.0; N];
        for v in &mut values {
            *v = self.f64()?;
        }
        Ok(values)
    }

    pub(crate) fn f64_sequence(&mut self) -> CdrResult<Vec<f64>> {
        let len = self.sequence_length(8)?;
        (0..len).map(|_| self.f64()).collect()
    }

    /// A trailing `float64[]` added to a message after recordings were made: empty when the
    /// payload ends before it.
    pub(crate) fn trailing_f64_sequence(&mut self) -> CdrResult<Vec<f64>> {
        if self.at_end() { Ok(Vec::new()) } else { self.f64_sequence() }
    }

    pub(crate) fn string_sequence(&mut self) -> CdrResult<Vec<String>> {
        let len = self.sequence_length(5)?;
        (0..len).map(|_| self.string()).collect()
    }

    /// A `uint8[]` sequence, borrowed.
    pub(crate) fn byte_sequence(&mut self) -> CdrResult<&'a [u8]> {
        let len = self.sequence_length(1)?;
        self.take(len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_are_aligned_to_their_size_after_the_encapsulation_header() {
        let mut w = CdrWriter::with_capacity(0);
        w.u8(7);
        w.u32(0x0102_0304);
        w.u8(9);
        w.f64(1.5);
        let bytes = w.into_bytes();
        assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
        assert_eq!(&bytes[4..], &[7, 0, 0, 0, 4, 3, 2, 1, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xf8, 0x3f]);
    }

    #[test]
    fn strings_count_their_terminating_nul() {
        let mut w = CdrWriter::with_capacity(0);
        w.string("ab");
        assert_eq!(&w.into_bytes()[4..], &[3, 0, 0, 0, b'a', b'b', 0]);
    }

    #[test]
    fn a_hostile_sequence_length_is_an_error_not_an_allocation() {
        let message = [0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 1, 2, 3];
        let mut r = CdrReader::new(&message).expect("header");
        assert!(r.f64_sequence().is_err());
    }

    #[test]
    fn big_endian_cdr_is_refused() {
        assert!(CdrReader::new(&[0, 0, 0, 0]).is_err());
    }
}
