//! Where skin can be expected in nearly every outfit: the face and the hands. These vertices of
//! the body model seed the skin colour model on the first frame's alignment.
//!
//! The head part also holds the scalp, which hair covers, so only its face is taken: head
//! vertices in the lower part of the head (below `FACE_TOP` of the head's height from the crown)
//! whose rest-pose normal faces forward (+Z, the model's facing direction) by more than
//! `FACE_FACING`. Cavities (eye sockets, the mouth) are left out: scans do not see them.

use crate::model::normals::vertex_normals;
use crate::model::{BodyModel, Part};

/// The face starts this fraction of the head's height below the crown (hairlines sit at about
/// a quarter to a third).
const FACE_TOP: f64 = 0.4;

/// Smallest forward component of a face vertex's rest normal.
const FACE_FACING: f64 = 0.5;

/// Per vertex of `model`: whether it is a skin seed (face or hands).
pub fn skin_seed_vertices(model: &BodyModel) -> Vec<bool> {
    let data = model.data();
    let rest = &data.template;
    let normals = vertex_normals(rest, &data.triangles);
    let head = || (0..rest.len()).filter(|&i| data.parts[i] == Part::Head);
    let crown = head().map(|i| rest[i].y).fold(f64::NEG_INFINITY, f64::max);
    let bottom = head().map(|i| rest[i].y).fold(f64::INFINITY, f64::min);
    let face_top = crown - FACE_TOP * (crown - bottom);
    (0..rest.len())
        .map(|i| {
            let part = data.parts[i];
            part.is_hand()
                || (part == Part::Head && rest[i].y < face_top && normals[i].z > FACE_FACING)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_model::default_model;

    #[test]
    fn face_and_hands_of_the_default_model() {
        let model = default_model();
        let seeds = skin_seed_vertices(model);
        let parts = &model.data().parts;
        let count = |p: &dyn Fn(Part) -> bool| {
            (0..seeds.len())
                .filter(|&i| seeds[i] && p(parts[i]))
                .count()
        };
        let hands = parts.iter().filter(|p| p.is_hand()).count();
        assert_eq!(count(&|p| p.is_hand()), hands);
        let face = count(&|p| p == Part::Head);
        let head = parts.iter().filter(|&&p| p == Part::Head).count();
        assert!(face > head / 10 && face < head / 2, "{face} of {head}");
        assert_eq!(count(&|p| !p.is_hand() && p != Part::Head), 0);
        // Face seeds sit well below the crown (the scalp, where hair grows, is left out).
        let rest = &model.data().template;
        let head: Vec<usize> = (0..rest.len())
            .filter(|&i| parts[i] == Part::Head)
            .collect();
        let crown = head
            .iter()
            .map(|&i| rest[i].y)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(head
            .iter()
            .filter(|&&i| seeds[i])
            .all(|&i| crown - rest[i].y > 0.08));
    }
}
