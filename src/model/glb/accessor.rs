//! Bounds-checked reading of glTF accessors from a glb's binary chunk: every size is checked
//! against the bytes actually present before anything is allocated.

use crate::model::ModelError;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::Root;

fn err(msg: String) -> ModelError {
    ModelError::Format(msg)
}

/// A glb's JSON root and its binary chunk.
pub(crate) struct Accessors<'a> {
    pub root: &'a Root,
    pub bin: &'a [u8],
}

fn components(ty: Type) -> usize {
    match ty {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn size_of(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

impl<'a> Accessors<'a> {
    /// The bytes of each element of accessor `index`, after checking its type and layout.
    fn elements(
        &self,
        index: usize,
        what: &str,
        ty: Type,
        allowed: &[ComponentType],
    ) -> Result<(ComponentType, usize, Vec<&'a [u8]>), ModelError> {
        let acc = self
            .root
            .accessors
            .get(index)
            .ok_or_else(|| err(format!("{what}: no accessor {index}")))?;
        let Checked::Valid(component) = acc.component_type.as_ref() else {
            return Err(err(format!("{what}: unknown component type")));
        };
        let component = component.0;
        let Checked::Valid(acc_ty) = acc.type_ else {
            return Err(err(format!("{what}: unknown accessor type")));
        };
        if acc_ty != ty || !allowed.contains(&component) {
            return Err(err(format!(
                "{what}: accessor {index} is {acc_ty:?} of {component:?}, expected {ty:?} of {allowed:?}"
            )));
        }
        if acc.sparse.is_some() || acc.normalized {
            return Err(err(format!(
                "{what}: sparse or normalized accessors are not supported"
            )));
        }
        let view_index = acc
            .buffer_view
            .ok_or_else(|| err(format!("{what}: accessor without a buffer view")))?
            .value();
        let view = self
            .root
            .buffer_views
            .get(view_index)
            .ok_or_else(|| err(format!("{what}: no buffer view {view_index}")))?;
        let buffer = self.root.buffers.get(view.buffer.value());
        if view.buffer.value() != 0 || buffer.is_none_or(|b| b.uri.is_some()) {
            return Err(err(format!(
                "{what}: data must be in the glb's binary chunk"
            )));
        }
        let view_start = view.byte_offset.map_or(0, |o| o.0) as usize;
        let view_len = view.byte_length.0 as usize;
        if view_start
            .checked_add(view_len)
            .is_none_or(|end| end > self.bin.len())
        {
            return Err(err(format!(
                "{what}: buffer view {view_index} runs past the data"
            )));
        }
        let elem = size_of(component) * components(ty);
        let stride = view.byte_stride.map_or(elem, |s| s.0);
        let count = acc.count.0 as usize;
        let offset = acc.byte_offset.map_or(0, |o| o.0) as usize;
        if stride < elem {
            return Err(err(format!(
                "{what}: stride {stride} below element size {elem}"
            )));
        }
        if count > 0 {
            let last = (count - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(elem));
            if last.is_none_or(|end| end > view_len) {
                return Err(err(format!(
                    "{what}: {count} elements do not fit buffer view {view_index}"
                )));
            }
        }
        let data = &self.bin[view_start..view_start + view_len];
        let out = (0..count)
            .map(|e| &data[offset + e * stride..offset + e * stride + elem])
            .collect();
        Ok((component, count, out))
    }

    /// The accessor's `f32` values, flattened; `count` elements if given.
    pub fn f32s(
        &self,
        index: usize,
        what: &str,
        ty: Type,
        count: Option<usize>,
    ) -> Result<Vec<f32>, ModelError> {
        let (_, n, elems) = self.elements(index, what, ty, &[ComponentType::F32])?;
        check_count(what, n, count)?;
        let mut out = Vec::with_capacity(n * components(ty));
        for e in elems {
            out.extend(
                e.chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            );
        }
        if out.iter().any(|x| !x.is_finite()) {
            return Err(err(format!("{what}: non-finite values")));
        }
        Ok(out)
    }

    /// The accessor's unsigned integer values (u8, u16 or u32), flattened.
    pub fn uints(
        &self,
        index: usize,
        what: &str,
        ty: Type,
        count: Option<usize>,
    ) -> Result<Vec<u32>, ModelError> {
        let allowed = [ComponentType::U8, ComponentType::U16, ComponentType::U32];
        let (component, n, elems) = self.elements(index, what, ty, &allowed)?;
        check_count(what, n, count)?;
        let size = size_of(component);
        let mut out = Vec::with_capacity(n * components(ty));
        for e in elems {
            out.extend(e.chunks_exact(size).map(|b| match size {
                1 => b[0] as u32,
                2 => u16::from_le_bytes([b[0], b[1]]) as u32,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            }));
        }
        Ok(out)
    }
}

fn check_count(what: &str, n: usize, count: Option<usize>) -> Result<(), ModelError> {
    match count {
        Some(c) if c != n => Err(err(format!("{what}: {n} elements, expected {c}"))),
        _ => Ok(()),
    }
}
