//! Labels back to the scan points: a point takes the label of the alignment vertex it is
//! attached to, unless its own colour contradicts that label with confidence (thin features the
//! alignment's resolution cannot follow: a hem line, a stray point on the floor by a bare foot).
//! The bar is lower towards cloth than towards skin: a cloth point taken for skin pulls the body
//! onto the cloth (Eq. 3), a skin point taken for cloth only loses its tight fit. Points the
//! alignment does not reach (unattached for their distance, or farther from it than skin lies on
//! an alignment that follows the body) are cloth unless their own colour is sure they are skin:
//! there the alignment has lost a part of the body (an arm a wide skirt's alignment left 30 cm
//! away) and only the colour tells. The floor's points and points without colour are cloth.

use super::attach::{Attachment, UNATTACHED};
use super::label::Label;

/// Thresholds on a point's own colour log-odds (nats) for overriding its vertex's label.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointOverride {
    /// A point on a cloth vertex becomes skin above this log-odds.
    pub to_skin: f64,
    /// A point on a skin vertex becomes cloth below minus this log-odds.
    pub to_cloth: f64,
}

impl Default for PointOverride {
    fn default() -> Self {
        Self {
            to_skin: 8.0,
            to_cloth: 4.0,
        }
    }
}

/// Point labels of one frame from its vertex labels. `attachment` comes from
/// [`super::attach::attach_sequence`]; `log_odds` (skin-minus-cloth, nats; NaN or absent where the
/// point has no colour) overrides the vertex label past the `thresholds`; points unattached or
/// farther than `max_skin_distance` from the surface are cloth unless their log-odds pass
/// `thresholds.to_skin` (never for the floor's, whose distance is infinite).
pub fn point_labels(
    attachment: &Attachment,
    vertex_labels: &[Label],
    log_odds: Option<&[f32]>,
    thresholds: PointOverride,
    max_skin_distance: f64,
) -> Vec<Label> {
    attachment
        .vertex
        .iter()
        .zip(&attachment.distance)
        .enumerate()
        .map(|(i, (&v, &d))| {
            let odds = log_odds.and_then(|l| l.get(i)).map(|&x| x as f64);
            // A sure skin colour wins wherever the point is, but on the floor (infinite
            // distance; attached points always have a finite one).
            if odds.is_some_and(|x| x > thresholds.to_skin) && d.is_finite() {
                return Label::Skin;
            }
            let out_of_reach = v == UNATTACHED || d as f64 > max_skin_distance;
            if out_of_reach || odds.is_some_and(|x| x < -thresholds.to_cloth) {
                return Label::Cloth;
            }
            vertex_labels.get(v as usize).copied().unwrap_or_default()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_label_unless_the_colour_is_sure() {
        let vertex_labels = [Label::Skin, Label::Cloth];
        let attach = Attachment {
            vertex: vec![0, 1, 0, UNATTACHED, 1, 7],
            distance: vec![0.0, 0.0, 0.0, f32::INFINITY, 0.0, 0.0],
        };
        let odds = [-3.0, 0.0, -20.0, 30.0, 20.0, f32::NAN];
        let t = PointOverride {
            to_skin: 10.0,
            to_cloth: 2.0,
        };
        let labels = point_labels(&attach, &vertex_labels, Some(&odds), t, 1.0);
        use Label::*;
        assert_eq!(labels, vec![Cloth, Cloth, Cloth, Cloth, Skin, Cloth]);
        let odds = [-1.0, 9.0, 0.0, 0.0, 0.0, 0.0];
        let labels = point_labels(&attach, &vertex_labels, Some(&odds), t, 1.0);
        assert_eq!(labels, vec![Skin, Cloth, Skin, Cloth, Cloth, Cloth]);
        let plain = point_labels(&attach, &vertex_labels, None, t, 1.0);
        assert_eq!(plain, vec![Skin, Cloth, Skin, Cloth, Cloth, Cloth]);
        // Too far from its vertex for skin.
        let mut far = attach.clone();
        far.distance[0] = 2.0;
        let labels = point_labels(&far, &vertex_labels, None, t, 1.0);
        assert_eq!(labels[0], Cloth);
        // Out of the alignment's reach (too far to attach, or farther than skin lies): the
        // colour alone decides, and only a sure skin colour makes skin; the floor's points
        // (infinite distance, point 3 before) stay cloth whatever their colour.
        far.distance[3] = 0.5;
        let odds = [30.0, 30.0, 9.0, 30.0, 0.0, 0.0];
        let labels = point_labels(&far, &vertex_labels, Some(&odds), t, 1.0);
        assert_eq!(labels[..4], [Skin, Skin, Skin, Skin]);
        let odds = [9.0, 30.0, 9.0, 9.0, 0.0, 0.0];
        let labels = point_labels(&far, &vertex_labels, Some(&odds), t, 1.0);
        assert_eq!(labels[..4], [Cloth, Skin, Skin, Cloth]);
    }
}
