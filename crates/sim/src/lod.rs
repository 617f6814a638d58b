//! Level of detail for rendering: fewer triangles in the visual meshes of a renderer's own model
//! copy.
//!
//! A frame's cost on a software rasteriser is its triangles, not its pixels: LIBERO's scenes
//! carry hundreds of thousands of them in visual meshes (a kitchen backdrop, a stove, a pot, each
//! Panda link) that an image of a few hundred pixels cannot resolve. [`MeshDetail`] names how far
//! the meshes a camera sees are simplified, as a geometric tolerance in metres: every simplified
//! surface stays within that distance of the original (meshoptimizer's quadric error, with the
//! texture coordinates weighed in and texture seams kept, so textures stay where they are; each
//! simplified face keeps the asset's normals of its own side).
//!
//! Only the copy of the model a [`crate::Renderer`] makes for its GL context is changed, and only
//! after compilation: physics, contacts and inertias use the simulation's model, which is never
//! touched. A mesh's vertices stay as they are; its face list is replaced by the simplified one
//! (a prefix of the same arrays) and its face count lowered. Simplified faces are cached per
//! process, keyed by the mesh's contents, so a scene is simplified once however many renderers
//! are made for it.

// Reading and rewriting the compiled model's mesh arrays goes through MuJoCo's raw pointers;
// every access is bounded by the counts MuJoCo stores beside them.
#![allow(unsafe_code)]

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Arc, Mutex, OnceLock};

use meshopt::{SimplifyOptions, SimplifyVertex};
use mujoco_rs::prelude::MjModel;

/// How detailed the rendered meshes are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum MeshDetail {
    /// The meshes as the assets have them (LIBERO's look, exactly).
    Full,
    /// Simplified within 0.5 mm.
    Fine,
    /// Simplified within 1 mm: the default, whose images stay within 1.5/255 mean absolute
    /// difference of the full-detail render at 224² (`cerebra bench render`).
    #[default]
    Balanced,
    /// Simplified within 2 mm.
    Coarse,
}

impl MeshDetail {
    /// Every level, from the most detailed.
    pub const ALL: [MeshDetail; 4] = [
        MeshDetail::Full,
        MeshDetail::Fine,
        MeshDetail::Balanced,
        MeshDetail::Coarse,
    ];

    /// The level's name, as command lines take it and results record it.
    pub fn name(self) -> &'static str {
        match self {
            MeshDetail::Full => "full",
            MeshDetail::Fine => "fine",
            MeshDetail::Balanced => "balanced",
            MeshDetail::Coarse => "coarse",
        }
    }

    /// The level called `name` (see [`MeshDetail::name`]).
    pub fn parse(name: &str) -> Option<MeshDetail> {
        MeshDetail::ALL.into_iter().find(|d| d.name() == name)
    }

    /// How far a simplified surface may stray from the original, in metres; `None` for
    /// [`MeshDetail::Full`].
    pub fn tolerance(self) -> Option<f32> {
        match self {
            MeshDetail::Full => None,
            MeshDetail::Fine => Some(0.0005),
            MeshDetail::Balanced => Some(0.001),
            MeshDetail::Coarse => Some(0.002),
        }
    }
}

impl std::fmt::Display for MeshDetail {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Triangles a renderer draws, before and after simplification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MeshCounts {
    /// Triangles of the meshes drawn (geoms outside group 0), as the assets have them.
    pub full: usize,
    /// The same meshes' triangles at the renderer's [`MeshDetail`].
    pub drawn: usize,
}

/// Meshes smaller than this are left alone: simplifying them saves nothing.
const MIN_FACES: usize = 64;

/// Attribute weights against position error (metres). A vertex's mean normal turned by 0.01
/// (about 0.6°) counts as 3 mm, so smooth shading keeps its gradients (chosen with `cerebra
/// bench render`: at a thirtieth of it the kitchen backdrop's shading drifts visibly); a texture
/// coordinate off by 1 % of the image counts as 1 mm.
const NORMAL_WEIGHT: f32 = 0.3;
const TEXCOORD_WEIGHT: f32 = 0.1;

/// The side of the cells in which one vertex stays where it is (metres); see [`grid_locks`].
/// 1.5 cm was chosen with `cerebra bench render`: at 5 cm a living room's table top is lit
/// visibly differently (mean absolute difference 1.3 at the finest level), at 1 cm little more is
/// gained.
const LOCK_CELL: f32 = 0.015;

/// One simplified face: the (vertex, normal, texcoord) index triples of its three corners,
/// relative to the mesh's own arrays.
type Face = [[i32; 3]; 3];

type Cache = Mutex<HashMap<(u64, MeshDetail), Arc<Vec<Face>>>>;

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Simplifies the drawn meshes of `model` (a renderer's own copy) to `detail`.
pub(crate) fn reduce(model: &mut MjModel, detail: MeshDetail) -> MeshCounts {
    let drawn = drawn_meshes(model);
    let mut counts = MeshCounts::default();
    for (mesh, &is_drawn) in drawn.iter().enumerate() {
        if !is_drawn {
            continue;
        }
        let count = face_count(model, mesh);
        counts.full += count;
        counts.drawn += match detail.tolerance() {
            Some(tol) if count >= MIN_FACES => {
                let faces = mesh_faces(model, mesh);
                match simplified(model, mesh, &faces, detail, tol) {
                    Some(s) if s.len() < count => {
                        write_faces(model, mesh, &s);
                        s.len()
                    }
                    _ => count,
                }
            }
            _ => count,
        };
    }
    counts
}

/// Which meshes a renderer draws: those of mesh geoms outside group 0 (the collision group,
/// which the renderer hides).
fn drawn_meshes(model: &MjModel) -> Vec<bool> {
    let f = model.ffi();
    let mut drawn = vec![false; f.nmesh.max(0) as usize];
    for g in 0..f.ngeom.max(0) as usize {
        // SAFETY: geom_type, geom_group and geom_dataid hold ngeom entries each.
        let (ty, group, data) = unsafe {
            (
                *f.geom_type.add(g),
                *f.geom_group.add(g),
                *f.geom_dataid.add(g),
            )
        };
        let is_mesh = ty == mujoco_rs::prelude::MjtGeom::mjGEOM_MESH as i32;
        if is_mesh && group != 0 && data >= 0 && (data as usize) < drawn.len() {
            drawn[data as usize] = true;
        }
    }
    drawn
}

/// How many faces `mesh` has.
fn face_count(model: &MjModel, mesh: usize) -> usize {
    // SAFETY: mesh_facenum holds nmesh entries; `mesh` comes from drawn_meshes, below nmesh.
    let n = unsafe { *model.ffi().mesh_facenum.add(mesh) };
    n.max(0) as usize
}

/// The faces of `mesh`, as (vertex, normal, texcoord) triples relative to its own arrays
/// (texcoord −1 when it has none).
fn mesh_faces(model: &MjModel, mesh: usize) -> Vec<Face> {
    let f = model.ffi();
    // SAFETY: the mesh_* per-mesh arrays hold nmesh entries; mesh_face, mesh_facenormal and
    // mesh_facetexcoord hold 3·nmeshface entries, and a mesh's faces lie at
    // faceadr..faceadr+facenum.
    unsafe {
        let adr = *f.mesh_faceadr.add(mesh) as usize;
        let num = *f.mesh_facenum.add(mesh) as usize;
        let textured = *f.mesh_texcoordadr.add(mesh) >= 0;
        (0..num)
            .map(|k| {
                let mut face = [[0i32; 3]; 3];
                for (c, corner) in face.iter_mut().enumerate() {
                    let i = 3 * (adr + k) + c;
                    *corner = [
                        *f.mesh_face.add(i),
                        *f.mesh_facenormal.add(i),
                        if textured {
                            *f.mesh_facetexcoord.add(i)
                        } else {
                            -1
                        },
                    ];
                }
                face
            })
            .collect()
    }
}

fn write_faces(model: &mut MjModel, mesh: usize, faces: &[Face]) {
    // SAFETY: as in mesh_faces; `faces` is no longer than the mesh's face count (checked by
    // the caller), so every write stays inside the mesh's own face range.
    unsafe {
        let f = model.ffi_mut();
        let adr = *f.mesh_faceadr.add(mesh) as usize;
        let textured = *f.mesh_texcoordadr.add(mesh) >= 0;
        for (k, face) in faces.iter().enumerate() {
            for (c, corner) in face.iter().enumerate() {
                let i = 3 * (adr + k) + c;
                *f.mesh_face.add(i) = corner[0];
                *f.mesh_facenormal.add(i) = corner[1];
                if textured {
                    *f.mesh_facetexcoord.add(i) = corner[2];
                }
            }
        }
        *f.mesh_facenum.add(mesh) = faces.len() as i32;
    }
}

/// The simplified faces of `mesh`, from the cache or made now.
fn simplified(
    model: &MjModel,
    mesh: usize,
    faces: &[Face],
    detail: MeshDetail,
    tol: f32,
) -> Option<Arc<Vec<Face>>> {
    let f = model.ffi();
    // SAFETY: a mesh's vertices, normals and texcoords lie at their adr..adr+num ranges of
    // mesh_vert (3 floats each), mesh_normal (3) and mesh_texcoord (2).
    let (vert, normal, texcoord) = unsafe {
        let slice = |p: *mut f32, adr: i32, num: i32, width: usize| -> &[f32] {
            if p.is_null() || adr < 0 || num <= 0 {
                return &[];
            }
            std::slice::from_raw_parts(p.add(width * adr as usize), width * num as usize)
        };
        (
            slice(
                f.mesh_vert,
                *f.mesh_vertadr.add(mesh),
                *f.mesh_vertnum.add(mesh),
                3,
            ),
            slice(
                f.mesh_normal,
                *f.mesh_normaladr.add(mesh),
                *f.mesh_normalnum.add(mesh),
                3,
            ),
            slice(
                f.mesh_texcoord,
                *f.mesh_texcoordadr.add(mesh),
                *f.mesh_texcoordnum.add(mesh),
                2,
            ),
        )
    };
    let key = {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for x in vert.iter().chain(normal).chain(texcoord) {
            x.to_bits().hash(&mut h);
        }
        faces.hash(&mut h);
        (h.finish(), detail)
    };
    if let Some(hit) = cache().lock().ok()?.get(&key) {
        return Some(hit.clone());
    }
    let made = Arc::new(simplify(vert, normal, texcoord, faces, tol)?);
    cache().lock().ok()?.insert(key, made.clone());
    Some(made)
}

/// Simplifies one mesh within `tol` metres.
///
/// Corners are merged by value, not by index (MuJoCo stores many meshes as triangle soups, three
/// vertices of their own per face): one meshoptimizer vertex per position and texture
/// coordinate, so a texture seam stays two vertices, which meshoptimizer keeps together. Normals
/// are not part of a vertex: the assets split them at every crease (five per position on a Panda
/// link), which would leave nothing to merge. Each corner of a simplified face takes, of the
/// normals its vertex had, the one nearest the face's own normal, so flat sides stay flat and
/// smooth ones smooth.
fn simplify(
    vert: &[f32],
    normal: &[f32],
    texcoord: &[f32],
    faces: &[Face],
    tol: f32,
) -> Option<Vec<Face>> {
    let get = |a: &[f32], i: i32, width: usize| -> Option<Vec<f32>> {
        let i = usize::try_from(i).ok()?;
        a.get(width * i..width * (i + 1)).map(<[f32]>::to_vec)
    };
    // Per merged vertex: its (vertex, texcoord) indices and the normal indices of its corners.
    let mut corners: Vec<([i32; 3], Vec<i32>)> = Vec::new();
    let mut index_of: HashMap<[u32; 5], u32> = HashMap::new();
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut texcoords: Vec<[f32; 2]> = Vec::new();
    let mut indices: Vec<u32> = Vec::with_capacity(3 * faces.len());
    for face in faces {
        for corner in face {
            let p = get(vert, corner[0], 3)?;
            let t = get(texcoord, corner[2], 2).unwrap_or_else(|| vec![0.0; 2]);
            let mut key = [0u32; 5];
            for (k, x) in key.iter_mut().zip(p.iter().chain(&t)) {
                *k = x.to_bits();
            }
            let next = corners.len() as u32;
            let id = *index_of.entry(key).or_insert(next);
            if id == next {
                positions.push([p[0], p[1], p[2]]);
                texcoords.push([t[0], t[1]]);
                corners.push((*corner, Vec::new()));
            }
            let normals = &mut corners[id as usize].1;
            if !normals.contains(&corner[1]) {
                normals.push(corner[1]);
            }
            indices.push(id);
        }
    }
    let normal_at = |i: i32| get(normal, i, 3).unwrap_or_else(|| vec![0.0; 3]);
    // Attributes: the texture coordinate and the mean of the vertex's normals.
    let mut attributes: Vec<f32> = Vec::with_capacity(5 * positions.len());
    for ((_, normals), t) in corners.iter().zip(&texcoords) {
        let mut m = [0.0f32; 3];
        for &n in normals {
            for (a, b) in m.iter_mut().zip(normal_at(n)) {
                *a += b;
            }
        }
        let len = dot(&m, &m).sqrt().max(1e-9);
        attributes.extend(m.map(|x| x / len));
        attributes.extend(t);
    }
    let weights = [
        NORMAL_WEIGHT,
        NORMAL_WEIGHT,
        NORMAL_WEIGHT,
        TEXCOORD_WEIGHT,
        TEXCOORD_WEIGHT,
    ];
    let out = meshopt::simplify_with_attributes_and_locks_decoder(
        &indices,
        &positions,
        &attributes,
        &weights,
        weights.len() * std::mem::size_of::<f32>(),
        &grid_locks(&positions, &indices),
        0,
        tol,
        SimplifyOptions::ErrorAbsolute,
        None,
    );
    Some(
        out.chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
                let (u, v) = (sub(b, a), sub(c, a));
                let n = [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ];
                [t[0], t[1], t[2]].map(|i| {
                    let (corner, normals) = &corners[i as usize];
                    let best = normals
                        .iter()
                        .copied()
                        .max_by(|&x, &y| dot(&normal_at(x), &n).total_cmp(&dot(&normal_at(y), &n)))
                        .unwrap_or(corner[1]);
                    [corner[0], best, corner[2]]
                })
            })
            .collect(),
    )
}

/// Locks one vertex in every `LOCK_CELL` cube a mesh occupies, and one of the border vertices
/// in every cube its border passes, so that no simplified triangle grows much larger than the
/// cell (a border could otherwise straighten into one long edge). MuJoCo's renderer lights per
/// vertex: a flat table top that collapsed to a few large triangles would be lit differently
/// from the finely tessellated one.
fn grid_locks(positions: &[[f32; 3]], indices: &[u32]) -> Vec<SimplifyVertex> {
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in indices.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut border = vec![false; positions.len()];
    for ((a, b), n) in edges {
        if n == 1 {
            border[a as usize] = true;
            border[b as usize] = true;
        }
    }
    let mut seen = std::collections::HashSet::new();
    positions
        .iter()
        .zip(border)
        .map(|(p, on_border)| {
            let key = (p.map(|x| (x / LOCK_CELL).floor() as i64), on_border);
            if seen.insert(key) {
                SimplifyVertex::Lock
            } else {
                SimplifyVertex::None
            }
        })
        .collect()
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: &[f32], b: &[f32; 3]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_round_trip_by_name_and_only_full_keeps_every_triangle() {
        for d in MeshDetail::ALL {
            assert_eq!(MeshDetail::parse(d.name()), Some(d));
            assert_eq!(d.tolerance().is_none(), d == MeshDetail::Full);
        }
        assert_eq!(MeshDetail::parse("ultra"), None);
    }

    /// A flat square of `n`×`n` cells, `side` metres wide: its vertices, one normal, its faces.
    fn grid(n: usize, side: f32) -> (Vec<f32>, Vec<Face>) {
        let mut vert = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                vert.extend([side * i as f32 / n as f32, side * j as f32 / n as f32, 0.0]);
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as i32;
        let mut faces = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                faces.push([[a, 0, -1], [b, 0, -1], [c, 0, -1]]);
                faces.push([[a, 0, -1], [c, 0, -1], [d, 0, -1]]);
            }
        }
        (vert, faces)
    }

    /// A finely tessellated flat 6 cm square (800 triangles) is one plane: within any tolerance
    /// it needs few triangles (one vertex per lock cell stays), and its corners stay.
    #[test]
    fn a_small_flat_grid_collapses_to_a_few_triangles() {
        let n = 20;
        let (vert, faces) = grid(n, 0.06);
        let out = simplify(&vert, &[0.0, 0.0, 1.0], &[], &faces, 0.001).unwrap();
        assert!(out.len() <= 100, "{} triangles left", out.len());
        let used: std::collections::HashSet<i32> =
            out.iter().flat_map(|f| f.iter().map(|c| c[0])).collect();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as i32;
        for corner in [id(0, 0), id(n, 0), id(n, n), id(0, n)] {
            assert!(used.contains(&corner), "corner {corner} lost");
        }
    }

    /// A metre-wide flat surface (20,000 triangles) is simplified, but no triangle grows much
    /// beyond the lock cell: the renderer lights per vertex.
    #[test]
    fn a_large_flat_surface_keeps_triangles_near_the_lock_cell() {
        let (vert, faces) = grid(100, 1.0);
        let out = simplify(&vert, &[0.0, 0.0, 1.0], &[], &faces, 0.003).unwrap();
        assert!(out.len() < faces.len() / 2, "{} triangles left", out.len());
        let p = |i: i32| &vert[3 * i as usize..3 * i as usize + 3];
        let longest = out
            .iter()
            .flat_map(|f| (0..3).map(move |k| (f[k][0], f[(k + 1) % 3][0])))
            .map(|(a, b)| {
                let (a, b) = (p(a), p(b));
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
            })
            .fold(0.0f32, f32::max);
        assert!(longest <= 4.0 * LOCK_CELL, "an edge of {longest} m");
    }
}
