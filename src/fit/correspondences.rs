//! The data pass of one iteration: pose the body, refit the surface index, find every scan
//! point's closest point on M(T_Est, theta) (batched, warm-started from the last pass) and score
//! the data terms (Eq. 3, Eq. 4, E_fit, the floor and flat-foot terms, and the initialisation's
//! model-to-scan term).

use super::energy::Energies;
use super::error::FitError;
use super::fit_term::fit_term;
use super::floor_term::{floor_term, HeightRow};
use super::foot_flat_term::{self, foot_flat_term, FootSoles};
use super::model_to_scan_term::{beyond_allowance, model_to_scan_term};
use super::objective::Objective;
use super::outside_term::outside_term;
use super::scan::{FitScan, PointLabel};
use super::skin_term::skin_term;
use super::variables::FitState;
use super::vertex_system::VertexSystem;
use crate::geometry::{ClosestPoint, NearestVertex, SurfaceIndex, TriMesh, VertexIndex};
use crate::model::{BodyModel, PosedBody};
use glam::DVec3;

/// Model vertices used by the model-to-scan term: every `MODEL_TO_SCAN_STRIDE`-th vertex.
const MODEL_TO_SCAN_STRIDE: usize = 3;

/// Correspondences and IRLS weights at one state.
#[derive(Clone)]
pub struct DataPass {
    /// The posed body at the evaluated state.
    pub posed: PosedBody,
    index: Option<SurfaceIndex>,
    closest: Vec<Option<ClosestPoint>>,
    omega: Vec<f64>,
    /// Nearest-point index over the scan (model-to-scan term), built on first use.
    scan_index: Option<VertexIndex>,
    m2s_vertices: Vec<u32>,
    m2s_nearest: Vec<Option<NearestVertex>>,
    m2s_omega: Vec<f64>,
    /// Number of cloth points inside the body at the last evaluation.
    pub inside_count: usize,
    /// Posed vertices below the floor.
    floor_rows: Vec<HeightRow>,
    /// The model's foot soles (flat-foot term), found on first use.
    soles: Option<FootSoles>,
    /// Sole vertices of the feet on the floor.
    foot_flat_rows: Vec<HeightRow>,
}

impl DataPass {
    /// An empty pass (buffers grow on first use).
    pub fn new() -> Self {
        Self {
            posed: PosedBody::default(),
            index: None,
            closest: Vec::new(),
            omega: Vec::new(),
            scan_index: None,
            m2s_vertices: Vec::new(),
            m2s_nearest: Vec::new(),
            m2s_omega: Vec::new(),
            inside_count: 0,
            floor_rows: Vec::new(),
            soles: None,
            foot_flat_rows: Vec::new(),
        }
    }

    /// The surface index of the last evaluated body (its normals are current only when the
    /// scan had cloth points: call `update_normals` on a clone otherwise).
    pub fn surface(&self) -> Option<&SurfaceIndex> {
        self.index.as_ref()
    }

    /// The closest points of the last evaluation, one per scan point.
    pub fn closest_points(&self) -> &[Option<ClosestPoint>] {
        &self.closest
    }

    /// Forgets the warm starts and the scan index (call when the scan changes).
    pub fn reset_scan(&mut self) {
        self.closest.clear();
        self.scan_index = None;
    }

    /// Poses `state`, finds the correspondences of `scan` and returns the weighted data energies.
    pub fn evaluate(
        &mut self,
        model: &BodyModel,
        state: &FitState,
        scan: &FitScan,
        objective: &Objective,
    ) -> Result<Energies, FitError> {
        self.posed
            .update(model, state.template_ref(), &state.beta, &state.pose);
        if self.posed.vertices.iter().any(|v| !v.is_finite()) {
            return Err(FitError::Diverged);
        }
        match &mut self.index {
            Some(index) => {
                index.refit_positions(&self.posed.vertices)?;
            }
            None => {
                let mesh =
                    TriMesh::new(self.posed.vertices.clone(), model.data().triangles.clone())?;
                self.index = Some(SurfaceIndex::new(mesh)?);
            }
        }
        let index = self.index.as_mut().expect("built above");
        // Only cloth points take the inside test (Eq. 4), the only reader of the normals.
        if scan.skin_count() < scan.len() {
            index.update_normals();
        }
        let index = &*index;
        let n = scan.len();
        if self.closest.len() != n {
            self.closest.clear();
            self.closest.resize(n, None);
        }
        index.closest_points(scan.points(), &mut self.closest);

        let w = &objective.weights;
        let sc = &objective.scales;
        let scale = objective.normalisation.scale(n, model.n_vertices());
        let mut e = Energies::default();
        self.omega.clear();
        self.omega.resize(n, 0.0);
        self.inside_count = 0;
        let (points, labels, g) = (scan.points(), scan.labels(), scan.skin_weights());
        let point_weight = scan.point_weights();
        for i in 0..n {
            let Some(cp) = &self.closest[i] else { continue };
            let d = cp.distance();
            let scale = scale * point_weight[i];
            match labels[i] {
                PointLabel::Skin => {
                    let t = skin_term(w, sc, scale, g[i]);
                    e.skin += t.energy(d);
                    self.omega[i] = t.omega(d);
                }
                PointLabel::Cloth => {
                    let inside = index.is_inside(points[i], cp);
                    self.inside_count += inside as usize;
                    let o = outside_term(w, scale, inside);
                    let fit = fit_term(w, sc, scale);
                    e.outside += o.energy(d);
                    e.fit += fit.energy(d);
                    self.omega[i] = o.omega(d) + fit.omega(d);
                }
            }
        }
        if w.model_to_scan > 0.0 {
            e.model_to_scan = self.evaluate_model_to_scan(model, scan, objective)?;
        } else {
            // No rows left over from an earlier problem with the term on (the
            // initialisation's one-way stage follows its two-way stage on the same pass).
            self.m2s_omega.clear();
        }
        e.floor = floor_term(
            &self.posed.vertices,
            &model.data().parts,
            objective,
            &mut self.floor_rows,
        );
        // The soles are found on first use, so stages without the term never build them.
        e.foot_flat = if foot_flat_term::applies(objective) {
            let soles = self.soles.get_or_insert_with(|| FootSoles::new(model));
            foot_flat_term(
                &self.posed.vertices,
                soles,
                objective,
                &mut self.foot_flat_rows,
            )
        } else {
            self.foot_flat_rows.clear();
            0.0
        };
        Ok(e)
    }

    fn evaluate_model_to_scan(
        &mut self,
        model: &BodyModel,
        scan: &FitScan,
        objective: &Objective,
    ) -> Result<f64, FitError> {
        if self.scan_index.is_none() {
            self.scan_index = Some(VertexIndex::new(scan.points())?);
            self.m2s_vertices = (0..model.n_vertices())
                .step_by(MODEL_TO_SCAN_STRIDE)
                .filter(|&i| !model.data().parts[i].is_cavity())
                .map(|i| i as u32)
                .collect();
        }
        let index = self.scan_index.as_ref().expect("built above");
        let queries: Vec<DVec3> = self
            .m2s_vertices
            .iter()
            .map(|&i| self.posed.vertices[i as usize])
            .collect();
        self.m2s_nearest.clear();
        self.m2s_nearest.resize(queries.len(), None);
        index.nearest_vertices(&queries, &mut self.m2s_nearest);
        let scale = objective
            .normalisation
            .scale(self.m2s_vertices.len(), model.n_vertices());
        let term = model_to_scan_term(&objective.weights, &objective.scales, scale);
        self.m2s_omega.clear();
        let mut energy = 0.0;
        for (k, nearest) in self.m2s_nearest.iter().enumerate() {
            let (e, o) = match nearest {
                Some(nv) => {
                    let d = nv.distance_squared.sqrt();
                    let allowance = objective
                        .model_to_scan_allowance
                        .map_or(0.0, |a| a[self.m2s_vertices[k] as usize]);
                    let r = beyond_allowance(d, allowance);
                    // The quadratic omega |v - s|^2 has the gradient of rho(d - allowance):
                    // omega = rho'(r) / (2 d) = omega(r) r / d.
                    let omega = if allowance == 0.0 {
                        term.omega(d)
                    } else if r > 0.0 {
                        term.omega(r) * r / d
                    } else {
                        0.0
                    };
                    (term.energy(r), omega)
                }
                None => (0.0, 0.0),
            };
            energy += e;
            self.m2s_omega.push(o);
        }
        Ok(energy)
    }

    /// Adds the last evaluation's data rows to `system` (posed-vertex space).
    pub fn accumulate(&self, model: &BodyModel, scan: &FitScan, system: &mut VertexSystem) {
        let index = self.index.as_ref().expect("evaluate first");
        let triangles = &model.data().triangles;
        let tri_edges = index.topology().triangle_edges();
        let points = scan.points();
        for (i, cp) in self.closest.iter().enumerate() {
            let (Some(cp), omega) = (cp, self.omega[i]) else {
                continue;
            };
            if omega == 0.0 {
                continue;
            }
            let t = cp.triangle as usize;
            system.add_point(
                triangles[t],
                tri_edges[t],
                cp.barycentric,
                points[i] - cp.point,
                omega,
            );
        }
        for row in self.floor_rows.iter().chain(&self.foot_flat_rows) {
            system.add_vertex_axis(row.vertex as usize, 1, row.offset, row.weight);
        }
        for (k, &v) in self.m2s_vertices.iter().enumerate() {
            let (Some(nv), Some(&omega)) = (self.m2s_nearest[k], self.m2s_omega.get(k)) else {
                continue;
            };
            if omega == 0.0 {
                continue;
            }
            let v = v as usize;
            let offset = self.posed.vertices[v] - points[nv.vertex as usize];
            system.add_vertex_offset(v, offset, omega);
        }
    }
}

impl Default for DataPass {
    fn default() -> Self {
        Self::new()
    }
}
