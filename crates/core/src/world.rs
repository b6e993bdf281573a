//! The world: owns the entities, updates them, and draws them through a backend.

use glam::{Mat4, Vec3};

use crate::camera::Viewport;
use crate::device::{Device, Draw, DrawParameters, Pass, RenderTarget, Target};
use crate::entity::{Entity, EntityId, EntityKind};
use crate::groups::{DrawUniforms, UniformGroup};
use crate::lights::LightBuffers;
use crate::material::Material;
use crate::mesh::Buffer;
use crate::shader::ShaderHandle;
use crate::shadow::{DepthOrtho, ShadowError, ShadowFrame, ShadowSettings};
use crate::state::{ActiveLight, State};
use crate::uniforms::MAX_LIGHTS;

/// Owns every entity, keeps cameras and lights in their own lists, and draws.
#[derive(Debug)]
pub struct World {
    /// Entities in insertion order; ids increase, so the list is sorted by id.
    entities: Vec<(EntityId, Entity)>,
    next_id: u64,
    cameras: Vec<EntityId>,
    lights: Vec<EntityId>,
    /// The emitters, whose streams each camera pass rewrites, and the
    /// skyboxes, which each draws first (kinds never change: exact lists).
    emitters: Vec<EntityId>,
    skyboxes: Vec<EntityId>,
    /// The eye-space boxes of a camera pass's lit parts ([`lit_boxes`]).
    lit_boxes: Vec<[Vec3; 2]>,
    /// Whether this frame's poses are computed (by its first pass, as it
    /// walks the entities: [`crate::entity::Model::refresh_pose`]).
    poses_fresh: bool,
    /// Whether an entity may have a parent (set by [`World::set_parent`],
    /// cleared by the frame's walk when none has): a world of roots walks
    /// no entity to resolve matrices.
    parented: bool,
    ambient: Vec3,
    state: State,
    warned_too_many_lights: bool,
    /// When the frame uses the light buffer, and its grid's size
    /// ([`crate::clusters`]); whether a light that fails
    /// [`crate::light::Light::check`] has been warned about.
    clustering: crate::clusters::Clustering,
    cluster_settings: crate::clusters::ClusterSettings,
    warned_bad_light: bool,
    /// This camera pass's transparent parts: (eye-space depth, entity
    /// index, part index); kept between frames so a steady frame allocates
    /// nothing.
    transparent: Vec<(f32, u32, u32)>,
    /// Fixed simulation steps a second ([`World::update`]).
    step_rate: u32,
    /// Seconds of [`World::update`] so far, and the steps they made.
    time: f64,
    steps: u64,
    /// Practice 8: whether the frame draws a shadow map first, its box and
    /// settings, the map (made on first use, remade when resized), whether
    /// a frame without a directional light has been warned about, and
    /// whether the frame ends by showing the map.
    shadows: bool,
    depth_ortho: DepthOrtho,
    shadow_settings: ShadowSettings,
    shadow_map: Option<RenderTarget>,
    point_map: Option<RenderTarget>,
    warned_no_shadow_light: bool,
    warned_bad_target: bool,
    show_depth_map: bool,
    overlay: Material,
    /// Practice 9: whether each camera pass ends by drawing the skeletons'
    /// bones as lines, and what it draws them with (kept between frames so
    /// that a steady frame allocates nothing).
    show_bones: bool,
    /// Whether skyboxes are drawn (the lab's switch; on by default).
    show_skybox: bool,
    bone_lines: Option<std::sync::Arc<Buffer>>,
    bone_vertices: Vec<crate::mesh::Vertex>,
    bone_indices: Vec<u32>,
    bone_globals: Vec<Mat4>,
    bone_material: Material,
    /// The wireframe view's copies of the drawn buffers
    /// ([`Buffer::wireframe`]), by the buffer's id: the generation they were
    /// made at and whether the buffer is alive; and what they draw with.
    wires: std::collections::HashMap<
        crate::mesh::BufferId,
        (u64, std::sync::Weak<()>, std::sync::Arc<Buffer>),
    >,
    wire_material: Material,
    /// The uniform groups each draw carries, recorded from the state and
    /// the materials.
    groups: DrawGroups,
}

/// A frame's uniform groups ([`crate::groups`]), recorded from the
/// [`State`] and each draw's [`Material`]: the frame group once per pass,
/// the material's when the material changes, the draw's every draw.
/// [`World::draw`] keeps one; a frame issued by hand (a test of the device
/// contract) makes its own.
#[derive(Debug, Default)]
pub struct DrawGroups {
    frame: UniformGroup,
    material: UniformGroup,
    draw: UniformGroup,
    /// The pass (its serial) the frame group holds.
    frame_of: u64,
    /// The pass and the material (by address) the material group holds.
    material_of: (u64, usize),
}

impl DrawGroups {
    /// The groups of a draw of `material` in `state`'s pass, and the pass's
    /// light buffers. A state of serial 0 (made by hand) records every
    /// group again, with key 0.
    #[inline]
    pub fn record<'g>(
        &'g mut self,
        state: &'g State,
        material: &Material,
    ) -> (DrawUniforms<'g>, Option<LightBuffers<'g>>) {
        let serial = state.serial;
        if serial == 0 || serial != self.frame_of {
            self.frame.begin(serial);
            state.prepare_frame(&mut self.frame);
            self.frame_of = serial;
        }
        let of = (serial, std::ptr::from_ref(material) as usize);
        if serial == 0 || of != self.material_of {
            let key = if serial == 0 {
                0
            } else {
                crate::groups::next_key()
            };
            self.material.begin(key);
            material.prepare_material(state, &mut self.material);
            self.material_of = of;
        }
        self.draw.begin(0);
        Material::prepare_draw(state, &mut self.draw);
        let uniforms = DrawUniforms {
            frame: &self.frame,
            material: &self.material,
            draw: &self.draw,
        };
        (uniforms, state.grid.buffers(serial))
    }
}

/// Why [`World::set_parent`] refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ParentError {
    /// The id names no entity of the world.
    #[error("no entity {0:?} in the world")]
    NoEntity(EntityId),
    /// The parent is the child or one of its descendants.
    #[error(
        "entity {parent:?} cannot be the parent of {child:?}: it is {child:?} or moves with it"
    )]
    Cycle {
        /// The child asked for.
        child: EntityId,
        /// The parent asked for.
        parent: EntityId,
    },
}

/// A world is the frame every device draws ([`World::draw`]).
impl crate::device::Frame for World {
    fn draw<D: Device>(&mut self, device: &mut D) -> Result<(), D::Error> {
        World::draw(self, device)
    }
}

/// The simulation's steps a second by default: particles advance 1/60 s at
/// a time whatever the frame rate.
pub const DEFAULT_STEP_RATE: u32 = 60;

impl Default for World {
    fn default() -> Self {
        Self::new()
    }
}

impl World {
    /// An empty world with black ambient light.
    pub fn new() -> Self {
        Self {
            entities: Vec::new(),
            next_id: 1,
            cameras: Vec::new(),
            lights: Vec::new(),
            emitters: Vec::new(),
            skyboxes: Vec::new(),
            lit_boxes: Vec::new(),
            poses_fresh: false,
            parented: false,
            ambient: Vec3::ZERO,
            state: State::default(),
            warned_too_many_lights: false,
            clustering: crate::clusters::Clustering::Auto,
            cluster_settings: crate::clusters::ClusterSettings::default(),
            warned_bad_light: false,
            transparent: Vec::new(),
            step_rate: DEFAULT_STEP_RATE,
            time: 0.0,
            steps: 0,
            shadows: false,
            depth_ortho: DepthOrtho::default(),
            shadow_settings: ShadowSettings::default(),
            shadow_map: None,
            point_map: None,
            warned_no_shadow_light: false,
            warned_bad_target: false,
            show_depth_map: false,
            overlay: Material::new(),
            show_bones: false,
            show_skybox: true,
            bone_lines: None,
            bone_vertices: Vec::new(),
            bone_indices: Vec::new(),
            bone_globals: Vec::new(),
            bone_material: {
                let mut m = Material::with_color(glam::Vec4::new(1.0, 0.85, 0.1, 1.0));
                m.set_lighting(false);
                m.set_culling(false);
                m.set_depth_write(false);
                m
            },
            wires: std::collections::HashMap::new(),
            wire_material: {
                let mut m = Material::with_color(glam::Vec4::new(0.2, 1.0, 0.4, 1.0));
                m.set_lighting(false);
                m.set_culling(false);
                m.set_depth_write(false);
                m.set_builtin_program(Some(crate::program::Builtin::Wire));
                m
            },
            groups: DrawGroups::default(),
        }
    }

    /// Adds an entity; cameras and lights also join their lists.
    pub fn add(&mut self, entity: Entity) -> EntityId {
        let id = EntityId(self.next_id);
        self.next_id += 1;
        match entity.kind() {
            EntityKind::Camera(_) => self.cameras.push(id),
            EntityKind::Light(_) => self.lights.push(id),
            EntityKind::Emitter(_) => self.emitters.push(id),
            EntityKind::Skybox(_) => self.skyboxes.push(id),
            EntityKind::Model(_) | EntityKind::Empty | EntityKind::Billboard(_) => {}
        }
        self.entities.push((id, entity));
        id
    }

    /// Makes `child` move with `parent`: its transform is then in the
    /// parent's space, and its world matrix the parent's world matrix times
    /// its own ([`World::global_matrix`]), for every kind (a model, a light's
    /// position, a camera, a billboard's place, an emitter's origin; a sky
    /// box follows the eye, whatever its parent). `None` makes it a root
    /// again. Refused when
    /// either id is not in the world, or `parent` is `child` or one of its
    /// descendants (a cycle).
    pub fn set_parent(
        &mut self,
        child: EntityId,
        parent: Option<EntityId>,
    ) -> Result<(), ParentError> {
        if self.position(child).is_none() {
            return Err(ParentError::NoEntity(child));
        }
        if let Some(p) = parent {
            if self.position(p).is_none() {
                return Err(ParentError::NoEntity(p));
            }
            // Up from the parent: the child must not be there.
            let mut at = Some(p);
            while let Some(a) = at {
                if a == child {
                    return Err(ParentError::Cycle { child, parent: p });
                }
                at = self.get(a).and_then(|e| e.parent());
            }
        }
        if let Some(e) = self.get_mut(child) {
            e.parent = parent.map(|id| {
                Box::new(crate::entity::Parented {
                    id,
                    global: Mat4::IDENTITY,
                })
            });
        }
        self.parented |= parent.is_some();
        Ok(())
    }

    /// The entity `id` moves with ([`World::set_parent`]).
    pub fn parent(&self, id: EntityId) -> Option<EntityId> {
        self.get(id).and_then(|e| e.parent())
    }

    /// The entities that move with `id`, in insertion order.
    pub fn children(&self, id: EntityId) -> impl Iterator<Item = EntityId> + '_ {
        self.entities
            .iter()
            .filter(move |(_, e)| e.parent() == Some(id))
            .map(|(c, _)| *c)
    }

    /// Entity `id`'s world matrix: its parents' transforms, root first,
    /// times its own (its own alone without a parent).
    pub fn global_matrix(&self, id: EntityId) -> Option<Mat4> {
        let e = self.get(id)?;
        Some(self.chain(e))
    }

    /// `e`'s transform through its parents'.
    fn chain(&self, e: &Entity) -> Mat4 {
        let mut m = e.transform.matrix();
        let mut at = e.parent();
        // (set_parent refuses cycles; the count only guards the walk.)
        let mut steps = 0;
        while let Some(p) = at.and_then(|p| self.get(p)) {
            m = p.transform.matrix() * m;
            at = p.parent();
            steps += 1;
            if steps > self.entities.len() {
                break;
            }
        }
        m
    }

    /// Every parented entity's world matrix for the frame (`Entity::global`;
    /// a root's is its transform's, read where it is used).
    fn resolve_globals(&mut self) {
        if !self.parented {
            return;
        }
        let mut any = false;
        for i in 0..self.entities.len() {
            if self.entities[i].1.parent.is_some() {
                let global = self.chain(&self.entities[i].1);
                if let Some(p) = &mut self.entities[i].1.parent {
                    p.global = global;
                }
                any = true;
            }
        }
        self.parented = any;
    }

    /// Removes an entity (and from the camera or light list), returning it.
    /// Its children become roots, their transforms as they are.
    pub fn remove(&mut self, id: EntityId) -> Option<Entity> {
        let at = self.position(id)?;
        let (_, entity) = self.entities.remove(at);
        for (_, e) in &mut self.entities {
            if e.parent() == Some(id) {
                e.parent = None;
            }
        }
        self.cameras.retain(|&c| c != id);
        self.lights.retain(|&l| l != id);
        self.emitters.retain(|&e| e != id);
        self.skyboxes.retain(|&e| e != id);
        Some(entity)
    }

    fn position(&self, id: EntityId) -> Option<usize> {
        self.entities.binary_search_by_key(&id, |(i, _)| *i).ok()
    }

    /// The entity with this id.
    pub fn get(&self, id: EntityId) -> Option<&Entity> {
        self.position(id).map(|at| &self.entities[at].1)
    }
    /// The entity with this id, mutably.
    pub fn get_mut(&mut self, id: EntityId) -> Option<&mut Entity> {
        self.position(id).map(|at| &mut self.entities[at].1)
    }
    /// Every entity in insertion order.
    pub fn entities(&self) -> impl ExactSizeIterator<Item = (EntityId, &Entity)> {
        self.entities.iter().map(|(id, e)| (*id, e))
    }
    /// Number of entities.
    pub fn len(&self) -> usize {
        self.entities.len()
    }
    /// Whether the world has no entities.
    pub fn is_empty(&self) -> bool {
        self.entities.is_empty()
    }
    /// The camera entities, in insertion order.
    pub fn cameras(&self) -> &[EntityId] {
        &self.cameras
    }
    /// The light entities, in insertion order.
    pub fn lights(&self) -> &[EntityId] {
        &self.lights
    }

    /// The ambient colour.
    pub fn ambient(&self) -> Vec3 {
        self.ambient
    }
    /// Sets the ambient colour.
    pub fn set_ambient(&mut self, ambient: Vec3) {
        self.ambient = ambient;
    }
    /// Sets the shader for materials without one of their own (`None`: built-in).
    pub fn set_default_shader(&mut self, shader: Option<ShaderHandle>) {
        self.state.default_shader = shader;
    }
    /// The state of the last draw.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The world-space box `(min, max)` around every model: each mesh's
    /// object-space box, its eight corners through the model's transform.
    /// `None` without models (or vertices).
    pub fn model_bounds(&self) -> Option<(Vec3, Vec3)> {
        crate::mesh::bounds(self.entities.iter().flat_map(|(_, e)| {
            let corners = e.as_model().and_then(|m| m.mesh.bounds()).map(|(lo, hi)| {
                let m = self.chain(e);
                (0..8).map(move |c| {
                    let pick = |bit: usize, l: f32, h: f32| if c & bit == 0 { l } else { h };
                    m.transform_point3(Vec3::new(
                        pick(1, lo.x, hi.x),
                        pick(2, lo.y, hi.y),
                        pick(4, lo.z, hi.z),
                    ))
                })
            });
            corners.into_iter().flatten()
        }))
    }

    /// Advances the world by a frame of `dt` seconds: every entity's update
    /// hook runs once with `dt`; every playing model's animation advances
    /// (Practice 9, [`crate::entity::Model::update_animation`]); then the simulation (every emitter, in the
    /// world's order) runs the whole fixed steps of
    /// 1/[`World::step_rate`] s that the total time now holds. Steps are
    /// counted from the total, so `update(2.0)` makes the same 120 steps as
    /// 120 updates of 1/60 s, and a scene at time `T` has the same particles
    /// on every device and every run.
    /// A long `dt` makes as many steps as it holds (`step_rate · dt`): the
    /// command line refuses times over a day.
    pub fn update(&mut self, dt: f32) {
        for (_, e) in &mut self.entities {
            e.update(dt);
        }
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        for (_, e) in &mut self.entities {
            if let Some(model) = e.as_model_mut() {
                model.update_animation(dt);
            }
        }
        self.time += f64::from(dt);
        // Where each emitter is, through its parents, after the hooks.
        self.resolve_globals();
        let rate = f64::from(self.step_rate);
        // A hair of slack so that 2.0 s at 60 Hz is 120 steps, not 119.
        let due = (self.time * rate + 1e-6).floor() as u64;
        let step = 1.0 / self.step_rate as f32;
        while self.steps < due {
            self.steps += 1;
            for (_, e) in &mut self.entities {
                let origin = e.world_matrix().w_axis.truncate();
                if let Some(emitter) = e.as_emitter_mut() {
                    emitter.update(step, origin);
                }
            }
        }
    }

    /// Fixed simulation steps a second (default [`DEFAULT_STEP_RATE`]).
    pub fn step_rate(&self) -> u32 {
        self.step_rate
    }
    /// Sets the simulation's steps a second (at least 1).
    pub fn set_step_rate(&mut self, rate: u32) {
        self.step_rate = rate.max(1);
        self.steps = (self.time * f64::from(self.step_rate) + 1e-6).floor() as u64;
    }
    /// Seconds the world has been updated by.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Turns Practice 8's shadow map on or off (the course's `setShadows`).
    /// On, each frame first draws every shadow-casting model's depth as the
    /// first enabled directional light sees it ([`crate::shadow`]), and lit
    /// materials drop that light where the map says they are in its shadow.
    /// With no directional light there is no shadow, and one warning.
    pub fn set_shadows(&mut self, on: bool) {
        self.shadows = on;
    }
    /// Whether shadows are on.
    pub fn shadows(&self) -> bool {
        self.shadows
    }
    /// Sets the depth camera's ortho box (the course's `setDepthOrtho`);
    /// refused, and the box kept, when degenerate.
    pub fn set_depth_ortho(
        &mut self,
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
    ) -> Result<(), ShadowError> {
        self.depth_ortho = DepthOrtho::new(left, right, bottom, top, near, far)?;
        Ok(())
    }
    /// The depth camera's ortho box (the course's demo box by default).
    pub fn depth_ortho(&self) -> DepthOrtho {
        self.depth_ortho
    }
    /// Sets the bias, slope bias, PCF radius and map size; refused, and the
    /// settings kept, when out of range ([`ShadowSettings::check`]).
    pub fn set_shadow_settings(&mut self, settings: ShadowSettings) -> Result<(), ShadowError> {
        settings.check()?;
        if settings.size != self.shadow_settings.size {
            self.shadow_map = None;
            self.point_map = None;
        }
        self.shadow_settings = settings;
        Ok(())
    }
    /// The shadow settings (the course's by default).
    pub fn shadow_settings(&self) -> ShadowSettings {
        self.shadow_settings
    }
    /// The depth-only target the shadow pass draws into, once a frame with
    /// shadows has made it (a material may sample it as
    /// [`crate::material::TextureSource::TargetDepth`]).
    pub fn shadow_map(&self) -> Option<RenderTarget> {
        self.shadow_map
    }
    /// The depth-only target the point light's six shadow passes draw into
    /// (its faces side by side, [`crate::shadow`]), once a frame with point
    /// shadows has made it.
    pub fn point_shadow_map(&self) -> Option<RenderTarget> {
        self.point_map
    }
    /// Draws every part with the debug program
    /// ([`crate::program::Builtin::Debug`]) showing `view` instead of its
    /// shading: normals, tangents, texture coordinates, depth or overdraw
    /// ([`crate::program::DebugView`]); sky boxes, which have no surface to
    /// show, are left out. `None`: shaded, as the course draws.
    pub fn set_debug_view(&mut self, view: Option<crate::program::DebugView>) {
        self.state.debug_view = view;
    }
    /// The bone whose weight [`crate::program::DebugView::BoneWeight`]
    /// shows, by its index in the skeleton (0 by default).
    pub fn set_debug_bone(&mut self, bone: u32) {
        self.state.debug_bone = bone;
    }
    /// The bone the bone-weight view shows.
    pub fn debug_bone(&self) -> u32 {
        self.state.debug_bone
    }
    /// The debug view the frame is drawn with, if any.
    pub fn debug_view(&self) -> Option<crate::program::DebugView> {
        self.state.debug_view
    }
    /// Whether the frame ends by showing the shadow map over the first
    /// screen camera's viewport, its depth as grey ([`crate::program::Builtin::DepthView`]):
    /// the demo's depth-map key, `farol render --depth-map`.
    pub fn set_show_depth_map(&mut self, show: bool) {
        self.show_depth_map = show;
    }
    /// Whether the frame shows the shadow map.
    pub fn show_depth_map(&self) -> bool {
        self.show_depth_map
    }
    /// Whether each camera pass ends by drawing every skeleton's bones as
    /// lines, from each joint to its parent's, over the scene (Practice 9:
    /// the demo's bones key). Unlit yellow, no depth test.
    pub fn set_show_bones(&mut self, show: bool) {
        self.show_bones = show;
    }
    /// Whether the bones are drawn.
    pub fn show_bones(&self) -> bool {
        self.show_bones
    }
    /// Whether skyboxes are drawn (Practice 7; on unless switched off, as
    /// the lab's panel does: the camera's clear colour then shows).
    pub fn set_show_skybox(&mut self, show: bool) {
        self.show_skybox = show;
    }
    /// Whether skyboxes are drawn.
    pub fn show_skybox(&self) -> bool {
        self.show_skybox
    }

    /// The eye-space boxes (`[min, max]`, through `view`) of what the first
    /// camera pass draws with the lighting program, into `out`, as the
    /// frame hands them to [`crate::clusters::LightGrid::build_within`]; `false` where
    /// they cannot bound it (a posed skin, a program of the user's).
    pub fn lit_boxes(&self, view: &Mat4, out: &mut Vec<[Vec3; 2]>) -> bool {
        lit_boxes(&self.entities, &self.state, view, 0, self.show_skybox, out)
    }

    /// When the frame reads its lights from the light buffer and the cluster
    /// grid ([`crate::clusters`]): by default ([`crate::clusters::Clustering::Auto`])
    /// when more than [`MAX_LIGHTS`] lights are enabled.
    pub fn set_clustering(&mut self, clustering: crate::clusters::Clustering) {
        self.clustering = clustering;
    }
    /// When the frame uses the light buffer.
    pub fn clustering(&self) -> crate::clusters::Clustering {
        self.clustering
    }
    /// The cluster grid's size (each side clamped to 1–64;
    /// [`crate::clusters::ClusterSettings::BRUTE_FORCE`]: one cluster, every light).
    pub fn set_cluster_settings(&mut self, settings: crate::clusters::ClusterSettings) {
        self.cluster_settings = settings.clamped();
    }
    /// The cluster grid's size.
    pub fn cluster_settings(&self) -> crate::clusters::ClusterSettings {
        self.cluster_settings
    }
    /// Whether this frame's lights go through the light buffer: the
    /// clustering mode for the enabled lights' count; always in the
    /// light-count view, which shows the grid.
    fn clustered(&self) -> bool {
        if self.state.debug_view == Some(crate::program::DebugView::LightCount) {
            return true;
        }
        match self.clustering {
            crate::clusters::Clustering::Auto => self.state.lights.len() > MAX_LIGHTS,
            crate::clusters::Clustering::Always => !self.state.lights.is_empty(),
            crate::clusters::Clustering::Never => false,
        }
    }

    /// Draws the world on `device`: the frame, written once for every device.
    ///
    /// 1. The state's lights (the enabled ones that pass
    ///    [`crate::light::Light::check`], in insertion order: the first
    ///    [`MAX_LIGHTS`] on the course's path, up to
    ///    [`crate::clusters::MAX_CLUSTER_LIGHTS`] with the light buffer,
    ///    whose grid each camera pass rebuilds) and ambient; each model's pose
    ///    ([`crate::entity::Model::refresh_pose`]).
    /// 2. With shadows on and a directional light, the shadow pass
    ///    ([`crate::shadow`]): every shadow-casting model's parts, depth only,
    ///    from the light, into the shadow map; then [`State::shadow`] tells the
    ///    camera passes where it is.
    /// 3. One pass per camera: first the cameras that draw into a
    ///    [`crate::device::RenderTarget`], then those that draw to the screen, each
    ///    group in insertion order, so a screen pass may sample a texture an
    ///    earlier pass drew. A camera whose target fails
    ///    [`crate::device::RenderTarget::check`] is skipped, with one warning;
    ///    a camera whose viewport covers no pixel
    ///    ([`crate::device::Viewport::is_empty`]) makes no pass.
    /// 4. Each pass clears its viewport (the camera's colour, depth 1), then
    ///    draws the skyboxes ([`crate::entity::EntityKind::Skybox`]), then
    ///    the opaque parts in the world's order, then the transparent
    ///    ones ([`crate::material::Material::is_transparent`]) sorted back to front by
    ///    the eye-space depth of their bounds' centre. (The course draws in
    ///    the world's order and does not sort.)
    /// 5. Each draw's program, states and textures are the material's
    ///    ([`crate::material::Material::program`], [`crate::material::Material::draw_parameters`],
    ///    [`crate::material::Material::textures`]); the lighting program's shadow
    ///    variants read the shadow map on unit 5.
    /// 6. With [`World::set_show_depth_map`], the shadow map over the first
    ///    screen camera's viewport.
    pub fn draw<D: Device>(&mut self, device: &mut D) -> Result<(), D::Error> {
        self.resolve_globals();
        self.collect_lights();
        self.state.ambient = self.ambient;
        // Each model's pose once a frame, for every pass: the first pass
        // computes them as it walks the entities.
        self.poses_fresh = false;
        self.state.shadow = None;
        self.state.point_shadow = None;
        self.state.grid.clear();
        if self.shadows {
            self.shadow_pass(device)?;
            if self.shadow_settings.point_shadows {
                self.point_shadow_passes(device)?;
            }
            if self.state.shadow.is_none()
                && self.state.point_shadow.is_none()
                && !self.warned_no_shadow_light
            {
                self.warned_no_shadow_light = true;
                log::warn!(
                    "shadows are on but no light casts them (an enabled directional light with a non-zero direction, or a point light with point shadows on): drawing without shadows"
                );
            }
        }
        let mut overlay_viewport = None;
        let mut pass_index = 0;
        for to_texture in [true, false] {
            for c in 0..self.cameras.len() {
                let Ok(at) = self
                    .entities
                    .binary_search_by_key(&self.cameras[c], |(i, _)| *i)
                else {
                    continue;
                };
                let entity = &self.entities[at].1;
                let Some(camera) = entity.as_camera() else {
                    continue;
                };
                // A camera over no pixel (a minimized window) makes no pass,
                // on every device.
                if camera.target.is_some() != to_texture || camera.viewport.is_empty() {
                    continue;
                }
                // A target made without `RenderTarget::framebuffer`'s checks:
                // no pass, one warning, the same on every device.
                if let Some(t) = camera.target
                    && let Err(e) = t.check()
                {
                    if !self.warned_bad_target {
                        self.warned_bad_target = true;
                        log::warn!("{e}: the camera drawing into it is skipped");
                    }
                    continue;
                }
                let pass = Pass {
                    target: camera.target.map_or(Target::Screen, Target::Texture),
                    viewport: camera.viewport,
                    clear_color: Some(camera.clear_color.extend(1.0)),
                    clear_depth: Some(1.0),
                };
                if pass.target == Target::Screen && overlay_viewport.is_none() {
                    overlay_viewport = Some(camera.viewport);
                }
                self.state.projection = camera.projection_matrix();
                self.state.view = entity.world_matrix().inverse();
                self.state.serial = State::next_serial();
                self.write_streams(pass_index);
                if self.clustered() {
                    let view = self.state.view;
                    let projection = self.state.projection;
                    let bounded = lit_boxes(
                        &self.entities,
                        &self.state,
                        &view,
                        pass_index,
                        self.show_skybox,
                        &mut self.lit_boxes,
                    );
                    let State { grid, lights, .. } = &mut self.state;
                    // The grid over the pass's light records, in eye space.
                    grid.build_within(
                        lights.iter().map(|a| a.light.eye_space(a.position, &view)),
                        &projection,
                        self.cluster_settings,
                        bounded.then_some(&self.lit_boxes[..]),
                    );
                } else {
                    self.state.grid.clear();
                }
                self.draw_pass(&pass, pass_index, device)?;
                pass_index += 1;
            }
        }
        if let (true, Some(viewport), Some(shadow)) =
            (self.show_depth_map, overlay_viewport, self.state.shadow)
        {
            self.draw_depth_map(device, viewport, shadow.map)?;
        }
        Ok(())
    }

    /// The shadow pass: from the first enabled directional light, the
    /// casters ([`World::caster_pass`]) into the shadow map (cleared to depth
    /// 1); then [`State::shadow`] for the camera passes. Nothing without a
    /// directional light.
    fn shadow_pass<D: Device>(&mut self, device: &mut D) -> Result<(), D::Error> {
        let light = self.state.lights.iter().enumerate().find_map(|(i, a)| {
            (a.light.kind == crate::light::LightKind::Directional).then_some((i, a.light.direction))
        });
        let view = light.and_then(|(i, d)| {
            crate::shadow::light_view(d, self.depth_ortho.far()).map(|v| (i, v))
        });
        let Some((light, view)) = view else {
            return Ok(());
        };
        let size = self.shadow_settings.size;
        let map = *self
            .shadow_map
            .get_or_insert_with(|| RenderTarget::with_attachments(size, size, false, true));
        let viewport = Viewport::full(size, size);
        let pass = Pass {
            target: Target::Texture(map),
            viewport,
            clear_color: None,
            clear_depth: Some(1.0),
        };
        let projection = self.depth_ortho.matrix();
        self.state.projection = projection;
        self.state.view = view;
        self.caster_pass(device, &pass)?;
        self.state.shadow = Some(ShadowFrame {
            map,
            world_to_map: crate::shadow::bias_matrix() * projection * view,
            light,
            settings: self.shadow_settings,
        });
        Ok(())
    }

    /// One pass of shadow casters into `pass`'s target and viewport, as the
    /// state's projection and view see them: every shadow-casting model's
    /// parts with [`crate::program::Builtin::DepthOnly`] (a masked part's
    /// with [`crate::program::Builtin::DepthOnlyMasked`], cut as it is
    /// drawn), depth written, the material's culling, no colour.
    fn caster_pass<D: Device>(&mut self, device: &mut D, pass: &Pass) -> Result<(), D::Error> {
        self.state.serial = State::next_serial();
        device.begin_pass(pass)?;
        let fresh = self.poses_fresh;
        for (_, e) in &mut self.entities {
            let e = posed(e, fresh);
            let Some(model) = e.as_model().filter(|m| m.cast_shadows) else {
                continue;
            };
            self.state.model = e.world_matrix();
            pose(e, &mut self.state.bone_matrices);
            for part in &model.mesh.parts {
                // A posed model's skinned buffer casts its shadow posed.
                let skinned = skins(&part.buffer, &self.state);
                // A masked part casts its shadow masked.
                let masked = part.material.alpha_cutoff().is_some();
                let program = crate::device::ProgramRef::Builtin(
                    crate::program::Builtin::depth_only(masked, skinned),
                );
                let mut parameters = part.material.draw_parameters(pass.viewport, program);
                parameters.depth_write = true;
                parameters.blend = crate::device::Blend::Opaque;
                let (uniforms, lights) = self.groups.record(&self.state, &part.material);
                device.draw(&Draw {
                    parameters,
                    program,
                    uniforms,
                    lights,
                    // The colour texture's alpha, for a mask.
                    textures: if masked {
                        part.material.textures()
                    } else {
                        Default::default()
                    },
                    geometry: &part.buffer,
                    indices: 0..part.buffer.indices().len() as u32,
                    instances: 1,
                    run: 0,
                })?;
            }
        }
        self.poses_fresh = true;
        device.end_pass(pass)
    }

    /// Beyond the course: the first enabled point light's cube shadow map,
    /// six passes (one a face, [`crate::shadow::CUBE_FACES`]) into the six
    /// squares of one depth target; then [`State::point_shadow`].
    fn point_shadow_passes<D: Device>(&mut self, device: &mut D) -> Result<(), D::Error> {
        let Some((light, position)) = self.state.lights.iter().enumerate().find_map(|(i, a)| {
            (a.light.kind == crate::light::LightKind::Point).then_some((i, a.position))
        }) else {
            return Ok(());
        };
        let settings = self.shadow_settings;
        let n = settings.size;
        let map = *self
            .point_map
            .get_or_insert_with(|| RenderTarget::with_attachments(6 * n, n, false, true));
        self.state.projection =
            crate::shadow::cube_face_projection(settings.point_near, settings.point_far);
        for face in 0..6 {
            let pass = Pass {
                target: Target::Texture(map),
                viewport: Viewport {
                    x: face * n,
                    y: 0,
                    width: n,
                    height: n,
                },
                clear_color: None,
                clear_depth: Some(1.0),
            };
            self.state.view = crate::shadow::cube_face_view(position, face as usize);
            self.caster_pass(device, &pass)?;
        }
        self.state.point_shadow = Some(crate::shadow::PointShadowFrame {
            map,
            light,
            settings,
        });
        Ok(())
    }

    /// Shows the shadow map over `viewport` on the screen, its depth as grey.
    fn draw_depth_map<D: Device>(
        &mut self,
        device: &mut D,
        viewport: Viewport,
        map: RenderTarget,
    ) -> Result<(), D::Error> {
        let pass = Pass {
            target: Target::Screen,
            viewport,
            clear_color: None,
            clear_depth: None,
        };
        // The unit quad (±0.5) scaled to clip space's ±1.
        self.state.projection = Mat4::IDENTITY;
        self.state.view = Mat4::IDENTITY;
        self.state.model = Mat4::from_scale(Vec3::new(2.0, 2.0, 1.0));
        self.state.bone_matrices.clear();
        self.state.serial = State::next_serial();
        device.begin_pass(&pass)?;
        let quad = crate::particles::unit_quad();
        let mut textures: [crate::device::TextureBinding<'_>; crate::device::MAX_TEXTURES] =
            Default::default();
        textures[0] = crate::device::TextureBinding::TargetDepth(map);
        let (uniforms, lights) = self.groups.record(&self.state, &self.overlay);
        device.draw(&Draw {
            parameters: DrawParameters {
                depth_test: crate::device::DepthTest::Always,
                depth_write: false,
                cull: crate::device::Cull::None,
                blend: crate::device::Blend::Opaque,
                ..DrawParameters::new(viewport)
            },
            program: crate::device::ProgramRef::Builtin(crate::program::Builtin::DepthView),
            uniforms,
            lights,
            textures,
            geometry: quad,
            indices: 0..quad.indices().len() as u32,
            instances: 1,
            run: 0,
        })?;
        device.end_pass(&pass)
    }

    /// Writes each emitter's particles, facing this pass's camera, into its
    /// stream for the pass.
    fn write_streams(&mut self, pass: usize) {
        let view = self.state.view;
        // By the emitters' list: a world of many models walks none of them.
        for i in 0..self.emitters.len() {
            if let Some(at) = self.position(self.emitters[i])
                && let Some(emitter) = self.entities[at].1.as_emitter_mut()
            {
                emitter.write_stream(pass, &view);
            }
        }
    }

    /// One camera's pass: the opaque parts in the world's order, then the
    /// transparent ones from the farthest to the nearest, by the eye-space
    /// depth of their bounds' centre; equal depths keep the world's order.
    /// A part that samples the pass's own target is left out of it (reading
    /// a texture while drawing into it is undefined in GL and refused by wgpu).
    fn draw_pass<D: Device>(
        &mut self,
        pass: &Pass,
        pass_index: usize,
        device: &mut D,
    ) -> Result<(), D::Error> {
        device.begin_pass(pass)?;
        // Skies first, centred on the camera, at the far plane.
        let eye = self.state.eye_position();
        // (A debug view shows surfaces: a sky has none.)
        let skies = self.show_skybox
            && self
                .state
                .debug_view
                .is_none_or(|v| v == crate::program::DebugView::Wireframe);
        for &id in self.skyboxes.iter().filter(|_| skies) {
            let Some(e) = self.position(id).map(|at| &self.entities[at].1) else {
                continue;
            };
            let Some(sky) = e.as_skybox() else {
                continue;
            };
            if sky.mesh.skeleton.is_some()
                && sky.mesh.parts.iter().any(|p| p.buffer.skin().is_some())
            {
                return Err(crate::device::FrameError::SkinnedSky {
                    sky: e.name.clone(),
                }
                .into());
            }
            let t = &e.transform;
            self.state.model = Mat4::from_scale_rotation_translation(t.scale, t.rotation, eye);
            self.state.bone_matrices.clear();
            for part in &sky.mesh.parts {
                let draw = sky_draw(
                    &part.buffer,
                    &part.material,
                    &mut self.groups,
                    &self.state,
                    pass,
                );
                device.draw(&draw)?;
            }
        }
        self.transparent.clear();
        let fresh = self.poses_fresh;
        // One decision a run of draws of one material (skinned or not).
        let mut decided: Option<Decision<'_>> = None;
        for (index, (_, e)) in self.entities.iter_mut().enumerate() {
            let e = posed(e, fresh);
            let Some(model) = model_matrix(e, &self.state.view) else {
                continue;
            };
            self.state.model = model;
            pose(e, &mut self.state.bone_matrices);
            for (part, (buffer, material)) in drawn_parts(e, pass_index).enumerate() {
                if samples_own_target(material, pass) {
                    continue;
                }
                if material.is_transparent() {
                    let centre = (self.state.view * model).transform_point3(buffer.centre());
                    self.transparent.push((centre.z, index as u32, part as u32));
                    continue;
                }
                let decision =
                    Decision::memo(&mut decided, material, buffer, &self.state, pass, &*device)
                        .map_err(|why| refused(&e.name, why))?;
                let (uniforms, lights) = self.groups.record(&self.state, material);
                device.draw(&decision.draw(buffer, uniforms, lights))?;
            }
        }
        self.poses_fresh = true;
        // Far first: eye space looks down −Z, so the most negative z.
        // Unstable (allocation-free), made stable by the index tiebreak.
        self.transparent
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
        let mut decided: Option<Decision<'_>> = None;
        for &(_, index, p) in &self.transparent {
            let e = &self.entities[index as usize].1;
            if let (Some(model), Some((buffer, material))) = (
                model_matrix(e, &self.state.view),
                drawn_parts(e, pass_index).nth(p as usize),
            ) {
                self.state.model = model;
                pose(e, &mut self.state.bone_matrices);
                let decision =
                    Decision::memo(&mut decided, material, buffer, &self.state, pass, &*device)
                        .map_err(|why| refused(&e.name, why))?;
                let (uniforms, lights) = self.groups.record(&self.state, material);
                device.draw(&decision.draw(buffer, uniforms, lights))?;
            }
        }
        if self.state.debug_view == Some(crate::program::DebugView::Wireframe) {
            self.draw_wires(pass, pass_index, device)?;
        }
        if self.show_bones {
            self.draw_bones(pass, device)?;
        }
        device.end_pass(pass)
    }

    /// The wireframe view: every model part's triangle edges over the shaded
    /// pass, drawn by the wire program ([`crate::program::WIRE`]) from the
    /// part's wireframe copy (made once a buffer and generation, kept while
    /// the buffer lives), posed as the part is.
    fn draw_wires<D: Device>(
        &mut self,
        pass: &Pass,
        pass_index: usize,
        device: &mut D,
    ) -> Result<(), D::Error> {
        let mut decided: Option<Decision<'_>> = None;
        for (_, e) in &self.entities {
            // Models only: an emitter's or a billboard's stream is new
            // every frame.
            if e.as_model().is_none() {
                continue;
            }
            let Some(model) = model_matrix(e, &self.state.view) else {
                continue;
            };
            self.state.model = model;
            pose(e, &mut self.state.bone_matrices);
            for (buffer, material) in drawn_parts(e, pass_index) {
                if samples_own_target(material, pass) {
                    continue;
                }
                let wire = match self.wires.get(&buffer.id()) {
                    Some((generation, _, wire)) if *generation == buffer.generation() => {
                        std::sync::Arc::clone(wire)
                    }
                    _ => {
                        let wire = std::sync::Arc::new(buffer.wireframe());
                        self.wires
                            .retain(|_, (_, alive, _)| alive.strong_count() > 0);
                        self.wires.insert(
                            buffer.id(),
                            (
                                buffer.generation(),
                                buffer.liveness(),
                                std::sync::Arc::clone(&wire),
                            ),
                        );
                        wire
                    }
                };
                let decision = Decision::memo(
                    &mut decided,
                    &self.wire_material,
                    &wire,
                    &self.state,
                    pass,
                    &*device,
                )
                .map_err(|why| refused(&e.name, why))?;
                let (uniforms, lights) = self.groups.record(&self.state, &self.wire_material);
                device.draw(&decision.draw(&wire, uniforms, lights))?;
            }
        }
        Ok(())
    }

    /// Every skeleton's bones as camera-facing lines (thin quads), from each
    /// joint to its parent's, in eye space, streamed into one buffer and
    /// drawn unlit over the pass.
    fn draw_bones<D: Device>(&mut self, pass: &Pass, device: &mut D) -> Result<(), D::Error> {
        self.bone_vertices.clear();
        self.bone_indices.clear();
        let view = self.state.view;
        for (_, e) in &self.entities {
            let Some(model) = e.as_model() else { continue };
            let Some(skeleton) = &model.mesh.skeleton else {
                continue;
            };
            skeleton.globals_into(model.frame, model.parents(), &mut self.bone_globals);
            let to_eye = view * e.world_matrix();
            for (i, parent) in model.parents().iter().enumerate() {
                let (Some(p), Some(child)) = (parent, self.bone_globals.get(i)) else {
                    continue;
                };
                let Some(from) = self.bone_globals.get(*p) else {
                    continue;
                };
                let a = to_eye.transform_point3(from.w_axis.truncate());
                let b = to_eye.transform_point3(child.w_axis.truncate());
                let mid = 0.5 * (a + b);
                // Across the segment and the line of sight: 1/125 of the
                // distance wide (about 1/150 of the view's height at 60°).
                let Some(across) = (b - a).cross(mid).try_normalize() else {
                    continue;
                };
                let side = across * 0.004 * mid.length();
                let first = self.bone_vertices.len() as u32;
                for corner in [a - side, a + side, b + side, b - side] {
                    self.bone_vertices.push(crate::mesh::Vertex::new(
                        corner,
                        glam::Vec2::ZERO,
                        Vec3::Z,
                    ));
                }
                self.bone_indices.extend_from_slice(&[
                    first,
                    first + 1,
                    first + 2,
                    first,
                    first + 2,
                    first + 3,
                ]);
            }
        }
        if self.bone_indices.is_empty() {
            return Ok(());
        }
        let rewritten = self
            .bone_lines
            .as_mut()
            .and_then(std::sync::Arc::get_mut)
            .is_some_and(|b| b.rewrite(&self.bone_vertices, &self.bone_indices).is_ok());
        if !rewritten {
            match Buffer::new(self.bone_vertices.clone(), self.bone_indices.clone()) {
                Ok(b) => self.bone_lines = Some(std::sync::Arc::new(b)),
                Err(_) => return Ok(()),
            }
        }
        let Some(lines) = &self.bone_lines else {
            return Ok(());
        };
        // The quads are in eye space: the model matrix undoes the view.
        self.state.model = view.inverse();
        self.state.bone_matrices.clear();
        let mut draw = draw_of(
            lines,
            &self.bone_material,
            &mut self.groups,
            &self.state,
            pass,
        );
        draw.parameters.depth_test = crate::device::DepthTest::Always;
        draw.parameters.blend = crate::device::Blend::Opaque;
        device.draw(&draw)
    }

    fn collect_lights(&mut self) {
        self.state.lights.clear();
        let mut enabled = 0;
        for &id in &self.lights {
            let Some(at) = self.entities.binary_search_by_key(&id, |(i, _)| *i).ok() else {
                continue;
            };
            let entity = &self.entities[at].1;
            let Some(light) = entity.as_light().filter(|l| l.enabled) else {
                continue;
            };
            if let Err(e) = light.check() {
                if !self.warned_bad_light {
                    self.warned_bad_light = true;
                    log::warn!("light {:?} is left out: {e}", entity.name);
                }
                continue;
            }
            enabled += 1;
            let room = match self.clustering {
                crate::clusters::Clustering::Never => MAX_LIGHTS,
                _ => crate::clusters::MAX_CLUSTER_LIGHTS,
            };
            if self.state.lights.len() < room {
                self.state.lights.push(ActiveLight {
                    light: *light,
                    position: entity.world_matrix().w_axis.truncate(),
                });
            }
        }
        let room = self.state.lights.len();
        if enabled > room && !self.warned_too_many_lights {
            self.warned_too_many_lights = true;
            let path = match self.clustering {
                crate::clusters::Clustering::Never => "shaders take (clustering is off)",
                _ => "the light buffer takes",
            };
            log::warn!(
                "{enabled} lights are enabled but {path} {room}: the last {} are dropped",
                enabled - room
            );
        }
    }
}

/// Entity `e`, its model posed for this frame first unless the frame's
/// poses are `fresh` (the frame's first pass poses each model as it walks
/// them).
#[inline]
fn posed(e: &mut crate::entity::Entity, fresh: bool) -> &crate::entity::Entity {
    if !fresh && let Some(model) = e.as_model_mut() {
        model.refresh_pose();
    }
    e
}

/// Entity `e`'s bone matrices, as this frame posed it, into `out` (Practice
/// 9; empty for what has no skeleton).
#[inline]
fn pose(e: &crate::entity::Entity, out: &mut Vec<Mat4>) {
    out.clear();
    if let Some(model) = e.as_model() {
        out.extend_from_slice(model.pose());
    }
}

/// The eye-space boxes (`[min, max]`) of what camera pass `pass` draws
/// with the lighting program (through `state.view`), into `out`: every lit
/// fragment lies in one. `false` where that cannot be known: a posed skin
/// (its vertices leave the mesh's box), a program of the user's.
fn lit_boxes(
    entities: &[(EntityId, crate::entity::Entity)],
    state: &State,
    view: &Mat4,
    pass: usize,
    show_skybox: bool,
    out: &mut Vec<[Vec3; 2]>,
) -> bool {
    out.clear();
    for (_, e) in entities {
        if let Some(sky) = e.as_skybox() {
            // The shipped sky is unlit; a sky of the user's program, unknown.
            if show_skybox && sky.mesh.parts.iter().any(|p| p.material.shader().is_some()) {
                return false;
            }
            continue;
        }
        let Some(model) = model_matrix(e, view) else {
            continue;
        };
        let posed = e.as_model().is_some_and(|m| !m.pose().is_empty());
        let model_view = *view * model;
        let linear = glam::Mat3::from_mat4(model_view);
        for (buffer, material) in drawn_parts(e, pass) {
            match material.program(state) {
                crate::device::ProgramRef::Custom(_) => return false,
                crate::device::ProgramRef::Builtin(b) if !b.is_lighting() => continue,
                crate::device::ProgramRef::Builtin(_) => {}
            }
            if posed && buffer.skin().is_some() {
                return false;
            }
            let Some(bounds) = buffer.bounds() else {
                continue;
            };
            let mut push = |[lo, hi]: [Vec3; 2]| {
                let centre = model_view.transform_point3(0.5 * (lo + hi));
                let half = 0.5 * (hi - lo);
                let reach = linear.x_axis.abs() * half.x
                    + linear.y_axis.abs() * half.y
                    + linear.z_axis.abs() * half.z;
                out.push([centre - reach, centre + reach]);
            };
            match buffer.cover() {
                Some(boxes) => boxes.iter().copied().for_each(&mut push),
                None => push([bounds.0, bounds.1]),
            }
        }
    }
    true
}

/// Whether `material` samples the render target `pass` draws into.
#[inline]
fn samples_own_target(material: &Material, pass: &Pass) -> bool {
    match pass.target {
        Target::Screen => false,
        Target::Texture(t) => {
            let slots = material.textures();
            slots.contains(&crate::device::TextureBinding::Target(t))
                || slots.contains(&crate::device::TextureBinding::TargetDepth(t))
        }
    }
}

/// The model matrix entity `e` draws with, seen through `view`, once for
/// all its parts: a model's transform; a billboard's, turned to the camera;
/// the identity for an emitter (its stream is in world space). `None` for
/// what does not draw.
#[inline]
fn model_matrix(e: &crate::entity::Entity, view: &Mat4) -> Option<Mat4> {
    match e.kind() {
        EntityKind::Model(_) => Some(e.world_matrix()),
        EntityKind::Billboard(b) => Some(match &e.parent {
            None => b.model_matrix(view, &e.transform),
            // Its place and size through its parents (it faces the camera
            // whatever their turn).
            Some(p) => {
                let (scale, rotation, position) = p.global.to_scale_rotation_translation();
                b.model_matrix(
                    view,
                    &crate::transform::Transform {
                        position,
                        rotation,
                        scale,
                    },
                )
            }
        }),
        EntityKind::Emitter(_) => Some(Mat4::IDENTITY),
        EntityKind::Empty
        | EntityKind::Camera(_)
        | EntityKind::Light(_)
        | EntityKind::Skybox(_) => None,
    }
}

/// The parts entity `e` draws in camera pass `pass`, each its geometry and
/// its material: a model's mesh parts; a billboard's quad, shared; an
/// emitter's stream for this pass, while it has particles.
fn drawn_parts(
    e: &crate::entity::Entity,
    pass: usize,
) -> impl Iterator<Item = (&std::sync::Arc<Buffer>, &Material)> {
    let (parts, one): (&[crate::mesh::MeshPart], _) = match e.kind() {
        EntityKind::Model(model) => (&model.mesh.parts, None),
        EntityKind::Billboard(b) => (&[], Some((crate::particles::unit_quad(), &b.material))),
        EntityKind::Emitter(em) if !em.particles().is_empty() => {
            (&[], em.stream(pass).map(|stream| (stream, &em.material)))
        }
        _ => (&[], None),
    };
    parts.iter().map(|p| (&p.buffer, &p.material)).chain(one)
}

/// The draw of one unposed buffer with its material in a pass (a sky,
/// the bones' lines): everything the material decides.
fn draw_of<'a>(
    geometry: &'a std::sync::Arc<Buffer>,
    material: &'a Material,
    groups: &'a mut DrawGroups,
    state: &'a State,
    pass: &Pass,
) -> Draw<'a> {
    let decision = match Decision::of(material, false, state, pass, &|_| None) {
        Ok(d) => d,
        Err(_) => unreachable!("only skinned geometry is refused"),
    };
    let (uniforms, lights) = groups.record(state, material);
    decision.draw(geometry, uniforms, lights)
}

/// Why the frame refuses a draw ([`Decision::memo`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Refusal {
    /// A posed skinned buffer under this program, which cannot skin.
    CannotSkin(&'static str),
    /// A built-in normal-mapped draw of a buffer without tangents.
    NoTangents,
}

/// The frame's refusal of a draw of model `model`.
#[cold]
fn refused<E: From<crate::device::FrameError>>(model: &str, why: Refusal) -> E {
    let model = model.to_owned();
    match why {
        Refusal::CannotSkin(program) => crate::device::FrameError::CannotSkin { model, program },
        Refusal::NoTangents => crate::device::FrameError::NoTangents { model },
    }
    .into()
}

/// Whether `geometry` is drawn skinned: it has bone influences and the
/// model drawing it a pose.
#[inline]
fn skins(geometry: &Buffer, state: &State) -> bool {
    !state.bone_matrices.is_empty() && geometry.skin().is_some()
}

/// What a material decides for its draws in a pass (skinned or not): the
/// program, the textures by unit and the states. The same for each of
/// them, so a run of draws of one material decides once.
#[derive(Clone, Copy)]
struct Decision<'a> {
    material: *const Material,
    skinned: bool,
    /// A built-in program reads the material's normal map (and so the
    /// geometry's tangents).
    normal_mapped: bool,
    program: crate::device::ProgramRef,
    textures: [crate::device::TextureBinding<'a>; crate::device::MAX_TEXTURES],
    parameters: crate::device::DrawParameters,
    /// Its draws' [`Draw::run`].
    run: u64,
}

impl<'a> Decision<'a> {
    /// The decision for `material` drawing `geometry` in `pass`: `decided`'s
    /// if it is `material`'s (the draw before was of the same run), else a
    /// new one, kept in `decided`. Refused as [`Decision::of`] refuses.
    fn memo<'d, D: Device + ?Sized>(
        decided: &'d mut Option<Self>,
        material: &'a Material,
        geometry: &Buffer,
        state: &State,
        pass: &Pass,
        device: &D,
    ) -> Result<&'d Self, Refusal> {
        let skinned = skins(geometry, state);
        if !decided
            .as_ref()
            .is_some_and(|d| d.is_for(material, skinned))
        {
            *decided = Some(
                Self::of(material, skinned, state, pass, &|h| {
                    device.program_interface(h)
                })
                .map_err(Refusal::CannotSkin)?,
            );
        }
        let decision = decided.as_ref().expect("decided above");
        // A normal map turns the tangent frame: without tangents the
        // shaders would read zeros and normalize them into NaN.
        if decision.normal_mapped && geometry.tangents().is_none() {
            return Err(Refusal::NoTangents);
        }
        Ok(decision)
    }

    /// What `material` decides in `pass`, drawing skinned geometry or not;
    /// `Err` with the program's name where skinned geometry meets a
    /// program that cannot skin (it would be drawn unposed): a built-in one
    /// with no skinned variant, or a user's whose interface does not skin
    /// ([`crate::program::ProgramInterface::skins`]; `interface` gives a user's
    /// program's, [`Device::program_interface`]).
    fn of(
        material: &'a Material,
        skinned: bool,
        state: &State,
        pass: &Pass,
        interface: &dyn Fn(
            crate::shader::ShaderHandle,
        ) -> Option<&'static crate::program::ProgramInterface>,
    ) -> Result<Self, &'static str> {
        let mut program = material.program(state);
        // A debug view draws every part but the sky box with the debug
        // program: the geometry as the lighting program sees it.
        if let Some(view) = state.debug_view
            && view != crate::program::DebugView::Wireframe
            && program != crate::device::ProgramRef::Builtin(crate::program::Builtin::Skybox)
        {
            // The light-count view reads the cluster grid (built for it
            // whatever the frame's lights: World::clustered).
            let debug = if view == crate::program::DebugView::LightCount {
                crate::program::Builtin::DebugClustered
            } else {
                crate::program::Builtin::Debug
            };
            let program = crate::device::ProgramRef::Builtin(if skinned {
                debug.skinned_variant().unwrap_or(debug)
            } else {
                debug
            });
            let mut parameters = material.draw_parameters(pass.viewport, program);
            parameters.color_write = true;
            (
                parameters.depth_test,
                parameters.depth_write,
                parameters.blend,
            ) = if view == crate::program::DebugView::Overdraw {
                // Every fragment counts: added, none hidden.
                (
                    crate::device::DepthTest::Always,
                    false,
                    crate::device::Blend::Add,
                )
            } else {
                (
                    crate::device::DepthTest::Less,
                    true,
                    crate::device::Blend::Opaque,
                )
            };
            return Ok(Self {
                material,
                skinned,
                normal_mapped: false,
                program,
                textures: Default::default(),
                parameters,
                run: Draw::next_run(),
            });
        }
        // A skinned buffer of a posed model: its program's skinned variant,
        // or a user's program that skins.
        match program {
            crate::device::ProgramRef::Builtin(b) if skinned => {
                program = crate::device::ProgramRef::Builtin(b.skinned_variant().ok_or(b.name())?);
            }
            crate::device::ProgramRef::Custom(h) if skinned => {
                // A handle no program is registered as: the device's error.
                if let Some(interface) = interface(h)
                    && !interface.skins()
                {
                    return Err(interface.name);
                }
            }
            _ => {}
        }
        let mut textures = material.textures();
        if let crate::device::ProgramRef::Builtin(b) = program
            && b.shadows() == Some(true)
        {
            if let Some(shadow) = &state.shadow {
                textures[crate::program::SHADOW_SAMPLER.unit as usize] =
                    crate::device::TextureBinding::TargetDepth(shadow.map);
            }
            if let Some(point) = &state.point_shadow {
                textures[crate::program::POINT_SHADOW_SAMPLER.unit as usize] =
                    crate::device::TextureBinding::TargetDepth(point.map);
            }
        }
        // A user's depth-only program is masked as the shipped one is: its
        // interface, the device's, says it writes no colour.
        let mut parameters = material.draw_parameters(pass.viewport, program);
        if let crate::device::ProgramRef::Custom(h) = program
            && let Some(i) = interface(h)
        {
            parameters.color_write = i.writes_color;
        }
        let normal_mapped = material.normal_texture().is_some()
            && matches!(program, crate::device::ProgramRef::Builtin(b) if b.maps() == Some(true));
        Ok(Self {
            material,
            skinned,
            normal_mapped,
            program,
            textures,
            parameters,
            run: Draw::next_run(),
        })
    }

    /// Whether it is what `material` decides for `skinned` geometry (in
    /// the pass it was made for).
    fn is_for(&self, material: &Material, skinned: bool) -> bool {
        std::ptr::eq(self.material, material) && self.skinned == skinned
    }

    /// The draw of `geometry`, whole, once, with its uniform groups and
    /// the pass's light buffers.
    fn draw<'d>(
        &self,
        geometry: &'d std::sync::Arc<Buffer>,
        uniforms: DrawUniforms<'d>,
        lights: Option<LightBuffers<'d>>,
    ) -> Draw<'d>
    where
        'a: 'd,
    {
        Draw {
            parameters: self.parameters,
            program: self.program,
            uniforms,
            lights,
            textures: self.textures,
            geometry,
            indices: 0..geometry.indices().len() as u32,
            instances: 1,
            run: self.run,
        }
    }
}

/// The draw of one part of a sky: [`crate::program::Builtin::Skybox`] unless the material
/// has a shader of its own, no depth writes, and no depth test (it is drawn
/// first, at the far plane), whatever the material says.
fn sky_draw<'a>(
    geometry: &'a std::sync::Arc<Buffer>,
    material: &'a Material,
    groups: &'a mut DrawGroups,
    state: &'a State,
    pass: &Pass,
) -> Draw<'a> {
    let mut draw = draw_of(geometry, material, groups, state, pass);
    draw.program = match material.shader() {
        Some(own) => crate::device::ProgramRef::Custom(own),
        None => crate::device::ProgramRef::Builtin(crate::program::Builtin::Skybox),
    };
    draw.parameters.depth_write = false;
    draw.parameters.depth_test = crate::device::DepthTest::Always;
    draw.parameters.color_write = true;
    draw
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{Mat4, Vec4};

    use super::*;
    use crate::camera::{Camera, Viewport};
    use crate::light::Light;
    use crate::material::Material;
    use crate::mesh::{Buffer, Mesh, Vertex};
    use crate::uniforms::{UniformBlock, UniformId};

    fn camera() -> Entity {
        Entity::camera(
            "cam",
            Camera::perspective(60.0, 0.1, 100.0, Viewport::full(64, 48)),
        )
    }

    #[test]
    fn a_camera_over_no_pixel_makes_no_pass() {
        let mut w = World::new();
        w.add(camera());
        w.add(Entity::camera(
            "minimized",
            Camera::perspective(60.0, 0.1, 100.0, Viewport::full(0, 48)),
        ));
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        assert_eq!(r.cameras, 1, "the 0 × 48 camera made no pass");
    }

    #[test]
    fn add_and_remove_keep_camera_and_light_lists() {
        let mut w = World::new();
        let c1 = w.add(camera());
        let l1 = w.add(Entity::light(
            "sun",
            Light::directional(Vec3::ONE, Vec3::ONE),
        ));
        let m = w.add(Entity::model("m", Arc::new(Mesh::new())));
        let c2 = w.add(camera());
        let l2 = w.add(Entity::light("bulb", Light::point(Vec3::X, 0.2)));
        assert_eq!(w.cameras(), &[c1, c2]);
        assert_eq!(w.lights(), &[l1, l2]);
        assert_eq!(w.len(), 5);

        assert!(w.remove(l1).and_then(|e| e.as_light().copied()).is_some());
        assert_eq!(w.lights(), &[l2]);
        assert!(w.remove(c2).is_some());
        assert_eq!(w.cameras(), &[c1]);
        assert!(w.remove(m).is_some());
        assert_eq!(w.cameras(), &[c1]);
        assert_eq!(w.lights(), &[l2]);
        assert!(w.remove(m).is_none(), "removed twice");
        assert!(w.get(m).is_none());
        // Ids are not reused.
        let l3 = w.add(Entity::light("again", Light::point(Vec3::Y, 0.0)));
        assert_ne!(l3, l1);
        assert_eq!(w.lights(), &[l2, l3]);
        assert_eq!(w.len(), 3);
    }

    /// Records every draw as the uniform block the draw produced.
    #[derive(Default)]
    struct Recorder {
        cameras: usize,
        draws: Vec<UniformBlock>,
    }

    impl Device for Recorder {
        type Error = crate::device::FrameError;
        fn begin_pass(&mut self, _: &Pass) -> Result<(), Self::Error> {
            self.cameras += 1;
            Ok(())
        }
        fn program_interface(
            &self,
            _: crate::shader::ShaderHandle,
        ) -> Option<&'static crate::program::ProgramInterface> {
            None
        }

        fn draw(&mut self, draw: &Draw<'_>) -> Result<(), Self::Error> {
            let mut block = UniformBlock::new();
            draw.uniforms.write_all(&mut block);
            self.draws.push(block);
            Ok(())
        }
    }

    fn triangle_mesh(color: Vec4) -> Arc<Mesh> {
        let v = |x, y| Vertex::new(Vec3::new(x, y, 0.0), glam::Vec2::ZERO, Vec3::Z);
        let buffer =
            Buffer::new(vec![v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)], vec![0, 1, 2]).unwrap();
        let mut mesh = Mesh::new();
        mesh.add_buffer(Arc::new(buffer), Material::with_color(color));
        Arc::new(mesh)
    }

    #[test]
    fn a_child_moves_with_its_parents_in_every_kind_and_cycles_are_refused() {
        use crate::transform::Transform;
        let mut w = World::new();
        let cam = w.add(camera());
        // A root turned 90° about +Y at (1, 0, 0), a group under it moved
        // 2 along its −Z, a model and a point light under that.
        let root = w.add(
            Entity::new("root", EntityKind::Empty).with_transform(Transform {
                position: Vec3::X,
                rotation: glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
                scale: Vec3::ONE,
            }),
        );
        let group = w.add(Entity::new("group", EntityKind::Empty).with_position(-2.0 * Vec3::Z));
        let model = w.add(
            Entity::model("m", triangle_mesh(Vec4::ONE)).with_position(Vec3::new(0.0, 0.5, 0.0)),
        );
        let bulb = w.add(Entity::light("bulb", Light::point(Vec3::ONE, 0.0)));
        w.set_parent(group, Some(root)).unwrap();
        w.set_parent(model, Some(group)).unwrap();
        w.set_parent(bulb, Some(group)).unwrap();
        assert_eq!(w.parent(model), Some(group));
        assert_eq!(w.children(group).collect::<Vec<_>>(), [model, bulb]);
        // −Z turned 90° about +Y is −X: the group sits at (1 − 2, 0, 0).
        let at = w.global_matrix(model).unwrap().w_axis.truncate();
        assert!(at.abs_diff_eq(Vec3::new(-1.0, 0.5, 0.0), 1e-6), "{at}");
        // Cycles and strangers are refused, and nothing changes.
        assert_eq!(
            w.set_parent(root, Some(model)),
            Err(ParentError::Cycle {
                child: root,
                parent: model
            })
        );
        assert_eq!(
            w.set_parent(root, Some(root)).unwrap_err(),
            ParentError::Cycle {
                child: root,
                parent: root
            }
        );
        let gone = EntityId(999);
        assert_eq!(
            w.set_parent(model, Some(gone)),
            Err(ParentError::NoEntity(gone))
        );
        assert_eq!(w.parent(root), None);
        // The frame draws the model and places the light through both.
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        let view = w.get(cam).unwrap().transform.matrix().inverse();
        let model_view = r.draws[0].mat4(UniformId::MODEL_VIEW);
        let expected = view * w.global_matrix(model).unwrap();
        assert!(
            model_view.abs_diff_eq(expected, 1e-6),
            "{model_view} {expected}"
        );
        let light = r.draws[0].lights().next().unwrap();
        let eye = view.transform_point3(Vec3::new(-1.0, 0.0, 0.0));
        assert!(
            light.vector.truncate().abs_diff_eq(eye, 1e-6),
            "{:?}",
            light.vector
        );
        // Moving the root moves them; removing the group makes its children
        // roots, where their own transforms put them.
        w.get_mut(root).unwrap().transform.position = Vec3::new(0.0, 3.0, 0.0);
        let at = w.global_matrix(model).unwrap().w_axis.truncate();
        assert!(at.abs_diff_eq(Vec3::new(-2.0, 3.5, 0.0), 1e-6), "{at}");
        w.remove(group);
        assert_eq!(w.parent(model), None);
        assert_eq!(
            w.global_matrix(model).unwrap().w_axis.truncate(),
            Vec3::new(0.0, 0.5, 0.0)
        );
    }

    #[test]
    fn draw_fills_state_and_prepares_every_buffer() {
        let mut w = World::new();
        w.set_ambient(Vec3::splat(0.2));
        let cam = w.add(camera().with_position(Vec3::new(0.0, 0.0, 4.0)));
        w.add(Entity::light(
            "sun",
            Light::directional(Vec3::ONE, Vec3::ONE),
        ));
        let mut off = Light::point(Vec3::Y, 0.0);
        off.enabled = false;
        w.add(Entity::light("off", off));
        w.add(
            Entity::light("bulb", Light::point(Vec3::X, 0.2))
                .with_position(Vec3::new(0.0, 0.0, 5.0)),
        );
        w.add(Entity::model("a", triangle_mesh(Vec4::ONE)).with_position(Vec3::X));
        w.add(Entity::model(
            "b",
            triangle_mesh(Vec4::new(1.0, 0.0, 0.0, 1.0)),
        ));

        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        assert_eq!(r.cameras, 1);
        assert_eq!(r.draws.len(), 2);
        let first = &r.draws[0];
        assert_eq!(
            first.int(UniformId::NUM_LIGHTS),
            2,
            "disabled light skipped"
        );
        assert_eq!(first.vec3(UniformId::AMBIENT), Vec3::splat(0.2));
        let lights: Vec<_> = first.lights().collect();
        // The bulb at z = 5 is 1 unit behind the camera at z = 4.
        assert!((lights[1].vector - Vec4::new(0.0, 0.0, 1.0, 1.0)).length() < 1e-6);
        assert_eq!(lights[0].vector.w, 0.0);
        let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -4.0));
        let mv = first.mat4(UniformId::MODEL_VIEW);
        assert!(mv.abs_diff_eq(view * Mat4::from_translation(Vec3::X), 1e-6));
        assert_eq!(
            r.draws[1].vec4(UniformId::MATERIAL_COLOR),
            Vec4::new(1.0, 0.0, 0.0, 1.0)
        );

        // Removing the camera draws nothing.
        w.remove(cam);
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        assert_eq!((r.cameras, r.draws.len()), (0, 0));
    }

    #[test]
    fn opaque_parts_first_then_transparent_back_to_front() {
        let mut w = World::new();
        w.add(camera().with_position(Vec3::new(0.0, 0.0, 4.0)));
        let glass = |a: f32| Vec4::new(1.0, 1.0, 1.0, a);
        // In the world's order: near glass, opaque, far glass, a part that
        // writes no depth in between, and a second far glass at the same depth.
        w.add(
            Entity::model("near", triangle_mesh(glass(0.5)))
                .with_position(Vec3::new(0.0, 0.0, 1.0)),
        );
        w.add(
            Entity::model("opaque", triangle_mesh(glass(1.0)))
                .with_position(Vec3::new(0.0, 0.0, -9.0)),
        );
        w.add(
            Entity::model("far", triangle_mesh(glass(0.25)))
                .with_position(Vec3::new(0.0, 0.0, -3.0)),
        );
        let mut no_depth = Material::with_color(Vec4::new(0.0, 1.0, 0.0, 1.0));
        no_depth.set_depth_write(false);
        let mut mesh = Mesh::new();
        mesh.add_buffer(triangle_mesh(Vec4::ONE).parts[0].buffer.clone(), no_depth);
        w.add(Entity::model("mid", Arc::new(mesh)));
        w.add(
            Entity::model("far too", triangle_mesh(glass(0.75)))
                .with_position(Vec3::new(0.0, 0.0, -3.0)),
        );
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        let order: Vec<Vec4> = r
            .draws
            .iter()
            .map(|d| d.vec4(UniformId::MATERIAL_COLOR))
            .collect();
        assert_eq!(
            order,
            [
                glass(1.0),
                glass(0.25),
                glass(0.75),
                Vec4::new(0.0, 1.0, 0.0, 1.0),
                glass(0.5)
            ],
            "opaque; then far, far too (same depth: the world's order), mid, near"
        );
        assert!(glass(0.5).w < 1.0 && Material::with_color(glass(0.5)).is_transparent());
        assert!(
            !Material::new().is_transparent(),
            "blending alone does not make a part transparent"
        );
    }

    #[test]
    fn lights_beyond_max_are_dropped_without_clustering() {
        let mut w = World::new();
        w.set_clustering(crate::clusters::Clustering::Never);
        w.add(camera());
        for i in 0..MAX_LIGHTS + 3 {
            w.add(Entity::light(
                format!("l{i}"),
                Light::point(Vec3::ONE, i as f32),
            ));
        }
        w.add(Entity::model("m", triangle_mesh(Vec4::ONE)));
        static WARNINGS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        struct CountWarnings;
        impl log::Log for CountWarnings {
            fn enabled(&self, m: &log::Metadata<'_>) -> bool {
                m.level() == log::Level::Warn
            }
            fn log(&self, r: &log::Record<'_>) {
                if r.level() == log::Level::Warn
                    && r.args().to_string().contains("lights are enabled")
                {
                    WARNINGS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                }
            }
            fn flush(&self) {}
        }
        let _ = log::set_logger(&CountWarnings);
        log::set_max_level(log::LevelFilter::Warn);
        let mut r = Recorder::default();
        for _ in 0..5 {
            r.draws.clear();
            w.draw(&mut r).unwrap();
        }
        assert_eq!(
            WARNINGS.load(std::sync::atomic::Ordering::SeqCst),
            1,
            "warned once, not every frame"
        );
        assert_eq!(r.draws[0].int(UniformId::NUM_LIGHTS), MAX_LIGHTS as i32);
        // The first MAX_LIGHTS in the world's order are kept.
        let atts: Vec<f32> = r.draws[0].lights().map(|l| l.linear_attenuation).collect();
        assert_eq!(atts, (0..MAX_LIGHTS).map(|i| i as f32).collect::<Vec<_>>());
        assert!(w.warned_too_many_lights);
    }

    #[test]
    fn past_the_light_buffer_lights_are_dropped_and_bad_lights_are_left_out() {
        let mut w = World::new();
        w.add(camera());
        let mut bad = Light::point(Vec3::ONE, 0.0);
        bad.range = Some(-1.0);
        w.add(Entity::light("bad", bad));
        let n = crate::clusters::MAX_CLUSTER_LIGHTS + 5;
        for i in 0..n {
            w.add(Entity::light(
                format!("l{i}"),
                Light::point(Vec3::ONE, i as f32),
            ));
        }
        w.add(Entity::model("m", triangle_mesh(Vec4::ONE)));
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        let kept = crate::clusters::MAX_CLUSTER_LIGHTS;
        assert_eq!(w.state.lights.len(), kept);
        assert!(w.state.grid.active());
        assert_eq!(w.state.grid.lights().len(), kept);
        // The bad one left out, the first `kept` good ones kept in order.
        assert_eq!(w.state.grid.lights()[0].linear_attenuation, 0.0);
        assert_eq!(
            w.state.grid.lights()[kept - 1].linear_attenuation,
            (kept - 1) as f32
        );
        assert!(w.warned_too_many_lights && w.warned_bad_light);
        // The course's path for the material: lights[] holds the first 16.
        assert_eq!(r.draws[0].int(UniformId::NUM_LIGHTS), MAX_LIGHTS as i32);
        assert_eq!(r.draws[0].int(UniformId::CLUSTER_LIGHTS), kept as i32);
        // Never clustering: the course's 16, and the grid unused.
        w.set_clustering(crate::clusters::Clustering::Never);
        w.draw(&mut r).unwrap();
        assert_eq!(w.state.lights.len(), MAX_LIGHTS);
        assert!(!w.state.grid.active());
    }

    #[test]
    fn model_bounds_follow_the_model_transforms() {
        let mut w = World::new();
        assert_eq!(w.model_bounds(), None);
        // The triangle spans (0,0,0)..(1,1,0); turned 90° about Z it spans (-1,0,0)..(0,1,0).
        let turned = crate::transform::Transform {
            position: Vec3::new(0.0, 0.0, 2.0),
            rotation: glam::Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            scale: Vec3::ONE,
        };
        w.add(Entity::model("a", triangle_mesh(Vec4::ONE)).with_transform(turned));
        w.add(
            Entity::light("not a model", Light::point(Vec3::ONE, 0.0))
                .with_position(Vec3::splat(9.0)),
        );
        let (lo, hi) = w.model_bounds().unwrap();
        assert!((lo - Vec3::new(-1.0, 0.0, 2.0)).length() < 1e-6, "{lo}");
        assert!((hi - Vec3::new(0.0, 1.0, 2.0)).length() < 1e-6, "{hi}");
    }

    #[test]
    fn a_playing_model_advances_at_its_fps_and_draws_with_its_pose() {
        use crate::mesh::{Bone, Keyframe, Skeleton};
        let mut mesh = Mesh::clone(&triangle_mesh(Vec4::ONE));
        let turn = |frame, angle: f32| Keyframe {
            frame,
            value: glam::Quat::from_rotation_z(angle),
        };
        mesh.skeleton = Some(Skeleton {
            last_frame: 10,
            fps: None,
            bones: vec![Bone {
                name: "root".into(),
                parent: None,
                inverse_pose: Mat4::IDENTITY,
                positions: Vec::new(),
                rotations: vec![turn(0.0, 0.0), turn(10.0, 1.0)],
                scales: Vec::new(),
            }],
        });
        let mesh = Arc::new(mesh);
        let mut w = World::new();
        w.add(camera());
        let id = w.add(Entity::model("dancer", Arc::clone(&mesh)));
        w.add(Entity::model("still", triangle_mesh(Vec4::ONE)));
        w.update(0.5);
        assert_eq!(
            w.get(id).unwrap().as_model().unwrap().frame,
            0.0,
            "not playing"
        );
        w.get_mut(id).unwrap().as_model_mut().unwrap().animate = true;
        w.update(0.5); // 16 fps: frame 8
        assert_eq!(w.get(id).unwrap().as_model().unwrap().frame, 8.0);
        w.update(0.25); // 12: wrapped past 10 to 2
        assert_eq!(w.get(id).unwrap().as_model().unwrap().frame, 2.0);

        /// Records each draw's bone matrices.
        #[derive(Default)]
        struct Bones(Vec<Vec<Mat4>>);
        impl Device for Bones {
            type Error = crate::device::FrameError;
            fn begin_pass(&mut self, _: &Pass) -> Result<(), Self::Error> {
                Ok(())
            }
            fn program_interface(
                &self,
                _: crate::shader::ShaderHandle,
            ) -> Option<&'static crate::program::ProgramInterface> {
                None
            }

            fn draw(&mut self, draw: &Draw<'_>) -> Result<(), Self::Error> {
                self.0.push(draw.uniforms.draw.bones().collect());
                Ok(())
            }
        }
        let mut r = Bones::default();
        w.draw(&mut r).unwrap();
        let expected = mesh.skeleton.as_ref().unwrap().pose(2.0);
        assert_eq!(
            r.0,
            vec![expected, Vec::new()],
            "the dancer posed, the still one not"
        );
    }

    #[test]
    fn the_bones_key_draws_one_line_a_bone_with_a_parent() {
        use crate::mesh::{Bone, Skeleton};
        let bone = |name: &str, parent: Option<&str>, y: f32| Bone {
            name: name.into(),
            parent: parent.map(Into::into),
            inverse_pose: Mat4::IDENTITY,
            positions: vec![crate::mesh::Keyframe {
                frame: 0.0,
                value: Vec3::new(0.0, y, 0.0),
            }],
            rotations: Vec::new(),
            scales: Vec::new(),
        };
        let mut mesh = Mesh::clone(&triangle_mesh(Vec4::ONE));
        mesh.skeleton = Some(Skeleton {
            last_frame: 1,
            fps: None,
            bones: vec![
                bone("a", None, 0.0),
                bone("b", Some("a"), 1.0),
                bone("c", Some("b"), 1.0),
            ],
        });
        let mut w = World::new();
        w.add(camera().with_position(Vec3::new(0.0, 1.0, 6.0)));
        w.add(Entity::model("m", Arc::new(mesh)));
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        assert_eq!(r.draws.len(), 1, "the model alone");
        w.set_show_bones(true);
        let mut r = Recorder::default();
        w.draw(&mut r).unwrap();
        assert_eq!(r.draws.len(), 2, "the model, then its bones");
        let lines = w.bone_lines.as_ref().unwrap();
        assert_eq!(
            lines.indices().len(),
            12,
            "two bones with a parent, a quad each"
        );
        // The second line runs from the joint at y = 1 to y = 2 (eye space,
        // the camera 6 back and 1 up): its vertices lie there.
        let ys: Vec<f32> = lines.vertices()[4..].iter().map(|v| v.position.y).collect();
        assert!(
            ys.iter()
                .all(|y| (y.abs() - 0.0).abs() < 0.05 || (y - 1.0).abs() < 0.05),
            "{ys:?}"
        );
    }

    #[test]
    fn an_entitys_speed_scales_its_hooks_time_and_the_sky_can_be_switched_off() {
        let mut w = World::new();
        let id = w.add(
            Entity::new("mover", EntityKind::Empty)
                .with_update(|e, dt| e.transform.move_by(Vec3::X * dt)),
        );
        let e = w.get_mut(id).unwrap();
        assert!(e.has_update());
        e.set_speed(2.0);
        e.set_speed(f32::NAN);
        e.set_speed(-1.0);
        assert_eq!(e.speed(), 2.0, "NaN and negative speeds are refused");
        w.update(0.25);
        assert_eq!(
            w.get(id).unwrap().transform.position,
            Vec3::new(0.5, 0.0, 0.0)
        );
        w.get_mut(id).unwrap().set_speed(0.0);
        w.update(1.0);
        assert_eq!(
            w.get(id).unwrap().transform.position,
            Vec3::new(0.5, 0.0, 0.0)
        );

        let mut w = World::new();
        w.add(camera().with_position(Vec3::new(0.0, 0.0, 4.0)));
        w.add(Entity::skybox("sky", triangle_mesh(Vec4::ONE)));
        w.add(Entity::model("m", triangle_mesh(Vec4::ONE)));
        let draws = |w: &mut World| {
            let mut r = Recorder::default();
            w.draw(&mut r).unwrap();
            r.draws.len()
        };
        assert!(w.show_skybox());
        assert_eq!(draws(&mut w), 2);
        w.set_show_skybox(false);
        assert_eq!(draws(&mut w), 1, "the sky is left out");
    }

    #[test]
    fn update_runs_hooks_with_dt() {
        let mut w = World::new();
        let id = w.add(
            Entity::new("mover", EntityKind::Empty)
                .with_update(|e, dt| e.transform.move_by(Vec3::X * dt)),
        );
        w.update(0.5);
        w.update(0.25);
        assert_eq!(
            w.get(id).unwrap().transform.position,
            Vec3::new(0.75, 0.0, 0.0)
        );
    }

    #[test]
    fn emitters_advance_in_fixed_steps_whatever_the_frames() {
        let make = || {
            let mut w = World::new();
            let mut e = crate::particles::Emitter::new(Material::new(), true);
            e.set_rate(20.0, 40.0).unwrap();
            e.set_velocity(Vec3::splat(-1.0), Vec3::splat(1.0)).unwrap();
            e.set_seed(5);
            let id = w.add(Entity::emitter("e", e));
            (w, id)
        };
        let particles = |w: &World, id| {
            w.get(id)
                .unwrap()
                .as_emitter()
                .unwrap()
                .particles()
                .to_vec()
        };
        // One update of 2 s, 120 of 1/60 s, and uneven frames summing to 2 s.
        let (mut a, ia) = make();
        a.update(2.0);
        let (mut b, ib) = make();
        for _ in 0..120 {
            b.update(1.0 / 60.0);
        }
        let (mut c, ic) = make();
        for dt in [0.013, 0.4, 0.087, 1.0, 0.5] {
            c.update(dt);
        }
        assert!(!particles(&a, ia).is_empty());
        assert_eq!(particles(&a, ia), particles(&b, ib));
        assert_eq!(particles(&a, ia), particles(&c, ic));
        assert_eq!(a.time(), 2.0);
    }
}
