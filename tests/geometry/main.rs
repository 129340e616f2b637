//! Native tests of the geometry queries (closest point, inside indicator, BVH, nearest vertex,
//! geodesics) against parry3d, brute force and shapes with known geometry.
#![cfg(not(target_arch = "wasm32"))]

mod common;
mod geodesic;
mod inside;
mod nearest;
mod nearest_vertex;
mod parry_reference;
mod triangle;
