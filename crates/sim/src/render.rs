//! Offscreen rendering through MuJoCo's renderer on EGL.

use std::time::Instant;

use mujoco_rs::prelude::{MjModel, MjvCamera, MjvOption};
use mujoco_rs::renderer::MjRenderer;

use crate::lod::{self, MeshCounts, MeshDetail};
use crate::{Model, ObjKind, Sim, SimError};

/// Rendering quality. MuJoCo reads these from the model's `<visual><quality>` when the GL
/// context is made, so each [`Renderer`] carries its own copy of the visual settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderSettings {
    /// Shadow map size in texels; 0 turns shadows off. LIBERO/robosuite use MuJoCo's 4096.
    pub shadow_size: u32,
    /// Multisampling samples for the offscreen buffer; 0 turns MSAA off. MuJoCo's default is 4.
    pub offscreen_samples: u32,
    /// How detailed the visual meshes are drawn (physics never changes with it).
    pub detail: MeshDetail,
}

impl RenderSettings {
    /// Fast: no shadows, no multisampling, the default [`MeshDetail`] (the default here;
    /// 10–20× faster on software GL).
    pub fn fast() -> RenderSettings {
        RenderSettings {
            shadow_size: 0,
            offscreen_samples: 0,
            detail: MeshDetail::default(),
        }
    }
    /// What LIBERO renders with: MuJoCo's defaults (shadow map 4096, 4× multisampling) and the
    /// meshes at full detail.
    pub fn libero() -> RenderSettings {
        RenderSettings {
            shadow_size: 4096,
            offscreen_samples: 4,
            detail: MeshDetail::Full,
        }
    }
    /// Whether MuJoCo's shadows or multisampling are on (LIBERO's look).
    pub fn has_libero_effects(&self) -> bool {
        self.shadow_size > 0 || self.offscreen_samples > 0
    }
    /// The same settings with the meshes at `detail`.
    pub fn with_detail(self, detail: MeshDetail) -> RenderSettings {
        RenderSettings { detail, ..self }
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings::fast()
    }
}

/// An offscreen renderer bound to one model layout, one image size and one GL context.
///
/// Not `Send`: create one per thread, inside the thread that uses it.
pub struct Renderer {
    inner: MjRenderer,
    width: usize,
    height: usize,
    ncam: usize,
    meshes: MeshCounts,
    // The copy of the model whose visual settings made the GL context.
    _vis_model: MjModel,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl Renderer {
    /// Creates a renderer of `width`×`height` pixels (each 1..=4096) for `model`.
    pub fn new(
        model: &Model,
        width: usize,
        height: usize,
        settings: RenderSettings,
        depth: bool,
    ) -> Result<Renderer, SimError> {
        if width == 0 || height == 0 || width > 4096 || height > 4096 {
            return Err(SimError::ImageSize {
                width,
                height,
                reason: "each side must be between 1 and 4096",
            });
        }
        // The copy shares the simulation model's layout snapshot (taken here if it was not yet),
        // so the renderer keeps this context: it rebuilds one from the simulation's model, at
        // full detail and with that model's visual settings, when the layouts differ, and the
        // mesh detail below changes the face counts the snapshot records.
        let _ = model.raw.layout();
        let mut vis_model: MjModel = (*model.raw).clone();
        {
            let vis = vis_model.vis_mut();
            vis.quality.shadowsize = settings.shadow_size as i32;
            vis.quality.offsamples = settings.offscreen_samples as i32;
            vis.global.offwidth = vis.global.offwidth.max(width as i32);
            vis.global.offheight = vis.global.offheight.max(height as i32);
        }
        let meshes = lod::reduce(&mut vis_model, settings.detail);
        // robosuite's offscreen view: collision geoms (group 0) hidden, visual geoms shown.
        let mut opts = MjvOption::default();
        opts.geomgroup[0] = 0;
        let inner = MjRenderer::builder()
            .opts(opts)
            .num_visual_user_geom(MAX_MARKERS as u32)
            .width(width as u32)
            .height(height as u32)
            .rgb(true)
            .depth(depth)
            .build(&vis_model)
            .map_err(|e| SimError::Render {
                message: format!("{e}"),
            })?;
        Ok(Renderer {
            inner,
            width,
            height,
            ncam: model.ncam(),
            meshes,
            _vis_model: vis_model,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Image height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }
    /// The triangles this renderer's visual meshes have, at full detail and as drawn.
    pub fn mesh_counts(&self) -> MeshCounts {
        self.meshes
    }

    /// Renders the current state of `sim` from the fixed camera `camera` (an id from
    /// [`Model::require`] with [`ObjKind::Camera`]). Afterwards [`Renderer::rgb`] holds the
    /// image, top row first.
    pub fn render(&mut self, sim: &mut Sim, camera: usize) -> Result<(), SimError> {
        self.render_with_markers(sim, camera, &[])
    }

    /// Like [`Renderer::render`], drawing `markers` (cylinders) into this frame as well; at most
    /// [`MAX_MARKERS`] are drawn.
    pub fn render_with_markers(
        &mut self,
        sim: &mut Sim,
        camera: usize,
        markers: &[Marker],
    ) -> Result<(), SimError> {
        {
            let scene = self.inner.user_scene_mut();
            scene.clear_geom();
            for m in markers.iter().take(MAX_MARKERS) {
                #[allow(unsafe_code)]
                // SAFETY: the geom keeps mjv_initGeom's matid = texid = -1 ("none") and is not a
                // flex or skin geom, which is the index contract create_geom asks for; the scene
                // has MAX_MARKERS user-geom slots and `take` never exceeds them.
                unsafe {
                    let _ = scene.try_create_geom(
                        mujoco_rs::prelude::MjtGeom::mjGEOM_CYLINDER,
                        Some(m.size),
                        Some(m.pos),
                        Some(m.mat),
                        Some(m.rgba),
                    );
                }
            }
        }
        if camera >= self.ncam || camera >= sim.model().ncam() {
            return Err(SimError::UnknownName {
                kind: ObjKind::Camera.word(),
                name: format!("#{camera}"),
            });
        }
        self.inner.set_camera(MjvCamera::new_fixed(camera));
        self.inner
            .sync_data(sim.raw_data_mut())
            .map_err(|e| SimError::Render {
                message: format!("{e}"),
            })?;
        self.inner.render().map_err(|e| SimError::Render {
            message: format!("{e}"),
        })
    }

    /// The last RGB image, `height × width × 3` bytes, **top row first** (image order).
    /// LIBERO's observations are bottom row first; see [`flip_rows`].
    pub fn rgb(&self) -> &[u8] {
        self.inner.rgb_flat().unwrap_or(&[])
    }

    /// Writes the last RGB image as a PNG (image order, top row first).
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), SimError> {
        self.inner.save_rgb(path).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Writes the last depth image as a 16-bit grey PNG, normalised to its own nearest and
    /// farthest pixel (black = nearest); returns that range in metres. Needs depth enabled.
    pub fn save_depth_png(&self, path: &std::path::Path) -> Result<(f32, f32), SimError> {
        self.inner.save_depth(path, true).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// The last depth image in metres, `height × width`, top row first (empty if depth is off).
    pub fn depth(&self) -> &[f32] {
        self.inner.depth_flat().unwrap_or(&[])
    }
}

/// Most markers one frame can carry.
pub const MAX_MARKERS: usize = 16;

/// A decoration drawn into one frame only (e.g. LIBERO's stove-burner indicator, which LIBERO
/// shows by toggling a site's alpha while the stove is on).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Cylinder half sizes as a site has them: (radius, half height, unused).
    pub size: [f64; 3],
    /// World position.
    pub pos: [f64; 3],
    /// World rotation, row-major.
    pub mat: [f64; 9],
    /// Colour.
    pub rgba: [f32; 4],
}

/// Flips an image vertically in place (`row_len` elements per row). Converts between image
/// order (top row first) and OpenGL order (bottom row first, LIBERO's convention).
pub fn flip_rows<T: Copy>(pixels: &mut [T], row_len: usize) {
    if row_len == 0 {
        return;
    }
    let rows = pixels.len() / row_len;
    for r in 0..rows / 2 {
        let (a, b) = pixels.split_at_mut((rows - 1 - r) * row_len);
        a[r * row_len..(r + 1) * row_len].swap_with_slice(&mut b[..row_len]);
    }
}

/// What [`render_check`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderReport {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Mean of all RGB bytes of the frame (0–255); a black frame means rendering is broken.
    pub mean_pixel: f64,
    /// The GL driver library the process loaded (from `/proc/self/maps`), if it can be told.
    pub gl_renderer: Option<String>,
    /// Wall time to create the context and draw one frame, in milliseconds.
    pub elapsed_ms: f64,
}

const CHECK_XML: &str = r#"<mujoco model="render_check">
  <visual><global offwidth="1024" offheight="1024"/><quality shadowsize="0" offsamples="0"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <camera name="front" pos="0 -1.5 0.6" xyaxes="1 0 0 0 0.37 0.93"/>
    <geom type="plane" size="2 2 0.1" rgba="0.5 0.5 0.5 1" group="1"/>
    <geom type="box" size="0.2 0.2 0.2" pos="0 0 0.2" rgba="0.9 0.2 0.2 1" group="1"/>
  </worldbody>
</mujoco>"#;

/// Compiles a tiny built-in scene, renders one RGB frame offscreen through EGL and reports
/// on it. This is what `cerebra doctor` calls to tell whether rendering works here.
pub fn render_check(width: usize, height: usize) -> Result<RenderReport, SimError> {
    let start = Instant::now();
    let model = Model::from_xml_str(CHECK_XML)?;
    let mut sim = Sim::new(&model)?;
    let camera = model.require(ObjKind::Camera, "front")?;
    let mut renderer = Renderer::new(&model, width, height, RenderSettings::fast(), false)?;
    renderer.render(&mut sim, camera)?;
    let rgb = renderer.rgb();
    let mean_pixel = if rgb.is_empty() {
        0.0
    } else {
        rgb.iter().map(|&b| b as f64).sum::<f64>() / rgb.len() as f64
    };
    Ok(RenderReport {
        width,
        height,
        mean_pixel,
        gl_renderer: gl_library(),
        elapsed_ms: start.elapsed().as_secs_f64() * 1e3,
    })
}

/// Names the GL driver loaded into this process, by looking at its memory maps.
fn gl_library() -> Option<String> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    let known = [
        ("libEGL_nvidia", "NVIDIA EGL"),
        ("swrast_dri", "Mesa llvmpipe (software)"),
        ("libgallium", "Mesa gallium"),
        ("radeonsi_dri", "Mesa radeonsi"),
        ("iris_dri", "Mesa iris"),
        ("libEGL_mesa", "Mesa EGL"),
    ];
    known
        .iter()
        .find(|(lib, _)| maps.contains(lib))
        .map(|(_, name)| name.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flip_rows_swaps_top_and_bottom() {
        let mut px = vec![1, 1, 2, 2, 3, 3];
        flip_rows(&mut px, 2);
        assert_eq!(px, vec![3, 3, 2, 2, 1, 1]);
    }

    /// A 10 cm square of 40×40 cells (3,200 triangles) under a light, seen from above, with the fast settings'
    /// visual quality (so that a context rebuilt from this model looks like the fast one).
    fn grid_model() -> Model {
        let n = 40;
        let mut vertex = String::new();
        let mut face = String::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (
                    0.1 * (i as f64 / n as f64 - 0.5),
                    0.1 * (j as f64 / n as f64 - 0.5),
                );
                vertex += &format!("{x} {y} 0 ");
            }
        }
        let id = |i: usize, j: usize| j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                face += &format!("{a} {b} {c} {a} {c} {d} ");
            }
        }
        Model::from_xml_str(&format!(
            r#"<mujoco>
              <visual><quality shadowsize="0" offsamples="0"/></visual>
              <asset><mesh name="grid" vertex="{vertex}" face="{face}" inertia="shell"/></asset>
              <worldbody>
                <light pos="0.01 0.01 0.04" dir="0 0 -1" specular="0.8 0.8 0.8"/>
                <camera name="top" pos="0 0 0.12" xyaxes="1 0 0 0 1 0"/>
                <geom type="mesh" mesh="grid" group="1" contype="0" conaffinity="0" rgba="0.7 0.7 0.7 1"/>
                <geom type="box" size="0.005 0.005 0.005" pos="0 0 0.03" group="0"/>
              </worldbody>
            </mujoco>"#
        ))
        .expect("grid model")
    }

    /// The simplified meshes are what the renderer draws, also for a model whose layout nobody
    /// asked for before (the renderer would otherwise rebuild its context from the simulation's
    /// model, at full detail), and the simulation's model keeps every face.
    #[test]
    fn mesh_detail_draws_fewer_triangles_and_leaves_the_simulation_model_alone() {
        let frame = |detail: MeshDetail| {
            // The renderer comes first, before anything has asked for the model's layout.
            let model = grid_model();
            let settings = RenderSettings::fast().with_detail(detail);
            let mut r = Renderer::new(&model, 64, 64, settings, false).unwrap();
            let mut sim = Sim::new(&model).unwrap();
            let cam = model.require(ObjKind::Camera, "top").unwrap();
            r.render(&mut sim, cam).unwrap();
            // The simulation's model still has all faces: a full-detail renderer made from it
            // now counts them all.
            let full = RenderSettings::fast().with_detail(MeshDetail::Full);
            let again = Renderer::new(&model, 8, 8, full, false).unwrap();
            (r.rgb().to_vec(), r.mesh_counts(), again.mesh_counts())
        };
        let (full, full_counts, _) = frame(MeshDetail::Full);
        assert_eq!(full_counts.full, 3200);
        assert_eq!(full_counts.drawn, 3200);
        let (coarse, coarse_counts, after) = frame(MeshDetail::Coarse);
        assert_eq!(coarse_counts.full, 3200);
        assert!(coarse_counts.drawn <= 320, "{coarse_counts:?}");
        assert_eq!(after.drawn, 3200, "the simulation's model lost faces");
        assert!(full != coarse, "the coarse renderer drew the full meshes");
    }

    #[test]
    fn render_check_draws_a_frame() {
        let r = render_check(64, 48).expect("offscreen EGL rendering should work here");
        assert_eq!((r.width, r.height), (64, 48));
        assert!(r.mean_pixel > 5.0, "frame is black: {r:?}");
    }
}
