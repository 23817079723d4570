//! The lines of a text point file (OBJ, XYZ / PTS / CSV): numbered from 1, `\n` or `\r\n`
//! endings, `#` comments cut off; a line that is not UTF-8 is an error that names it.

use super::cloud::FormatError;

pub(crate) fn text_lines(bytes: &[u8]) -> impl Iterator<Item = Result<(usize, &str), FormatError>> {
    bytes.split(|&c| c == b'\n').enumerate().map(|(idx, raw)| {
        let line_no = idx + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let text = std::str::from_utf8(raw)
            .map_err(|_| FormatError::new(format!("line {line_no}: not text")))?;
        Ok((line_no, text.find('#').map_or(text, |i| &text[..i])))
    })
}
