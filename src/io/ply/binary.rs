//! Binary bodies, in either byte order: one generic scalar decoder, a fixed-offset fast path for
//! elements without lists, and a linear cursor for elements with lists.

use super::decode::{walk_element, Action, ElementPlan, Record, Sinks, Target, Values, SLOTS};
use super::error::{PlyError, PlyErrorKind};
use super::header::{Element, PropertyKind, ScalarType};

/// A byte order: turns fixed-size byte arrays into integers and back.
pub(super) trait ByteOrder {
    /// The 16-bit integer in `b`.
    fn u16(b: [u8; 2]) -> u16;
    /// The 32-bit integer in `b`.
    fn u32(b: [u8; 4]) -> u32;
    /// The 64-bit integer in `b`.
    fn u64(b: [u8; 8]) -> u64;
    /// The bytes of a 32-bit integer.
    fn u32_bytes(v: u32) -> [u8; 4];
}

/// Least significant byte first.
pub(super) struct LittleEndian;
/// Most significant byte first.
pub(super) struct BigEndian;

impl ByteOrder for LittleEndian {
    fn u16(b: [u8; 2]) -> u16 {
        u16::from_le_bytes(b)
    }
    fn u32(b: [u8; 4]) -> u32 {
        u32::from_le_bytes(b)
    }
    fn u64(b: [u8; 8]) -> u64 {
        u64::from_le_bytes(b)
    }
    fn u32_bytes(v: u32) -> [u8; 4] {
        v.to_le_bytes()
    }
}

impl ByteOrder for BigEndian {
    fn u16(b: [u8; 2]) -> u16 {
        u16::from_be_bytes(b)
    }
    fn u32(b: [u8; 4]) -> u32 {
        u32::from_be_bytes(b)
    }
    fn u64(b: [u8; 8]) -> u64 {
        u64::from_be_bytes(b)
    }
    fn u32_bytes(v: u32) -> [u8; 4] {
        v.to_be_bytes()
    }
}

/// The first `N` bytes of `b` (callers guarantee there are that many).
#[inline]
fn array<const N: usize>(b: &[u8]) -> [u8; N] {
    let mut a = [0; N];
    a.copy_from_slice(&b[..N]);
    a
}

/// Decodes the value of type `ty` at the start of `b`, which holds at least `ty.size()` bytes.
#[inline]
pub(super) fn decode<O: ByteOrder>(ty: ScalarType, b: &[u8]) -> f64 {
    match ty {
        ScalarType::I8 => f64::from(b[0] as i8),
        ScalarType::U8 => f64::from(b[0]),
        ScalarType::I16 => f64::from(O::u16(array(b)) as i16),
        ScalarType::U16 => f64::from(O::u16(array(b))),
        ScalarType::I32 => f64::from(O::u32(array(b)) as i32),
        ScalarType::U32 => f64::from(O::u32(array(b))),
        ScalarType::F32 => f64::from(f32::from_bits(O::u32(array(b)))),
        ScalarType::F64 => f64::from_bits(O::u64(array(b))),
    }
}

/// Decodes every element of a binary body that starts at file offset `base`; returns the number
/// of bytes left after the last element.
pub(super) fn read_body<O: ByteOrder>(
    body: &[u8],
    base: usize,
    elements: &[Element],
    plans: &[ElementPlan],
    sinks: &mut Sinks,
) -> Result<usize, PlyError> {
    let mut pos = 0;
    for (element, plan) in elements.iter().zip(plans) {
        pos = if element.has_lists() {
            let mut cursor = Cursor::<O> {
                body,
                base,
                pos,
                value_at: pos,
                element: &element.name,
                index: 0,
                order: std::marker::PhantomData,
            };
            walk_element(&mut cursor, element, plan, sinks)?;
            cursor.pos
        } else {
            read_fixed::<O>(body, base, pos, element, plan, sinks)?
        };
    }
    Ok(body.len() - pos)
}

/// The fast path for an element without lists: every instance has the same size, so each
/// wanted property is read at a fixed offset and skipped elements cost nothing.
fn read_fixed<O: ByteOrder>(
    body: &[u8],
    base: usize,
    pos: usize,
    element: &Element,
    plan: &ElementPlan,
    sinks: &mut Sinks,
) -> Result<usize, PlyError> {
    let mut fields: Vec<(usize, usize, ScalarType)> = Vec::with_capacity(SLOTS);
    let mut stride = 0;
    for (property, action) in element.properties.iter().zip(&plan.actions) {
        if let PropertyKind::Scalar(t) = property.kind {
            if let Action::Field(slot) = *action {
                fields.push((slot, stride, t));
            }
            stride += t.size();
        }
    }
    let len = stride
        .checked_mul(element.count)
        .filter(|&len| len <= body.len() - pos)
        .ok_or_else(|| {
            PlyError::new(
                PlyErrorKind::Truncated,
                base + body.len(),
                None,
                format!(
                    "{} `{}` elements of {stride} bytes do not fit in the data",
                    element.count, element.name
                ),
            )
        })?;
    if plan.target == Target::Vertex && stride > 0 {
        let mut record: Record = [0.0; SLOTS];
        for chunk in body[pos..pos + len].chunks_exact(stride) {
            for &(slot, offset, ty) in &fields {
                record[slot] = decode::<O>(ty, &chunk[offset..]);
            }
            sinks.vertices.push(&record);
        }
    }
    Ok(pos + len)
}

/// Reads values one after the other, for elements with lists.
struct Cursor<'a, O> {
    body: &'a [u8],
    base: usize,
    pos: usize,
    value_at: usize,
    element: &'a str,
    index: usize,
    order: std::marker::PhantomData<O>,
}

impl<O> Cursor<'_, O> {
    fn truncated(&self, need: usize) -> PlyError {
        PlyError::new(
            PlyErrorKind::Truncated,
            self.base + self.pos,
            None,
            format!(
                "`{}` element {} needs {need} more bytes, only {} remain",
                self.element,
                self.index,
                self.body.len() - self.pos
            ),
        )
    }
}

impl<O: ByteOrder> Values for Cursor<'_, O> {
    fn begin(&mut self, index: usize) -> Result<(), PlyError> {
        self.index = index;
        Ok(())
    }

    #[inline]
    fn scalar(&mut self, ty: ScalarType) -> Result<f64, PlyError> {
        let size = ty.size();
        let bytes = self
            .body
            .get(self.pos..self.pos + size)
            .ok_or_else(|| self.truncated(size))?;
        self.value_at = self.pos;
        self.pos += size;
        Ok(decode::<O>(ty, bytes))
    }

    fn skip(&mut self, ty: ScalarType, n: usize) -> Result<(), PlyError> {
        let left = self.body.len() - self.pos;
        match n.checked_mul(ty.size()) {
            Some(len) if len <= left => {
                self.pos += len;
                Ok(())
            }
            len => Err(self.truncated(len.unwrap_or(usize::MAX))),
        }
    }

    fn check_list_room(&self, n: usize, item: ScalarType) -> Result<(), PlyError> {
        let left = self.body.len() - self.pos;
        if n > left / item.size() {
            return Err(self.error(
                PlyErrorKind::BadListCount,
                format!(
                    "list of {n} {} values in `{}` element {} is longer than the {left} bytes left",
                    item.name(),
                    self.element,
                    self.index
                ),
            ));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), PlyError> {
        Ok(())
    }

    fn error(&self, kind: PlyErrorKind, message: String) -> PlyError {
        PlyError::new(
            kind,
            self.base + self.value_at,
            None,
            format!("{message} (`{}` element {})", self.element, self.index),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_every_type_in_both_orders() {
        let cases: [(ScalarType, &[u8], f64); 8] = [
            (ScalarType::I8, &[0xff], -1.0),
            (ScalarType::U8, &[0xff], 255.0),
            (ScalarType::I16, &[0xfe, 0xff], -257.0),
            (ScalarType::U16, &[0x01, 0x02], 258.0),
            (ScalarType::I32, &[0xff, 0xff, 0xff, 0xfe], -2.0),
            (ScalarType::U32, &[0x80, 0, 0, 0], 2147483648.0),
            (ScalarType::F32, &[0x3f, 0xc0, 0, 0], 1.5),
            (ScalarType::F64, &[0xc0, 0x04, 0, 0, 0, 0, 0, 0], -2.5),
        ];
        for (ty, be, value) in cases {
            assert_eq!(decode::<BigEndian>(ty, be), value, "{ty:?} big-endian");
            let le: Vec<u8> = be.iter().rev().copied().collect();
            assert_eq!(
                decode::<LittleEndian>(ty, &le),
                value,
                "{ty:?} little-endian"
            );
        }
    }
}
