//! Seeded k-means++ (Arthur and Vassilvitskii 2007) and (trimmed) Lloyd iterations on weighted
//! 3-vectors (distinct colours weighted by how many points have them): the deterministic
//! initialisation of the colour mixtures. k-means++ picks far points on purpose, so stray
//! colours would become centres: seeding can be restricted to dense grid cells
//! ([`dense_points`]).

use crate::random::SplitMix;
use glam::DVec3;
use std::collections::HashMap;

/// Indices of the points (finite, of positive weight) lying in cubic cells of side `cell` whose
/// total weight is at least `min_weight`; all such points when `cell` is not positive or when
/// fewer than `keep_at_least` qualify.
pub fn dense_points(
    points: &[DVec3],
    weights: &[f64],
    cell: f64,
    min_weight: f64,
    keep_at_least: usize,
) -> Vec<usize> {
    let usable: Vec<usize> = (0..points.len().min(weights.len()))
        .filter(|&i| points[i].is_finite() && weights[i] > 0.0)
        .collect();
    if cell.is_nan() || cell <= 0.0 {
        return usable;
    }
    let key = |p: DVec3| {
        let c = (p / cell).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    };
    let mut mass: HashMap<(i64, i64, i64), f64> = HashMap::new();
    for &i in &usable {
        *mass.entry(key(points[i])).or_insert(0.0) += weights[i];
    }
    let dense: Vec<usize> = usable
        .iter()
        .copied()
        .filter(|&i| mass[&key(points[i])] >= min_weight)
        .collect();
    if dense.len() < keep_at_least {
        usable
    } else {
        dense
    }
}

/// Up to `k` centres chosen by k-means++ among `points[candidates]` with the generator `rng`:
/// the first with probability proportional to its weight, each next one proportional to its
/// weight times its squared distance to the nearest centre chosen so far. Fewer than `k` when
/// the candidates have fewer distinct values.
pub fn kmeans_plus_plus(
    points: &[DVec3],
    weights: &[f64],
    candidates: &[usize],
    k: usize,
    rng: &mut SplitMix,
) -> Vec<DVec3> {
    if candidates.is_empty() || k == 0 {
        return Vec::new();
    }
    let pick = |score: &[f64], rng: &mut SplitMix| -> Option<usize> {
        let total: f64 = score.iter().sum();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let mut target = rng.unit() * total;
        for (j, &s) in score.iter().enumerate() {
            if target < s {
                return Some(j);
            }
            target -= s;
        }
        score.iter().rposition(|&s| s > 0.0)
    };
    let w: Vec<f64> = candidates.iter().map(|&i| weights[i].max(0.0)).collect();
    let Some(first) = pick(&w, rng) else {
        return Vec::new();
    };
    let mut centres = vec![points[candidates[first]]];
    let mut d2: Vec<f64> = candidates
        .iter()
        .map(|&i| points[i].distance_squared(centres[0]))
        .collect();
    while centres.len() < k {
        let score: Vec<f64> = d2.iter().zip(&w).map(|(d, w)| d * w).collect();
        let Some(j) = pick(&score, rng) else { break };
        let centre = points[candidates[j]];
        centres.push(centre);
        for (d, &i) in d2.iter_mut().zip(candidates) {
            *d = d.min(points[i].distance_squared(centre));
        }
    }
    centres
}

/// The index of the centre nearest to `p` (the lowest index on ties).
pub fn nearest_centre(centres: &[DVec3], p: DVec3) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (j, c) in centres.iter().enumerate() {
        let d = p.distance_squared(*c);
        if d < best.0 {
            best = (d, j);
        }
    }
    best.1
}

/// Trimmed k-means (Cuesta-Albertos, Gordaliza and Matran 1997) on weighted points: Lloyd's
/// iterations (at most `iterations`, stopping when nothing changes) in which the points farthest
/// from their nearest centre, a `trim` fraction of the total weight, are left out of the
/// weighted centre updates, so stray points cannot drag a centre. Returns each point's
/// cluster, `None` for trimmed points and those of zero weight or not finite. A centre that
/// loses all its points stays put.
pub fn trimmed_lloyd(
    points: &[DVec3],
    weights: &[f64],
    centres: &mut [DVec3],
    iterations: usize,
    trim: f64,
) -> Vec<Option<usize>> {
    let n = points.len().min(weights.len());
    let usable: Vec<usize> = (0..n)
        .filter(|&i| points[i].is_finite() && weights[i] > 0.0)
        .collect();
    let total: f64 = usable.iter().map(|&i| weights[i]).sum();
    let keep = (1.0 - trim.clamp(0.0, 0.5)) * total;
    let mut assignment: Vec<Option<usize>> = vec![None; points.len()];
    let mut order = usable.clone();
    for _ in 0..iterations.max(1) {
        let mut nearest = vec![(0usize, 0.0f64); points.len()];
        for &i in &usable {
            let j = nearest_centre(centres, points[i]);
            nearest[i] = (j, points[i].distance_squared(centres[j]));
        }
        // The nearest points up to the kept weight stay (at least one); ties by index.
        order.sort_by(|&a, &b| nearest[a].1.total_cmp(&nearest[b].1).then(a.cmp(&b)));
        let mut next = vec![None; points.len()];
        let mut kept = 0.0;
        for &i in &order {
            if kept >= keep && kept > 0.0 {
                break;
            }
            next[i] = Some(nearest[i].0);
            kept += weights[i];
        }
        if next == assignment {
            break;
        }
        assignment = next;
        let mut sums = vec![(DVec3::ZERO, 0.0f64); centres.len()];
        for (i, a) in assignment.iter().enumerate() {
            if let Some(j) = a {
                sums[*j].0 += points[i] * weights[i];
                sums[*j].1 += weights[i];
            }
        }
        for (c, (sum, mass)) in centres.iter_mut().zip(sums) {
            if mass > 0.0 {
                *c = sum / mass;
            }
        }
    }
    assignment
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blobs() -> Vec<DVec3> {
        let mut rng = SplitMix::new(5);
        let centres = [
            DVec3::ZERO,
            DVec3::new(50.0, 0.0, 0.0),
            DVec3::new(0.0, 50.0, 0.0),
        ];
        (0..300)
            .map(|i| centres[i % 3] + rng.direction() * rng.unit())
            .collect()
    }

    fn all(n: usize) -> Vec<usize> {
        (0..n).collect()
    }

    #[test]
    fn finds_separated_clusters() {
        let points = blobs();
        let w = vec![1.0; points.len()];
        let mut rng = SplitMix::new(1);
        let mut centres = kmeans_plus_plus(&points, &w, &all(300), 3, &mut rng);
        assert_eq!(centres.len(), 3);
        let assignment = trimmed_lloyd(&points, &w, &mut centres, 20, 0.0);
        // Every true cluster maps to one found cluster.
        for c in 0..3 {
            let first = assignment[c];
            assert!(first.is_some());
            assert!((c..300).step_by(3).all(|i| assignment[i] == first));
        }
        let mut ids: Vec<usize> = (0..3).map(|c| assignment[c].unwrap()).collect();
        ids.sort_unstable();
        assert_eq!(ids, vec![0, 1, 2]);
    }

    #[test]
    fn weights_count_like_repeated_points() {
        // One point of weight 4 pulls a centre like four copies would.
        let points = [DVec3::ZERO, DVec3::X * 10.0];
        let mut c = [DVec3::splat(3.0)];
        trimmed_lloyd(&points, &[4.0, 1.0], &mut c, 5, 0.0);
        assert!((c[0] - DVec3::X * 2.0).length() < 1e-12);
        // Zero-weight points are never centres and never assigned.
        let mut rng = SplitMix::new(3);
        let centres = kmeans_plus_plus(&points, &[0.0, 1.0], &[0, 1], 2, &mut rng);
        assert_eq!(centres, vec![DVec3::X * 10.0]);
        let a = trimmed_lloyd(&points, &[0.0, 1.0], &mut [DVec3::ZERO], 3, 0.0);
        assert_eq!(a, vec![None, Some(0)]);
    }

    #[test]
    fn dense_cells_drop_scattered_points() {
        let mut points = blobs();
        let mut rng = SplitMix::new(2);
        points.extend((0..30).map(|_| rng.direction() * 500.0));
        let w = vec![1.0; points.len()];
        let dense = dense_points(&points, &w, 4.0, 5.0, 10);
        assert_eq!(dense, all(300));
        // Too few dense points, or no cell size: all are kept.
        assert_eq!(dense_points(&points, &w, 4.0, 5.0, 301).len(), 330);
        assert_eq!(dense_points(&points, &w, 0.0, 5.0, 10).len(), 330);
        // A heavy single point is dense.
        let mut heavy = w.clone();
        heavy[310] = 9.0;
        assert!(dense_points(&points, &heavy, 4.0, 5.0, 10).contains(&310));
    }

    #[test]
    fn trimming_ignores_stray_points() {
        let mut points: Vec<DVec3> = blobs().into_iter().step_by(3).collect();
        // One far point would drag a plain mean far off.
        points.push(DVec3::splat(1000.0));
        let w = vec![1.0; points.len()];
        let mut plain = vec![DVec3::ONE];
        trimmed_lloyd(&points, &w, &mut plain, 5, 0.0);
        let mut trimmed = vec![DVec3::ONE];
        let a = trimmed_lloyd(&points, &w, &mut trimmed, 5, 0.05);
        assert!(plain[0].length() > 5.0);
        assert!(trimmed[0].length() < 1.0, "{}", trimmed[0]);
        assert_eq!(a.last(), Some(&None));
        assert_eq!(a.iter().filter(|x| x.is_none()).count(), 5);
    }

    #[test]
    fn deterministic_and_degenerate_inputs() {
        let points = blobs();
        let w = vec![1.0; points.len()];
        let a = kmeans_plus_plus(&points, &w, &all(300), 3, &mut SplitMix::new(9));
        let b = kmeans_plus_plus(&points, &w, &all(300), 3, &mut SplitMix::new(9));
        assert_eq!(a, b);
        assert!(kmeans_plus_plus(&[], &[], &[], 3, &mut SplitMix::new(1)).is_empty());
        let same = vec![DVec3::ONE; 10];
        let centres = kmeans_plus_plus(&same, &[1.0; 10], &all(10), 4, &mut SplitMix::new(1));
        assert_eq!(centres.len(), 1);
    }
}
