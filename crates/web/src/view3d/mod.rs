//! The page's 3D view of the arm inspection world: an orbit camera, the geometry to draw, and
//! picking / dragging of the cones' detectable spheres — plain Rust, tested natively — plus,
//! in wasm only, the wgpu renderer (`gpu`: WebGPU, falling back to WebGL2) that the page
//! drives from `web/view3d.js`.
//!
//! - [`camera`]: [`OrbitCamera`], its matrices (right-handed, z up, depth `0..1`) and the
//!   cursor's [`ray`](OrbitCamera::ray).
//! - [`mesh`]: the scene's quads as flat-shaded triangles, the end-effector as a yellow box,
//!   every cone as lines and its detectable sphere as translucent triangles in the
//!   proposition's colour, the next symbol's sphere highlighted.
//! - [`drag`]: [`pick`] (which sphere the cursor is on) and [`drag_spec`] (the spec a dragged
//!   sphere asks for, [`DragMode::Around`] the axis or [`DragMode::Along`] it, clamped to the
//!   ranges). The view never changes the environment: the page applies the spec.
//!
//! ```
//! use siams_env::{ObsMode, Scenario, TaskEnv};
//! use siams_web::view3d::{DragMode, OrbitCamera, drag_spec, dynamic_mesh, pick};
//!
//! let env = TaskEnv::new(Scenario::Arm, ObsMode::State).unwrap();
//! let camera = OrbitCamera::arm();
//! let mesh = dynamic_mesh(&env);
//! assert_eq!(mesh.translucent.len(), 3 * siams_web::view3d::mesh::SPHERE_VERTICES);
//! // The sky above the scene holds no sphere.
//! assert_eq!(pick(&env, &camera, 400.0, 2.0, 800.0, 600.0), None);
//! let spec = drag_spec(&env, 0, &camera, 300.0, 250.0, 800.0, 600.0, DragMode::Along);
//! assert!(spec.is_some_and(|s| (0.2..=0.6).contains(&s.d)));
//! ```

pub mod camera;
pub mod drag;
#[cfg(target_arch = "wasm32")]
pub mod gpu;
pub mod mesh;

pub use camera::OrbitCamera;
pub use drag::{DragMode, drag_spec, pick};
pub use mesh::{Mesh, Vertex, dynamic_mesh, scene_mesh, static_mesh};

#[cfg(test)]
pub(crate) mod tests {
    use siams_env::{ObsMode, Scenario, TaskEnv};

    /// The arm world with the arm scenario's three propositions, as the page builds it.
    pub(crate) fn arm_env() -> TaskEnv {
        TaskEnv::new(Scenario::Arm, ObsMode::State).unwrap()
    }
}
