//! Line and token helpers shared by the text formats.
//!
//! Input is handled as bytes, not `str`: a file with one stray non-UTF-8 byte
//! in a comment should still load, and only the offending token (if any)
//! needs to be valid text.

use std::str::FromStr;

use super::MeshIoError;

/// Lines with 1-based numbers and any trailing `\r` removed.
pub(super) fn lines(data: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    // A final newline does not start another (empty) line; harmless either way.
    data.split(|&b| b == b'\n').enumerate().map(|(i, l)| {
        let l = l.strip_suffix(b"\r").unwrap_or(l);
        (i + 1, l)
    })
}

/// The part of `line` before a `#` comment.
pub(super) fn strip_comment(line: &[u8]) -> &[u8] {
    match line.iter().position(|&b| b == b'#') {
        Some(p) => &line[..p],
        None => line,
    }
}

pub(super) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// A token for an error message, shortened so garbage input gives a short
/// message.
pub(super) fn show(token: &[u8]) -> String {
    const MAX: usize = 40;
    let s = String::from_utf8_lossy(token);
    if s.chars().count() > MAX {
        let mut t: String = s.chars().take(MAX).collect();
        t.push_str("...");
        t
    } else {
        s.into_owned()
    }
}

fn parse<T: FromStr>(token: &[u8]) -> Option<T> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// Parses a number of type `T`, naming the line and token on failure.
/// Floats accept `inf` and `NaN`: non-finite values are data, not errors.
pub(super) fn number<T: FromStr>(
    format: &'static str,
    line: usize,
    token: &[u8],
) -> Result<T, MeshIoError> {
    parse(token).ok_or_else(|| MeshIoError::BadNumber {
        format,
        line,
        token: show(token),
    })
}

/// A cursor over whitespace-separated tokens that may span lines (PLY ASCII
/// bodies and ASCII STL do not require one record per line).
pub(super) struct TokenCursor<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> TokenCursor<'a> {
    pub(super) fn new(data: &'a [u8], first_line: usize) -> Self {
        TokenCursor {
            data,
            pos: 0,
            line: first_line,
        }
    }

    /// The next token and its line number.
    pub(super) fn next_token(&mut self) -> Option<(&'a [u8], usize)> {
        while let Some(&b) = self.data.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while let Some(&b) = self.data.get(self.pos) {
            if b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        if start == self.pos {
            None
        } else {
            Some((&self.data[start..self.pos], self.line))
        }
    }

    /// Skips to the start of the next line (for ignoring the rest of one).
    pub(super) fn skip_line(&mut self) {
        while let Some(&b) = self.data.get(self.pos) {
            self.pos += 1;
            if b == b'\n' {
                self.line += 1;
                break;
            }
        }
    }

    /// Bytes not consumed yet (bounds allocations like a binary length).
    pub(super) fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    pub(super) fn line(&self) -> usize {
        self.line
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_numbered_and_cr_stripped() {
        let v: Vec<_> = lines(b"a\r\nb\nc").collect();
        assert_eq!(v, vec![(1, &b"a"[..]), (2, &b"b"[..]), (3, &b"c"[..])]);
    }

    #[test]
    fn cursor_tracks_lines() {
        let mut c = TokenCursor::new(b"  1 2\n\n 3\r\n4", 10);
        assert_eq!(c.next_token(), Some((&b"1"[..], 10)));
        assert_eq!(c.next_token(), Some((&b"2"[..], 10)));
        assert_eq!(c.next_token(), Some((&b"3"[..], 12)));
        assert_eq!(c.next_token(), Some((&b"4"[..], 13)));
        assert_eq!(c.next_token(), None);
    }

    #[test]
    fn numbers_keep_non_finite_values() {
        assert!(number::<f32>("OBJ", 1, b"inf").unwrap().is_infinite());
        assert!(number::<f32>("OBJ", 1, b"NaN").unwrap().is_nan());
        assert!(number::<f32>("OBJ", 1, b"-inf").unwrap() < 0.0);
        let e = number::<f32>("OBJ", 7, b"1.2.3").unwrap_err().to_string();
        assert_eq!(e, "OBJ line 7: expected a number, found '1.2.3'");
    }

    #[test]
    fn long_tokens_are_shortened() {
        let t = show(&[b'x'; 100]);
        assert_eq!(t.len(), 43);
        assert!(t.ends_with("..."));
    }
}
