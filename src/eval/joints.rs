//! Mean joint position error: the average Euclidean distance between corresponding joints.

use glam::DVec3;

/// Mean distance between `a[j]` and `b[j]` over the joints both have (`None` if none).
pub fn mean_joint_error(a: &[DVec3], b: &[DVec3]) -> Option<f64> {
    let n = a.len().min(b.len());
    (n > 0).then(|| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (*p - *q).length())
            .sum::<f64>()
            / n as f64
    })
}
