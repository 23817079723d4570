//! The `Range` request header (RFC 9110 section 14), one byte range: `bytes=a-b`,
//! `bytes=a-`, `bytes=-n`.

#[derive(Debug, PartialEq, Eq)]
pub enum RangeRequest {
    /// Serve the whole representation (no header, or one we may ignore: malformed, several ranges).
    Full,
    /// Bytes `start..=end`.
    Part { start: u64, end: u64 },
    /// 416.
    Unsatisfiable,
}

pub fn parse(header: Option<&str>, len: u64) -> RangeRequest {
    let Some(h) = header else { return RangeRequest::Full };
    let Some(spec) = h.trim().strip_prefix("bytes=") else { return RangeRequest::Full };
    if spec.contains(',') {
        return RangeRequest::Full;
    }
    let Some((a, b)) = spec.trim().split_once('-') else { return RangeRequest::Full };
    let num = |s: &str| -> Option<u64> {
        if s.is_empty() || !s.bytes().all(|c| c.is_ascii_digit()) {
            None
        } else {
            s.parse().ok()
        }
    };
    match (a.trim(), b.trim()) {
        ("", suffix) => match num(suffix) {
            None => RangeRequest::Full,
            Some(0) => RangeRequest::Unsatisfiable,
            Some(_) if len == 0 => RangeRequest::Unsatisfiable,
            Some(n) => RangeRequest::Part { start: len.saturating_sub(n), end: len - 1 },
        },
        (start, "") => match num(start) {
            None => RangeRequest::Full,
            Some(s) if s >= len => RangeRequest::Unsatisfiable,
            Some(s) => RangeRequest::Part { start: s, end: len - 1 },
        },
        (start, end) => match (num(start), num(end)) {
            (Some(s), Some(e)) if s <= e => {
                if s >= len {
                    RangeRequest::Unsatisfiable
                } else {
                    RangeRequest::Part { start: s, end: e.min(len - 1) }
                }
            }
            _ => RangeRequest::Full,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::{parse, RangeRequest::*};

    #[test]
    fn byte_ranges_of_a_100_byte_blob() {
        assert_eq!(parse(None, 100), Full);
        assert_eq!(parse(Some("bytes=0-9"), 100), Part { start: 0, end: 9 });
        assert_eq!(parse(Some("bytes=90-"), 100), Part { start: 90, end: 99 });
        assert_eq!(parse(Some("bytes=-10"), 100), Part { start: 90, end: 99 });
        assert_eq!(parse(Some("bytes=-1000"), 100), Part { start: 0, end: 99 });
        assert_eq!(parse(Some("bytes=50-1000"), 100), Part { start: 50, end: 99 });
        assert_eq!(parse(Some("bytes=100-"), 100), Unsatisfiable);
        assert_eq!(parse(Some("bytes=100-200"), 100), Unsatisfiable);
        assert_eq!(parse(Some("bytes=-0"), 100), Unsatisfiable);
        // Ignored (the whole blob is sent): malformed, reversed, several ranges, other units.
        assert_eq!(parse(Some("bytes=9-0"), 100), Full);
        assert_eq!(parse(Some("bytes=a-b"), 100), Full);
        assert_eq!(parse(Some("bytes=0-1,5-6"), 100), Full);
        assert_eq!(parse(Some("items=0-1"), 100), Full);
        assert_eq!(parse(Some("bytes=+1-2"), 100), Full);
    }
}
