//! Ascii bodies: one element per line (LF or CRLF; blank lines are ignored), values separated
//! by spaces or tabs, each parsed strictly as its property's type.

use super::decode::{walk_element, ElementPlan, Sinks, Values};
use super::error::{PlyError, PlyErrorKind};
use super::header::{clip, Element, ScalarType};
use std::str::SplitAsciiWhitespace;

/// Decodes every element of an ascii body that starts at file offset `base` on line
/// `first_line`; returns the number of bytes of non-blank text left after the last element.
pub(super) fn read_body(
    body: &[u8],
    base: usize,
    first_line: usize,
    elements: &[Element],
    plans: &[ElementPlan],
    sinks: &mut Sinks,
) -> Result<usize, PlyError> {
    let mut reader = LineReader {
        body,
        base,
        pos: 0,
        line_no: first_line - 1,
        line_start: 0,
        tokens: "".split_ascii_whitespace(),
        value_at: 0,
        element: "",
        count: 0,
        index: 0,
        properties: 0,
    };
    for (element, plan) in elements.iter().zip(plans) {
        if element.properties.is_empty() {
            // Nothing to read, however large the count: such elements take no lines.
            continue;
        }
        reader.element = &element.name;
        reader.count = element.count;
        reader.properties = element.properties.len();
        walk_element(&mut reader, element, plan, sinks)?;
    }
    let rest = &body[reader.pos..];
    Ok(if rest.iter().all(u8::is_ascii_whitespace) {
        0
    } else {
        rest.len()
    })
}

/// Walks the body line by line, and each line value by value.
struct LineReader<'a> {
    body: &'a [u8],
    base: usize,
    /// Where the next line starts.
    pos: usize,
    /// The number of the current line.
    line_no: usize,
    line_start: usize,
    tokens: SplitAsciiWhitespace<'a>,
    value_at: usize,
    element: &'a str,
    count: usize,
    index: usize,
    properties: usize,
}

impl<'a> LineReader<'a> {
    /// The next line, without its line break.
    fn next_line(&mut self) -> Option<&'a [u8]> {
        let rest = self.body.get(self.pos..).filter(|r| !r.is_empty())?;
        let len = rest.iter().position(|&b| b == b'\n');
        self.line_start = self.pos;
        self.line_no += 1;
        self.pos += len.map_or(rest.len(), |n| n + 1);
        let line = &rest[..len.unwrap_or(rest.len())];
        Some(line.strip_suffix(b"\r").unwrap_or(line))
    }

    /// The body offset of a token of the current line.
    fn offset_of(&self, token: &str) -> usize {
        token.as_ptr() as usize - self.body.as_ptr() as usize
    }

    fn error_at(&self, kind: PlyErrorKind, offset: usize, message: String) -> PlyError {
        PlyError::new(
            kind,
            self.base + offset,
            Some(self.line_no),
            format!("{message} (`{}` element {})", self.element, self.index),
        )
    }

    /// The next value on the line, remembering where it starts.
    fn token(&mut self) -> Result<&'a str, PlyError> {
        let line_end = self.pos;
        match self.tokens.next() {
            Some(token) => {
                self.value_at = self.offset_of(token);
                Ok(token)
            }
            None => Err(self.error_at(
                PlyErrorKind::ValueCount,
                line_end,
                format!(
                    "the line ends before the element's {} properties do",
                    self.properties
                ),
            )),
        }
    }
}

/// The values an integer type can hold.
fn int_range(ty: ScalarType) -> (i64, i64) {
    match ty {
        ScalarType::I8 => (i8::MIN.into(), i8::MAX.into()),
        ScalarType::U8 => (0, u8::MAX.into()),
        ScalarType::I16 => (i16::MIN.into(), i16::MAX.into()),
        ScalarType::U16 => (0, u16::MAX.into()),
        ScalarType::I32 => (i32::MIN.into(), i32::MAX.into()),
        ScalarType::U32 | ScalarType::F32 | ScalarType::F64 => (0, u32::MAX.into()),
    }
}

/// Parses `token` as a value of type `ty`; the error says why it is not one.
fn parse(token: &str, ty: ScalarType) -> Result<f64, String> {
    let not_a = || format!("`{}` is not a valid {} value", clip(token), ty.name());
    match ty {
        ScalarType::F32 => token.parse::<f32>().map(f64::from).map_err(|_| not_a()),
        ScalarType::F64 => token.parse::<f64>().map_err(|_| not_a()),
        _ => {
            let v = token.parse::<i64>().map_err(|_| not_a())?;
            let (lo, hi) = int_range(ty);
            if v < lo || v > hi {
                return Err(format!("{v} is out of range for {}", ty.name()));
            }
            Ok(v as f64)
        }
    }
}

impl Values for LineReader<'_> {
    fn begin(&mut self, index: usize) -> Result<(), PlyError> {
        self.index = index;
        loop {
            let Some(line) = self.next_line() else {
                return Err(PlyError::new(
                    PlyErrorKind::Truncated,
                    self.base + self.body.len(),
                    Some(self.line_no),
                    format!(
                        "the file ends after {index} of {} `{}` elements",
                        self.count, self.element
                    ),
                ));
            };
            if line.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            let text = std::str::from_utf8(line).map_err(|_| {
                self.error_at(
                    PlyErrorKind::BadNumber,
                    self.line_start,
                    "the line is not text".into(),
                )
            })?;
            self.tokens = text.split_ascii_whitespace();
            return Ok(());
        }
    }

    fn scalar(&mut self, ty: ScalarType) -> Result<f64, PlyError> {
        let token = self.token()?;
        parse(token, ty).map_err(|m| self.error(PlyErrorKind::BadNumber, m))
    }

    fn skip(&mut self, _ty: ScalarType, n: usize) -> Result<(), PlyError> {
        for _ in 0..n {
            self.token()?;
        }
        Ok(())
    }

    fn check_list_room(&self, _n: usize, _item: ScalarType) -> Result<(), PlyError> {
        // A too-long list runs out of values at the end of its line, in linear time.
        Ok(())
    }

    fn finish(&mut self) -> Result<(), PlyError> {
        match self.tokens.next() {
            None => Ok(()),
            Some(extra) => {
                let at = self.offset_of(extra);
                Err(self.error_at(
                    PlyErrorKind::ValueCount,
                    at,
                    format!(
                        "extra value `{}` after the element's {} properties",
                        clip(extra),
                        self.properties
                    ),
                ))
            }
        }
    }

    fn error(&self, kind: PlyErrorKind, message: String) -> PlyError {
        self.error_at(kind, self.value_at, message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_strictly_by_type() {
        assert_eq!(parse("-128", ScalarType::I8), Ok(-128.0));
        assert!(parse("128", ScalarType::I8)
            .unwrap_err()
            .contains("out of range"));
        assert!(parse("-1", ScalarType::U32).is_err());
        assert_eq!(parse("4294967295", ScalarType::U32), Ok(4294967295.0));
        assert!(parse("1.5", ScalarType::I32)
            .unwrap_err()
            .contains("not a valid int"));
        assert_eq!(parse("1e3", ScalarType::F32), Ok(1000.0));
        assert!(parse("nan", ScalarType::F32).unwrap().is_nan());
        assert!(parse("-nan", ScalarType::F64).unwrap().is_nan());
        assert_eq!(parse("-inf", ScalarType::F64), Ok(f64::NEG_INFINITY));
        assert!(parse("1,5", ScalarType::F64).is_err());
    }
}
