//! PLY reader: `ascii`, `binary_little_endian` and `binary_big_endian`, parsed from bytes.
//!
//! What is read: the `vertex` element's `x y z` (required), `nx ny nz` (optional, all three or
//! none) and `red green blue` (optional, all three or none; `diffuse_red …` accepted as aliases).
//! Every other vertex property is ignored; every other element (faces, `range_grid`, `tristrips`,
//! custom elements, before or after `vertex`) is skipped, its list properties included, but it is
//! still checked: a file whose data does not match its header is refused, with the place.
//!
//! Scalar types: `char uchar short ushort int uint float double` and the aliases
//! `int8 uint8 int16 uint16 int32 uint32 float32 float64`. List counts must be an integer type.
//!
//! Colours: 8-bit integer types are taken as they are (a negative `char` becomes 0); 16-bit
//! unsigned values are scaled from 0..65535; other integer types are clamped to 0..255. Float
//! colours are read as 0..1 (scaled by 255, rounded, clamped) unless some colour value of the file
//! is above 1, in which case the file's float colours are read as 0..255 (rounded, clamped).
//!
//! Robustness: no count read from the header is trusted for an allocation: buffers are sized by
//! `min(declared count, what the remaining bytes can hold)`, and every read is bounds-checked.
//! NaN or infinite positions and normals are refused, naming the vertex and the coordinate.
//! A file without points (`element vertex 0`) is refused, as every parser here does.
//! ASCII bodies are read one element instance per line (blank lines skipped), which is how every
//! PLY writer lays them out; the error then names the line. Trailing bytes after the last
//! element are refused in ASCII files (unless blank) and in binary files unless they are ASCII
//! whitespace (some writers end with a newline).

use super::cloud::{Cloud, FormatError};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Decodes one value; `b` holds at least `self.size()` bytes (checked by the caller).
    fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big_endian {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => get!(i16, 2),
            Scalar::U16 => get!(u16, 2),
            Scalar::I32 => get!(i32, 4),
            Scalar::U32 => get!(u32, 4),
            Scalar::F32 => get!(f32, 4),
            Scalar::F64 => get!(f64, 8),
        }
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar { name: String, ty: Scalar },
    List { name: String, count: Scalar, item: Scalar },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

impl Element {
    /// Bytes of one instance when every property is a scalar.
    fn fixed_size(&self) -> Option<usize> {
        let mut s = 0usize;
        for p in &self.props {
            match p {
                Property::Scalar { ty, .. } => s += ty.size(),
                Property::List { .. } => return None,
            }
        }
        Some(s)
    }

    /// The fewest bytes one binary instance can take (a list with zero items).
    fn min_size(&self) -> usize {
        self.props
            .iter()
            .map(|p| match p {
                Property::Scalar { ty, .. } => ty.size(),
                Property::List { count, .. } => count.size(),
            })
            .sum()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    BinaryLittle,
    BinaryBig,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the first data byte.
    body_start: usize,
    /// Number of header lines (`ply` … `end_header`).
    lines: usize,
}

fn err(message: impl Into<String>) -> FormatError {
    FormatError::new(message)
}

/// Cuts `bytes[start..]` at the next `\n`: (line without `\r\n`, offset after the newline).
fn next_line(bytes: &[u8], start: usize) -> Option<(&[u8], usize)> {
    if start >= bytes.len() {
        return None;
    }
    let rest = &bytes[start..];
    let (line, next) = match rest.iter().position(|&c| c == b'\n') {
        Some(i) => (&rest[..i], start + i + 1),
        None => (rest, bytes.len()),
    };
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    Some((line, next))
}

fn parse_header(bytes: &[u8]) -> Result<Header, FormatError> {
    if bytes.is_empty() {
        return Err(err("empty file"));
    }
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some((raw, next)) = next_line(bytes, pos) else {
            return Err(err(format!(
                "header: no end_header line before the end of the file (line {line_no})"
            )));
        };
        pos = next;
        line_no += 1;
        let Ok(line) = std::str::from_utf8(raw) else {
            if line_no == 1 {
                return Err(err("not a PLY file (the first line is not 'ply')"));
            }
            return Err(err(format!("header line {line_no}: not text")));
        };
        if line_no == 1 {
            if line.trim_end() != "ply" {
                return Err(err("not a PLY file (the first line is not 'ply')"));
            }
            continue;
        }
        let mut tokens = line.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else { continue };
        let rest: Vec<&str> = tokens.collect();
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                if encoding.is_some() {
                    return Err(err(format!("header line {line_no}: a second format line")));
                }
                let e = match rest.first().copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::BinaryLittle,
                    Some("binary_big_endian") => Encoding::BinaryBig,
                    Some(other) => {
                        return Err(err(format!("header line {line_no}: unknown format '{other}'")))
                    }
                    None => {
                        return Err(err(format!(
                            "header line {line_no}: format line without a format"
                        )))
                    }
                };
                match rest.get(1).copied() {
                    Some(v) if v.starts_with('1') => {}
                    Some(v) => {
                        return Err(err(format!(
                            "header line {line_no}: unsupported PLY version '{v}'"
                        )))
                    }
                    None => {
                        return Err(err(format!(
                            "header line {line_no}: format line without a version"
                        )))
                    }
                }
                encoding = Some(e);
            }
            "element" => {
                if rest.len() != 2 {
                    return Err(err(format!(
                        "header line {line_no}: expected 'element NAME COUNT', found '{}'",
                        line.trim()
                    )));
                }
                let name = rest[0].to_string();
                let count: usize = rest[1].parse().map_err(|_| {
                    err(format!(
                        "header line {line_no}: element {name}: count '{}' is not a non-negative integer",
                        rest[1]
                    ))
                })?;
                if name == "vertex" && elements.iter().any(|e| e.name == "vertex") {
                    return Err(err(format!("header line {line_no}: a second vertex element")));
                }
                elements.push(Element { name, count, props: Vec::new() });
            }
            "property" => {
                let Some(el) = elements.last_mut() else {
                    return Err(err(format!("header line {line_no}: property before any element")));
                };
                let prop = if rest.first() == Some(&"list") {
                    if rest.len() != 4 {
                        return Err(err(format!(
                            "header line {line_no}: expected 'property list COUNT_TYPE ITEM_TYPE NAME'"
                        )));
                    }
                    let count = Scalar::parse(rest[1]).ok_or_else(|| {
                        err(format!("header line {line_no}: unknown property type '{}'", rest[1]))
                    })?;
                    if !count.is_integer() {
                        return Err(err(format!(
                            "header line {line_no}: list count type '{}' is not an integer type",
                            rest[1]
                        )));
                    }
                    let item = Scalar::parse(rest[2]).ok_or_else(|| {
                        err(format!("header line {line_no}: unknown property type '{}'", rest[2]))
                    })?;
                    Property::List { name: rest[3].to_string(), count, item }
                } else {
                    if rest.len() != 2 {
                        return Err(err(format!(
                            "header line {line_no}: expected 'property TYPE NAME'"
                        )));
                    }
                    let ty = Scalar::parse(rest[0]).ok_or_else(|| {
                        err(format!("header line {line_no}: unknown property type '{}'", rest[0]))
                    })?;
                    Property::Scalar { name: rest[1].to_string(), ty }
                };
                if el.props.iter().any(|p| p.name() == prop.name()) {
                    return Err(err(format!(
                        "header line {line_no}: element {} has two properties named {}",
                        el.name,
                        prop.name()
                    )));
                }
                el.props.push(prop);
            }
            "end_header" => break,
            other => {
                let shown: String = other.chars().take(40).collect();
                return Err(err(format!("header line {line_no}: unknown keyword '{shown}'")));
            }
        }
    }
    let Some(encoding) = encoding else {
        return Err(err("header: no format line"));
    };
    Ok(Header { encoding, elements, body_start: pos, lines: line_no })
}

/// Where each vertex property goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Index into the 9 values x y z nx ny nz r g b.
    Value(usize),
    Ignore,
}

const SLOT_NAMES: [&str; 9] = ["x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"];

struct VertexLayout {
    slots: Vec<Slot>,
    has_normals: bool,
    has_colors: bool,
    color_type: Scalar,
}

fn vertex_layout(el: &Element) -> Result<VertexLayout, FormatError> {
    let aliases: [&[&str]; 9] = [
        &["x"],
        &["y"],
        &["z"],
        &["nx"],
        &["ny"],
        &["nz"],
        &["red", "diffuse_red"],
        &["green", "diffuse_green"],
        &["blue", "diffuse_blue"],
    ];
    let mut found: [Option<Scalar>; 9] = [None; 9];
    let mut slots = Vec::with_capacity(el.props.len());
    for p in &el.props {
        let target = aliases.iter().position(|names| names.contains(&p.name()));
        match (target, p) {
            (Some(k), Property::Scalar { ty, .. }) => {
                if found[k].is_some() {
                    return Err(err(format!("vertex: two properties give {}", SLOT_NAMES[k])));
                }
                found[k] = Some(*ty);
                slots.push(Slot::Value(k));
            }
            (Some(_), Property::List { name, .. }) => {
                return Err(err(format!("vertex: property {name} is a list, expected a scalar")));
            }
            (None, _) => slots.push(Slot::Ignore),
        }
    }
    for k in 0..3 {
        if found[k].is_none() {
            return Err(err(format!("vertex: no {} property (x y z are required)", SLOT_NAMES[k])));
        }
    }
    let group = |range: std::ops::Range<usize>, what: &str| -> Result<bool, FormatError> {
        let n = range.clone().filter(|&k| found[k].is_some()).count();
        if n == 0 {
            Ok(false)
        } else if n == 3 {
            Ok(true)
        } else {
            let have: Vec<&str> =
                range.clone().filter(|&k| found[k].is_some()).map(|k| SLOT_NAMES[k]).collect();
            let miss: Vec<&str> =
                range.filter(|&k| found[k].is_none()).map(|k| SLOT_NAMES[k]).collect();
            Err(err(format!(
                "vertex: {what} need all three properties: has {} but not {}",
                have.join(" "),
                miss.join(" ")
            )))
        }
    };
    let has_normals = group(3..6, "normals")?;
    let has_colors = group(6..9, "colours")?;
    if has_colors {
        let (r, g, b) = (found[6], found[7], found[8]);
        if r != g || g != b {
            return Err(err("vertex: red green blue have different types"));
        }
    }
    if !has_normals {
        for s in &mut slots {
            if matches!(s, Slot::Value(3..=5)) {
                *s = Slot::Ignore;
            }
        }
    }
    Ok(VertexLayout { slots, has_normals, has_colors, color_type: found[6].unwrap_or(Scalar::U8) })
}

/// Accumulates the vertices and turns them into a [`Cloud`].
struct VertexSink {
    positions: Vec<f64>,
    normals: Vec<f64>,
    raw_colors: Vec<f64>,
    has_normals: bool,
    has_colors: bool,
    color_type: Scalar,
}

impl VertexSink {
    fn new(layout: &VertexLayout, capacity: usize) -> Self {
        VertexSink {
            positions: Vec::with_capacity(capacity.saturating_mul(3)),
            normals: if layout.has_normals {
                Vec::with_capacity(capacity.saturating_mul(3))
            } else {
                Vec::new()
            },
            raw_colors: if layout.has_colors {
                Vec::with_capacity(capacity.saturating_mul(3))
            } else {
                Vec::new()
            },
            has_normals: layout.has_normals,
            has_colors: layout.has_colors,
            color_type: layout.color_type,
        }
    }

    /// `where_` prefixes the error (e.g. "vertex 7" or "line 20: vertex 7").
    fn push(&mut self, v: &[f64; 9], where_: impl Fn() -> String) -> Result<(), FormatError> {
        let check = |k: usize| -> Result<(), FormatError> {
            let x = v[k];
            if x.is_nan() {
                Err(err(format!("{}: {} is NaN", where_(), SLOT_NAMES[k])))
            } else if x.is_infinite() {
                Err(err(format!("{}: {} is infinite", where_(), SLOT_NAMES[k])))
            } else {
                Ok(())
            }
        };
        for k in 0..3 {
            check(k)?;
        }
        self.positions.extend_from_slice(&v[0..3]);
        if self.has_normals {
            for k in 3..6 {
                check(k)?;
            }
            self.normals.extend_from_slice(&v[3..6]);
        }
        if self.has_colors {
            for k in 6..9 {
                if v[k].is_nan() {
                    return Err(err(format!("{}: {} is NaN", where_(), SLOT_NAMES[k])));
                }
            }
            self.raw_colors.extend_from_slice(&v[6..9]);
        }
        Ok(())
    }

    fn finish(self) -> Result<Cloud, FormatError> {
        if self.positions.is_empty() {
            return Err(err("no points (element vertex 0)"));
        }
        let colors = if self.has_colors {
            let ty = self.color_type;
            let float_scale = if ty.is_integer() {
                0.0
            } else if self.raw_colors.iter().any(|&c| c > 1.0) {
                1.0
            } else {
                255.0
            };
            Some(
                self.raw_colors
                    .iter()
                    .map(|&c| {
                        let c = match ty {
                            Scalar::U16 => c / 257.0,
                            Scalar::F32 | Scalar::F64 => c * float_scale,
                            _ => c,
                        };
                        c.round().clamp(0.0, 255.0) as u8
                    })
                    .collect(),
            )
        } else {
            None
        };
        Ok(Cloud {
            dim: 3,
            positions: self.positions,
            normals: if self.has_normals { Some(self.normals) } else { None },
            colors,
        })
    }
}

/// Parses a PLY file (any of the three encodings) into a [`Cloud`] of dimension 3.
pub fn parse_ply(bytes: &[u8]) -> Result<Cloud, FormatError> {
    let header = parse_header(bytes)?;
    let Some(vi) = header.elements.iter().position(|e| e.name == "vertex") else {
        return Err(err("no vertex element"));
    };
    let layout = vertex_layout(&header.elements[vi])?;
    match header.encoding {
        Encoding::Ascii => read_ascii(bytes, &header, vi, &layout),
        Encoding::BinaryLittle => read_binary(bytes, &header, vi, &layout, false),
        Encoding::BinaryBig => read_binary(bytes, &header, vi, &layout, true),
    }
}

fn plural(name: &str) -> String {
    match name {
        "vertex" => "vertices".to_string(),
        n => format!("{n} elements"),
    }
}

fn read_binary(
    bytes: &[u8],
    header: &Header,
    vi: usize,
    layout: &VertexLayout,
    big: bool,
) -> Result<Cloud, FormatError> {
    let len = bytes.len();
    let mut pos = header.body_start;
    let mut sink: Option<VertexSink> = None;
    for (ei, el) in header.elements.iter().enumerate() {
        if el.props.is_empty() || el.count == 0 {
            if ei == vi {
                return Err(err("no points (element vertex 0)"));
            }
            continue;
        }
        let truncated = |i: usize| {
            err(format!("{} {}: truncated binary data (file ends at byte {})", el.name, i, len))
        };
        let remaining = len - pos;
        // Cheap up-front check: every instance takes at least min_size bytes.
        let min = el.min_size();
        if let Some(need) = el.count.checked_mul(min) {
            if need > remaining {
                if let Some(fixed) = el.fixed_size() {
                    return Err(truncated(remaining / fixed));
                }
            }
        } else if let Some(fixed) = el.fixed_size() {
            return Err(truncated(remaining / fixed));
        }
        if ei == vi {
            let capacity = el.count.min(remaining / min.max(1));
            let mut s = VertexSink::new(layout, capacity);
            let mut v = [0.0f64; 9];
            for i in 0..el.count {
                for (p, slot) in el.props.iter().zip(&layout.slots) {
                    match p {
                        Property::Scalar { ty, .. } => {
                            let n = ty.size();
                            if len - pos < n {
                                return Err(truncated(i));
                            }
                            if let Slot::Value(k) = slot {
                                v[*k] = ty.decode(&bytes[pos..], big);
                            }
                            pos += n;
                        }
                        Property::List { name, count, item } => {
                            pos = skip_binary_list(bytes, pos, *count, *item, big, || {
                                format!("{} {}: list {}", el.name, i, name)
                            })?;
                        }
                    }
                }
                s.push(&v, || format!("vertex {i}"))?;
            }
            sink = Some(s);
        } else if let Some(fixed) = el.fixed_size() {
            // Checked above: count * fixed <= remaining.
            pos += el.count * fixed;
        } else {
            for i in 0..el.count {
                for p in &el.props {
                    match p {
                        Property::Scalar { ty, .. } => {
                            if len - pos < ty.size() {
                                return Err(truncated(i));
                            }
                            pos += ty.size();
                        }
                        Property::List { name, count, item } => {
                            pos = skip_binary_list(bytes, pos, *count, *item, big, || {
                                format!("{} {}: list {}", el.name, i, name)
                            })?;
                        }
                    }
                }
            }
        }
    }
    if bytes[pos..].iter().any(|c| !c.is_ascii_whitespace()) {
        return Err(err(format!(
            "{} bytes of unexpected data after the last element, from byte {} (wrong element counts?)",
            len - pos,
            pos
        )));
    }
    match sink {
        Some(s) => s.finish(),
        None => Err(err("no vertex element")),
    }
}

/// Skips one binary list starting at `pos`; returns the offset after it.
fn skip_binary_list(
    bytes: &[u8],
    pos: usize,
    count_ty: Scalar,
    item: Scalar,
    big: bool,
    what: impl Fn() -> String,
) -> Result<usize, FormatError> {
    let len = bytes.len();
    let truncated =
        || err(format!("{}: truncated binary data (file ends at byte {})", what(), len));
    let cs = count_ty.size();
    if len - pos < cs {
        return Err(truncated());
    }
    let n = count_ty.decode(&bytes[pos..], big);
    if n < 0.0 {
        return Err(err(format!("{}: negative item count {} (at byte {})", what(), n, pos)));
    }
    let n = n as usize;
    let pos = pos + cs;
    match n.checked_mul(item.size()) {
        Some(b) if b <= len - pos => Ok(pos + b),
        _ => Err(truncated()),
    }
}

/// One ASCII data line: its 1-based number in the file and its tokens.
struct AsciiLines<'a> {
    bytes: &'a [u8],
    pos: usize,
    line_no: usize,
}

impl<'a> AsciiLines<'a> {
    /// The next non-blank line, as text.
    fn next_line(&mut self) -> Result<Option<(usize, &'a str)>, FormatError> {
        while let Some((raw, next)) = next_line(self.bytes, self.pos) {
            self.pos = next;
            self.line_no += 1;
            let Ok(text) = std::str::from_utf8(raw) else {
                return Err(err(format!("line {}: not text", self.line_no)));
            };
            if !text.trim().is_empty() {
                return Ok(Some((self.line_no, text)));
            }
        }
        Ok(None)
    }
}

fn parse_number(token: &str, line: usize, what: impl Fn() -> String) -> Result<f64, FormatError> {
    token.parse::<f64>().map_err(|_| {
        let shown: String = token.chars().take(40).collect();
        err(format!("line {line}: '{shown}' is not a number ({})", what()))
    })
}

fn parse_count(token: &str, line: usize, what: impl Fn() -> String) -> Result<usize, FormatError> {
    token.parse::<usize>().map_err(|_| {
        let shown: String = token.chars().take(40).collect();
        err(format!("line {line}: list count '{shown}' is not a non-negative integer ({})", what()))
    })
}

fn read_ascii(
    bytes: &[u8],
    header: &Header,
    vi: usize,
    layout: &VertexLayout,
) -> Result<Cloud, FormatError> {
    let mut lines = AsciiLines { bytes, pos: header.body_start, line_no: header.lines };
    let mut sink: Option<VertexSink> = None;
    let mut tokens: Vec<&str> = Vec::new();
    for (ei, el) in header.elements.iter().enumerate() {
        if el.props.is_empty() || el.count == 0 {
            if ei == vi {
                return Err(err("no points (element vertex 0)"));
            }
            continue;
        }
        let fixed = el.fixed_size().map(|_| el.props.len());
        let is_vertex = ei == vi;
        if is_vertex {
            // Each vertex line holds at least 3 numbers, i.e. at least 6 bytes with separators.
            let capacity = el.count.min((bytes.len() - header.body_start) / 6 + 1);
            sink = Some(VertexSink::new(layout, capacity));
        }
        let mut v = [0.0f64; 9];
        for i in 0..el.count {
            let Some((line, text)) = lines.next_line()? else {
                return Err(err(format!(
                    "{} {}: the file ends (line {}) after {} of {} {}",
                    el.name,
                    i,
                    lines.line_no,
                    i,
                    el.count,
                    plural(&el.name)
                )));
            };
            tokens.clear();
            tokens.extend(text.split_ascii_whitespace());
            if let Some(n) = fixed {
                if tokens.len() != n {
                    return Err(err(format!(
                        "line {line}: {} {i}: expected {n} numbers, found {}",
                        el.name,
                        tokens.len()
                    )));
                }
            }
            let mut t = 0usize;
            for (pi, p) in el.props.iter().enumerate() {
                match p {
                    Property::Scalar { name, .. } => {
                        let Some(tok) = tokens.get(t) else {
                            return Err(err(format!(
                                "line {line}: {} {i}: the line ends before property {name}",
                                el.name
                            )));
                        };
                        t += 1;
                        let value =
                            parse_number(tok, line, || format!("{} of {} {i}", name, el.name))?;
                        if is_vertex {
                            if let Slot::Value(k) = layout.slots[pi] {
                                v[k] = value;
                            }
                        }
                    }
                    Property::List { name, .. } => {
                        let Some(tok) = tokens.get(t) else {
                            return Err(err(format!(
                                "line {line}: {} {i}: the line ends before list {name}",
                                el.name
                            )));
                        };
                        t += 1;
                        let n = parse_count(tok, line, || format!("{} of {} {i}", name, el.name))?;
                        if tokens.len() - t < n {
                            return Err(err(format!(
                                "line {line}: {} {i}: list {name} declares {n} items, the line holds {}",
                                el.name,
                                tokens.len() - t
                            )));
                        }
                        for tok in &tokens[t..t + n] {
                            parse_number(tok, line, || {
                                format!("item of {} in {} {i}", name, el.name)
                            })?;
                        }
                        t += n;
                    }
                }
            }
            if t != tokens.len() {
                return Err(err(format!(
                    "line {line}: {} {i}: expected {t} numbers, found {}",
                    el.name,
                    tokens.len()
                )));
            }
            if is_vertex {
                if let Some(s) = sink.as_mut() {
                    s.push(&v, || format!("line {line}: vertex {i}"))?;
                }
            }
        }
    }
    if let Some((line, _)) = lines.next_line()? {
        return Err(err(format!(
            "line {line}: unexpected data after the last element (wrong element counts?)"
        )));
    }
    match sink {
        Some(s) => s.finish(),
        None => Err(err("no vertex element")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ascii(body: &str, header_extra: &str) -> Vec<u8> {
        format!("ply\nformat ascii 1.0\ncomment test\n{header_extra}end_header\n{body}")
            .into_bytes()
    }

    #[test]
    fn minimal_ascii() {
        let b = ascii(
            "0 0 0\n1 2 3\n",
            "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n",
        );
        let c = parse_ply(&b).unwrap();
        assert_eq!(c.dim, 3);
        assert_eq!(c.positions, vec![0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        assert!(c.normals.is_none() && c.colors.is_none());
    }

    #[test]
    fn missing_number_names_the_line() {
        let h = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n";
        let b = ascii("0 0 0 0 0 1\n1 2 3 0 0\n", h);
        let e = parse_ply(&b).unwrap_err().message;
        assert_eq!(e, "line 13: vertex 1: expected 6 numbers, found 5");
    }

    #[test]
    fn nan_names_the_vertex() {
        let h = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
        let b = ascii("0 0 0\nnan 2 3\n", h);
        let e = parse_ply(&b).unwrap_err().message;
        assert_eq!(e, "line 10: vertex 1: x is NaN");
    }

    #[test]
    fn partial_normals_refused() {
        let h = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float nz\n";
        let e = parse_ply(&ascii("0 0 0 0 1\n", h)).unwrap_err().message;
        assert!(e.contains("has nx nz but not ny"), "{e}");
    }

    #[test]
    fn decode_all_types_both_endians() {
        let v: u32 = 0xDEADBEEF;
        assert_eq!(Scalar::U32.decode(&v.to_le_bytes(), false), v as f64);
        assert_eq!(Scalar::U32.decode(&v.to_be_bytes(), true), v as f64);
        assert_eq!(Scalar::I16.decode(&(-2i16).to_be_bytes(), true), -2.0);
        assert_eq!(Scalar::I8.decode(&[0xFF], false), -1.0);
        assert_eq!(Scalar::F64.decode(&1.5f64.to_be_bytes(), true), 1.5);
    }
}
