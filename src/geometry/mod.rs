//! Part geometry: loading (STL, OBJ, STEP), the indexed mesh, its BVH and the exact,
//! allocation-free queries the servo uses; the part's pose on the CMM table.

pub mod bvh;
mod edges;
pub mod error;
pub mod info;
pub mod load;
pub mod mesh;
mod mesh_builder;
pub mod obj;
mod parallel;
pub mod part;
pub mod pose;
pub mod query;
pub mod shapes;
pub mod step;
pub mod stl;
pub mod stl_write;
pub mod units;
mod vertex_table;

pub use mesh::{Aabb, Mesh};
pub use units::Units;
