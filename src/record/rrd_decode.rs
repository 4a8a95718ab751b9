//! Decoding a user's `.rrd` file without trusting it. Rerun's decoder (0.36.3) and arrow-ipc
//! allocate whatever lengths a file declares (a damaged byte can ask for terabytes and abort the
//! process), so before a message reaches them its lengths are checked here: the stream's framing
//! (each message's length within the file), the declared decompressed size of each Arrow
//! payload, and the Arrow IPC framing inside it. A file cut off or damaged mid-way decodes up
//! to the last sound message, with a warning.

use crate::{Error, Result};
use re_log_encoding::external::lz4_flex;
use re_log_encoding::{DecoderTransport, ToApplication};
use re_protos::log_msg::v1alpha1::log_msg::Msg;
use rerun::log::LogMsg;
use std::path::Path;

/// Largest `.rrd` file read, bytes.
pub(super) const MAX_RRD_BYTES: u64 = 4 << 30;
/// Largest single message (compressed or not), bytes.
const MAX_MESSAGE_BYTES: u64 = 256 << 20;
const STREAM_HEADER_BYTES: usize = 12;
const MESSAGE_HEADER_BYTES: usize = 16;
const STREAM_FOOTER_BYTES: usize = 32;
const END_OF_STREAM: u64 = 0;

/// The messages of a file, in order, and why decoding stopped early (None: the whole file).
#[derive(Debug)]
pub(super) struct Decoded {
    pub messages: Vec<LogMsg>,
    pub warning: Option<String>,
}

/// Decodes `path`; not an `.rrd` at all (nothing sound in it) is an error.
pub(super) fn decode_rrd(path: &Path) -> Result<Decoded> {
    crate::files::check_size(path, MAX_RRD_BYTES, "a Rerun recording")?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let (sound, mut warning) = sound_prefix(&bytes);
    if sound == 0 {
        let why = warning.unwrap_or_else(|| "empty".into());
        return Err(Error::file(path, format!("not a readable Rerun recording (rerun 0.36.3): {why}")));
    }
    let mut injector = re_log_encoding::CachingApplicationIdInjector::default();
    let mut messages = Vec::new();
    for message in DecoderTransport::decode_lazy(&bytes[..sound]) {
        let checked = message.map_err(|e| e.to_string()).and_then(|m| check_message(&m).map(|()| m));
        match checked.and_then(|m| m.to_application((&mut injector, None)).map_err(|e| e.to_string())) {
            Ok(message) => messages.push(message),
            Err(why) if messages.is_empty() => {
                return Err(Error::file(path, format!("not a readable Rerun recording (rerun 0.36.3): {why}")));
            }
            Err(why) => {
                warning = Some(format!("damaged after {} messages ({why})", messages.len()));
                break;
            }
        }
    }
    Ok(Decoded { messages, warning })
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?))
}

/// The length of the longest prefix of `bytes` made of whole streams and messages whose lengths
/// fit the file, and why the rest was left out.
fn sound_prefix(bytes: &[u8]) -> (usize, Option<String>) {
    let mut at = 0;
    let mut end = 0;
    while at < bytes.len() {
        if bytes.get(at..at + 4) != Some(b"RRF2") || bytes.len() < at + STREAM_HEADER_BYTES {
            let why = if at == 0 { "no RRF2 stream header" } else { "the data after a stream's end is not a stream" };
            return (end, Some(why.into()));
        }
        at += STREAM_HEADER_BYTES;
        loop {
            let (Some(kind), Some(len)) = (u64_at(bytes, at), u64_at(bytes, at + 8)) else {
                return (end, Some(format!("the file is cut off at byte {at}")));
            };
            let body = at + MESSAGE_HEADER_BYTES;
            if len > MAX_MESSAGE_BYTES || body as u64 + len > bytes.len() as u64 {
                return (end, Some(format!("the message at byte {at} declares {len} bytes: cut off or damaged")));
            }
            at = body + len as usize;
            if kind == END_OF_STREAM {
                // An optional footer follows the end of a stream: its entries, then RRF2 FOOT.
                if bytes.get(at + STREAM_FOOTER_BYTES - 12..at + STREAM_FOOTER_BYTES - 4) == Some(b"RRF2FOOT") {
                    at = (at + STREAM_FOOTER_BYTES).min(bytes.len());
                }
                end = at;
                break;
            }
            end = at;
        }
    }
    (end, None)
}

/// Checks the lengths an Arrow message declares before Rerun's decoder allocates them.
fn check_message(message: &Msg) -> std::result::Result<(), String> {
    let Msg::ArrowMsg(arrow) = message else { return Ok(()) };
    let declared = arrow.uncompressed_size;
    let payload = &arrow.payload;
    let ipc: std::borrow::Cow<'_, [u8]> = if !is_lz4(arrow) {
        payload.as_ref().into()
    } else {
        // LZ4 cannot expand more than 255-fold.
        if declared > MAX_MESSAGE_BYTES || declared > 255 * payload.len() as u64 + 64 {
            return Err(format!("an Arrow payload declares {declared} bytes from {}", payload.len()));
        }
        let mut out = vec![0u8; declared as usize];
        lz4_flex::block::decompress_into(payload, &mut out).map_err(|e| format!("bad LZ4 payload: {e}"))?;
        out.into()
    };
    check_ipc_stream(&ipc)
}

fn is_lz4(arrow: &re_protos::log_msg::v1alpha1::ArrowMsg) -> bool {
    arrow.compression == re_protos::common::v1alpha1::Compression::Lz4 as i32
}

/// Walks an Arrow IPC stream: every message's metadata and body must lie inside it.
fn check_ipc_stream(data: &[u8]) -> std::result::Result<(), String> {
    let read_i32 = |at: usize| data.get(at..at + 4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let mut at = 0usize;
    loop {
        let Some(mut len) = read_i32(at) else { return Err("Arrow stream cut off".into()) };
        at += 4;
        if len == -1 {
            len = read_i32(at).ok_or("Arrow stream cut off")?;
            at += 4;
        }
        if len == 0 {
            return Ok(());
        }
        let meta = usize::try_from(len).ok().and_then(|n| data.get(at..at + n)).ok_or("Arrow metadata out of bounds")?;
        at += meta.len();
        let message = rerun::external::arrow::ipc::root_as_message(meta).map_err(|e| format!("bad Arrow metadata: {e}"))?;
        let body = usize::try_from(message.bodyLength()).map_err(|_| "negative Arrow body length".to_string())?;
        if data.len().saturating_sub(at) < body {
            return Err(format!("an Arrow body declares {body} bytes, {} remain", data.len() - at));
        }
        at += body;
    }
}

/// Runs `decode` (which drives Rerun's decoder over a user's file) and turns a panic inside it
/// into an error: the decoder and arrow assume well-formed input and can panic on a damaged
/// file. The panic message is kept out of the terminal while it runs.
pub(super) fn guard_decoder<T>(path: &Path, decode: impl FnOnce() -> Result<T>) -> Result<T> {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(decode));
    std::panic::set_hook(previous);
    outcome.unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("unknown failure");
        Err(Error::file(path, format!("a damaged Rerun recording (its decoder failed: {why})")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream_header() -> Vec<u8> {
        let mut bytes = b"RRF2".to_vec();
        bytes.extend_from_slice(&[0, 36, 3, 0, 1, 2, 0, 0]);
        bytes
    }

    fn message(kind: u64, body: &[u8], declared: u64) -> Vec<u8> {
        let mut bytes = kind.to_le_bytes().to_vec();
        bytes.extend_from_slice(&declared.to_le_bytes());
        bytes.extend_from_slice(body);
        bytes
    }

    #[test]
    fn a_message_declaring_more_than_the_file_holds_ends_the_sound_prefix() {
        let mut bytes = stream_header();
        bytes.extend(message(1, &[7; 10], 10));
        let whole = bytes.len();
        bytes.extend(message(2, &[7; 10], 1 << 40));
        let (sound, warning) = sound_prefix(&bytes);
        assert_eq!(sound, whole, "only the first message is whole");
        assert!(warning.is_some_and(|w| w.contains("1099511627776")));
        assert_eq!(sound_prefix(b"not an rrd at all").0, 0);
    }

    #[test]
    fn an_arrow_stream_whose_body_overruns_it_is_refused() {
        // A continuation marker, then a metadata length far beyond the data.
        let mut ipc = (-1i32).to_le_bytes().to_vec();
        ipc.extend_from_slice(&1_000_000i32.to_le_bytes());
        ipc.extend_from_slice(&[0; 16]);
        assert!(check_ipc_stream(&ipc).is_err());
        let mut end = (-1i32).to_le_bytes().to_vec();
        end.extend_from_slice(&0i32.to_le_bytes());
        assert!(check_ipc_stream(&end).is_ok(), "an empty stream is sound");
    }
}
