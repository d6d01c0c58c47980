//! The framing: one frame per line, with a maximum length, that survives bad bytes.
//!
//! tokio-util's `LinesCodec` ends the stream on the first line that is not UTF-8; a monitor must instead answer
//! such a line with an error and go on serving, so the codec reports it as a value, not an error.

use bytes::BytesMut;
use tokio_util::codec::Decoder;

/// One decoded line.
#[derive(Debug, PartialEq)]
pub(crate) enum Line {
    /// A complete line of text, without its newline.
    Text(String),
    /// A complete line that is not UTF-8.
    NotUtf8,
    /// Bytes left without a newline when the peer closed.
    Truncated,
}

/// Why the stream cannot go on.
#[derive(Debug)]
pub(crate) enum LineError {
    /// A line longer than the maximum: the rest cannot be trusted to hold a frame boundary.
    TooLong,
    /// The socket failed.
    Io(std::io::Error),
}

impl From<std::io::Error> for LineError {
    fn from(error: std::io::Error) -> Self {
        LineError::Io(error)
    }
}

/// Splits a byte stream into lines of at most `max_length` bytes.
pub(crate) struct LineCodec {
    max_length: usize,
    /// Where to resume looking for a newline, so a long line is scanned once.
    next_index: usize,
}

impl LineCodec {
    pub(crate) fn new(max_length: usize) -> LineCodec {
        LineCodec {
            max_length,
            next_index: 0,
        }
    }
}

impl Decoder for LineCodec {
    type Item = Line;
    type Error = LineError;

    fn decode(&mut self, buffer: &mut BytesMut) -> Result<Option<Line>, LineError> {
        let Some(offset) = buffer[self.next_index..]
            .iter()
            .position(|&byte| byte == b'\n')
        else {
            if buffer.len() > self.max_length {
                return Err(LineError::TooLong);
            }
            self.next_index = buffer.len();
            return Ok(None);
        };
        let end = self.next_index + offset;
        self.next_index = 0;
        if end > self.max_length {
            return Err(LineError::TooLong);
        }
        let line = buffer.split_to(end + 1);
        let mut text = &line[..end];
        if let Some(stripped) = text.strip_suffix(b"\r") {
            text = stripped;
        }
        Ok(Some(match std::str::from_utf8(text) {
            Ok(text) => Line::Text(text.to_owned()),
            Err(_) => Line::NotUtf8,
        }))
    }

    fn decode_eof(&mut self, buffer: &mut BytesMut) -> Result<Option<Line>, LineError> {
        if let Some(line) = self.decode(buffer)? {
            return Ok(Some(line));
        }
        if buffer.iter().all(u8::is_ascii_whitespace) {
            buffer.clear();
            return Ok(None);
        }
        buffer.clear();
        self.next_index = 0;
        Ok(Some(Line::Truncated))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode_all(codec: &mut LineCodec, bytes: &[u8]) -> Vec<Result<Line, String>> {
        let mut buffer = BytesMut::from(bytes);
        let mut lines = Vec::new();
        loop {
            match codec.decode_eof(&mut buffer) {
                Ok(Some(line)) => lines.push(Ok(line)),
                Ok(None) => return lines,
                Err(error) => {
                    lines.push(Err(format!("{error:?}")));
                    return lines;
                }
            }
        }
    }

    #[test]
    fn lines_bad_bytes_and_truncation() {
        let mut codec = LineCodec::new(16);
        let lines = decode_all(&mut codec, b"one\r\n\xff\xfe\ntwo\n{\"id\":");
        assert_eq!(
            lines,
            [
                Ok(Line::Text("one".into())),
                Ok(Line::NotUtf8),
                Ok(Line::Text("two".into())),
                Ok(Line::Truncated)
            ]
        );
    }

    #[test]
    fn long_lines_end_the_stream() {
        let mut codec = LineCodec::new(8);
        let lines = decode_all(&mut codec, b"short\nmuch too long a line\n");
        assert_eq!(
            lines,
            [Ok(Line::Text("short".into())), Err("TooLong".into())]
        );
        let mut codec = LineCodec::new(8);
        let mut buffer = BytesMut::from(&b"no newline for a long while"[..]);
        assert!(matches!(codec.decode(&mut buffer), Err(LineError::TooLong)));
    }
}
