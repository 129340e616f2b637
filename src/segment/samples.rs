//! Which points teach the colour models: the seeds (points close to face and hand vertices in
//! the first coloured frame, or in all frames when that one shows too few) and an even sample
//! of the coloured points of the whole sequence.

use super::attach::{Attachment, UNATTACHED};
use super::colour_table::{ColourTable, NO_COLOUR};

/// `(frame, point)` of the seed points: coloured points within `max_distance` of a vertex with
/// `seed_vertex[v]`, taken from the first frame with colours, or from every frame when that one
/// has fewer than `min_count`.
pub fn seed_points(
    seed_vertex: &[bool],
    attachments: &[Attachment],
    table: &ColourTable,
    max_distance: f64,
    min_count: usize,
) -> Vec<(usize, usize)> {
    let of_frame = |k: usize| {
        let a = &attachments[k];
        let colour = table.frame(k);
        (0..a.vertex.len())
            .filter(move |&i| {
                let v = a.vertex[i];
                v != UNATTACHED
                    && seed_vertex.get(v as usize).copied().unwrap_or(false)
                    && a.distance[i] as f64 <= max_distance
                    && colour[i] != NO_COLOUR
            })
            .map(move |i| (k, i))
    };
    let first = (0..table.frame_count()).find(|&k| table.frame(k).iter().any(|&c| c != NO_COLOUR));
    let seeds: Vec<(usize, usize)> = first.map_or_else(Vec::new, |k| of_frame(k).collect());
    if seeds.len() >= min_count {
        seeds
    } else {
        (0..table.frame_count()).flat_map(of_frame).collect()
    }
}

/// `(frame, point)` of up to `limit` coloured points spread evenly over the sequence.
pub fn sample_points(table: &ColourTable, limit: usize) -> Vec<(usize, usize)> {
    let all: Vec<(usize, usize)> = (0..table.frame_count())
        .flat_map(|k| {
            table
                .frame(k)
                .iter()
                .enumerate()
                .filter(|(_, &c)| c != NO_COLOUR)
                .map(move |(i, _)| (k, i))
        })
        .collect();
    every_nth(all, limit)
}

/// At most `limit` items, every `ceil(len / limit)`-th one.
pub fn every_nth<T>(items: Vec<T>, limit: usize) -> Vec<T> {
    if items.len() <= limit || limit == 0 {
        return items;
    }
    let step = items.len().div_ceil(limit);
    items.into_iter().step_by(step).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::segment::input::{Colours, FrameColours};
    use glam::DVec3;

    #[test]
    fn seeds_from_the_first_coloured_frame() {
        let points = [DVec3::ZERO; 4];
        let rgb = [[1, 2, 3]; 4];
        let frames = [
            FrameColours {
                points: &points,
                colours: None,
            },
            FrameColours {
                points: &points,
                colours: Some(Colours::Rgb(&rgb)),
            },
            FrameColours {
                points: &points,
                colours: Some(Colours::Rgb(&rgb)),
            },
        ];
        let attachment = Attachment {
            vertex: vec![0, 1, 0, UNATTACHED],
            distance: vec![0.01, 0.01, 0.5, f32::INFINITY],
        };
        let attachments = vec![attachment; 3];
        let table = ColourTable::new(&frames, &attachments);
        let seed_vertex = [true, false];
        // Frame 1 is the first with colours; point 2 is too far, point 3 unattached.
        assert_eq!(
            seed_points(&seed_vertex, &attachments, &table, 0.03, 1),
            vec![(1, 0)]
        );
        // Too few there: every frame.
        assert_eq!(
            seed_points(&seed_vertex, &attachments, &table, 0.03, 2),
            vec![(1, 0), (2, 0)]
        );
        assert_eq!(sample_points(&table, 100).len(), 6);
        assert_eq!(sample_points(&table, 3), vec![(1, 0), (1, 2), (2, 1)]);
        assert_eq!(every_nth((0..10).collect(), 4), vec![0, 3, 6, 9]);
    }
}
