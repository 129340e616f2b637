//! The one error type of the PLY reader: what went wrong, where, and why.

use std::fmt;

/// What kind of problem made a PLY file unreadable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PlyErrorKind {
    /// The input has no bytes at all.
    Empty,
    /// The input does not start with the `ply` magic line.
    NotPly,
    /// The header never ends: no `end_header` line.
    MissingEndHeader,
    /// A header line is malformed (unknown keyword, missing or extra fields, bad count).
    BadHeader,
    /// The `format` line names an unknown encoding or a version other than 1.0.
    UnsupportedFormat,
    /// A property names a scalar type PLY does not have.
    UnknownType,
    /// Something the mesh needs is absent: the `vertex` element or one of `x y z`.
    MissingProperty,
    /// The header's element counts need more bytes than the file has after the header.
    CountExceedsData,
    /// The data ends in the middle of an element.
    Truncated,
    /// An ascii value is not a number of its property's type (or not text at all).
    BadNumber,
    /// An ascii line holds fewer or more values than its element's properties.
    ValueCount,
    /// A list count is negative or larger than the data that remains.
    BadListCount,
    /// A face refers to a negative vertex index.
    NegativeIndex,
    /// A face refers to a vertex index past the last vertex.
    IndexOutOfRange,
}

impl PlyErrorKind {
    /// A short human-readable name of the kind, as it starts an error message.
    pub fn describe(self) -> &'static str {
        match self {
            PlyErrorKind::Empty => "empty file",
            PlyErrorKind::NotPly => "not a PLY file",
            PlyErrorKind::MissingEndHeader => "missing end_header",
            PlyErrorKind::BadHeader => "malformed header",
            PlyErrorKind::UnsupportedFormat => "unsupported format",
            PlyErrorKind::UnknownType => "unknown property type",
            PlyErrorKind::MissingProperty => "missing vertex data",
            PlyErrorKind::CountExceedsData => "element counts exceed the file size",
            PlyErrorKind::Truncated => "truncated data",
            PlyErrorKind::BadNumber => "bad number",
            PlyErrorKind::ValueCount => "wrong number of values",
            PlyErrorKind::BadListCount => "bad list count",
            PlyErrorKind::NegativeIndex => "negative vertex index",
            PlyErrorKind::IndexOutOfRange => "vertex index out of range",
        }
    }
}

/// A PLY file could not be read: the kind of problem, the byte offset where it was found, the
/// line number when the place is text (the header, or an ascii body), and a message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlyError {
    kind: PlyErrorKind,
    offset: usize,
    line: Option<usize>,
    message: String,
}

impl PlyError {
    /// An error of `kind` found at byte `offset` (and 1-based `line` for text), with a message
    /// saying what was expected and what was found.
    pub fn new(
        kind: PlyErrorKind,
        offset: usize,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        PlyError {
            kind,
            offset,
            line,
            message: message.into(),
        }
    }

    /// What kind of problem this is.
    pub fn kind(&self) -> PlyErrorKind {
        self.kind
    }

    /// The byte offset in the input where the problem was found.
    pub fn offset(&self) -> usize {
        self.offset
    }

    /// The 1-based line number, for problems in the header or an ascii body.
    pub fn line(&self) -> Option<usize> {
        self.line
    }

    /// The detailed reason, without the kind and position.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for PlyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {} (", self.kind.describe(), self.message)?;
        if let Some(line) = self.line {
            write!(f, "line {line}, ")?;
        }
        write!(f, "byte {})", self.offset)
    }
}

impl std::error::Error for PlyError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_kind_reason_and_position() {
        let e = PlyError::new(
            PlyErrorKind::BadNumber,
            120,
            Some(7),
            "`abc` is not a float",
        );
        assert_eq!(
            e.to_string(),
            "bad number: `abc` is not a float (line 7, byte 120)"
        );
        let e = PlyError::new(
            PlyErrorKind::Truncated,
            99,
            None,
            "face 3 ends past the data",
        );
        assert_eq!(
            e.to_string(),
            "truncated data: face 3 ends past the data (byte 99)"
        );
        assert_eq!(e.kind(), PlyErrorKind::Truncated);
        assert_eq!(e.offset(), 99);
        assert_eq!(e.line(), None);
    }
}
