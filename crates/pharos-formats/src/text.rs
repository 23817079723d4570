//! Plain-text point lists (`.xyz`, `.txt`, `.csv`, `.pts`), one point a line, parsed from bytes.
//!
//! Layout:
//! - Separators: any ASCII whitespace and commas (`1.0, 2.0, 3.0` and `1 2 3` are the same line).
//! - `#` starts a comment that runs to the end of the line; blank lines are skipped.
//! - The first data line may be a column header (no token of it is a number, e.g. `x,y,z,nx,ny,nz`):
//!   it is skipped. It may instead be a single non-negative integer, the point count of the PTS
//!   format: it is skipped too, and the number of points read must equal it.
//! - Every data line has the same number of columns as the first one.
//!
//! Columns, dimension 3:
//! - 3: `x y z`.
//! - 6: `x y z nx ny nz`, unless the last three columns hold colours, which is decided for the whole
//!   file: they are colours `r g b` when, on every line, all three are written as integers (no
//!   decimal point, no exponent) within 0..=255 and somewhere in the file one of them exceeds 1
//!   (integer-written unit normals only use -1, 0 and 1, so they are never mistaken for colours).
//! - 7: `x y z intensity r g b` (the PTS layout; intensity ignored).
//! - 9: `x y z nx ny nz r g b`.
//!
//! Columns, dimension 2: 2 (`x y`) or 4 (`x y nx ny`).
//!
//! Colour scale (7 and 9 columns): 0..1 floats when every colour value of the file lies in [0, 1]
//! and at least one is written with a decimal point or an exponent (scaled by 255 and rounded);
//! otherwise 0..255 (rounded), and a value outside 0..255 is an error naming its line.
//!
//! NaN or infinite positions and normals are refused, naming the line and the column.

use super::cloud::{Cloud, FormatError};
use super::lines::text_lines;

fn err(message: impl Into<String>) -> FormatError {
    FormatError::new(message)
}

fn is_integer_literal(t: &str) -> bool {
    let d = t.strip_prefix(['+', '-']).unwrap_or(t);
    !d.is_empty() && d.bytes().all(|c| c.is_ascii_digit())
}

fn is_separator(c: char) -> bool {
    c.is_ascii_whitespace() || c == ','
}

/// Column names for error messages, by column count and dimension.
fn column_name(dim: usize, ncols: usize, k: usize) -> &'static str {
    const D3: [&str; 9] = ["x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"];
    const D3_PTS: [&str; 7] = ["x", "y", "z", "intensity", "red", "green", "blue"];
    const D2: [&str; 4] = ["x", "y", "nx", "ny"];
    match (dim, ncols) {
        (2, _) => D2.get(k).copied().unwrap_or("?"),
        (3, 7) => D3_PTS.get(k).copied().unwrap_or("?"),
        _ => D3.get(k).copied().unwrap_or("?"),
    }
}

/// Parses a text point list of dimension `dim` (2 or 3) into a [`Cloud`].
pub fn parse_text(bytes: &[u8], dim: usize) -> Result<Cloud, FormatError> {
    if dim != 2 && dim != 3 {
        return Err(err(format!("unsupported dimension {dim} (text point lists are 2D or 3D)")));
    }
    if bytes.is_empty() {
        return Err(err("empty file"));
    }
    let allowed: &[usize] = if dim == 3 { &[3, 6, 7, 9] } else { &[2, 4] };
    let allowed_text = if dim == 3 { "3, 6, 7 or 9" } else { "2 or 4" };

    let mut ncols = 0usize;
    let mut values: Vec<f64> = Vec::new();
    let mut first_line_of_point: Vec<usize> = Vec::new();
    let mut declared: Option<(usize, usize)> = None; // (line, count) of a PTS count line
    let mut seen_data = false;
    // Statistics over the colour candidate columns (the last three).
    let mut all_int_0_255 = true;
    let mut any_above_1 = false;
    let mut all_in_0_1 = true;
    let mut any_decimal = false;
    let mut tokens: Vec<&str> = Vec::new();

    for line in text_lines(bytes) {
        let (line_no, text) = line?;
        tokens.clear();
        tokens.extend(text.split(is_separator).filter(|t| !t.is_empty()));
        if tokens.is_empty() {
            continue;
        }
        if !seen_data {
            seen_data = true;
            if tokens.len() == 1 && is_integer_literal(tokens[0]) && !tokens[0].starts_with('-') {
                let count = tokens[0].trim_start_matches('+').parse::<usize>().map_err(|_| {
                    err(format!("line {line_no}: point count '{}' is too large", tokens[0]))
                })?;
                declared = Some((line_no, count));
                continue;
            }
            if tokens.iter().all(|t| t.parse::<f64>().is_err()) {
                continue; // a column header such as `x y z nx ny nz`
            }
        }
        if ncols == 0 {
            if !allowed.contains(&tokens.len()) {
                return Err(err(format!(
                    "line {line_no}: expected {allowed_text} numbers per line, found {}",
                    tokens.len()
                )));
            }
            ncols = tokens.len();
        } else if tokens.len() != ncols {
            return Err(err(format!(
                "line {line_no}: expected {ncols} numbers, found {}",
                tokens.len()
            )));
        }
        for (k, t) in tokens.iter().enumerate() {
            let v: f64 = t.parse().map_err(|_| {
                let shown: String = t.chars().take(40).collect();
                err(format!(
                    "line {line_no}: '{shown}' is not a number (column {}, {})",
                    k + 1,
                    column_name(dim, ncols, k)
                ))
            })?;
            if v.is_nan() {
                return Err(err(format!("line {line_no}: {} is NaN", column_name(dim, ncols, k))));
            }
            if v.is_infinite() {
                return Err(err(format!(
                    "line {line_no}: {} is infinite",
                    column_name(dim, ncols, k)
                )));
            }
            if dim == 3 && ncols > 3 && k >= ncols - 3 {
                let int = is_integer_literal(t);
                all_int_0_255 &= int && (0.0..=255.0).contains(&v);
                any_above_1 |= v > 1.0;
                all_in_0_1 &= (0.0..=1.0).contains(&v);
                any_decimal |= !int;
            }
            values.push(v);
        }
        first_line_of_point.push(line_no);
    }

    let n = first_line_of_point.len();
    if n == 0 {
        return Err(err("no points (the file holds no data lines)"));
    }
    if let Some((line, count)) = declared {
        if count != n {
            return Err(err(format!(
                "line {line}: the file declares {count} points but holds {n}"
            )));
        }
    }

    let mut positions = Vec::with_capacity(n * dim);
    let (normal_cols, color_cols): (Option<usize>, Option<usize>) = match (dim, ncols) {
        (2, 4) => (Some(2), None),
        (3, 6) if all_int_0_255 && any_above_1 => (None, Some(3)),
        (3, 6) => (Some(3), None),
        (3, 7) => (None, Some(4)),
        (3, 9) => (Some(3), Some(6)),
        _ => (None, None),
    };
    let mut normals = normal_cols.map(|_| Vec::with_capacity(n * dim));
    let mut colors = color_cols.map(|_| Vec::with_capacity(n * 3));
    // 6-column colours passed the 0..255 integer test already; 7/9 columns pick their scale here.
    let unit_scale = ncols != 6 && all_in_0_1 && any_decimal;
    for (i, row) in values.chunks_exact(ncols).enumerate() {
        positions.extend_from_slice(&row[..dim]);
        if let (Some(c), Some(nr)) = (normal_cols, normals.as_mut()) {
            nr.extend_from_slice(&row[c..c + dim]);
        }
        if let (Some(c), Some(out)) = (color_cols, colors.as_mut()) {
            for k in 0..3 {
                let v = row[c + k];
                let byte = if unit_scale {
                    (v * 255.0).round()
                } else {
                    let r = v.round();
                    if !(0.0..=255.0).contains(&r) {
                        return Err(err(format!(
                            "line {}: {} = {} is outside 0..255",
                            first_line_of_point[i],
                            column_name(dim, ncols, c + k),
                            v
                        )));
                    }
                    r
                };
                out.push(byte.clamp(0.0, 255.0) as u8);
            }
        }
    }
    Ok(Cloud { dim, positions, normals, colors, triangles: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_columns_normals_or_colours() {
        let n = parse_text(b"0 0 0 0 0 1\n1 0 0 0 1 0\n", 3).unwrap();
        assert!(n.normals.is_some() && n.colors.is_none());
        let c = parse_text(b"0 0 0 255 0 1\n1 0 0 0 12 0\n", 3).unwrap();
        assert!(c.normals.is_none());
        assert_eq!(c.colors.unwrap(), vec![255, 0, 1, 0, 12, 0]);
        // A decimal point anywhere makes them normals (non-unit, but stored as given).
        let m = parse_text(b"0 0 0 255 0 1\n1 0 0 0 12.0 0\n", 3).unwrap();
        assert!(m.normals.is_some());
    }

    #[test]
    fn commas_comments_header() {
        let c = parse_text(b"# a comment\nx,y,z\n1,2,3 # trailing\n\n4, 5, 6\n", 3).unwrap();
        assert_eq!(c.positions, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[test]
    fn errors_name_the_line() {
        assert_eq!(
            parse_text(b"1 2 3 0 0 1\n1 2 3 0 0\n", 3).unwrap_err().message,
            "line 2: expected 6 numbers, found 5"
        );
        assert_eq!(parse_text(b"1 2 3\n\n1 nan 3\n", 3).unwrap_err().message, "line 3: y is NaN");
        assert_eq!(
            parse_text(b"3\n1 2 3\n", 3).unwrap_err().message,
            "line 1: the file declares 3 points but holds 1"
        );
    }

    #[test]
    fn pts_and_unit_colours() {
        let c = parse_text(b"2\n0 0 0 -100 255 0 0\n1 1 1 7 0 128 255\n", 3).unwrap();
        assert_eq!(c.colors.unwrap(), vec![255, 0, 0, 0, 128, 255]);
        let u = parse_text(b"0 0 0 0 0 1 1.0 0.5 0\n", 3).unwrap();
        assert_eq!(u.colors.unwrap(), vec![255, 128, 0]);
        assert_eq!(u.normals.unwrap(), vec![0.0, 0.0, 1.0]);
    }

    #[test]
    fn two_d() {
        let c = parse_text(b"0 1 0 1\n2 3 1 0\n", 2).unwrap();
        assert_eq!(c.dim, 2);
        assert_eq!(c.len(), 2);
        assert_eq!(c.normals.unwrap(), vec![0.0, 1.0, 1.0, 0.0]);
    }
}
