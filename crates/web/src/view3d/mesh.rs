//! The view's geometry as plain vertex lists: the static scene, and per frame the end-effector,
//! every cone spec and its detectable sphere.
//!
//! Every list is non-indexed: triangle lists (three vertices a triangle) and line lists (two
//! vertices a segment). Colours are straight (not premultiplied) RGBA in `0..=1`, sRGB-encoded
//! like the scene's `Rgb` colours; the renderer decodes them when its target is an sRGB format.

use glam::Vec3;
use siams_env::TaskEnv;
use siams_env::arm::{WORKSPACE_MAX, WORKSPACE_MIN};
use siams_render::{Rgb, Scene, Surface, shade};
use siams_spec::{Anchor, ConeSpec, Pose, SpatialAnchor, SymbolSpec};

/// One vertex as the shaders read it: 28 bytes, position then colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// World position (m).
    pub position: [f32; 3],
    /// Straight RGBA in `0..=1`.
    pub colour: [f32; 4],
}

/// The size of one [`Vertex`] in bytes (the vertex buffers' stride).
pub const VERTEX_SIZE: usize = core::mem::size_of::<Vertex>();

/// Segments of a cone's base circle (and of the next symbol's sphere ring).
pub const CIRCLE_SEGMENTS: usize = 24;
/// Lines from a cone's apex to its base circle.
pub const CONE_SPOKES: usize = 8;
/// A sphere's stacks (latitude bands).
pub const SPHERE_STACKS: usize = 8;
/// A sphere's slices (longitude bands).
pub const SPHERE_SLICES: usize = 12;
/// Line vertices of one cone: base circle, spokes and the axis from apex to base centre.
pub const CONE_LINE_VERTICES: usize = 2 * (CIRCLE_SEGMENTS + CONE_SPOKES + 1);
/// Extra line vertices around the next symbol's sphere (a ring about the cone's axis).
pub const HIGHLIGHT_LINE_VERTICES: usize = 2 * CIRCLE_SEGMENTS;
/// Triangle vertices of one sphere: one triangle per slice in the two polar stacks, two in
/// every other stack.
pub const SPHERE_VERTICES: usize = 3 * SPHERE_SLICES * (2 + 2 * (SPHERE_STACKS - 2));
/// Triangle vertices of a box (six faces of two triangles).
pub const BOX_VERTICES: usize = 36;
/// Line vertices of the arm's workspace box (twelve edges).
pub const WORKSPACE_LINE_VERTICES: usize = 24;

/// The end-effector's colour (the arm world's marker yellow).
pub const END_EFFECTOR: Rgb = [240, 200, 40];
/// The end-effector box's half size (m).
pub const END_EFFECTOR_HALF: f32 = 0.03;
/// A textured quad's colour when its texture is missing or empty.
pub const TEXTURE_FALLBACK: Rgb = [128, 128, 128];
/// The workspace box's colour and opacity.
pub const WORKSPACE: [f32; 4] = [0.25, 0.25, 0.3, 0.35];
/// A sphere's opacity; the next symbol's sphere gets [`HIGHLIGHT_ALPHA`].
pub const SPHERE_ALPHA: f32 = 0.3;
/// The next symbol's sphere's opacity.
pub const HIGHLIGHT_ALPHA: f32 = 0.6;
/// The colours of the propositions' cones and spheres, by binding index (cycled): the top
/// view's palette.
pub const PALETTE: [Rgb; 6] = siams_env::view::AREA_COLOURS;

/// Vertex lists for the three pipelines.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Opaque triangles, depth-written.
    pub solid: Vec<Vertex>,
    /// Translucent triangles (the spheres), drawn after the solid ones without depth writes.
    pub translucent: Vec<Vertex>,
    /// Line segments (cones, rings, the workspace box), alpha-blended.
    pub lines: Vec<Vertex>,
}

impl Mesh {
    /// Appends `other`'s vertices.
    pub fn append(&mut self, other: &Mesh) {
        self.solid.extend_from_slice(&other.solid);
        self.translucent.extend_from_slice(&other.translucent);
        self.lines.extend_from_slice(&other.lines);
    }

    /// Every vertex, of all three lists.
    pub fn vertices(&self) -> impl Iterator<Item = &Vertex> {
        self.solid
            .iter()
            .chain(&self.translucent)
            .chain(&self.lines)
    }
}

/// `vertices` as little-endian bytes, [`VERTEX_SIZE`] per vertex (what the GPU buffers hold;
/// wasm32 is little-endian).
pub fn to_bytes(vertices: &[Vertex]) -> Vec<u8> {
    let mut out = Vec::with_capacity(vertices.len() * VERTEX_SIZE);
    for v in vertices {
        for x in v.position.iter().chain(&v.colour) {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

/// An `Rgb` and opacity as straight RGBA in `0..=1`.
pub fn rgba(colour: Rgb, alpha: f32) -> [f32; 4] {
    [
        f32::from(colour[0]) / 255.0,
        f32::from(colour[1]) / 255.0,
        f32::from(colour[2]) / 255.0,
        alpha.clamp(0.0, 1.0),
    ]
}

/// The colour of binding `index`.
pub fn proposition_colour(index: usize) -> Rgb {
    PALETTE[index % PALETTE.len()]
}

/// The scene's quads as solid triangles (two per quad: corners 0-1-2 and 0-2-3, keeping the
/// quads' counter-clockwise winding), flat-shaded with [`siams_render::shade`]. A textured quad
/// takes its texture's mean colour. Degenerate or non-finite quads are skipped.
pub fn scene_mesh(scene: &Scene) -> Mesh {
    let mut mesh = Mesh::default();
    for quad in scene.quads() {
        let Some(normal) = quad.normal() else {
            continue;
        };
        if !quad.corners.iter().all(|c| c.is_finite()) {
            continue;
        }
        let base = match quad.surface {
            Surface::Flat(colour) => colour,
            Surface::Textured(id) => scene.texture(id).map_or(TEXTURE_FALLBACK, |t| {
                mean_colour(&t.texels).unwrap_or(TEXTURE_FALLBACK)
            }),
        };
        let colour = rgba(shade(base, normal), 1.0);
        push_quad(&mut mesh.solid, quad.corners, colour);
    }
    mesh
}

/// What stays the same while the world does: the scene, plus the workspace box's edges for
/// the arm world.
pub fn static_mesh(env: &TaskEnv) -> Mesh {
    let mut mesh = scene_mesh(env.world().scene());
    if env.world().name() == "arm" {
        push_box_edges(&mut mesh.lines, WORKSPACE_MIN, WORKSPACE_MAX, WORKSPACE);
    }
    mesh
}

/// What changes as the agent moves and specs are dragged: the end-effector as a small yellow
/// box, and for every cone binding (others are skipped) its cone as lines and its detectable
/// sphere as translucent triangles in the proposition's colour; the next symbol's sphere is
/// more opaque and ringed.
pub fn dynamic_mesh(env: &TaskEnv) -> Mesh {
    let mut mesh = Mesh::default();
    if let Pose::Spatial { position } = env.world().pose()
        && position.is_finite()
    {
        push_box(
            &mut mesh.solid,
            position,
            Vec3::splat(END_EFFECTOR_HALF),
            END_EFFECTOR,
        );
    }
    let next = env
        .next_symbol()
        .and_then(|i| env.propositions().get(i).copied());
    for (index, binding) in env.bindings().iter().enumerate() {
        let (Anchor::Spatial(anchor), SymbolSpec::Cone(spec)) = (&binding.anchor, &binding.spec)
        else {
            continue;
        };
        let highlighted = next == Some(binding.prop);
        push_cone(
            &mut mesh,
            anchor,
            spec,
            proposition_colour(index),
            highlighted,
        );
    }
    mesh
}

/// An orthonormal frame `(axis, reference, binormal)` of the anchor (θ = 0 along reference,
/// θ = 90° along binormal = axis × reference), or `None` for a degenerate anchor.
pub fn frame(anchor: &SpatialAnchor) -> Option<(Vec3, Vec3, Vec3)> {
    let axis = anchor.axis.try_normalize()?;
    let reference = (anchor.reference - axis * axis.dot(anchor.reference)).try_normalize()?;
    anchor
        .centre
        .is_finite()
        .then(|| (axis, reference, axis.cross(reference)))
}

fn push_cone(
    mesh: &mut Mesh,
    anchor: &SpatialAnchor,
    spec: &ConeSpec,
    colour: Rgb,
    highlighted: bool,
) {
    let Some((axis, reference, binormal)) = frame(anchor) else {
        return;
    };
    let centre = spec.centre(anchor);
    if !centre.is_finite() || !spec.d.is_finite() || !spec.r_c.is_finite() {
        return;
    }
    let apex = anchor.centre;
    let base = apex + axis * spec.d;
    let line = rgba(colour, 0.9);
    let circle = |k: usize, radius: f32| {
        let angle = core::f32::consts::TAU * k as f32 / CIRCLE_SEGMENTS as f32;
        let (s, c) = angle.sin_cos();
        base + (reference * c + binormal * s) * radius
    };
    for k in 0..CIRCLE_SEGMENTS {
        push_line(
            &mut mesh.lines,
            circle(k, spec.r_c),
            circle(k + 1, spec.r_c),
            line,
        );
    }
    for k in 0..CONE_SPOKES {
        let point = circle(k * CIRCLE_SEGMENTS / CONE_SPOKES, spec.r_c);
        push_line(&mut mesh.lines, apex, point, line);
    }
    push_line(&mut mesh.lines, apex, base, line);

    let r_d = if spec.r_d.is_finite() {
        spec.r_d.max(0.0)
    } else {
        0.0
    };
    let (shade_colour, alpha) = if highlighted {
        (lighten(colour), HIGHLIGHT_ALPHA)
    } else {
        (colour, SPHERE_ALPHA)
    };
    push_sphere(&mut mesh.translucent, centre, r_d, shade_colour, alpha);
    if highlighted {
        // A ring about the axis through the sphere's centre, just outside it.
        let ring = rgba(lighten(colour), 1.0);
        let radius = r_d * 1.05;
        let point = |k: usize| {
            let angle = core::f32::consts::TAU * k as f32 / CIRCLE_SEGMENTS as f32;
            let (s, c) = angle.sin_cos();
            centre + (reference * c + binormal * s) * radius
        };
        for k in 0..CIRCLE_SEGMENTS {
            push_line(&mut mesh.lines, point(k), point(k + 1), ring);
        }
    }
}

/// Halfway to white.
fn lighten(colour: Rgb) -> Rgb {
    colour.map(|c| c + (255 - c) / 2)
}

fn mean_colour(texels: &[Rgb]) -> Option<Rgb> {
    if texels.is_empty() {
        return None;
    }
    let mut sum = [0u64; 3];
    for t in texels {
        for (s, &c) in sum.iter_mut().zip(t) {
            *s += u64::from(c);
        }
    }
    let n = texels.len() as u64;
    Some(sum.map(|s| u8::try_from(s / n).unwrap_or(u8::MAX)))
}

fn push_quad(out: &mut Vec<Vertex>, [a, b, c, d]: [Vec3; 4], colour: [f32; 4]) {
    for p in [a, b, c, a, c, d] {
        out.push(Vertex {
            position: p.to_array(),
            colour,
        });
    }
}

fn push_line(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, colour: [f32; 4]) {
    for p in [a, b] {
        out.push(Vertex {
            position: p.to_array(),
            colour,
        });
    }
}

fn push_triangle(out: &mut Vec<Vertex>, [a, b, c]: [Vec3; 3], colour: Rgb, alpha: f32) {
    let normal = (b - a).cross(c - a).normalize_or(Vec3::Z);
    let colour = rgba(shade(colour, normal), alpha);
    for p in [a, b, c] {
        out.push(Vertex {
            position: p.to_array(),
            colour,
        });
    }
}

/// An axis-aligned box of six outward, counter-clockwise, flat-shaded faces.
fn push_box(out: &mut Vec<Vertex>, centre: Vec3, half: Vec3, colour: Rgb) {
    let mut scene = Scene::new([0; 3]);
    scene.add_box(centre, half, 0.0, colour);
    out.extend(scene_mesh(&scene).solid);
}

fn push_box_edges(out: &mut Vec<Vertex>, lo: Vec3, hi: Vec3, colour: [f32; 4]) {
    let corner = |i: usize| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    for i in 0..8 {
        for bit in [1, 2, 4] {
            if i & bit == 0 {
                push_line(out, corner(i), corner(i | bit), colour);
            }
        }
    }
}

/// A UV sphere, counter-clockwise seen from outside, flat-shaded per triangle.
fn push_sphere(out: &mut Vec<Vertex>, centre: Vec3, radius: f32, colour: Rgb, alpha: f32) {
    let point = |stack: usize, slice: usize| {
        let polar = core::f32::consts::PI * stack as f32 / SPHERE_STACKS as f32;
        let azimuth = core::f32::consts::TAU * slice as f32 / SPHERE_SLICES as f32;
        let (sp, cp) = polar.sin_cos();
        let (sa, ca) = azimuth.sin_cos();
        centre + Vec3::new(sp * ca, sp * sa, cp) * radius
    };
    for stack in 0..SPHERE_STACKS {
        for slice in 0..SPHERE_SLICES {
            let (a, b) = (point(stack, slice), point(stack, slice + 1));
            let (c, d) = (point(stack + 1, slice), point(stack + 1, slice + 1));
            // a b on the upper ring, c d below; outward winding is a → c → d.
            if stack != 0 {
                push_triangle(out, [a, c, b], colour, alpha);
            }
            if stack != SPHERE_STACKS - 1 {
                push_triangle(out, [b, c, d], colour, alpha);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view3d::tests::arm_env;

    fn in_unit_range(v: &Vertex) -> bool {
        v.colour.iter().all(|c| (0.0..=1.0).contains(c)) && v.position.iter().all(|p| p.is_finite())
    }

    #[test]
    fn the_scene_becomes_two_triangles_a_quad() {
        let env = arm_env();
        let scene = env.world().scene();
        let mesh = scene_mesh(scene);
        assert_eq!(mesh.solid.len(), 6 * scene.quad_count());
        assert!(mesh.translucent.is_empty() && mesh.lines.is_empty());
        assert!(mesh.vertices().all(in_unit_range));
        assert!(mesh.solid.iter().all(|v| v.colour[3] == 1.0));
        let with_box = static_mesh(&env);
        assert_eq!(with_box.lines.len(), WORKSPACE_LINE_VERTICES);
    }

    #[test]
    fn triangles_keep_the_quads_winding() {
        let env = arm_env();
        let scene = env.world().scene();
        let mesh = scene_mesh(scene);
        for (quad, tris) in scene.quads().iter().zip(mesh.solid.chunks(6)) {
            let n = quad.normal().unwrap();
            for t in tris.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|i| Vec3::from(t[i].position));
                assert!((b - a).cross(c - a).dot(n) > 0.0);
            }
        }
    }

    #[test]
    fn the_dynamic_mesh_has_a_box_and_one_cone_and_sphere_per_proposition() {
        let env = arm_env();
        let cones = env.bindings().len();
        assert_eq!(cones, 3);
        let mesh = dynamic_mesh(&env);
        assert_eq!(mesh.solid.len(), BOX_VERTICES);
        assert_eq!(mesh.translucent.len(), cones * SPHERE_VERTICES);
        let highlighted = usize::from(env.next_symbol().is_some());
        assert_eq!(
            mesh.lines.len(),
            cones * CONE_LINE_VERTICES + highlighted * HIGHLIGHT_LINE_VERTICES
        );
        assert!(mesh.vertices().all(in_unit_range));
        // The end-effector box is yellow and sits around the end-effector.
        let Pose::Spatial { position } = env.world().pose() else {
            unreachable!("the arm's pose is spatial")
        };
        for v in &mesh.solid {
            assert!((Vec3::from(v.position) - position).abs().max_element() <= 0.0301);
            assert!(v.colour[0] > v.colour[2] && v.colour[1] > v.colour[2]);
        }
    }

    #[test]
    fn spheres_are_closed_and_on_their_radius() {
        let mut out = Vec::new();
        let centre = Vec3::new(1.0, 2.0, 3.0);
        push_sphere(&mut out, centre, 0.5, [200, 0, 0], 0.3);
        assert_eq!(out.len(), SPHERE_VERTICES);
        for t in out.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|i| Vec3::from(t[i].position));
            for p in [a, b, c] {
                assert!(((p - centre).length() - 0.5).abs() < 1e-5);
            }
            // Outward winding.
            let mid = (a + b + c) / 3.0 - centre;
            assert!((b - a).cross(c - a).dot(mid) > 0.0);
        }
    }

    #[test]
    fn next_symbols_sphere_is_highlighted() {
        let env = arm_env();
        let next = env.next_symbol().expect("the arm task has a next symbol");
        let mesh = dynamic_mesh(&env);
        let alphas: Vec<f32> = mesh
            .translucent
            .chunks(SPHERE_VERTICES)
            .map(|s| s[0].colour[3])
            .collect();
        for (i, alpha) in alphas.iter().enumerate() {
            let expected = if i == next {
                HIGHLIGHT_ALPHA
            } else {
                SPHERE_ALPHA
            };
            assert_eq!(*alpha, expected, "binding {i}");
        }
    }

    #[test]
    fn bytes_are_28_per_vertex() {
        let v = Vertex {
            position: [1.0, 2.0, 3.0],
            colour: [0.5; 4],
        };
        let bytes = to_bytes(&[v, v]);
        assert_eq!(VERTEX_SIZE, 28);
        assert_eq!(bytes.len(), 56);
        assert_eq!(&bytes[4..8], &2.0f32.to_le_bytes());
    }
}
