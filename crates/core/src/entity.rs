//! Entities: things in the world with a transform — models, cameras, lights,
//! billboards and particle emitters.

use std::fmt;
use std::sync::Arc;

use glam::{Quat, Vec3};

use crate::camera::Camera;
use crate::light::Light;
use crate::mesh::Mesh;
use crate::particles::{Billboard, Emitter};
use crate::transform::Transform;

/// Identifies an entity in its [`crate::world::World`]. Ids are never reused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EntityId(pub(crate) u64);

/// A drawable entity's content: a shared mesh.
#[derive(Debug, Clone)]
pub struct Model {
    /// The mesh (shared: many models may draw one mesh).
    pub mesh: Arc<Mesh>,
    /// Whether it draws into the shadow map (Practice 8; on by default).
    pub cast_shadows: bool,
    /// Whether [`crate::world::World::update`] plays its skeleton's animation (the
    /// course's `animate`; off by default).
    pub animate: bool,
    /// Frames a second while it plays (the course's 16).
    pub fps: f32,
    /// The animation frame it is drawn at (the course's `currentFrame`),
    /// `0..last_frame`.
    pub frame: f32,
    /// Each bone's parent index, resolved once from the mesh's skeleton.
    parents: Vec<Option<usize>>,
    /// Its bones' final matrices at `frame`, as [`Model::refresh_pose`] last
    /// computed them.
    pose: Vec<glam::Mat4>,
}

/// The course's animation speed: 16 frames a second.
pub const DEFAULT_FPS: f32 = 16.0;

impl Model {
    /// A model drawing `mesh`, casting shadows, its animation (if its mesh
    /// has a skeleton) at frame 0, not playing, at its skeleton's rate
    /// ([`crate::Skeleton::fps`]) or the course's 16 fps.
    pub fn new(mesh: Arc<Mesh>) -> Self {
        let parents = mesh
            .skeleton
            .as_ref()
            .map(crate::mesh::Skeleton::parent_indices)
            .unwrap_or_default();
        let fps = mesh
            .skeleton
            .as_ref()
            .and_then(|s| s.fps)
            .unwrap_or(DEFAULT_FPS);
        Self {
            mesh,
            cast_shadows: true,
            animate: false,
            fps,
            frame: 0.0,
            parents,
            pose: Vec::new(),
        }
    }

    /// Advances its animation by `dt` seconds when it plays
    /// ([`crate::animation::advance`]: wrapped past the last frame).
    pub fn update_animation(&mut self, dt: f32) {
        if let (true, Some(s)) = (self.animate, &self.mesh.skeleton) {
            self.frame = crate::animation::advance(self.frame, self.fps, dt, s.last_frame);
        }
    }

    /// Each bone's parent index, resolved from the mesh's skeleton (again by
    /// [`Model::refresh_pose`] if the mesh's bone count changed).
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// Computes its bones' final matrices at [`Model::frame`] ([`Model::pose`];
    /// empty without a skeleton). [`crate::world::World::draw`] does it once a frame,
    /// for every pass to read. No allocation once the pose has room.
    #[inline]
    pub fn refresh_pose(&mut self) {
        // (Read before written: a model without a skeleton keeps its
        // entity's memory clean, a frame of many models cheaper.)
        if self.mesh.skeleton.is_some() || !self.pose.is_empty() {
            self.pose_again();
        }
    }

    /// [`Model::refresh_pose`]'s work, for a model with a skeleton or a pose.
    fn pose_again(&mut self) {
        match &self.mesh.skeleton {
            Some(s) => {
                if self.parents.len() != s.bones.len() {
                    self.parents = s.parent_indices();
                }
                s.pose_into(self.frame, &self.parents, &mut self.pose);
            }
            None => self.pose.clear(),
        }
    }

    /// Its bones' final matrices as [`Model::refresh_pose`] last computed them.
    pub fn pose(&self) -> &[glam::Mat4] {
        &self.pose
    }
}

/// What an entity is. Fixed when the entity is made, so the world's camera and
/// light lists stay true.
#[derive(Debug, Clone)]
pub enum EntityKind {
    /// Only a transform (a pivot, a marker).
    Empty,
    /// A mesh to draw.
    Model(Model),
    /// A viewpoint to draw from (boxed, as the billboard and the emitter
    /// are: the frame walks every entity, and the kinds a world holds by
    /// the thousand, models, stay small; BENCHMARKS.md, "Draw-bound: the entity walk").
    Camera(Box<Camera>),
    /// A light source.
    Light(Light),
    /// A quad that faces the camera (Practice 6).
    Billboard(Box<Billboard>),
    /// A source of particles (Practice 6; boxed: it is far larger than the
    /// other kinds).
    Emitter(Box<Emitter>),
    /// A sky (Practice 7): a mesh, usually a cube of side ±1 wound inward,
    /// drawn first in every camera pass, centred on the camera (its own
    /// rotation and scale kept), with [`crate::program::Builtin::Skybox`] (unless its
    /// material has a shader of its own): unlit, without depth writes, at
    /// the far plane, so it never hides or clips the scene.
    Skybox(Model),
}

/// Called once per frame with the entity and the frame's delta time in seconds.
pub type UpdateFn = Box<dyn FnMut(&mut Entity, f32)>;

/// A thing in the world: a name, a transform, what it is, and an optional
/// per-frame update hook.
///
/// Laid out in the order the frame reads it (`repr(C)`): its parent, its
/// transform and its kind first, in the first two of its three cache lines,
/// its name and hook last.
#[repr(C)]
pub struct Entity {
    /// The entity it moves with and its world matrix
    /// ([`crate::World::set_parent`]): boxed, since most entities have no
    /// parent and the frame walks every entity (an entity of 384 bytes
    /// became one of 192 with this and the boxed kinds; BENCHMARKS.md,
    /// "Draw-bound: the entity walk").
    pub(crate) parent: Option<Box<Parented>>,
    /// How fast the update hook's time runs (1: as given).
    speed: f32,
    /// Position, rotation, scale: in its parent's space when it has one
    /// ([`crate::World::set_parent`]), else in the world's.
    pub transform: Transform,
    kind: EntityKind,
    /// Free-form name, for people and logs.
    pub name: String,
    update: Option<UpdateFn>,
}

/// An entity's parent and its world matrix through it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Parented {
    /// The entity it moves with.
    pub(crate) id: EntityId,
    /// Its world matrix, as the frame last resolved it (the parents'
    /// matrices times its own).
    pub(crate) global: glam::Mat4,
}

impl fmt::Debug for Entity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Entity")
            .field("name", &self.name)
            .field("transform", &self.transform)
            .field("kind", &self.kind)
            .field("has_update", &self.update.is_some())
            .field("speed", &self.speed)
            .field("parent", &self.parent())
            .finish()
    }
}

impl Entity {
    /// An entity of a given kind at the origin.
    pub fn new(name: impl Into<String>, kind: EntityKind) -> Self {
        Self {
            name: name.into(),
            transform: Transform::IDENTITY,
            kind,
            update: None,
            speed: 1.0,
            parent: None,
        }
    }
    /// A model entity.
    pub fn model(name: impl Into<String>, mesh: Arc<Mesh>) -> Self {
        Self::new(name, EntityKind::Model(Model::new(mesh)))
    }
    /// A camera entity.
    pub fn camera(name: impl Into<String>, camera: Camera) -> Self {
        Self::new(name, EntityKind::Camera(Box::new(camera)))
    }
    /// A light entity.
    pub fn light(name: impl Into<String>, light: Light) -> Self {
        Self::new(name, EntityKind::Light(light))
    }

    /// A billboard entity.
    pub fn billboard(name: impl Into<String>, billboard: Billboard) -> Self {
        Self::new(name, EntityKind::Billboard(Box::new(billboard)))
    }
    /// A particle-emitter entity.
    pub fn emitter(name: impl Into<String>, emitter: Emitter) -> Self {
        Self::new(name, EntityKind::Emitter(Box::new(emitter)))
    }

    /// A skybox entity ([`EntityKind::Skybox`]).
    pub fn skybox(name: impl Into<String>, mesh: Arc<Mesh>) -> Self {
        Self::new(name, EntityKind::Skybox(Model::new(mesh)))
    }

    /// Places the entity.
    pub fn with_position(mut self, position: Vec3) -> Self {
        self.transform.position = position;
        self
    }
    /// The entity it moves with ([`crate::World::set_parent`]), if any.
    pub fn parent(&self) -> Option<EntityId> {
        self.parent.as_ref().map(|p| p.id)
    }
    /// Its world matrix in the frame: its transform's without a parent,
    /// else as the world last resolved it through its parents (at the
    /// start of each `World::draw` and simulation step).
    #[inline]
    pub(crate) fn world_matrix(&self) -> glam::Mat4 {
        match &self.parent {
            None => self.transform.matrix(),
            Some(p) => p.global,
        }
    }
    /// Sets the whole transform.
    pub fn with_transform(mut self, transform: Transform) -> Self {
        self.transform = transform;
        self
    }
    /// Installs the per-frame update hook.
    pub fn with_update(mut self, update: impl FnMut(&mut Entity, f32) + 'static) -> Self {
        self.update = Some(Box::new(update));
        self
    }
    /// Replaces or removes the per-frame update hook.
    pub fn set_update(&mut self, update: Option<UpdateFn>) {
        self.update = update;
    }

    /// The sky's mesh, if this is a skybox entity.
    pub fn as_skybox(&self) -> Option<&Model> {
        match &self.kind {
            EntityKind::Skybox(m) => Some(m),
            _ => None,
        }
    }

    /// The sky box's model, to change (its materials, its mesh).
    pub fn as_skybox_mut(&mut self) -> Option<&mut Model> {
        match &mut self.kind {
            EntityKind::Skybox(m) => Some(m),
            _ => None,
        }
    }

    /// What the entity is.
    pub fn kind(&self) -> &EntityKind {
        &self.kind
    }
    /// The model, if this is a model.
    pub fn as_model(&self) -> Option<&Model> {
        match &self.kind {
            EntityKind::Model(m) => Some(m),
            _ => None,
        }
    }
    /// The model, mutably.
    pub fn as_model_mut(&mut self) -> Option<&mut Model> {
        match &mut self.kind {
            EntityKind::Model(m) => Some(m),
            _ => None,
        }
    }
    /// The camera, if this is a camera.
    pub fn as_camera(&self) -> Option<&Camera> {
        match &self.kind {
            EntityKind::Camera(c) => Some(c),
            _ => None,
        }
    }
    /// The camera, mutably.
    pub fn as_camera_mut(&mut self) -> Option<&mut Camera> {
        match &mut self.kind {
            EntityKind::Camera(c) => Some(c),
            _ => None,
        }
    }
    /// The light, if this is a light.
    pub fn as_light(&self) -> Option<&Light> {
        match &self.kind {
            EntityKind::Light(l) => Some(l),
            _ => None,
        }
    }
    /// The light, mutably.
    pub fn as_light_mut(&mut self) -> Option<&mut Light> {
        match &mut self.kind {
            EntityKind::Light(l) => Some(l),
            _ => None,
        }
    }

    /// The billboard, if this is a billboard.
    pub fn as_billboard(&self) -> Option<&Billboard> {
        match &self.kind {
            EntityKind::Billboard(b) => Some(b),
            _ => None,
        }
    }
    /// The billboard, mutably.
    pub fn as_billboard_mut(&mut self) -> Option<&mut Billboard> {
        match &mut self.kind {
            EntityKind::Billboard(b) => Some(b),
            _ => None,
        }
    }
    /// The emitter, if this is an emitter.
    pub fn as_emitter(&self) -> Option<&Emitter> {
        match &self.kind {
            EntityKind::Emitter(e) => Some(e),
            _ => None,
        }
    }
    /// The emitter, mutably.
    pub fn as_emitter_mut(&mut self) -> Option<&mut Emitter> {
        match &mut self.kind {
            EntityKind::Emitter(e) => Some(e),
            _ => None,
        }
    }

    /// Whether it has an update hook (an orbit, a script).
    pub fn has_update(&self) -> bool {
        self.update.is_some()
    }
    /// How fast its update hook's time runs: 1 as given, 0 stopped, 2 twice
    /// as fast (an orbit's speed, in the lab's panel).
    pub fn speed(&self) -> f32 {
        self.speed
    }
    /// Sets [`Entity::speed`] (not negative; NaN is refused: 1 stays).
    pub fn set_speed(&mut self, speed: f32) {
        if speed >= 0.0 && speed.is_finite() {
            self.speed = speed;
        }
    }

    /// Runs the update hook, if any, with the frame's delta time in seconds
    /// times [`Entity::speed`].
    pub fn update(&mut self, dt: f32) {
        if let Some(mut f) = self.update.take() {
            // × 1 is exact: at the default speed the hook sees `dt` itself.
            f(self, dt * self.speed);
            // The hook may have installed a successor; keep it if so.
            if self.update.is_none() {
                self.update = Some(f);
            }
        }
    }
}

/// An update hook that orbits the entity about `axis` through `center` at
/// `degrees_per_second` (right-hand rule), keeping its distance to the axis;
/// a directional light's direction turns with it (Practice 8's turning sun).
pub fn orbit(center: Vec3, axis: Vec3, degrees_per_second: f32) -> impl FnMut(&mut Entity, f32) {
    let axis = axis.try_normalize().unwrap_or(Vec3::Y);
    move |entity, dt| {
        let turn = Quat::from_axis_angle(axis, (degrees_per_second * dt).to_radians());
        let t = &mut entity.transform;
        t.position = center + turn * (t.position - center);
        // A directional light has no position that shows: its direction turns.
        if let Some(light) = entity.as_light_mut()
            && light.kind == crate::light::LightKind::Directional
        {
            light.direction = turn * light.direction;
        }
    }
}

/// Like [`orbit`], and the entity turns with it, so that a camera keeps
/// looking at the same point of the axis (the course's orbiting camera).
pub fn orbit_turning(
    center: Vec3,
    axis: Vec3,
    degrees_per_second: f32,
) -> impl FnMut(&mut Entity, f32) {
    let axis = axis.try_normalize().unwrap_or(Vec3::Y);
    move |entity, dt| {
        let turn = Quat::from_axis_angle(axis, (degrees_per_second * dt).to_radians());
        let t = &mut entity.transform;
        t.position = center + turn * (t.position - center);
        t.rotation = (turn * t.rotation).normalize();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_keeps_distance_and_turns() {
        let mut e = Entity::light("red", Light::point(Vec3::X, 0.2))
            .with_position(Vec3::new(0.0, 0.0, 5.0))
            .with_update(orbit(Vec3::ZERO, Vec3::Y, 30.0));
        for _ in 0..3 {
            e.update(1.0);
        }
        // 90° about +Y takes +Z to +X.
        assert!((e.transform.position - Vec3::new(5.0, 0.0, 0.0)).length() < 1e-4);
    }

    #[test]
    fn a_turning_orbit_keeps_looking_at_the_centre() {
        let centre = Vec3::new(0.0, 5.0, 0.0);
        // Looking down −Z from +Z, at the centre.
        let mut e = Entity::new("cam", EntityKind::Empty)
            .with_position(Vec3::new(0.0, 5.0, 25.0))
            .with_update(orbit_turning(centre, Vec3::Y, 25.0));
        for _ in 0..7 {
            e.update(0.5);
            let forward = e.transform.rotation * Vec3::NEG_Z;
            let to_centre = (centre - e.transform.position).normalize();
            assert!(forward.dot(to_centre) > 1.0 - 1e-5);
            assert!(((e.transform.position - centre).length() - 25.0).abs() < 1e-3);
        }
    }

    /// The frame walks every entity: the kinds held by the thousand stay
    /// inline, the rest (and the parent) boxed, so an entity is three cache
    /// lines (it was six; BENCHMARKS.md, "Draw-bound: the entity walk").
    #[test]
    fn an_entity_is_at_most_three_cache_lines() {
        assert!(
            std::mem::size_of::<Entity>() <= 192,
            "{}",
            std::mem::size_of::<Entity>()
        );
    }
}
