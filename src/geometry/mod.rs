//! Geometry queries on the deforming body mesh, as the single-frame objective of section 4.1 needs
//! them: the closest point with its primitive (triangle, edge or vertex) for dist() in Eq. 3 and 4,
//! the inside indicator delta_i of Eq. 4, the nearest vertex (to carry g to scan points) and
//! geodesic distances (for g).
//!
//! Everything is f64 at the interface and single-threaded; queries borrow the index immutably, so
//! a native caller may split a batch over threads.

pub mod bvh;
pub mod bvh_nearest;
pub mod closest_point_triangle;
pub mod error;
pub mod feature;
pub mod geodesic;
pub mod inside;
pub mod mesh;
pub mod morton;
pub mod nearest;
pub mod nearest_batch;
pub mod nearest_vertex;
pub mod pseudo_normals;
pub mod raycast;
pub mod shapes;
pub mod surface_index;
pub mod topology;
mod triangle_packet;

pub use bvh::{Bvh, BvhOptions, BvhUpdate};
pub use bvh_nearest::{LeafCandidates, TraversalStack};
pub use closest_point_triangle::{closest_point_triangle, TriangleProjection};
pub use error::GeometryError;
pub use feature::{Feature, TriangleFeature};
pub use geodesic::{geodesic_distances, GeodesicMethod};
pub use mesh::{vertex_areas, TriMesh};
pub use morton::morton_order;
pub use nearest::ClosestPoint;
pub use nearest_vertex::{NearestVertex, VertexIndex};
pub use pseudo_normals::PseudoNormals;
pub use raycast::{RayHitPoint, RayIndex};
pub use surface_index::SurfaceIndex;
pub use topology::MeshTopology;
