//! The PLY header: its types, the parser, and the text form the writer emits.
//!
//! A header is text lines (LF or CRLF): `ply`, one `format`, then `comment`, `obj_info`,
//! `element NAME COUNT` and `property TYPE NAME` / `property list COUNT_TYPE ITEM_TYPE NAME`
//! lines, closed by `end_header`. The body follows the line break after `end_header`.

use super::error::{PlyError, PlyErrorKind};
use std::fmt;

/// How the body of a PLY file is encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Format {
    /// Whitespace-separated decimal values, one element per line.
    Ascii,
    /// Packed binary values, least significant byte first (the writer's default).
    #[default]
    BinaryLittleEndian,
    /// Packed binary values, most significant byte first.
    BinaryBigEndian,
}

impl Format {
    /// Every format, in the order of the PLY specification.
    pub const ALL: [Format; 3] = [
        Format::Ascii,
        Format::BinaryLittleEndian,
        Format::BinaryBigEndian,
    ];

    /// The name used on the `format` line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Ascii => "ascii",
            Format::BinaryLittleEndian => "binary_little_endian",
            Format::BinaryBigEndian => "binary_big_endian",
        }
    }

    /// The format a `format` line names, if it is one.
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScalarType {
    /// `char` / `int8`.
    I8,
    /// `uchar` / `uint8`.
    U8,
    /// `short` / `int16`.
    I16,
    /// `ushort` / `uint16`.
    U16,
    /// `int` / `int32`.
    I32,
    /// `uint` / `uint32`.
    U32,
    /// `float` / `float32`.
    F32,
    /// `double` / `float64`.
    F64,
}

impl ScalarType {
    /// Every scalar type, smallest integers first.
    pub const ALL: [ScalarType; 8] = [
        ScalarType::I8,
        ScalarType::U8,
        ScalarType::I16,
        ScalarType::U16,
        ScalarType::I32,
        ScalarType::U32,
        ScalarType::F32,
        ScalarType::F64,
    ];

    /// The type a header names, accepting both the original names and the sized aliases.
    pub fn from_name(name: &str) -> Option<ScalarType> {
        Some(match name {
            "char" | "int8" => ScalarType::I8,
            "uchar" | "uint8" => ScalarType::U8,
            "short" | "int16" => ScalarType::I16,
            "ushort" | "uint16" => ScalarType::U16,
            "int" | "int32" => ScalarType::I32,
            "uint" | "uint32" => ScalarType::U32,
            "float" | "float32" => ScalarType::F32,
            "double" | "float64" => ScalarType::F64,
            _ => return None,
        })
    }

    /// The original PLY name (`char`, `uchar`, ..., `double`), as the writer uses it.
    pub fn name(self) -> &'static str {
        match self {
            ScalarType::I8 => "char",
            ScalarType::U8 => "uchar",
            ScalarType::I16 => "short",
            ScalarType::U16 => "ushort",
            ScalarType::I32 => "int",
            ScalarType::U32 => "uint",
            ScalarType::F32 => "float",
            ScalarType::F64 => "double",
        }
    }

    /// The size of one value in a binary body, in bytes.
    pub fn size(self) -> usize {
        match self {
            ScalarType::I8 | ScalarType::U8 => 1,
            ScalarType::I16 | ScalarType::U16 => 2,
            ScalarType::I32 | ScalarType::U32 | ScalarType::F32 => 4,
            ScalarType::F64 => 8,
        }
    }

    /// Whether this is one of the six integer types.
    pub fn is_integer(self) -> bool {
        !matches!(self, ScalarType::F32 | ScalarType::F64)
    }
}

/// The type of a property: one scalar, or a list prefixed by its length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PropertyKind {
    /// A single value.
    Scalar(ScalarType),
    /// A length of integer type `count`, then that many values of type `item`.
    List {
        /// The type of the length prefix (always an integer type).
        count: ScalarType,
        /// The type of each value.
        item: ScalarType,
    },
}

/// One property of an element.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Property {
    /// The property's name (`x`, `red`, `vertex_indices`, ...).
    pub name: String,
    /// Its type.
    pub kind: PropertyKind,
}

/// One element of the header: a name, how many there are, and the properties of each.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Element {
    /// The element's name (`vertex`, `face`, ...).
    pub name: String,
    /// How many such elements the body holds.
    pub count: usize,
    /// The properties of each element, in body order.
    pub properties: Vec<Property>,
}

impl Element {
    /// The index of the first property called `name`.
    pub fn property_index(&self, name: &str) -> Option<usize> {
        self.properties.iter().position(|p| p.name == name)
    }

    /// Whether any property is a list (the element then has no fixed binary size).
    pub fn has_lists(&self) -> bool {
        self.properties
            .iter()
            .any(|p| matches!(p.kind, PropertyKind::List { .. }))
    }
}

/// A parsed PLY header.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Header {
    /// How the body is encoded.
    pub format: Format,
    /// The elements, in body order.
    pub elements: Vec<Element>,
    /// The text of each `comment` line (after the keyword and one separator), in file order.
    pub comments: Vec<String>,
    /// The text of each `obj_info` line, in file order.
    pub obj_info: Vec<String>,
}

impl Header {
    /// The first element called `name`.
    pub fn element(&self, name: &str) -> Option<&Element> {
        self.elements.iter().find(|e| e.name == name)
    }

    /// Parses the header at the start of `bytes`; returns it with the byte offset where the
    /// body starts. Only `format ... 1.0` is accepted.
    pub fn parse(bytes: &[u8]) -> Result<(Header, usize), PlyError> {
        if bytes.is_empty() {
            return Err(PlyError::new(
                PlyErrorKind::Empty,
                0,
                None,
                "the input has no bytes",
            ));
        }
        let mut lines = Lines { bytes, pos: 0 };
        let magic = lines.next().map(|l| l.text).unwrap_or_default();
        if magic.trim_ascii_end() != b"ply" {
            return Err(PlyError::new(
                PlyErrorKind::NotPly,
                0,
                Some(1),
                "the first line is not `ply`",
            ));
        }
        let body_start = find_end_header(bytes, lines.clone())?;
        let mut parser = HeaderParser::default();
        for (i, line) in lines.enumerate() {
            let line_no = i + 2;
            if line.text.trim_ascii() == b"end_header" {
                break;
            }
            parser
                .line(line.text)
                .map_err(|(kind, msg)| PlyError::new(kind, line.start, Some(line_no), msg))?;
        }
        let header = parser.finish().map_err(|(kind, msg)| {
            PlyError::new(
                kind,
                body_start,
                Some(count_lines(&bytes[..body_start])),
                msg,
            )
        })?;
        Ok((header, body_start))
    }
}

/// The number of line breaks in `text`: the 1-based number of the line after it, minus one.
pub(super) fn count_lines(text: &[u8]) -> usize {
    text.iter().filter(|&&b| b == b'\n').count()
}

/// Returns the offset just past the `end_header` line, scanning lines without parsing them so
/// that a file without one is reported as such rather than as a bad header line.
fn find_end_header(bytes: &[u8], mut lines: Lines<'_>) -> Result<usize, PlyError> {
    lines
        .find(|l| l.text.trim_ascii() == b"end_header")
        .map(|l| l.end)
        .ok_or_else(|| {
            PlyError::new(
                PlyErrorKind::MissingEndHeader,
                bytes.len(),
                None,
                "the header has no `end_header` line",
            )
        })
}

/// One line of the header: its text without the line break, where it starts, and where the
/// next line starts.
struct Line<'a> {
    text: &'a [u8],
    start: usize,
    end: usize,
}

/// Splits bytes into lines at LF, dropping a CR before it.
#[derive(Clone)]
struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Iterator for Lines<'a> {
    type Item = Line<'a>;

    fn next(&mut self) -> Option<Line<'a>> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let start = self.pos;
        let rest = &self.bytes[start..];
        let (mut text, end) = match rest.iter().position(|&b| b == b'\n') {
            Some(n) => (&rest[..n], start + n + 1),
            None => (rest, self.bytes.len()),
        };
        if let Some(stripped) = text.strip_suffix(b"\r") {
            text = stripped;
        }
        self.pos = end;
        Some(Line { text, start, end })
    }
}

type LineError = (PlyErrorKind, String);

/// Builds a [`Header`] one line at a time.
#[derive(Default)]
struct HeaderParser {
    format: Option<Format>,
    header: Header,
}

impl HeaderParser {
    fn line(&mut self, raw: &[u8]) -> Result<(), LineError> {
        for keyword in ["comment", "obj_info"] {
            if let Some(rest) = keyword_rest(raw, keyword) {
                let text = String::from_utf8_lossy(rest).into_owned();
                if keyword == "comment" {
                    self.header.comments.push(text);
                } else {
                    self.header.obj_info.push(text);
                }
                return Ok(());
            }
        }
        let text = std::str::from_utf8(raw)
            .map_err(|_| bad("a header line is not text (binary data before `end_header`?)"))?;
        let mut tokens = text.split_ascii_whitespace();
        match tokens.next() {
            None => Ok(()),
            Some("format") => self.format(&mut tokens),
            Some("element") => self.element(&mut tokens),
            Some("property") => self.property(&mut tokens),
            Some(other) => Err(bad(format!("unknown header keyword `{}`", clip(other)))),
        }
    }

    fn format<'a>(&mut self, tokens: &mut impl Iterator<Item = &'a str>) -> Result<(), LineError> {
        let [name, version] = fields(tokens, "format NAME VERSION")?;
        if self.format.is_some() {
            return Err(bad("a second `format` line"));
        }
        let format = Format::from_name(name).ok_or_else(|| {
            (
                PlyErrorKind::UnsupportedFormat,
                format!(
                    "unknown format `{}` (expected ascii, binary_little_endian or binary_big_endian)",
                    clip(name)
                ),
            )
        })?;
        if version.parse::<f64>() != Ok(1.0) {
            return Err((
                PlyErrorKind::UnsupportedFormat,
                format!("format version `{}` (only 1.0 exists)", clip(version)),
            ));
        }
        self.format = Some(format);
        self.header.format = format;
        Ok(())
    }

    fn element<'a>(&mut self, tokens: &mut impl Iterator<Item = &'a str>) -> Result<(), LineError> {
        let [name, count] = fields(tokens, "element NAME COUNT")?;
        let count = count.parse::<usize>().map_err(|_| {
            bad(format!(
                "element `{}` has count `{}`, not a non-negative integer",
                clip(name),
                clip(count)
            ))
        })?;
        self.header.elements.push(Element {
            name: name.to_owned(),
            count,
            properties: Vec::new(),
        });
        Ok(())
    }

    fn property<'a>(
        &mut self,
        tokens: &mut impl Iterator<Item = &'a str>,
    ) -> Result<(), LineError> {
        let element = self
            .header
            .elements
            .last_mut()
            .ok_or_else(|| bad("a `property` line before any `element` line"))?;
        let first = tokens
            .next()
            .ok_or_else(|| bad("a `property` line without a type"))?;
        let (kind, name) = if first == "list" {
            let [count, item, name] = fields(tokens, "property list COUNT_TYPE ITEM_TYPE NAME")?;
            let count = scalar_type(count)?;
            if !count.is_integer() {
                return Err(bad(format!(
                    "list `{}` has a {} count; counts must be integers",
                    clip(name),
                    count.name()
                )));
            }
            let item = scalar_type(item)?;
            (PropertyKind::List { count, item }, name)
        } else {
            let [name] = fields(tokens, "property TYPE NAME")?;
            (PropertyKind::Scalar(scalar_type(first)?), name)
        };
        element.properties.push(Property {
            name: name.to_owned(),
            kind,
        });
        Ok(())
    }

    fn finish(self) -> Result<Header, LineError> {
        match self.format {
            Some(_) => Ok(self.header),
            None => Err(bad("the header has no `format` line")),
        }
    }
}

/// The text after `keyword` and one separator, when `raw` is a line starting with `keyword`.
fn keyword_rest<'a>(raw: &'a [u8], keyword: &str) -> Option<&'a [u8]> {
    let rest = raw.strip_prefix(keyword.as_bytes())?;
    match rest.first() {
        None => Some(rest),
        Some(b' ' | b'\t') => Some(&rest[1..]),
        Some(_) => None,
    }
}

/// Exactly `N` more fields of a line whose syntax is `usage`.
fn fields<'a, const N: usize>(
    tokens: &mut impl Iterator<Item = &'a str>,
    usage: &str,
) -> Result<[&'a str; N], LineError> {
    let mut out = [""; N];
    for slot in &mut out {
        *slot = tokens
            .next()
            .ok_or_else(|| bad(format!("too few fields (expected `{usage}`)")))?;
    }
    match tokens.next() {
        Some(extra) => Err(bad(format!(
            "unexpected `{}` (expected `{usage}`)",
            clip(extra)
        ))),
        None => Ok(out),
    }
}

fn scalar_type(name: &str) -> Result<ScalarType, LineError> {
    ScalarType::from_name(name).ok_or_else(|| {
        (
            PlyErrorKind::UnknownType,
            format!("unknown scalar type `{}`", clip(name)),
        )
    })
}

fn bad(message: impl Into<String>) -> LineError {
    (PlyErrorKind::BadHeader, message.into())
}

/// At most 40 characters of a token, so a message never quotes a megabyte of garbage.
pub(super) fn clip(token: &str) -> &str {
    match token.char_indices().nth(40) {
        Some((i, _)) => &token[..i],
        None => token,
    }
}

/// Replaces line breaks, which would end a header line early.
fn one_line(text: &str) -> String {
    text.replace(['\r', '\n'], " ")
}

impl fmt::Display for Header {
    /// The header as the writer emits it: LF line breaks, comments first, then `obj_info`,
    /// then the elements; line breaks inside comments become spaces.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "ply")?;
        writeln!(f, "format {} 1.0", self.format.name())?;
        for c in &self.comments {
            writeln!(f, "comment {}", one_line(c))?;
        }
        for c in &self.obj_info {
            writeln!(f, "obj_info {}", one_line(c))?;
        }
        for e in &self.elements {
            writeln!(f, "element {} {}", e.name, e.count)?;
            for p in &e.properties {
                match p.kind {
                    PropertyKind::Scalar(t) => writeln!(f, "property {} {}", t.name(), p.name)?,
                    PropertyKind::List { count, item } => writeln!(
                        f,
                        "property list {} {} {}",
                        count.name(),
                        item.name(),
                        p.name
                    )?,
                }
            }
        }
        writeln!(f, "end_header")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_err(text: &str) -> PlyError {
        Header::parse(text.as_bytes()).unwrap_err()
    }

    #[test]
    fn parses_every_line_kind_and_alias() {
        let text = "ply\r\nformat binary_big_endian 1.0\r\ncomment made by hand\r\n\
                    obj_info scanner 7\r\nelement vertex 2\r\nproperty float32 x\r\n\
                    property int8 c\r\nelement face 1\r\n\
                    property list uint8 uint32 vertex_indices\r\nend_header\r\nBODY";
        let (h, body) = Header::parse(text.as_bytes()).unwrap();
        assert_eq!(&text.as_bytes()[body..], b"BODY");
        assert_eq!(h.format, Format::BinaryBigEndian);
        assert_eq!(h.comments, ["made by hand"]);
        assert_eq!(h.obj_info, ["scanner 7"]);
        let v = h.element("vertex").unwrap();
        assert_eq!(v.count, 2);
        assert_eq!(v.properties[0].kind, PropertyKind::Scalar(ScalarType::F32));
        assert_eq!(v.properties[1].kind, PropertyKind::Scalar(ScalarType::I8));
        let f = h.element("face").unwrap();
        assert!(f.has_lists());
        assert_eq!(
            f.properties[0].kind,
            PropertyKind::List {
                count: ScalarType::U8,
                item: ScalarType::U32
            }
        );
    }

    #[test]
    fn every_type_name_round_trips() {
        for t in ScalarType::ALL {
            assert_eq!(ScalarType::from_name(t.name()), Some(t));
        }
        assert_eq!(ScalarType::from_name("float64"), Some(ScalarType::F64));
        assert_eq!(ScalarType::from_name("int64"), None);
    }

    #[test]
    fn display_reparses_to_the_same_header() {
        let text = "ply\nformat ascii 1.0\ncomment  two spaces kept\nobj_info x\n\
                    element vertex 3\nproperty double x\nelement face 0\n\
                    property list ushort int vertex_index\nend_header\n";
        let (h, _) = Header::parse(text.as_bytes()).unwrap();
        assert_eq!(h.comments, [" two spaces kept"]);
        assert_eq!(h.to_string(), text);
    }

    #[test]
    fn rejects_malformed_headers_with_kind_and_line() {
        assert_eq!(parse_err("").kind(), PlyErrorKind::Empty);
        assert_eq!(parse_err("PLY\n").kind(), PlyErrorKind::NotPly);
        assert_eq!(parse_err("plyx\nend_header\n").kind(), PlyErrorKind::NotPly);
        let e = parse_err("ply\nformat ascii 1.0\nelement vertex 1\n");
        assert_eq!(e.kind(), PlyErrorKind::MissingEndHeader);
        let e = parse_err("ply\nformat ascii 2.0\nend_header\n");
        assert_eq!(
            (e.kind(), e.line()),
            (PlyErrorKind::UnsupportedFormat, Some(2))
        );
        let e = parse_err("ply\nformat ascii 1.0\nelement v 1\nproperty int64 x\nend_header\n");
        assert_eq!((e.kind(), e.line()), (PlyErrorKind::UnknownType, Some(4)));
        assert!(e.message().contains("int64"), "{e}");
        let e = parse_err("ply\nformat ascii 1.0\nproperty float x\nend_header\n");
        assert_eq!(e.kind(), PlyErrorKind::BadHeader);
        let e = parse_err("ply\nformat ascii 1.0\nelement v -1\nend_header\n");
        assert_eq!(e.kind(), PlyErrorKind::BadHeader);
        let e = parse_err(
            "ply\nformat ascii 1.0\nelement v 1\nproperty list float int i\nend_header\n",
        );
        assert_eq!(e.kind(), PlyErrorKind::BadHeader);
        let e = parse_err("ply\nelement v 1\nend_header\n");
        assert_eq!(e.kind(), PlyErrorKind::BadHeader);
        assert!(e.message().contains("format"), "{e}");
        let e = parse_err("ply\nformat ascii 1.0\nbogus\nend_header\n");
        assert_eq!((e.kind(), e.offset()), (PlyErrorKind::BadHeader, 21));
    }
}
