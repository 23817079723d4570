//! PLY reader: `ascii`, `binary_little_endian` and `binary_big_endian`, parsed from bytes.
//!
//! What is read: the `vertex` element's `x y z` (required), `nx ny nz` (optional, all three or
//! none) and `red green blue` (optional, all three or none; `diffuse_red …` accepted as aliases),
//! and the first `face` element's `vertex_indices` list (alias `vertex_index`; any integer count
//! type, any item type: integer, or float holding whole numbers), as [`Cloud::triangles`]. Every other vertex and face property is ignored;
//! every other element (`range_grid`, `tristrips`, custom elements, before or after `vertex`) is
//! skipped, its list properties included, but it is still checked: a file whose data does not
//! match its header is refused, with the place.
//!
//! Faces: a polygon of n ≥ 3 corners becomes the fan of triangles (0, i, i+1) for i in 1..n-1, in
//! file order; a face of fewer than 3 corners is skipped. A corner index that is negative, not an
//! integer, or not below the vertex count is refused, naming the face (0-based, like vertices) and
//! the index. `triangles` is `None` when the file has no `face` element, when that element has no
//! `vertex_indices` list, and when its faces give no triangle (`element face 0`, or only faces of
//! fewer than 3 corners). A `vertex_indices` that is a scalar, or two properties giving it, are
//! refused.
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
//! `min(declared count, what the remaining bytes can hold)` (vertices and faces alike; a face's
//! list is read only once its bytes are known to be there), and every read is bounds-checked.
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

/// Where the triangles come from: element `element`'s list property number `prop`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct FaceLayout {
    element: usize,
    prop: usize,
}

/// The first `face` element's `vertex_indices` (or `vertex_index`) list, if the file has one.
fn face_layout(elements: &[Element]) -> Result<Option<FaceLayout>, FormatError> {
    let Some(element) = elements.iter().position(|e| e.name == "face") else {
        return Ok(None);
    };
    let mut found: Option<usize> = None;
    for (pi, p) in elements[element].props.iter().enumerate() {
        if !matches!(p.name(), "vertex_indices" | "vertex_index") {
            continue;
        }
        if let Property::Scalar { name, .. } = p {
            return Err(err(format!("face: property {name} is a scalar, expected a list")));
        }
        if found.is_some() {
            return Err(err("face: two properties give vertex_indices"));
        }
        found = Some(pi);
    }
    Ok(found.map(|prop| FaceLayout { element, prop }))
}

/// Accumulates the faces as fan-triangulated vertex indices.
struct FaceSink {
    /// The vertex element's declared count (the data must then hold that many).
    vertices: usize,
    triangles: Vec<u32>,
    /// The corners of the face being read.
    corners: Vec<u32>,
}

impl FaceSink {
    /// `capacity`: triangles to reserve (already bounded by the bytes available).
    fn new(vertices: usize, capacity: usize) -> Self {
        FaceSink {
            vertices,
            triangles: Vec::with_capacity(capacity.saturating_mul(3)),
            corners: Vec::new(),
        }
    }

    /// Starts a face.
    fn begin(&mut self) {
        self.corners.clear();
    }

    /// One corner; `where_` prefixes the error (e.g. "face 7" or "line 20: face 7").
    fn corner(&mut self, index: f64, where_: impl Fn() -> String) -> Result<(), FormatError> {
        if index.fract() != 0.0 {
            return Err(err(format!("{}: vertex index {index} is not an integer", where_())));
        }
        if !(index >= 0.0 && index < self.vertices as f64 && index <= u32::MAX as f64) {
            return Err(err(format!(
                "{}: vertex index {index} is out of range ({} vertices)",
                where_(),
                self.vertices
            )));
        }
        self.corners.push(index as u32);
        Ok(())
    }

    /// Ends a face: its fan of triangles (none when it has fewer than 3 corners).
    fn end(&mut self) {
        let c = &self.corners;
        for i in 1..c.len().saturating_sub(1) {
            self.triangles.extend_from_slice(&[c[0], c[i], c[i + 1]]);
        }
    }

    fn finish(self) -> Option<Vec<u32>> {
        (!self.triangles.is_empty()).then_some(self.triangles)
    }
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

    fn finish(self, triangles: Option<Vec<u32>>) -> Result<Cloud, FormatError> {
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
            triangles,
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
    let faces = face_layout(&header.elements)?;
    match header.encoding {
        Encoding::Ascii => read_ascii(bytes, &header, vi, &layout, faces),
        Encoding::BinaryLittle => read_binary(bytes, &header, vi, &layout, faces, false),
        Encoding::BinaryBig => read_binary(bytes, &header, vi, &layout, faces, true),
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
    faces: Option<FaceLayout>,
    big: bool,
) -> Result<Cloud, FormatError> {
    let len = bytes.len();
    let mut pos = header.body_start;
    let mut sink: Option<VertexSink> = None;
    let mut face_sink: Option<FaceSink> = None;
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
        let is_vertex = ei == vi;
        // The list property read as face corners, when this is the face element.
        let face_prop = faces.filter(|f| f.element == ei).map(|f| f.prop);
        if is_vertex {
            let capacity = el.count.min(remaining / min.max(1));
            sink = Some(VertexSink::new(layout, capacity));
        } else if let Some(prop) = face_prop {
            // A triangle takes at least the instance's minimum plus 3 items.
            let item = match el.props[prop] {
                Property::List { item, .. } => item.size(),
                Property::Scalar { .. } => 0,
            };
            let capacity = el.count.min(remaining / (min + 3 * item).max(1));
            face_sink = Some(FaceSink::new(header.elements[vi].count, capacity));
        } else if let Some(fixed) = el.fixed_size() {
            // Checked above: count * fixed <= remaining.
            pos += el.count * fixed;
            continue;
        }
        // (face property, sink) while reading the face element.
        let mut face = face_prop.zip(face_sink.as_mut());
        let mut v = [0.0f64; 9];
        for i in 0..el.count {
            if let Some((_, f)) = face.as_mut() {
                f.begin();
            }
            for (pi, p) in el.props.iter().enumerate() {
                match p {
                    Property::Scalar { ty, .. } => {
                        let n = ty.size();
                        if len - pos < n {
                            return Err(truncated(i));
                        }
                        if is_vertex {
                            if let Slot::Value(k) = layout.slots[pi] {
                                v[k] = ty.decode(&bytes[pos..], big);
                            }
                        }
                        pos += n;
                    }
                    Property::List { name, count, item } => {
                        let end = skip_binary_list(bytes, pos, *count, *item, big, || {
                            format!("{} {}: list {}", el.name, i, name)
                        })?;
                        if let Some((_, f)) = face.as_mut().filter(|(prop, _)| *prop == pi) {
                            // skip_binary_list checked that the items are all there.
                            for b in bytes[pos + count.size()..end].chunks_exact(item.size()) {
                                f.corner(item.decode(b, big), || format!("face {i}"))?;
                            }
                        }
                        pos = end;
                    }
                }
            }
            if is_vertex {
                if let Some(s) = sink.as_mut() {
                    s.push(&v, || format!("vertex {i}"))?;
                }
            } else if let Some((_, f)) = face.as_mut() {
                f.end();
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
        Some(s) => s.finish(face_sink.and_then(FaceSink::finish)),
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
    faces: Option<FaceLayout>,
) -> Result<Cloud, FormatError> {
    let mut lines = AsciiLines { bytes, pos: header.body_start, line_no: header.lines };
    let mut sink: Option<VertexSink> = None;
    let mut face_sink: Option<FaceSink> = None;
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
        // The list property read as face corners, when this is the face element.
        let face_prop = faces.filter(|f| f.element == ei).map(|f| f.prop);
        if is_vertex {
            // Each vertex line holds at least 3 numbers, i.e. at least 6 bytes with separators.
            let capacity = el.count.min((bytes.len() - header.body_start) / 6 + 1);
            sink = Some(VertexSink::new(layout, capacity));
        } else if face_prop.is_some() {
            // A triangle's line holds at least 4 numbers ("3 a b c"), i.e. at least 8 bytes.
            let capacity = el.count.min((bytes.len() - header.body_start) / 8 + 1);
            face_sink = Some(FaceSink::new(header.elements[vi].count, capacity));
        }
        // (face property, sink) while reading the face element.
        let mut face = face_prop.zip(face_sink.as_mut());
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
                        if let Some((_, f)) = face.as_mut().filter(|(prop, _)| *prop == pi) {
                            f.begin();
                            for tok in &tokens[t..t + n] {
                                let index = parse_number(tok, line, || {
                                    format!("item of {} in {} {i}", name, el.name)
                                })?;
                                f.corner(index, || format!("line {line}: face {i}"))?;
                            }
                            f.end();
                        } else {
                            for tok in &tokens[t..t + n] {
                                parse_number(tok, line, || {
                                    format!("item of {} in {} {i}", name, el.name)
                                })?;
                            }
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
        Some(s) => s.finish(face_sink.and_then(FaceSink::finish)),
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
        assert!(c.triangles.is_none(), "no face element: no triangles");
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

    /// A unit square's corners.
    const SQUARE: [[f32; 3]; 4] =
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

    /// The header of [`SQUARE`]'s 4 vertices (float x y z) and `faces` faces whose
    /// `vertex_indices` list has the given count and item types, with a `uchar flags` after it.
    fn mesh_header(
        format: &str,
        faces: usize,
        count: &str,
        item: &str,
        faces_first: bool,
    ) -> String {
        let v = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n";
        let f = format!(
            "element face {faces}\nproperty list {count} {item} vertex_indices\nproperty uchar flags\n"
        );
        let (a, b) = if faces_first { (f, v.to_string()) } else { (v.to_string(), f) };
        format!("ply\nformat {format} 1.0\n{a}{b}end_header\n")
    }

    /// A quad, a triangle and a 2-corner face (skipped) over [`SQUARE`].
    const FACES: [&[i64]; 3] = [&[0, 1, 2, 3], &[0, 2, 3], &[1, 2]];
    /// Their fans.
    const TRIANGLES: [u32; 9] = [0, 1, 2, 0, 2, 3, 0, 2, 3];

    fn binary_mesh(
        big: bool,
        count: &str,
        item: &str,
        faces: &[&[i64]],
        faces_first: bool,
    ) -> Vec<u8> {
        let format = if big { "binary_big_endian" } else { "binary_little_endian" };
        let mut out = mesh_header(format, faces.len(), count, item, faces_first).into_bytes();
        let mut vertices = Vec::new();
        for p in SQUARE {
            for x in p {
                vertices.extend(if big { x.to_be_bytes() } else { x.to_le_bytes() });
            }
        }
        let mut face_bytes = Vec::new();
        for f in faces {
            let n = f.len() as i32;
            match count {
                "uchar" => face_bytes.push(n as u8),
                _ => face_bytes.extend(if big { n.to_be_bytes() } else { n.to_le_bytes() }),
            }
            for &i in *f {
                let i = match item {
                    "uint" => (i as u32).to_le_bytes(),
                    _ => (i as i32).to_le_bytes(),
                };
                let i = if big { [i[3], i[2], i[1], i[0]] } else { i };
                face_bytes.extend(i);
            }
            face_bytes.push(7); // flags
        }
        if faces_first {
            out.extend(face_bytes);
            out.extend(vertices);
        } else {
            out.extend(vertices);
            out.extend(face_bytes);
        }
        out
    }

    #[test]
    fn ascii_faces_are_fan_triangulated() {
        let h = mesh_header("ascii", 3, "uchar", "int", false);
        let b = format!("{h}0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 7\n3 0 2 3 7\n2 1 2 7\n");
        let c = parse_ply(b.as_bytes()).unwrap();
        assert_eq!(c.len(), 4);
        assert_eq!(c.triangles.unwrap(), TRIANGLES);
        // The alias vertex_index, and faces before the vertices.
        let h =
            mesh_header("ascii", 1, "int", "uint", true).replace("vertex_indices", "vertex_index");
        let b = format!("{h}3 2 1 0 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n");
        assert_eq!(parse_ply(b.as_bytes()).unwrap().triangles.unwrap(), [2, 1, 0]);
    }

    #[test]
    fn binary_faces_both_endians_and_all_index_types() {
        for big in [false, true] {
            for count in ["uchar", "int"] {
                for item in ["uint", "int"] {
                    for faces_first in [false, true] {
                        let what =
                            format!("big {big}, list {count} {item}, faces first {faces_first}");
                        let c = parse_ply(&binary_mesh(big, count, item, &FACES, faces_first))
                            .unwrap_or_else(|e| panic!("{what}: {e}"));
                        assert_eq!(c.positions[3..6], [1.0, 0.0, 0.0], "{what}");
                        assert_eq!(c.triangles.unwrap(), TRIANGLES, "{what}");
                    }
                }
            }
        }
    }

    #[test]
    fn an_out_of_range_index_names_the_face() {
        let h = mesh_header("ascii", 2, "uchar", "int", false);
        let b = format!("{h}0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 0\n3 0 4 2 0\n");
        let e = parse_ply(b.as_bytes()).unwrap_err().message;
        assert_eq!(e, "line 16: face 1: vertex index 4 is out of range (4 vertices)");
        for big in [false, true] {
            let e = parse_ply(&binary_mesh(big, "uchar", "int", &[&[0, 1, 2], &[3, -1, 2]], false))
                .unwrap_err()
                .message;
            assert_eq!(e, "face 1: vertex index -1 is out of range (4 vertices)");
        }
        // As uint, -1 is 4294967295.
        let e = parse_ply(&binary_mesh(false, "int", "uint", &[&[0, -1, 2]], false))
            .unwrap_err()
            .message;
        assert_eq!(e, "face 0: vertex index 4294967295 is out of range (4 vertices)");
    }

    #[test]
    fn files_without_triangles_have_none() {
        let h = mesh_header("ascii", 0, "uchar", "int", false);
        let c = parse_ply(format!("{h}0 0 0\n1 0 0\n1 1 0\n0 1 0\n").as_bytes()).unwrap();
        assert_eq!((c.len(), c.triangles), (4, None), "element face 0");
        let c = parse_ply(&binary_mesh(false, "uchar", "int", &[&[1, 2]], false)).unwrap();
        assert_eq!(c.triangles, None, "only a 2-corner face");
        let c = parse_ply(&binary_mesh(true, "uchar", "int", &[], false)).unwrap();
        assert_eq!(c.triangles, None, "element face 0, binary");
        // A face element without vertex_indices is skipped as any element.
        let h = mesh_header("ascii", 1, "uchar", "int", false).replace("vertex_indices", "other");
        let c =
            parse_ply(format!("{h}0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 0\n").as_bytes()).unwrap();
        assert_eq!(c.triangles, None);
    }

    #[test]
    fn a_huge_face_count_is_refused_without_allocating_for_it() {
        let mut b = binary_mesh(false, "uchar", "int", &FACES, false);
        let at = b.windows(12).position(|w| w == b"element face").unwrap();
        b.splice(at..at + 14, b"element face 4000000000".iter().copied());
        let e = parse_ply(&b).unwrap_err().message;
        assert!(e.starts_with("face 3: list vertex_indices: truncated binary data"), "{e}");
    }

    #[test]
    fn bunny_zipper_res3_has_its_3851_triangles() {
        // The scan of ../shared (see pharos_test_support::shared_dir); skipped when it is absent.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data/stanford_bunny/reconstruction/bun_zipper_res3.ply");
        if !path.exists() {
            eprintln!("skipped: {} is not there", path.display());
            return;
        }
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let c = parse_ply(&bytes).unwrap();
        assert_eq!(c.len(), 1889);
        let t = c.triangles.unwrap();
        assert_eq!(t.len(), 3 * 3851);
        assert!(t.iter().all(|&i| i < 1889));
    }
}
