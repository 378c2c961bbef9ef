//! Small scenes for the checks' own tests: a UV sphere whose triangles share vertices, and
//! separate triangles facing the default camera.

use glam::Vec3;

use crate::mesh::{Mesh, Vertex};
use crate::scene::Scene;

/// A UV sphere of radius 1 around the origin, counter-clockwise seen from outside. The
/// seam and the poles share vertices, so every interior edge joins triangles that share
/// vertex indices.
pub(crate) fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
    let point = |stack: u32, slice: u32| {
        let phi = std::f32::consts::PI * stack as f32 / stacks as f32;
        let theta = std::f32::consts::TAU * slice as f32 / slices as f32;
        [phi.sin() * theta.sin(), phi.cos(), phi.sin() * theta.cos()]
    };
    let mut mesh = Mesh::default();
    let mut add = |p: [f32; 3]| {
        mesh.vertices.push(Vertex {
            position: p,
            normal: p,
        });
    };
    add(point(0, 0));
    for stack in 1..stacks {
        for slice in 0..slices {
            add(point(stack, slice));
        }
    }
    add(point(stacks, 0));
    let south = mesh.vertices.len() as u32 - 1;
    let ring = |stack: u32, slice: u32| match stack {
        0 => 0,
        s if s == stacks => south,
        s => 1 + (s - 1) * slices + slice % slices,
    };
    let mut triangles = Vec::new();
    for stack in 0..stacks {
        for slice in 0..slices {
            let quad = [
                ring(stack, slice),
                ring(stack + 1, slice),
                ring(stack + 1, slice + 1),
                ring(stack, slice + 1),
            ];
            triangles.push([quad[0], quad[1], quad[2]]);
            triangles.push([quad[0], quad[2], quad[3]]);
        }
    }
    for [a, b, c] in triangles {
        if a == b || b == c || c == a {
            continue; // the degenerate half of a pole quad
        }
        let p = |i: u32| Vec3::from(mesh.vertices[i as usize].position);
        let outward = (p(b) - p(a)).cross(p(c) - p(a)).dot(p(a) + p(b) + p(c)) > 0.0;
        mesh.indices
            .extend(if outward { [a, b, c] } else { [a, c, b] });
    }
    mesh
}

/// A triangle at z = 0 facing the default camera, counter-clockwise, about 37 pixels
/// across at 64 × 64.
pub(crate) const BIG_TRIANGLE: [[f32; 3]; 3] =
    [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];

/// One mesh of separate triangles (no shared vertices), all with normal +z.
pub(crate) fn triangles_scene(triangles: &[[[f32; 3]; 3]]) -> Scene {
    let vertices = (triangles.iter().flatten())
        .map(|&position| Vertex {
            position,
            normal: [0.0, 0.0, 1.0],
        })
        .collect();
    let indices = (0..3 * triangles.len() as u32).collect();
    Scene::new(Mesh { vertices, indices })
}
