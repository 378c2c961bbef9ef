//! The oracle's depth buffer and the classification of every pixel: which triangle wins,
//! which triangles are connected, and where a sub-pixel difference could change the colour.

use std::collections::HashSet;

use glam::DVec3;

use super::raster::{pixel_centre, Screen, ScreenTriangle};
use super::{PixelClass, BACKGROUND, COVERAGE_TIE_PX, DEPTH_TIE};

/// `NO_WINNER` in `Visibility::winner`: the clear value.
pub(super) const NO_WINNER: u32 = u32::MAX;

/// The depth buffer and, per pixel, the index into the screen triangles that won.
pub(super) struct Visibility {
    pub(super) depth: Vec<f64>,
    pub(super) winner: Vec<u32>,
}

pub(super) fn resolve_visibility(triangles: &[ScreenTriangle], screen: Screen) -> Visibility {
    let mut visibility = Visibility {
        depth: vec![1.0; screen.pixel_count()],
        winner: vec![NO_WINNER; screen.pixel_count()],
    };
    for (s, triangle) in triangles.iter().enumerate() {
        for (x, y) in triangle.pixels(0.0, screen) {
            let b = triangle.barycentrics(pixel_centre(x, y));
            if b.iter().any(|&bi| bi < 0.0) {
                continue;
            }
            let depth = triangle.depth_at(b);
            let i = screen.index(x, y);
            if (0.0..=1.0).contains(&depth) && depth < visibility.depth[i] {
                visibility.depth[i] = depth;
                visibility.winner[i] = s as u32;
            }
        }
    }
    visibility
}

/// Which mesh triangles are connected (see [`PixelClass`]): their attributes join up.
pub(super) struct Connectivity<'a> {
    pub(super) indices: &'a [u32],
    pub(super) edges: HashSet<(u32, u32)>,
    /// Per triangle, its face normal when colour only joins up between coplanar triangles.
    pub(super) facets: Option<Vec<DVec3>>,
}

impl<'a> Connectivity<'a> {
    pub(super) fn new(indices: &'a [u32], facets: Option<Vec<DVec3>>) -> Self {
        let edges = (indices.chunks_exact(3))
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        Self {
            indices,
            edges,
            facets,
        }
    }

    fn coplanar(&self, a: u32, b: u32) -> bool {
        self.facets.as_ref().is_none_or(|facets| {
            let (na, nb) = (facets[a as usize], facets[b as usize]);
            na.dot(nb) > 1.0 - 1e-9
        })
    }

    fn corners(&self, triangle: u32) -> &[u32] {
        &self.indices[3 * triangle as usize..3 * triangle as usize + 3]
    }

    /// Whether triangles `a` and `b` share an edge: two vertex indices, so that the
    /// rasterizer snaps both to the same positions and covers each centre along it once.
    fn share_an_edge(&self, a: u32, b: u32) -> bool {
        let shared = (self.corners(a).iter())
            .filter(|u| self.corners(b).contains(u))
            .count();
        shared >= 2
    }

    fn connected(&self, a: u32, b: u32) -> bool {
        self.coplanar(a, b)
            && (self.corners(a).iter()).any(|&u| {
                (self.corners(b).iter())
                    .any(|&v| u == v || self.edges.contains(&(u.min(v), u.max(v))))
            })
    }

    /// Whether the colour may jump between pixels showing `a` and `b` (ids or
    /// [`BACKGROUND`]).
    pub(super) fn discontinuous(&self, a: u32, b: u32) -> bool {
        a != b && (a == BACKGROUND || b == BACKGROUND || !self.connected(a, b))
    }
}

/// Where a sub-pixel difference in rasterization could change which surface a pixel shows.
pub(super) struct Ties {
    /// A triangle unrelated to the winner covers, or almost covers, the centre at almost the
    /// winning depth or nearer.
    near: Vec<bool>,
    /// The winner covers the centre by less than [`COVERAGE_TIE_PX`]: whatever lies beyond
    /// that edge could win instead (it matters where the pixel is at a discontinuity, or
    /// where no `shared_edge` covers the centre).
    pub(super) barely_covered: Vec<bool>,
    /// A triangle that shares an edge with the winner (two vertex indices) covers, or almost
    /// covers, the centre. Where none does, a barely covered centre's edge is shared with
    /// nothing, and what lies beyond it may show instead — a gap between triangles that share
    /// only a vertex, too thin to hold a neighbour's centre, or another triangle's edge that
    /// only lies on the same line on screen (each snapped to the rasterizer's sub-pixel grid
    /// on its own) — so the centre can be left uncovered even where all eight neighbours are
    /// covered.
    shared_edge: Vec<bool>,
}

/// Second rasterization pass: finds the [`Ties`].
pub(super) fn find_near_ties(
    triangles: &[ScreenTriangle],
    visibility: &Visibility,
    triangle_ids: &[u32],
    connectivity: &Connectivity,
    screen: Screen,
) -> Ties {
    let mut near = vec![false; screen.pixel_count()];
    // A triangle that shares an edge with the winner covers the centre (or nearly).
    let mut shared_edge = vec![false; screen.pixel_count()];
    for triangle in triangles {
        for (x, y) in triangle.pixels(COVERAGE_TIE_PX, screen) {
            let i = screen.index(x, y);
            let winner = triangle_ids[i];
            if winner != BACKGROUND
                && winner != triangle.id
                && !shared_edge[i]
                && connectivity.share_an_edge(triangle.id, winner)
            {
                let b = triangle.barycentrics(pixel_centre(x, y));
                shared_edge[i] = triangle.inside_distance(b) >= -COVERAGE_TIE_PX;
            }
            if !connectivity.discontinuous(triangle.id, winner) {
                continue;
            }
            if near[i] {
                continue;
            }
            let b = triangle.barycentrics(pixel_centre(x, y));
            if triangle.inside_distance(b) >= -COVERAGE_TIE_PX
                && triangle.depth_at(b) < visibility.depth[i] + DEPTH_TIE
            {
                near[i] = true;
            }
        }
    }
    let barely_covered = (0..screen.pixel_count())
        .map(|i| {
            let winner = triangles.get(visibility.winner[i] as usize);
            winner.is_some_and(|triangle| {
                let (x, y) = (i as u32 % screen.width, i as u32 / screen.width);
                triangle.inside_distance(triangle.barycentrics(pixel_centre(x, y)))
                    < COVERAGE_TIE_PX
            })
        })
        .collect();
    Ties {
        near,
        barely_covered,
        shared_edge,
    }
}

/// [`PixelClass`] of every pixel, row-major.
pub(super) fn classify(
    triangle_ids: &[u32],
    ties: &Ties,
    connectivity: &Connectivity,
    screen: Screen,
) -> Vec<PixelClass> {
    let mut classes = Vec::with_capacity(screen.pixel_count());
    for y in 0..screen.height {
        for x in 0..screen.width {
            let i = screen.index(x, y);
            let id = triangle_ids[i];
            let mut neighbours = (y.saturating_sub(1)..(y + 2).min(screen.height)).flat_map(|ny| {
                (x.saturating_sub(1)..(x + 2).min(screen.width)).map(move |nx| (nx, ny))
            });
            let edge = neighbours
                .any(|(nx, ny)| connectivity.discontinuous(id, triangle_ids[screen.index(nx, ny)]));
            classes.push(match () {
                _ if ties.near[i] || (ties.barely_covered[i] && (edge || !ties.shared_edge[i])) => {
                    PixelClass::Tie
                }
                _ if edge => PixelClass::Edge,
                _ => PixelClass::Interior,
            });
        }
    }
    classes
}
