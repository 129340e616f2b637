//! What the reader takes from each element, where the values go, and the value-by-value walk
//! over an element that both the ascii decoder and the binary list path use.
//!
//! Every PLY scalar (integers up to 32 bits, floats, doubles) is exactly representable as an
//! `f64`, so decoded values travel as `f64` and are converted once at the sink.

use super::error::{PlyError, PlyErrorKind};
use super::header::{Element, PropertyKind, ScalarType};
use super::read::PlyWarning;
use glam::Vec3;

/// Slots of a decoded vertex record: position, normal, colour.
const X: usize = 0;
const NX: usize = 3;
const RED: usize = 6;
const ALPHA: usize = 9;
/// The number of slots in a vertex record.
pub(super) const SLOTS: usize = 10;
/// A vertex as decoded, before conversion.
pub(super) type Record = [f64; SLOTS];

/// The names that fill each slot, in slot order.
const SLOT_NAMES: [&[&str]; SLOTS] = [
    &["x"],
    &["y"],
    &["z"],
    &["nx"],
    &["ny"],
    &["nz"],
    &["red", "diffuse_red"],
    &["green", "diffuse_green"],
    &["blue", "diffuse_blue"],
    &["alpha", "diffuse_alpha"],
];

/// What to do with one property of an element.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Action {
    /// Read past it.
    Skip,
    /// Store the scalar in this vertex record slot.
    Field(usize),
    /// The face's vertex index list.
    Indices,
}

/// Which output an element feeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Target {
    /// Nothing: an element bodyfuse does not use.
    Skip,
    /// The vertex sink.
    Vertex,
    /// The face sink.
    Face,
}

/// The plan for one element: an action per property and the output it feeds.
pub(super) struct ElementPlan {
    pub target: Target,
    pub actions: Vec<Action>,
}

impl ElementPlan {
    /// Skips every property of `element`.
    pub fn skip(element: &Element) -> ElementPlan {
        ElementPlan {
            target: Target::Skip,
            actions: vec![Action::Skip; element.properties.len()],
        }
    }

    /// Maps the vertex element's properties to record slots; `x y z` are required, normals
    /// and colours are taken when complete (an incomplete set is skipped with a warning).
    pub fn vertex(
        element: &Element,
        warnings: &mut Vec<PlyWarning>,
    ) -> Result<(ElementPlan, VertexLayout), (PlyErrorKind, String)> {
        let mut found: [Option<(usize, ScalarType)>; SLOTS] = [None; SLOTS];
        for (slot, names) in SLOT_NAMES.iter().enumerate() {
            let hit = element
                .properties
                .iter()
                .enumerate()
                .find(|(_, p)| names.contains(&p.name.as_str()));
            if let Some((i, p)) = hit {
                match p.kind {
                    PropertyKind::Scalar(t) => found[slot] = Some((i, t)),
                    PropertyKind::List { .. } if slot < NX => {
                        return Err((
                            PlyErrorKind::MissingProperty,
                            format!("vertex property `{}` is a list, not a scalar", p.name),
                        ))
                    }
                    PropertyKind::List { .. } => {}
                }
            }
        }
        for slot in X..NX {
            if found[slot].is_none() {
                return Err((
                    PlyErrorKind::MissingProperty,
                    format!(
                        "the vertex element has no `{}` property",
                        SLOT_NAMES[slot][0]
                    ),
                ));
            }
        }
        let mut complete = |range: std::ops::Range<usize>, attribute: &'static str| {
            let present = found[range.clone()].iter().filter(|f| f.is_some()).count();
            if present != 0 && present != range.len() {
                warnings.push(PlyWarning::IncompleteAttribute { attribute });
                found[range.clone()].fill(None);
            }
            present == range.len()
        };
        let normals = complete(NX..RED, "normals");
        let colors = complete(RED..ALPHA, "colors");
        if !colors {
            found[ALPHA] = None;
        }
        let mut actions = vec![Action::Skip; element.properties.len()];
        for (slot, f) in found.iter().enumerate() {
            if let Some((i, _)) = f {
                actions[*i] = Action::Field(slot);
            }
        }
        let color_types = colors.then(|| {
            let t = |slot: usize| found[slot].map(|(_, t)| t);
            ColorTypes {
                rgb: [t(RED), t(RED + 1), t(RED + 2)].map(|t| t.unwrap_or(ScalarType::U8)),
                alpha: t(ALPHA),
            }
        });
        let plan = ElementPlan {
            target: Target::Vertex,
            actions,
        };
        Ok((
            plan,
            VertexLayout {
                normals,
                colors: color_types,
            },
        ))
    }

    /// Reads the index list at property `indices` of the face element, skipping the rest.
    pub fn face(element: &Element, indices: usize) -> ElementPlan {
        let mut plan = ElementPlan::skip(element);
        plan.target = Target::Face;
        plan.actions[indices] = Action::Indices;
        plan
    }
}

/// Which optional vertex attributes the file has.
#[derive(Clone, Copy, Debug)]
pub(super) struct VertexLayout {
    pub normals: bool,
    pub colors: Option<ColorTypes>,
}

/// The types of the colour channels, which decide how they are scaled to bytes.
#[derive(Clone, Copy, Debug)]
pub(super) struct ColorTypes {
    rgb: [ScalarType; 3],
    alpha: Option<ScalarType>,
}

/// One colour channel as a byte: floats are 0..1 and scaled, `ushort` is 16-bit and scaled,
/// other integers are clamped to 0..255.
fn color_byte(value: f64, ty: ScalarType) -> u8 {
    match ty {
        ScalarType::F32 | ScalarType::F64 => (value.clamp(0.0, 1.0) * 255.0).round() as u8,
        ScalarType::U16 => (value / 257.0).round() as u8,
        _ => value.clamp(0.0, 255.0) as u8,
    }
}

/// Collects decoded vertices.
pub(super) struct VertexSink {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub colors: Option<Vec<[u8; 4]>>,
    color_types: Option<ColorTypes>,
}

impl VertexSink {
    /// A sink with room for `count` vertices (a count already checked against the file size).
    pub fn new(layout: VertexLayout, count: usize) -> VertexSink {
        VertexSink {
            positions: Vec::with_capacity(count),
            normals: layout.normals.then(|| Vec::with_capacity(count)),
            colors: layout.colors.map(|_| Vec::with_capacity(count)),
            color_types: layout.colors,
        }
    }

    /// Converts and stores one record.
    #[inline]
    pub fn push(&mut self, r: &Record) {
        let vec3 = |s: usize| Vec3::new(r[s] as f32, r[s + 1] as f32, r[s + 2] as f32);
        self.positions.push(vec3(X));
        if let Some(normals) = &mut self.normals {
            normals.push(vec3(NX));
        }
        if let (Some(colors), Some(types)) = (&mut self.colors, &self.color_types) {
            let [r_t, g_t, b_t] = types.rgb;
            let alpha = types.alpha.map_or(255, |t| color_byte(r[ALPHA], t));
            colors.push([
                color_byte(r[RED], r_t),
                color_byte(r[RED + 1], g_t),
                color_byte(r[RED + 2], b_t),
                alpha,
            ]);
        }
    }
}

/// Collects faces, fan-triangulated.
pub(super) struct FaceSink {
    pub triangles: Vec<[u32; 3]>,
    /// Faces with fewer than three indices (dropped).
    pub short_faces: usize,
    vertex_count: usize,
}

impl FaceSink {
    /// A sink for `count` faces indexing `vertex_count` vertices (both checked counts).
    pub fn new(count: usize, vertex_count: usize) -> FaceSink {
        FaceSink {
            triangles: Vec::with_capacity(count),
            short_faces: 0,
            vertex_count,
        }
    }

    /// Validates one decoded index.
    fn index(&self, value: f64) -> Result<u32, (PlyErrorKind, String)> {
        if value < 0.0 {
            Err((
                PlyErrorKind::NegativeIndex,
                format!("face index {value} is negative"),
            ))
        } else if value >= self.vertex_count as f64 {
            Err((
                PlyErrorKind::IndexOutOfRange,
                format!(
                    "face index {value} is past the last of {} vertices",
                    self.vertex_count
                ),
            ))
        } else {
            Ok(value as u32)
        }
    }
}

/// A source of values, one element at a time: the ascii line reader or the binary cursor.
pub(super) trait Values {
    /// Starts element number `index` (0-based) of the current element type.
    fn begin(&mut self, index: usize) -> Result<(), PlyError>;
    /// Decodes the next value, of type `ty`.
    fn scalar(&mut self, ty: ScalarType) -> Result<f64, PlyError>;
    /// Moves past `n` values of type `ty`.
    fn skip(&mut self, ty: ScalarType, n: usize) -> Result<(), PlyError>;
    /// Checks that `n` items of type `item` can still follow, so an absurd count fails early.
    fn check_list_room(&self, n: usize, item: ScalarType) -> Result<(), PlyError>;
    /// Ends the current element (ascii: the line must hold no more values).
    fn finish(&mut self) -> Result<(), PlyError>;
    /// An error at the value read last.
    fn error(&self, kind: PlyErrorKind, message: String) -> PlyError;

    /// Decodes a list length prefix and checks it.
    fn list_len(&mut self, count: ScalarType, item: ScalarType) -> Result<usize, PlyError> {
        let n = self.scalar(count)?;
        if n < 0.0 {
            return Err(self.error(
                PlyErrorKind::BadListCount,
                format!("list count {n} is negative"),
            ));
        }
        let n = n as usize;
        self.check_list_room(n, item)?;
        Ok(n)
    }
}

/// The outputs an element walk writes to.
pub(super) struct Sinks {
    pub vertices: VertexSink,
    pub faces: FaceSink,
}

/// Reads every instance of `element` from `values` value by value, following `plan`.
pub(super) fn walk_element<V: Values>(
    values: &mut V,
    element: &Element,
    plan: &ElementPlan,
    sinks: &mut Sinks,
) -> Result<(), PlyError> {
    let mut record: Record = [0.0; SLOTS];
    for index in 0..element.count {
        values.begin(index)?;
        for (property, action) in element.properties.iter().zip(&plan.actions) {
            match (property.kind, *action) {
                (PropertyKind::Scalar(t), Action::Field(slot)) => {
                    record[slot] = values.scalar(t)?
                }
                (PropertyKind::Scalar(t), _) => values.skip(t, 1)?,
                (PropertyKind::List { count, item }, Action::Indices) => {
                    let n = values.list_len(count, item)?;
                    read_polygon(values, item, n, &mut sinks.faces)?;
                }
                (PropertyKind::List { count, item }, _) => {
                    let n = values.list_len(count, item)?;
                    values.skip(item, n)?;
                }
            }
        }
        values.finish()?;
        if plan.target == Target::Vertex {
            sinks.vertices.push(&record);
        }
    }
    Ok(())
}

/// Reads `n` indices of type `item` and fan-triangulates them on the fly.
fn read_polygon<V: Values>(
    values: &mut V,
    item: ScalarType,
    n: usize,
    faces: &mut FaceSink,
) -> Result<(), PlyError> {
    let (mut first, mut previous) = (0, 0);
    for k in 0..n {
        let raw = values.scalar(item)?;
        let index = faces
            .index(raw)
            .map_err(|(kind, message)| values.error(kind, message))?;
        match k {
            0 => first = index,
            1 => previous = index,
            _ => {
                faces.triangles.push([first, previous, index]);
                previous = index;
            }
        }
    }
    if n < 3 {
        faces.short_faces += 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn color_bytes_scale_by_type() {
        assert_eq!(color_byte(1.0, ScalarType::F32), 255);
        assert_eq!(color_byte(0.5, ScalarType::F64), 128);
        assert_eq!(color_byte(-3.0, ScalarType::F32), 0);
        assert_eq!(color_byte(f64::NAN, ScalarType::F32), 0);
        assert_eq!(color_byte(65535.0, ScalarType::U16), 255);
        assert_eq!(color_byte(200.0, ScalarType::U8), 200);
        assert_eq!(color_byte(-5.0, ScalarType::I8), 0);
        assert_eq!(color_byte(1000.0, ScalarType::I32), 255);
    }

    #[test]
    fn face_indices_are_checked() {
        let faces = FaceSink::new(0, 3);
        assert_eq!(faces.index(2.0), Ok(2));
        assert_eq!(
            faces.index(-1.0).unwrap_err().0,
            PlyErrorKind::NegativeIndex
        );
        assert_eq!(
            faces.index(3.0).unwrap_err().0,
            PlyErrorKind::IndexOutOfRange
        );
    }
}
