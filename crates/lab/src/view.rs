//! What the panel shows of a world: every value one of its widgets reads,
//! read in one place. [`crate::Lab::ui`] builds the panel from a [`View`]
//! alone, so two frames with equal views (and the same input and lab
//! lines) show the same panel, and the window skips egui's pass for the
//! second ([`crate::Lab::stale`]).
//!
//! Reading a view into the last one's vectors allocates nothing once they
//! have their lengths: a frame whose panel shows but does not change costs
//! the read and one comparison.

use farol_core::glam::{Vec3, Vec4};
use farol_core::{BlendMode, EntityId, LightKind, Projection, ShadowSettings, World};

/// The panel's view of a world: the values its widgets show, in the order
/// they show them.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct View {
    pub ambient: Vec3,
    pub lights: Vec<LightView>,
    /// Each model part's material, models in the world's order.
    pub materials: Vec<MaterialView>,
    /// The first camera's projection (`None`: no camera).
    pub camera: Option<Projection>,
    pub emitters: Vec<EmitterView>,
    /// Whether the skybox shows (`None`: the world has none).
    pub skybox: Option<bool>,
    pub shadows: bool,
    pub shadow: ShadowSettings,
    /// The models with a skeleton.
    pub skinned: Vec<SkinnedView>,
    /// The debug view the frame is drawn with (`None`: shaded).
    pub debug_view: Option<farol_core::DebugView>,
}

/// A light as the panel shows it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LightView {
    pub id: EntityId,
    pub name: String,
    pub kind: LightKind,
    pub enabled: bool,
    pub color: Vec3,
    pub attenuation: f32,
    pub direction: Vec3,
    /// Its orbit's speed (`None`: it has no update).
    pub speed: Option<f32>,
    pub position: Vec3,
}

/// A model part's material as the panel shows it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MaterialView {
    pub id: EntityId,
    pub part: usize,
    pub name: String,
    pub color: Vec4,
    pub shininess: u8,
    pub blend: BlendMode,
    pub lighting: bool,
    pub culling: bool,
    pub depth_write: bool,
    pub texture: bool,
}

/// A particle emitter as the panel shows it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EmitterView {
    pub id: EntityId,
    pub name: String,
    pub emitting: bool,
}

/// A skinned model's animation as the panel shows it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SkinnedView {
    pub id: EntityId,
    pub name: String,
    pub animate: bool,
    pub frame: f32,
    pub last_frame: u32,
    pub fps: f32,
}

/// An element that carries an entity's name.
trait Named {
    fn name_mut(&mut self) -> &mut String;
}

macro_rules! named {
    ($($t:ty),*) => {
        $(impl Named for $t {
            fn name_mut(&mut self) -> &mut String {
                &mut self.name
            }
        })*
    };
}
named!(LightView, MaterialView, EmitterView, SkinnedView);

/// Writes `item` (its name empty) with `name` at `v[*i]`, keeping the
/// name's buffer of what was there, or pushes it, and counts it in `i`: no
/// allocation once the buffers are long enough.
fn put<T: Named>(v: &mut Vec<T>, i: &mut usize, mut item: T, name: &str) {
    let slot = v.get_mut(*i);
    *i += 1;
    if let Some(slot) = slot {
        std::mem::swap(item.name_mut(), slot.name_mut());
        item.name_mut().clear();
        item.name_mut().push_str(name);
        *slot = item;
    } else {
        item.name_mut().push_str(name);
        v.push(item);
    }
}

impl View {
    /// Reads `world` into this view, reusing its vectors and names.
    pub fn read(&mut self, world: &World) {
        self.ambient = world.ambient();
        let mut n = 0;
        for &id in world.lights() {
            let Some(entity) = world.get(id) else {
                continue;
            };
            let Some(l) = entity.as_light() else {
                continue;
            };
            let light = LightView {
                id,
                name: String::new(),
                kind: l.kind,
                enabled: l.enabled,
                color: l.color,
                attenuation: l.linear_attenuation,
                direction: l.direction,
                speed: entity.has_update().then(|| entity.speed()),
                position: entity.transform.position,
            };
            put(&mut self.lights, &mut n, light, &entity.name);
        }
        self.lights.truncate(n);

        self.camera = world
            .cameras()
            .first()
            .and_then(|&id| world.get(id))
            .and_then(|e| e.as_camera())
            .map(|c| c.projection);

        // The models' parts, emitters and skinned models, in one walk.
        let (mut materials, mut emitters, mut skinned, mut skybox) = (0, 0, 0, false);
        for (id, entity) in world.entities() {
            skybox |= entity.as_skybox().is_some();
            if let Some(e) = entity.as_emitter() {
                let emitter = EmitterView {
                    id,
                    name: String::new(),
                    emitting: e.is_emitting(),
                };
                put(&mut self.emitters, &mut emitters, emitter, &entity.name);
            }
            let Some(model) = entity.as_model() else {
                continue;
            };
            for (part, p) in model.mesh.parts.iter().enumerate() {
                let m = &p.material;
                let material = MaterialView {
                    id,
                    part,
                    name: String::new(),
                    color: m.color(),
                    shininess: m.shininess(),
                    blend: m.blend(),
                    lighting: m.lighting(),
                    culling: m.culling(),
                    depth_write: m.depth_write(),
                    texture: m.texture().is_some(),
                };
                put(&mut self.materials, &mut materials, material, &entity.name);
            }
            if let Some(skeleton) = &model.mesh.skeleton {
                let animated = SkinnedView {
                    id,
                    name: String::new(),
                    animate: model.animate,
                    frame: model.frame,
                    last_frame: skeleton.last_frame,
                    fps: model.fps,
                };
                put(&mut self.skinned, &mut skinned, animated, &entity.name);
            }
        }
        self.materials.truncate(materials);
        self.emitters.truncate(emitters);
        self.skinned.truncate(skinned);
        self.skybox = skybox.then(|| world.show_skybox());
        self.debug_view = world.debug_view();
        self.shadows = world.shadows();
        self.shadow = world.shadow_settings();
    }
}
