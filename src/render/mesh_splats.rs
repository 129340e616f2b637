//! A triangle mesh as a dense point cloud for the splat pipeline: every vertex, every
//! triangle's centroid and the three points halfway from the centroid to its corners, so a
//! body mesh with centimetre-sized limb triangles reads as a closed surface.

/// Splat positions (x y z per point) for the mesh `vertices` (x y z per vertex) and `faces`
/// (three vertex indices per triangle). The message says what is inconsistent.
pub fn mesh_splats(vertices: &[f32], faces: &[u32]) -> Result<Vec<f32>, String> {
    if vertices.len() % 3 != 0 {
        return Err(format!(
            "{} coordinates do not make whole vertices",
            vertices.len()
        ));
    }
    if faces.len() % 3 != 0 {
        return Err(format!(
            "{} indices do not make whole triangles",
            faces.len()
        ));
    }
    let n = vertices.len() / 3;
    if let Some(&bad) = faces.iter().find(|&&i| i as usize >= n) {
        return Err(format!("vertex index {bad} is out of range ({n} vertices)"));
    }
    let at = |i: u32| {
        let o = i as usize * 3;
        [vertices[o], vertices[o + 1], vertices[o + 2]]
    };
    let mut out = Vec::with_capacity(vertices.len() + faces.len() / 3 * 12);
    out.extend_from_slice(vertices);
    for t in faces.chunks_exact(3) {
        let [a, b, c] = [at(t[0]), at(t[1]), at(t[2])];
        let centre: [f32; 3] = std::array::from_fn(|j| (a[j] + b[j] + c[j]) / 3.0);
        out.extend_from_slice(&centre);
        for corner in [a, b, c] {
            out.extend((0..3).map(|j| 0.5 * (centre[j] + corner[j])));
        }
    }
    Ok(out)
}
