//! The clothed surface of one frame: the posed ground-truth body where skin shows, garments laid
//! on it as offset surfaces with hem walls where one garment ends over another or over skin,
//! and the skirt's own surface. The layout (which triangle wears which garment) is fixed for a
//! sequence; positions follow the pose, the garments' thickness follows pose and time.

use crate::model::normals::vertex_normals;
use crate::model::{BodyModel, Part, Pose, PosedBody, Template};
use crate::synth::atlas::{BodyCoord, Region};
use crate::synth::garment::{Cover, MIN_THICKNESS};
use crate::synth::outfit::Outfit;
use crate::synth::refine::Refinement;
use crate::synth::rng::Rng;
use crate::synth::skirt::{build_skirt, SkirtShape};
use crate::synth::subject::Subject;
use crate::synth::wrinkles::{PoseFeatures, WrinkleField};
use glam::DVec3;
use std::collections::HashMap;

/// Gap kept between an outer garment and an inner one beneath it (metres).
const LAYER_GAP: f64 = 0.001;
/// Largest lag offset of loose cloth (metres).
const MAX_LAG: f64 = 0.03;

/// Which garment covers which part of the refined body, and the scene's connectivity.
#[derive(Clone, Debug)]
pub struct Layout {
    refinement: Refinement,
    coords: Vec<BodyCoord>,
    /// Per refined vertex: bit `g` set when offset garment `g` covers it.
    covers: Vec<u64>,
    /// Per refined vertex: bit `g` set when garment `g`'s offset is needed there.
    needed: Vec<u64>,
    /// Per garment, per refined vertex: the looseness field.
    looseness: Vec<Vec<f32>>,
    /// Scene vertices as (refined vertex, label): label 0 is skin, `g + 1` garment `g`.
    keys: Vec<(u32, u8)>,
    /// Scene triangles over `keys`: surface triangles first, then hem walls.
    triangles: Vec<[u32; 3]>,
    /// Label of each scene triangle.
    labels: Vec<u8>,
    /// Number of surface (non-wall) triangles.
    n_surface: usize,
    /// Coarse vertices that may push the skirt out (not arms or hands).
    skirt_body: Vec<bool>,
    /// The skirt, if the outfit has one: its garment index and shape.
    skirt: Option<(usize, SkirtShape)>,
    wrinkles: Vec<WrinkleField>,
}

/// The clothed surface of one frame, in metres (model frame, +Y up).
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Unit vertex normals (outward).
    pub normals: Vec<DVec3>,
    /// Pattern coordinates per vertex (along, around).
    pub uv: Vec<[f64; 2]>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: 0 skin, `g + 1` garment `g` of the outfit.
    pub labels: Vec<u8>,
    /// Per triangle: a hem wall or skirt (seen from both sides) rather than an outward surface.
    pub two_sided: Vec<bool>,
    /// Per triangle: shaded with its face normal (hem walls, which have no smooth normals).
    pub flat: Vec<bool>,
    /// The posed ground-truth body (model topology).
    pub body: Vec<DVec3>,
    /// Posed joints.
    pub joints: Vec<DVec3>,
}

impl Layout {
    /// Lays `outfit` on `subject` (built on `model`).
    pub fn new(model: &BodyModel, subject: &Subject, outfit: &Outfit, seed: u64) -> Self {
        let d = model.data();
        let refinement = Refinement::new(model.n_vertices(), &d.triangles);
        let mut rest = Vec::new();
        refinement.positions(&subject.rest, &mut rest);
        let weights = refinement.map(&subject.region_weights, |a, b| {
            std::array::from_fn(|r| 0.5 * (a[r] + b[r]))
        });
        let parts = refinement.map(&d.parts, |a, _| *a);
        let lm = &subject.landmarks;
        let coords: Vec<BodyCoord> = (0..rest.len())
            .map(|v| lm.locate(rest[v], &weights[v], parts[v]))
            .collect();
        let garments = &outfit.garments;
        let offset_garment = |g: usize| !matches!(garments[g].cover, Cover::Skirt(_));
        let covers: Vec<u64> = coords
            .iter()
            .map(|c| {
                (0..garments.len())
                    .filter(|&g| offset_garment(g) && garments[g].covers(c, lm))
                    .fold(0u64, |m, g| m | 1 << g)
            })
            .collect();
        let looseness = garments
            .iter()
            .map(|g| coords.iter().map(|c| g.looseness(c, lm) as f32).collect())
            .collect();
        // Each refined triangle wears its outermost garment covering its centroid.
        let tri_label: Vec<u8> = refinement
            .triangles
            .iter()
            .map(|t| {
                let centroid = t.iter().map(|&v| rest[v as usize]).sum::<DVec3>() / 3.0;
                let w: [f32; 6] = std::array::from_fn(|r| {
                    t.iter().map(|&v| weights[v as usize][r]).sum::<f32>() / 3.0
                });
                let part = majority_part(t.map(|v| parts[v as usize]));
                let c = lm.locate(centroid, &w, part);
                (0..garments.len())
                    .rev()
                    .find(|&g| offset_garment(g) && garments[g].covers(&c, lm))
                    .map_or(0, |g| g as u8 + 1)
            })
            .collect();
        let mut key_index: Vec<Vec<(u8, u32)>> = vec![Vec::new(); rest.len()];
        let mut keys = Vec::new();
        let mut key = |v: u32, label: u8, keys: &mut Vec<(u32, u8)>| -> u32 {
            let slot = &mut key_index[v as usize];
            if let Some(&(_, k)) = slot.iter().find(|(l, _)| *l == label) {
                return k;
            }
            keys.push((v, label));
            let k = (keys.len() - 1) as u32;
            slot.push((label, k));
            k
        };
        let mut triangles = Vec::with_capacity(refinement.triangles.len() + 4096);
        let mut labels = Vec::with_capacity(triangles.capacity());
        for (t, tri) in refinement.triangles.iter().enumerate() {
            let l = tri_label[t];
            triangles.push(tri.map(|v| key(v, l, &mut keys)));
            labels.push(l);
        }
        let n_surface = triangles.len();
        // Hem walls along edges between triangles wearing different labels.
        let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in refinement.triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tri[e], tri[(e + 1) % 3]);
                let edge = (a.min(b), a.max(b));
                match edges.get(&edge) {
                    None => {
                        edges.insert(edge, t);
                    }
                    Some(&other) => {
                        let (la, lb) = (tri_label[t], tri_label[other]);
                        if la != lb {
                            let ka = [key(a, la, &mut keys), key(b, la, &mut keys)];
                            let kb = [key(a, lb, &mut keys), key(b, lb, &mut keys)];
                            triangles.push([ka[0], ka[1], kb[1]]);
                            triangles.push([ka[0], kb[1], kb[0]]);
                            labels.extend_from_slice(&[la.max(lb); 2]);
                        }
                    }
                }
            }
        }
        let mut needed = covers.clone();
        for &(v, l) in &keys {
            if l > 0 {
                needed[v as usize] |= 1 << (l - 1);
            }
        }
        let skirt_body = subject
            .region_weights
            .iter()
            .map(|w| w[Region::LeftArm as usize] + w[Region::RightArm as usize] < 0.5)
            .collect();
        let skirt = garments
            .iter()
            .enumerate()
            .find_map(|(g, garment)| match garment.cover {
                Cover::Skirt(shape) => Some((g, shape)),
                _ => None,
            });
        let mut rng = Rng::new(seed, 4);
        let wrinkles = garments
            .iter()
            .map(|_| WrinkleField::new(&mut rng))
            .collect();
        Self {
            refinement,
            coords,
            covers,
            needed,
            looseness,
            keys,
            triangles,
            labels,
            n_surface,
            skirt_body,
            skirt,
            wrinkles,
        }
    }

    /// The clothed surface for `pose` at time `t`, with `previous` the pose `dt` seconds earlier
    /// (for the cloth's lag behind the motion).
    #[allow(clippy::too_many_arguments)]
    pub fn scene(
        &self,
        model: &BodyModel,
        subject: &Subject,
        outfit: &Outfit,
        pose: &Pose,
        previous: &Pose,
        t: f64,
        dt: f64,
    ) -> Scene {
        let beta = &subject.spec.beta;
        let template = Template::FreeForm(&subject.rest);
        let posed = PosedBody::new(model, template, beta, pose);
        let before = PosedBody::new(model, template, beta, previous);
        let tris = &model.data().triangles;
        let coarse_normals = vertex_normals(&posed.vertices, tris);
        let (mut p, mut n, mut p_prev) = (Vec::new(), Vec::new(), Vec::new());
        self.refinement.positions(&posed.vertices, &mut p);
        self.refinement.normals(&coarse_normals, &mut n);
        self.refinement.positions(&before.vertices, &mut p_prev);
        let features = PoseFeatures::new(model.skeleton(), pose);
        let lm = &subject.landmarks;
        let garments = &outfit.garments;
        // Effective offset of every needed garment at every refined vertex (stacked).
        let mut offsets = vec![0.0f64; p.len() * garments.len().max(1)];
        for v in 0..p.len() {
            let mut below = 0.0;
            let mut bits = self.needed[v];
            while bits != 0 {
                let g = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let fit = &garments[g].fit;
                let loose = self.looseness[g][v] as f64;
                let down = (-n[v].y).max(0.0);
                let wrinkle = self.wrinkles[g].height(&self.coords[v], lm, &features, t);
                let h = fit.base
                    + fit.ease * loose
                    + fit.drape * (0.3 + 0.7 * loose) * down * down.sqrt()
                    + fit.wrinkle * (0.3 + 0.7 * loose) * wrinkle;
                let h = if below > 0.0 {
                    h.max(below + LAYER_GAP)
                } else {
                    h
                };
                let h = h.max(MIN_THICKNESS);
                offsets[v * garments.len() + g] = h;
                if self.covers[v] & (1 << g) != 0 {
                    below = h;
                }
            }
        }
        let mut scene = Scene {
            body: posed.vertices.clone(),
            joints: posed.joints().to_vec(),
            ..Default::default()
        };
        for &(v, l) in &self.keys {
            let v = v as usize;
            let c = &self.coords[v];
            scene.uv.push([c.s, c.phi]);
            if l == 0 {
                scene.positions.push(p[v]);
                continue;
            }
            let g = l as usize - 1;
            let h = offsets[v * garments.len() + g];
            let loose = self.looseness[g][v] as f64;
            let velocity = (p[v] - p_prev[v]) / dt.max(1e-6);
            let lag = (-velocity * garments[g].fit.lag * loose).clamp_length_max(MAX_LAG);
            let along = lag.dot(n[v]);
            let normal = (h + along).max(MIN_THICKNESS);
            scene
                .positions
                .push(p[v] + n[v] * normal + (lag - n[v] * along));
        }
        scene.triangles = self.triangles.clone();
        scene.labels = self.labels.clone();
        scene.two_sided = (0..self.triangles.len())
            .map(|t| t >= self.n_surface)
            .collect();
        scene.flat = scene.two_sided.clone();
        scene.normals = vertex_normals(&scene.positions, &self.triangles[..self.n_surface]);
        if let Some((g, shape)) = &self.skirt {
            let body: Vec<DVec3> = posed
                .vertices
                .iter()
                .zip(&self.skirt_body)
                .filter(|(_, &keep)| keep)
                .map(|(v, _)| *v)
                .collect();
            let pelvis_rot = posed.global_rotations()[0];
            let waist = posed.joints()[0] + pelvis_rot * DVec3::new(0.0, shape.waist, 0.0);
            let velocity = (posed.joints()[0] - before.joints()[0]) / dt.max(1e-6);
            let skirt = build_skirt(shape, &body, waist, velocity, t);
            let base = scene.positions.len() as u32;
            scene.positions.extend_from_slice(&skirt.positions);
            scene.normals.extend_from_slice(&skirt.normals);
            scene.uv.extend_from_slice(&skirt.uv);
            for tri in &skirt.triangles {
                scene.triangles.push(tri.map(|i| i + base));
                scene.labels.push(*g as u8 + 1);
                scene.two_sided.push(true);
                scene.flat.push(false);
            }
        }
        scene
    }

    /// Number of scene vertices laid on the body (before the skirt's).
    pub fn body_vertex_count(&self) -> usize {
        self.keys.len()
    }
}

/// The part most corners of a triangle carry (the first corner's on a three-way tie).
fn majority_part(p: [Part; 3]) -> Part {
    if p[1] == p[2] {
        p[1]
    } else {
        p[0]
    }
}
