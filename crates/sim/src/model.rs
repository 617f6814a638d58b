//! A compiled MuJoCo model, shared between threads.

use std::sync::Arc;

use mujoco_rs::prelude::{MjModel, MjtObjBase};

use crate::SimError;

/// The kinds of named model elements this crate looks up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjKind {
    /// A body.
    Body,
    /// A joint.
    Joint,
    /// A geom.
    Geom,
    /// A site.
    Site,
    /// A camera.
    Camera,
    /// An actuator.
    Actuator,
}

impl ObjKind {
    fn raw(self) -> MjtObjBase {
        match self {
            ObjKind::Body => MjtObjBase::mjOBJ_BODY,
            ObjKind::Joint => MjtObjBase::mjOBJ_JOINT,
            ObjKind::Geom => MjtObjBase::mjOBJ_GEOM,
            ObjKind::Site => MjtObjBase::mjOBJ_SITE,
            ObjKind::Camera => MjtObjBase::mjOBJ_CAMERA,
            ObjKind::Actuator => MjtObjBase::mjOBJ_ACTUATOR,
        }
    }

    /// The lower-case word used in messages.
    pub fn word(self) -> &'static str {
        match self {
            ObjKind::Body => "body",
            ObjKind::Joint => "joint",
            ObjKind::Geom => "geom",
            ObjKind::Site => "site",
            ObjKind::Camera => "camera",
            ObjKind::Actuator => "actuator",
        }
    }
}

/// A compiled model. Cheap to clone (the model is shared behind an `Arc`).
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) raw: Arc<MjModel>,
}

impl Model {
    /// Compiles MJCF text. Relative file paths inside it resolve against the current directory,
    /// so scene builders write absolute paths.
    pub fn from_xml_str(xml: &str) -> Result<Model, SimError> {
        if xml.contains('\0') {
            return Err(SimError::Compile {
                message: "the MJCF text contains a NUL byte".into(),
            });
        }
        let raw = MjModel::from_xml_string(xml).map_err(|e| SimError::Compile {
            message: e.to_string(),
        })?;
        Ok(Model { raw: Arc::new(raw) })
    }

    /// Number of generalised coordinates.
    pub fn nq(&self) -> usize {
        self.raw.ffi().nq as usize
    }
    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        self.raw.ffi().nv as usize
    }
    /// Number of actuators.
    pub fn nu(&self) -> usize {
        self.raw.ffi().nu as usize
    }
    /// Number of bodies, including the world body.
    pub fn nbody(&self) -> usize {
        self.raw.ffi().nbody as usize
    }
    /// Number of geoms.
    pub fn ngeom(&self) -> usize {
        self.raw.ffi().ngeom as usize
    }
    /// Number of cameras.
    pub fn ncam(&self) -> usize {
        self.raw.ffi().ncam as usize
    }
    /// Physics timestep in seconds.
    pub fn timestep(&self) -> f64 {
        self.raw.opt().timestep
    }

    fn count(&self, kind: ObjKind) -> usize {
        let f = self.raw.ffi();
        (match kind {
            ObjKind::Body => f.nbody,
            ObjKind::Joint => f.njnt,
            ObjKind::Geom => f.ngeom,
            ObjKind::Site => f.nsite,
            ObjKind::Camera => f.ncam,
            ObjKind::Actuator => f.nu,
        }) as usize
    }

    /// The id of a named element, or `None`.
    pub fn id(&self, kind: ObjKind, name: &str) -> Option<usize> {
        if name.contains('\0') {
            return None;
        }
        self.raw.name_to_id(kind.raw(), name)
    }

    /// The id of a named element, or an error naming it.
    pub fn require(&self, kind: ObjKind, name: &str) -> Result<usize, SimError> {
        self.id(kind, name).ok_or_else(|| SimError::UnknownName {
            kind: kind.word(),
            name: name.to_string(),
        })
    }

    /// The name of an element, if it has one and the id is in range.
    pub fn name(&self, kind: ObjKind, id: usize) -> Option<&str> {
        if id >= self.count(kind) {
            return None;
        }
        self.raw
            .id_to_name(kind.raw(), id)
            .filter(|s| !s.is_empty())
    }

    /// All names of one kind, in id order (unnamed elements give empty strings).
    pub fn names(&self, kind: ObjKind) -> Vec<String> {
        (0..self.count(kind))
            .map(|i| self.name(kind, i).unwrap_or("").to_string())
            .collect()
    }

    /// qpos address of a joint.
    pub fn jnt_qposadr(&self, joint: usize) -> Option<usize> {
        self.raw.jnt_qposadr().get(joint).map(|&a| a as usize)
    }
    /// qvel (dof) address of a joint.
    pub fn jnt_dofadr(&self, joint: usize) -> Option<usize> {
        self.raw.jnt_dofadr().get(joint).map(|&a| a as usize)
    }
    /// The joint type as MuJoCo's integer (0 free, 1 ball, 2 slide, 3 hinge).
    pub fn jnt_type(&self, joint: usize) -> Option<i32> {
        self.raw.jnt_type().get(joint).map(|&t| t as i32)
    }
    /// The body a joint belongs to.
    pub fn jnt_body(&self, joint: usize) -> Option<usize> {
        self.raw.jnt_bodyid().get(joint).map(|&b| b as usize)
    }
    /// The body of a geom.
    pub fn geom_body(&self, geom: usize) -> Option<usize> {
        self.raw.geom_bodyid().get(geom).map(|&b| b as usize)
    }
    /// `(contype, conaffinity, group)` of a geom.
    pub fn geom_collision(&self, geom: usize) -> Option<(i32, i32, i32)> {
        let g = geom;
        Some((
            *self.raw.geom_contype().get(g)?,
            *self.raw.geom_conaffinity().get(g)?,
            *self.raw.geom_group().get(g)?,
        ))
    }
    /// Parent of a body (the world body is its own parent).
    pub fn body_parent(&self, body: usize) -> Option<usize> {
        self.raw.body_parentid().get(body).map(|&b| b as usize)
    }
    /// The body a site is attached to.
    pub fn site_body(&self, site: usize) -> Option<usize> {
        self.raw.site_bodyid().get(site).map(|&b| b as usize)
    }
    /// Half sizes of a site.
    pub fn site_size(&self, site: usize) -> Option<[f64; 3]> {
        self.raw.site_size().get(site).copied()
    }
    /// Axis-aligned bounding box of a geom in its own frame: `(centre, half sizes)`.
    pub fn geom_aabb(&self, geom: usize) -> Option<([f64; 3], [f64; 3])> {
        let b = self.raw.geom_aabb().get(geom)?;
        Some(([b[0], b[1], b[2]], [b[3], b[4], b[5]]))
    }
    /// Limits of a joint (`[0, 0]` when unlimited).
    pub fn jnt_range(&self, joint: usize) -> Option<[f64; 2]> {
        self.raw.jnt_range().get(joint).copied()
    }
    /// Mass of a body.
    pub fn body_mass(&self, body: usize) -> Option<f64> {
        self.raw.body_mass().get(body).copied()
    }
    /// `ctrlrange` of an actuator.
    pub fn actuator_ctrlrange(&self, actuator: usize) -> Option<[f64; 2]> {
        self.raw.actuator_ctrlrange().get(actuator).copied()
    }
    /// The joint an actuator drives (its transmission target).
    pub fn actuator_joint(&self, actuator: usize) -> Option<usize> {
        self.raw
            .actuator_trnid()
            .get(actuator)
            .map(|t| t[0])
            .filter(|&j| j >= 0)
            .map(|j| j as usize)
    }
    /// The model's default `qpos0`.
    pub fn qpos0(&self) -> &[f64] {
        self.raw.qpos0()
    }
    /// Body position relative to its parent, as compiled.
    pub fn body_pos(&self, body: usize) -> Option<[f64; 3]> {
        self.raw.body_pos().get(body).copied()
    }
    /// Body orientation (wxyz) relative to its parent, as compiled.
    pub fn body_quat(&self, body: usize) -> Option<[f64; 4]> {
        self.raw.body_quat().get(body).copied()
    }
    /// Camera position relative to its body, as compiled.
    pub fn cam_pos(&self, cam: usize) -> Option<[f64; 3]> {
        self.raw.cam_pos().get(cam).copied()
    }
    /// Camera orientation (wxyz) relative to its body, as compiled (normalised).
    pub fn cam_quat(&self, cam: usize) -> Option<[f64; 4]> {
        self.raw.cam_quat().get(cam).copied()
    }
    /// Total mass of the model.
    pub fn total_mass(&self) -> f64 {
        self.raw.body_mass().iter().sum()
    }
    /// Offscreen buffer size `(width, height)` from `<visual><global offwidth offheight>`.
    pub fn offscreen_size(&self) -> (usize, usize) {
        let g = &self.raw.vis().global;
        (g.offwidth as usize, g.offheight as usize)
    }
}
