//! farol lab: an egui panel that edits a [`World`] while it draws.
//!
//! The panel is backend-agnostic: [`Lab::ui`] builds it with egui and
//! writes the edits straight into the world, and the window (GL or wgpu)
//! paints egui's output over its frame. Every edit goes through one
//! [`Edit`] and [`Lab::apply`], so a script (or a test) changes the world
//! exactly as the widgets do.
//!
//! What it shows: the world's ambient; each light (kind, on/off, colour,
//! linear attenuation, direction or position, orbit speed); each model
//! part's material (colour, shininess, blend mode, lighting, culling, depth
//! write, texture on/off); the camera's field of view and planes; the later
//! practices' knobs (emission, the skybox, shadows with their bias and filtering,
//! animation play/pause and frame); and a plot of the last
//! [`FRAME_HISTORY`] frame times.
//! An edit, applied as the panel's widget would:
//!
//! ```
//! use farol_core::glam::Vec3;
//! let mut world = farol_core::World::new();
//! let mut lab = farol_lab::Lab::new();
//! lab.apply(&mut world, &farol_lab::Edit::Ambient(Vec3::splat(0.3)));
//! assert_eq!(world.ambient(), Vec3::splat(0.3));
//! ```

use std::collections::HashMap;

pub mod compare;
pub mod shaders;
mod view;
#[cfg(any(feature = "gl", feature = "wgpu"))]
pub mod window;

use egui::{Color32, DragValue, Pos2, Stroke, Ui};
use farol_core::glam::{Vec3, Vec4};
use farol_core::{BlendMode, EntityId, LightKind, Projection, TextureSource, World};
use view::View;

/// Frames the frame-time plot keeps.
pub const FRAME_HISTORY: usize = 300;

/// How often the frame-time plot and its line are drawn again, in
/// milliseconds of recorded frames: between two, the panel shows the same,
/// so the window need not run egui for it
#[cfg_attr(any(feature = "gl", feature = "wgpu"), doc = "([`window::Overlay`]).")]
pub const PLOT_REFRESH_MS: f32 = 250.0;

/// The last [`FRAME_HISTORY`] frame times, in milliseconds: a ring, so a
/// frame's record allocates nothing.
#[derive(Debug, Clone)]
pub struct FrameTimes {
    ms: [f32; FRAME_HISTORY],
    next: usize,
    len: usize,
}

impl Default for FrameTimes {
    fn default() -> Self {
        Self {
            ms: [0.0; FRAME_HISTORY],
            next: 0,
            len: 0,
        }
    }
}

impl FrameTimes {
    /// Records one frame's time.
    pub fn push(&mut self, ms: f32) {
        self.ms[self.next] = ms;
        self.next = (self.next + 1) % FRAME_HISTORY;
        self.len = (self.len + 1).min(FRAME_HISTORY);
    }
    /// The recorded times, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = f32> + '_ {
        let start = (self.next + FRAME_HISTORY - self.len) % FRAME_HISTORY;
        (0..self.len).map(move |i| self.ms[(start + i) % FRAME_HISTORY])
    }
    /// How many are recorded.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The mean of the recorded times (0 with none).
    pub fn mean(&self) -> f32 {
        if self.len == 0 {
            0.0
        } else {
            self.iter().sum::<f32>() / self.len as f32
        }
    }
}

/// One change the panel makes to a world.
#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    /// The world's ambient colour.
    Ambient(Vec3),
    /// A light on or off.
    LightEnabled(EntityId, bool),
    /// A light's colour.
    LightColor(EntityId, Vec3),
    /// A light's linear attenuation (not negative).
    LightAttenuation(EntityId, f32),
    /// A directional or spot light's direction (not zero).
    LightDirection(EntityId, Vec3),
    /// A point or spot light's position (its entity's).
    LightPosition(EntityId, Vec3),
    /// How fast an entity's update hook runs (a light's orbit): 1 as the
    /// scene says, 0 stopped.
    Speed(EntityId, f32),
    /// Skyboxes drawn or not (P7).
    Skybox(bool),
    /// A model part's colour (RGBA).
    MaterialColor(EntityId, usize, Vec4),
    /// A model part's shininess.
    MaterialShininess(EntityId, usize, u8),
    /// A model part's blend mode.
    MaterialBlend(EntityId, usize, BlendMode),
    /// A model part lit or unlit.
    MaterialLighting(EntityId, usize, bool),
    /// A model part's back-face culling.
    MaterialCulling(EntityId, usize, bool),
    /// A model part's depth writes.
    MaterialDepthWrite(EntityId, usize, bool),
    /// A model part's colour texture shown or left out (kept to show again).
    MaterialTexture(EntityId, usize, bool),
    /// The first camera's vertical field of view, degrees (1 to 179).
    CameraFov(f32),
    /// The first camera's near and far planes (0 < near < far).
    CameraPlanes(f32, f32),
    /// An emitter emitting or not.
    Emitting(EntityId, bool),
    /// Shadows on or off.
    Shadows(bool),
    /// The shadow map's constant and slope biases.
    ShadowBias(f32, f32),
    /// The shadow map's percentage-closer filter radius, texels.
    ShadowFilter(u32),
    /// A skinned model's animation playing or paused.
    Animate(EntityId, bool),
    /// A skinned model's frame (paused).
    AnimationFrame(EntityId, f32),
    /// A skinned model's frames a second (0 to 240).
    AnimationFps(EntityId, f32),
    /// The debug view the frame is drawn with (`None`: shaded).
    DebugView(Option<farol_core::DebugView>),
    /// The window shows the heat map of its frame against the formula's
    /// (the reference's) instead of the frame ([`compare`]).
    Compare(bool),
}

/// The panel: whether it shows, the frame times it plots, the textures it
/// took off materials (to give back), and a message line (a shader error,
/// a screenshot's path).
#[derive(Debug, Default)]
pub struct Lab {
    visible: bool,
    times: FrameTimes,
    /// The times the plot shows: `times` as it was at its last refresh.
    plotted: FrameTimes,
    /// Milliseconds recorded since then.
    since_plot: f32,
    /// Where the last [`Lab::ui`] put the panel's background (a frame as
    /// tall as what it shows, at most the window's height), in points.
    panel_rect: Option<egui::Rect>,
    hidden_textures: HashMap<(EntityId, usize), TextureSource>,
    message: Option<String>,
    can_save: bool,
    save_requested: bool,
    /// The world as [`Lab::stale`] last read it, and as the last
    /// [`Lab::ui`] read and showed it.
    view: View,
    shown: View,
    /// Counts the changes to what the panel shows of the lab itself (its
    /// visibility, message, save button, plot); and its count at the last
    /// `ui`.
    revision: u64,
    shown_revision: u64,
    /// The live comparison with the formula.
    compare: compare::LiveCompare,
}

impl Lab {
    /// A hidden panel.
    pub fn new() -> Self {
        Self::default()
    }
    /// Whether the panel shows.
    pub fn visible(&self) -> bool {
        self.visible
    }
    /// Shows or hides it.
    pub fn set_visible(&mut self, visible: bool) {
        if visible != self.visible {
            self.visible = visible;
            self.revision += 1;
        }
    }
    /// Shows it if hidden, hides it if shown.
    pub fn toggle(&mut self) {
        self.set_visible(!self.visible);
    }
    /// Records a frame's time for the plot, which shows the times as they
    /// were at most [`PLOT_REFRESH_MS`] of frames ago.
    pub fn record_frame(&mut self, ms: f32) {
        self.times.push(ms);
        self.since_plot += ms;
        if self.since_plot >= PLOT_REFRESH_MS || self.plotted.len() < 2 {
            self.plotted = self.times.clone();
            self.since_plot = 0.0;
            self.revision += 1;
        }
    }
    /// Where the panel's background was last shown, in points (`None`
    /// before): a frame down the window's left edge, as tall as what the
    /// panel shows.
    pub fn panel_rect(&self) -> Option<egui::Rect> {
        self.panel_rect
    }
    /// The recorded frame times.
    pub fn frame_times(&self) -> &FrameTimes {
        &self.times
    }
    /// Sets the message line (`None` clears it).
    pub fn set_message(&mut self, message: Option<String>) {
        if message != self.message {
            self.message = message;
            self.revision += 1;
        }
    }
    /// The message line.
    pub fn message(&self) -> Option<&str> {
        self.message.as_deref()
    }
    /// Offers a "save scene" button (the window knows the scene file).
    pub fn set_can_save(&mut self, can: bool) {
        if can != self.can_save {
            self.can_save = can;
            self.revision += 1;
        }
    }
    /// Whether "save scene" was pressed since the last call.
    pub fn take_save_request(&mut self) -> bool {
        std::mem::take(&mut self.save_requested)
    }

    /// Applies one edit to `world`; an edit naming an entity that is not
    /// there (or not of that kind), or a value out of its range, changes
    /// nothing and returns `false`.
    pub fn apply(&mut self, world: &mut World, edit: &Edit) -> bool {
        match *edit {
            Edit::Ambient(a) => {
                world.set_ambient(a.max(Vec3::ZERO));
                true
            }
            Edit::LightEnabled(id, on) => light(world, id, |l| l.enabled = on),
            Edit::LightColor(id, c) => light(world, id, |l| l.color = c.max(Vec3::ZERO)),
            Edit::LightAttenuation(id, a) if a >= 0.0 && a.is_finite() => {
                light(world, id, |l| l.linear_attenuation = a)
            }
            Edit::LightDirection(id, d) if d.length_squared() > 0.0 && d.is_finite() => {
                light(world, id, |l| l.direction = d)
            }
            Edit::LightPosition(id, p) if p.is_finite() => {
                match world.get_mut(id).filter(|e| e.as_light().is_some()) {
                    Some(e) => {
                        e.transform.position = p;
                        true
                    }
                    None => false,
                }
            }
            Edit::Speed(id, speed) if (0.0..=100.0).contains(&speed) => {
                match world.get_mut(id).filter(|e| e.has_update()) {
                    Some(e) => {
                        e.set_speed(speed);
                        true
                    }
                    None => false,
                }
            }
            Edit::Skybox(on) => {
                world.set_show_skybox(on);
                true
            }
            Edit::DebugView(view) => {
                world.set_debug_view(view);
                true
            }
            Edit::Compare(on) => {
                self.compare.set_on(on);
                self.revision += 1;
                true
            }
            Edit::MaterialColor(id, part, c) => material(world, id, part, |m| m.set_color(c)),
            Edit::MaterialShininess(id, part, s) => {
                material(world, id, part, |m| m.set_shininess(s))
            }
            Edit::MaterialBlend(id, part, b) => material(world, id, part, |m| m.set_blend(b)),
            Edit::MaterialLighting(id, part, on) => {
                material(world, id, part, |m| m.set_lighting(on))
            }
            Edit::MaterialCulling(id, part, on) => material(world, id, part, |m| m.set_culling(on)),
            Edit::MaterialDepthWrite(id, part, on) => {
                material(world, id, part, |m| m.set_depth_write(on))
            }
            Edit::MaterialTexture(id, part, on) => {
                let hidden = &mut self.hidden_textures;
                material(world, id, part, |m| {
                    if on {
                        if let Some(t) = hidden.remove(&(id, part)) {
                            m.set_texture(Some(t));
                        }
                    } else if let Some(t) = m.texture().cloned() {
                        hidden.insert((id, part), t);
                        m.set_texture(None);
                    }
                })
            }
            Edit::CameraFov(fov) if (1.0..=179.0).contains(&fov) => camera(world, |p| {
                if let Projection::Perspective { fov_y_degrees, .. } = p {
                    *fov_y_degrees = fov;
                }
            }),
            Edit::CameraPlanes(n, f) if n > 0.0 && f > n && f.is_finite() => camera(world, |p| {
                if let Projection::Perspective { near, far, .. } = p {
                    (*near, *far) = (n, f);
                }
            }),
            Edit::Emitting(id, on) => match world.get_mut(id).and_then(|e| e.as_emitter_mut()) {
                Some(e) => {
                    e.emit(on);
                    true
                }
                None => false,
            },
            Edit::Shadows(on) => {
                world.set_shadows(on);
                true
            }
            Edit::ShadowBias(bias, slope) => {
                let mut s = world.shadow_settings();
                (s.bias, s.slope_bias) = (bias, slope);
                world.set_shadow_settings(s).is_ok()
            }
            Edit::ShadowFilter(pcf) => {
                let mut s = world.shadow_settings();
                s.pcf = pcf;
                world.set_shadow_settings(s).is_ok()
            }
            Edit::Animate(id, on) => match world.get_mut(id).and_then(|e| e.as_model_mut()) {
                Some(m) if m.mesh.skeleton.is_some() => {
                    m.animate = on;
                    true
                }
                _ => false,
            },
            Edit::AnimationFrame(id, frame) => {
                match world.get_mut(id).and_then(|e| e.as_model_mut()) {
                    Some(m) => match m.mesh.skeleton.as_ref().map(|s| s.last_frame) {
                        Some(last) if (0.0..=last as f32).contains(&frame) => {
                            m.animate = false;
                            m.frame = frame;
                            true
                        }
                        _ => false,
                    },
                    None => false,
                }
            }
            Edit::AnimationFps(id, fps) if (0.0..=240.0).contains(&fps) => {
                match world.get_mut(id).and_then(|e| e.as_model_mut()) {
                    Some(m) if m.mesh.skeleton.is_some() => {
                        m.fps = fps;
                        true
                    }
                    _ => false,
                }
            }
            _ => false,
        }
    }

    /// Whether the panel would show something else than at the last
    /// [`Lab::ui`]: a value of `world` that a widget shows, or the lab's
    /// own lines (its message, save button, plot) changed since. egui's
    /// input and animations aside, a panel that is not stale shows the
    /// same shapes, so a window need not run egui for it
    #[cfg_attr(
        any(feature = "gl", feature = "wgpu"),
        doc = "([`window::Overlay::run`])."
    )]
    /// Reads `world`'s values into vectors kept from the last frame: no
    /// allocation in a steady frame.
    pub fn stale(&mut self, world: &World) -> bool {
        self.view.read(world);
        self.revision != self.shown_revision || self.view != self.shown
    }

    /// The live comparison with the formula ([`compare`]).
    pub fn compare(&self) -> &compare::LiveCompare {
        &self.compare
    }

    /// Hands the window's captured frame to the comparison
    /// ([`compare::LiveCompare::update`]); `true` when it made a new heat
    /// map (the panel, which shows its figures, is then stale).
    pub fn compare_frame(&mut self, shot: &image::RgbaImage, world: &mut World) -> bool {
        let made = self.compare.update(shot, world);
        if made {
            self.revision += 1;
        }
        made
    }

    /// The shaders changed (hot reload): the next comparison draws the
    /// reference again.
    pub fn shaders_changed(&mut self) {
        self.compare.invalidate();
    }

    /// Builds the panel (when it shows) in `ui`'s left edge, applying every
    /// edit its widgets make to `world`. Returns the edits made, in order.
    /// The panel is built from `world`'s values as [`Lab::stale`] reads
    /// them, and from nothing else of it.
    pub fn ui(&mut self, ui: &mut Ui, world: &mut World) -> Vec<Edit> {
        let mut edits = Vec::new();
        if !self.visible {
            return edits;
        }
        // (Taken out while the closures below borrow the rest of the lab.)
        let mut view = std::mem::take(&mut self.shown);
        view.read(world);
        // A panel down the left edge, resizable, with no frame of its own:
        // its background is a frame as tall as what it shows (at most the
        // window, then it scrolls), so the world shows below it, and with
        // no separator line its edges are the frame's, opaque.
        let panel = egui::Panel::left("farol lab")
            .resizable(true)
            .default_size(300.0)
            .show_separator_line(false)
            .frame(egui::Frame::NONE)
            .show(ui, |ui| {
                egui::Frame::side_top_panel(ui.style())
                    .show(ui, |ui| {
                        ui.set_min_width(ui.available_width());
                        let scroll = egui::ScrollArea::vertical().auto_shrink([false, true]);
                        scroll.show(ui, |ui| {
                            ui.heading("farol lab");
                            ui.label(
                                "Tab or F1: hide · F12: screenshot · V: debug view · H: heat map",
                            );
                            if let Some(m) = &self.message {
                                ui.colored_label(Color32::from_rgb(255, 120, 100), m);
                            }
                            if self.can_save && ui.button("Save scene").clicked() {
                                self.save_requested = true;
                            }
                            self.frame_plot(ui);
                            world_section(ui, &view, &mut edits);
                            lights_section(ui, &view, &mut edits);
                            materials_section(ui, &view, &mut edits);
                            camera_section(ui, &view, &mut edits);
                            practices_section(ui, &view, &mut edits);
                            debug_section(ui, &view, &mut edits);
                            compare_section(ui, &self.compare, &mut edits);
                        });
                    })
                    .response
                    .rect
            });
        self.panel_rect = Some(panel.inner);
        self.shown = view;
        self.shown_revision = self.revision;
        for e in &edits {
            self.apply(world, e);
        }
        edits
    }

    fn frame_plot(&self, ui: &mut Ui) {
        let t = &self.plotted;
        let worst = t.iter().fold(1.0f32, f32::max);
        ui.label(format!(
            "frame: {:.2} ms mean over {} frames, {:.2} ms worst",
            t.mean(),
            t.len(),
            worst
        ));
        let (rect, _) =
            ui.allocate_exact_size(egui::vec2(ui.available_width(), 60.0), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, Color32::from_gray(30));
        if t.len() < 2 {
            return;
        }
        let scale = worst.max(1e-3);
        let step = rect.width() / (FRAME_HISTORY - 1) as f32;
        let points: Vec<Pos2> = t
            .iter()
            .enumerate()
            .map(|(i, ms)| {
                Pos2::new(
                    rect.left() + i as f32 * step,
                    rect.bottom() - (ms / scale) * rect.height(),
                )
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            Stroke::new(1.0, Color32::LIGHT_GREEN),
        ));
    }
}

/// Runs `f` on light `id`; `false` when there is none.
fn light(world: &mut World, id: EntityId, f: impl FnOnce(&mut farol_core::Light)) -> bool {
    match world.get_mut(id).and_then(|e| e.as_light_mut()) {
        Some(l) => {
            f(l);
            true
        }
        None => false,
    }
}

/// Runs `f` on part `part` of model `id`'s material (its mesh copied first
/// if other models share it, so the edit is this model's alone).
fn material(
    world: &mut World,
    id: EntityId,
    part: usize,
    f: impl FnOnce(&mut farol_core::Material),
) -> bool {
    let Some(model) = world.get_mut(id).and_then(|e| e.as_model_mut()) else {
        return false;
    };
    if part >= model.mesh.parts.len() {
        return false;
    }
    f(&mut std::sync::Arc::make_mut(&mut model.mesh).parts[part].material);
    true
}

/// Runs `f` on the first camera's projection; `false` without a camera.
fn camera(world: &mut World, f: impl FnOnce(&mut Projection)) -> bool {
    let Some(&id) = world.cameras().first() else {
        return false;
    };
    match world.get_mut(id).and_then(|e| e.as_camera_mut()) {
        Some(c) => {
            f(&mut c.projection);
            true
        }
        None => false,
    }
}

/// A labelled number on one line: its new value when it was dragged.
fn drag_f32(
    ui: &mut Ui,
    label: &str,
    value: f32,
    speed: f64,
    range: std::ops::RangeInclusive<f32>,
) -> Option<f32> {
    ui.horizontal(|ui| {
        ui.label(label);
        let mut v = value;
        let changed = ui
            .add(DragValue::new(&mut v).speed(speed).range(range))
            .changed();
        changed.then_some(v)
    })
    .inner
}

fn drag_vec3(ui: &mut Ui, v: Vec3, speed: f32) -> Option<Vec3> {
    let mut a = v.to_array();
    let mut changed = false;
    ui.horizontal(|ui| {
        for c in &mut a {
            changed |= ui.add(DragValue::new(c).speed(speed)).changed();
        }
    });
    changed.then(|| Vec3::from_array(a))
}

fn world_section(ui: &mut Ui, view: &View, edits: &mut Vec<Edit>) {
    egui::CollapsingHeader::new("World")
        .default_open(true)
        .show(ui, |ui| {
            let mut a = view.ambient.to_array();
            ui.horizontal(|ui| {
                ui.label("ambient");
                if ui.color_edit_button_rgb(&mut a).changed() {
                    edits.push(Edit::Ambient(Vec3::from_array(a)));
                }
            });
        });
}

fn lights_section(ui: &mut Ui, view: &View, edits: &mut Vec<Edit>) {
    let title = format!("Lights ({})", view.lights.len());
    egui::CollapsingHeader::new(title)
        .default_open(true)
        .show(ui, |ui| {
            for l in &view.lights {
                let id = l.id;
                let kind = match l.kind {
                    LightKind::Directional => "directional",
                    LightKind::Point => "point",
                    LightKind::Spot => "spot",
                };
                ui.push_id(id, |ui| {
                    ui.separator();
                    ui.horizontal(|ui| {
                        let mut on = l.enabled;
                        if ui
                            .checkbox(&mut on, format!("{} ({kind})", l.name))
                            .changed()
                        {
                            edits.push(Edit::LightEnabled(id, on));
                        }
                        let mut c = l.color.to_array();
                        if ui.color_edit_button_rgb(&mut c).changed() {
                            edits.push(Edit::LightColor(id, Vec3::from_array(c)));
                        }
                    });
                    // The course attenuates point lights only (w = 1).
                    if l.kind != LightKind::Directional
                        && let Some(a) =
                            drag_f32(ui, "linear attenuation", l.attenuation, 0.01, 0.0..=100.0)
                    {
                        edits.push(Edit::LightAttenuation(id, a));
                    }
                    if l.kind != LightKind::Point {
                        ui.label("direction");
                        if let Some(d) = drag_vec3(ui, l.direction, 0.01) {
                            edits.push(Edit::LightDirection(id, d));
                        }
                    }
                    if let Some(speed) = l.speed
                        && let Some(speed) = drag_f32(ui, "orbit speed ×", speed, 0.05, 0.0..=100.0)
                    {
                        edits.push(Edit::Speed(id, speed));
                    }
                    if l.kind != LightKind::Directional {
                        ui.label("position");
                        if let Some(p) = drag_vec3(ui, l.position, 0.05) {
                            edits.push(Edit::LightPosition(id, p));
                        }
                    }
                });
            }
        });
}

fn materials_section(ui: &mut Ui, view: &View, edits: &mut Vec<Edit>) {
    ui.collapsing("Materials", |ui| {
        for m in &view.materials {
            let (id, part) = (m.id, m.part);
            ui.push_id((id, part), |ui| {
                ui.separator();
                ui.label(format!("{} · part {part}", m.name));
                ui.horizontal(|ui| {
                    let mut c = m.color.to_array();
                    if ui.color_edit_button_rgba_unmultiplied(&mut c).changed() {
                        edits.push(Edit::MaterialColor(id, part, Vec4::from_array(c)));
                    }
                    ui.label("shininess");
                    let mut s = m.shininess;
                    if ui.add(DragValue::new(&mut s)).changed() {
                        edits.push(Edit::MaterialShininess(id, part, s));
                    }
                });
                ui.horizontal(|ui| {
                    let mut b = m.blend;
                    egui::ComboBox::from_id_salt("blend")
                        .selected_text(format!("{b:?}"))
                        .show_ui(ui, |ui| {
                            for mode in [BlendMode::Alpha, BlendMode::Add, BlendMode::Mul] {
                                ui.selectable_value(&mut b, mode, format!("{mode:?}"));
                            }
                        });
                    if b != m.blend {
                        edits.push(Edit::MaterialBlend(id, part, b));
                    }
                    let mut lit = m.lighting;
                    if ui.checkbox(&mut lit, "lighting").changed() {
                        edits.push(Edit::MaterialLighting(id, part, lit));
                    }
                });
                ui.horizontal(|ui| {
                    let mut cull = m.culling;
                    if ui.checkbox(&mut cull, "culling").changed() {
                        edits.push(Edit::MaterialCulling(id, part, cull));
                    }
                    let mut dw = m.depth_write;
                    if ui.checkbox(&mut dw, "depth write").changed() {
                        edits.push(Edit::MaterialDepthWrite(id, part, dw));
                    }
                    let mut tex = m.texture;
                    if ui.checkbox(&mut tex, "texture").changed() {
                        edits.push(Edit::MaterialTexture(id, part, tex));
                    }
                });
            });
        }
    });
}

fn camera_section(ui: &mut Ui, view: &View, edits: &mut Vec<Edit>) {
    let Some(projection) = view.camera else {
        return;
    };
    ui.collapsing("Camera", |ui| match projection {
        Projection::Perspective {
            mut fov_y_degrees,
            mut near,
            mut far,
        } => {
            ui.horizontal(|ui| {
                ui.label("fov");
                if ui
                    .add(
                        DragValue::new(&mut fov_y_degrees)
                            .range(1.0..=179.0)
                            .suffix("°"),
                    )
                    .changed()
                {
                    edits.push(Edit::CameraFov(fov_y_degrees));
                }
            });
            ui.horizontal(|ui| {
                ui.label("near");
                let n = ui.add(DragValue::new(&mut near).speed(0.01).range(0.001..=far));
                ui.label("far");
                let f = ui.add(DragValue::new(&mut far).speed(0.5).range(near..=1.0e6));
                if n.changed() || f.changed() {
                    edits.push(Edit::CameraPlanes(near, far));
                }
            });
        }
        Projection::Matrix(_) => {
            ui.label("a projection matrix given as is");
        }
    });
}

/// See inside the frame: the debug views (V cycles through them).
fn debug_section(ui: &mut Ui, view: &View, edits: &mut Vec<Edit>) {
    ui.collapsing("Debug view (V)", |ui| {
        let mut chosen = view.debug_view;
        ui.radio_value(&mut chosen, None, "shaded");
        for v in farol_core::DebugView::ALL {
            ui.radio_value(&mut chosen, Some(v), v.name());
        }
        if chosen != view.debug_view {
            edits.push(Edit::DebugView(chosen));
        }
    });
}

/// Compare with the formula: the toggle (H), and the last heat map's
/// figures.
fn compare_section(ui: &mut Ui, compare: &compare::LiveCompare, edits: &mut Vec<Edit>) {
    ui.collapsing("Compare with the formula (H)", |ui| {
        let mut on = compare.on();
        if ui
            .checkbox(&mut on, "heat map against the reference")
            .changed()
        {
            edits.push(Edit::Compare(on));
        }
        if let Some(e) = compare.error() {
            ui.colored_label(Color32::from_rgb(255, 120, 100), e);
        } else if let Some(h) = compare.heat() {
            ui.label(h.summary());
        }
        ui.label("dark: within 2/255 of the formula; yellow to red: beyond");
    });
}

/// The debug view after `view` in [`farol_core::DebugView::ALL`], then
/// shaded again: what the V key steps through.
pub fn next_debug_view(view: Option<farol_core::DebugView>) -> Option<farol_core::DebugView> {
    let all = farol_core::DebugView::ALL;
    match view {
        None => all.first().copied(),
        Some(v) => all
            .iter()
            .position(|&w| w == v)
            .and_then(|i| all.get(i + 1).copied()),
    }
}

fn practices_section(ui: &mut Ui, view: &View, edits: &mut Vec<Edit>) {
    if !view.emitters.is_empty() {
        ui.collapsing("Emitters (P6)", |ui| {
            for e in &view.emitters {
                let mut on = e.emitting;
                if ui.checkbox(&mut on, format!("{} emits", e.name)).changed() {
                    edits.push(Edit::Emitting(e.id, on));
                }
            }
        });
    }
    if let Some(shown) = view.skybox {
        ui.collapsing("Sky (P7)", |ui| {
            let mut on = shown;
            if ui.checkbox(&mut on, "skybox").changed() {
                edits.push(Edit::Skybox(on));
            }
        });
    }
    ui.collapsing("Shadows (P8)", |ui| {
        let mut on = view.shadows;
        if ui.checkbox(&mut on, "shadows").changed() {
            edits.push(Edit::Shadows(on));
        }
        let s = view.shadow;
        let (mut bias, mut slope, mut pcf) = (s.bias, s.slope_bias, s.pcf);
        ui.horizontal(|ui| {
            ui.label("bias");
            let b = ui.add(DragValue::new(&mut bias).speed(0.0001).range(0.0..=0.1));
            ui.label("slope");
            let sl = ui.add(DragValue::new(&mut slope).speed(0.0001).range(0.0..=0.1));
            if b.changed() || sl.changed() {
                edits.push(Edit::ShadowBias(bias, slope));
            }
        });
        ui.horizontal(|ui| {
            ui.label("filter radius");
            if ui.add(DragValue::new(&mut pcf).range(0..=4)).changed() {
                edits.push(Edit::ShadowFilter(pcf));
            }
        });
    });
    if !view.skinned.is_empty() {
        ui.collapsing("Animation (P9)", |ui| {
            for m in &view.skinned {
                let id = m.id;
                ui.horizontal(|ui| {
                    let mut play = m.animate;
                    if ui
                        .checkbox(&mut play, format!("{} plays", m.name))
                        .changed()
                    {
                        edits.push(Edit::Animate(id, play));
                    }
                    let mut f = m.frame;
                    if ui
                        .add(
                            DragValue::new(&mut f)
                                .speed(0.1)
                                .range(0.0..=m.last_frame as f32)
                                .prefix("frame "),
                        )
                        .changed()
                    {
                        edits.push(Edit::AnimationFrame(id, f));
                    }
                    let mut rate = m.fps;
                    if ui
                        .add(
                            DragValue::new(&mut rate)
                                .speed(0.5)
                                .range(0.0..=240.0)
                                .suffix(" fps"),
                        )
                        .changed()
                    {
                        edits.push(Edit::AnimationFps(id, rate));
                    }
                });
            }
        });
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use std::sync::Arc;

    use farol_core::{
        Buffer, Camera, Entity, Light, Material, Mesh, MeshPart, TextureSource, Vertex, Viewport,
    };

    use super::*;

    /// A camera, a sun, a bulb, two models sharing one mesh (one part with
    /// a texture) and an emitter.
    fn world() -> (World, [EntityId; 3]) {
        let mut w = World::new();
        w.add(Entity::camera(
            "camera",
            Camera::perspective(60.0, 0.1, 100.0, Viewport::full(64, 48)),
        ));
        let sun = w.add(Entity::light(
            "sun",
            Light::directional(Vec3::ONE, Vec3::ONE),
        ));
        let bulb = w.add(Entity::light("bulb", Light::point(Vec3::X, 0.2)));
        let buffer = Buffer::new(
            vec![Vertex::new(Vec3::ZERO, farol_core::glam::Vec2::ZERO, Vec3::Z); 3],
            vec![0, 1, 2],
        )
        .unwrap();
        let mut material = Material::new();
        material.set_texture(Some(TextureSource::Image("tex.png".into())));
        let mesh = Arc::new(Mesh {
            parts: vec![MeshPart {
                buffer: Arc::new(buffer),
                material,
            }],
            skeleton: None,
        });
        let a = w.add(Entity::model("a", mesh.clone()));
        w.add(Entity::model("b", mesh));
        (w, [sun, bulb, a])
    }

    #[test]
    fn the_plot_is_drawn_again_every_refresh_not_every_frame() {
        let mut lab = Lab::new();
        lab.record_frame(10.0);
        lab.record_frame(10.0);
        assert_eq!(lab.plotted.len(), 2, "the first two frames show at once");
        for _ in 0..24 {
            lab.record_frame(10.0);
        }
        assert_eq!(lab.plotted.len(), 2, "240 ms later, still the same plot");
        assert_eq!(lab.frame_times().len(), 26, "every frame is recorded");
        lab.record_frame(10.0);
        assert_eq!(lab.plotted.len(), 27, "at 250 ms the plot shows them all");
        assert_eq!(lab.plotted.iter().sum::<f32>(), 270.0);
    }

    #[test]
    fn the_debug_view_is_an_edit_and_v_steps_through_every_view_then_shaded() {
        let (mut w, _) = world();
        let mut lab = Lab::new();
        assert!(lab.apply(&mut w, &Edit::DebugView(Some(farol_core::DebugView::Depth))));
        assert_eq!(w.debug_view(), Some(farol_core::DebugView::Depth));
        let mut seen = Vec::new();
        let mut v = next_debug_view(None);
        while let Some(view) = v {
            seen.push(view);
            v = next_debug_view(v);
        }
        assert_eq!(seen, farol_core::DebugView::ALL);
        assert!(lab.apply(&mut w, &Edit::DebugView(None)));
        assert_eq!(w.debug_view(), None);
    }

    #[test]
    fn the_frame_times_are_a_ring_of_the_last_frames() {
        let mut t = FrameTimes::default();
        assert!(t.is_empty() && t.mean() == 0.0);
        for i in 0..FRAME_HISTORY + 10 {
            t.push(i as f32);
        }
        assert_eq!(t.len(), FRAME_HISTORY);
        let kept: Vec<f32> = t.iter().collect();
        assert_eq!(kept.first(), Some(&10.0));
        assert_eq!(kept.last(), Some(&(FRAME_HISTORY as f32 + 9.0)));
        assert_eq!(t.mean(), (10.0 + FRAME_HISTORY as f32 + 9.0) / 2.0);
    }

    #[test]
    fn edits_change_the_world_and_bad_ones_change_nothing() {
        let (mut w, [sun, bulb, a]) = world();
        let mut lab = Lab::new();
        assert!(lab.apply(&mut w, &Edit::Ambient(Vec3::splat(0.3))));
        assert_eq!(w.ambient(), Vec3::splat(0.3));
        assert!(lab.apply(&mut w, &Edit::LightColor(bulb, Vec3::new(1.0, 0.0, 0.0))));
        assert!(lab.apply(&mut w, &Edit::LightEnabled(sun, false)));
        assert!(lab.apply(&mut w, &Edit::LightAttenuation(bulb, 0.5)));
        assert!(lab.apply(&mut w, &Edit::LightPosition(bulb, Vec3::new(1.0, 2.0, 3.0))));
        let l = w.get(bulb).unwrap();
        assert_eq!(l.transform.position, Vec3::new(1.0, 2.0, 3.0));
        let l = l.as_light().unwrap();
        assert_eq!((l.color, l.linear_attenuation), (Vec3::X, 0.5));
        assert!(!w.get(sun).unwrap().as_light().unwrap().enabled);
        // Out of range, or the wrong entity: refused, nothing changes.
        assert!(!lab.apply(&mut w, &Edit::LightAttenuation(bulb, -1.0)));
        assert!(!lab.apply(&mut w, &Edit::LightDirection(sun, Vec3::ZERO)));
        assert!(!lab.apply(&mut w, &Edit::LightColor(a, Vec3::ONE)));
        assert!(!lab.apply(&mut w, &Edit::CameraFov(0.0)));
        assert!(!lab.apply(&mut w, &Edit::CameraPlanes(1.0, 0.5)));
        assert!(!lab.apply(&mut w, &Edit::MaterialShininess(a, 7, 3)));
        assert_eq!(
            w.get(bulb).unwrap().as_light().unwrap().linear_attenuation,
            0.5
        );
        // Speed only for an entity with an update hook; the sky switch.
        assert!(
            !lab.apply(&mut w, &Edit::Speed(bulb, 2.0)),
            "no orbit to speed up"
        );
        assert!(lab.apply(&mut w, &Edit::Skybox(false)));
        assert!(!w.show_skybox());
        // The camera.
        assert!(lab.apply(&mut w, &Edit::CameraFov(45.0)));
        assert!(lab.apply(&mut w, &Edit::CameraPlanes(0.5, 50.0)));
        let c = w.get(w.cameras()[0]).unwrap().as_camera().unwrap();
        assert_eq!(
            c.projection,
            Projection::Perspective {
                fov_y_degrees: 45.0,
                near: 0.5,
                far: 50.0
            }
        );
    }

    #[test]
    fn a_material_edit_is_the_models_own_and_a_texture_comes_back() {
        let (mut w, [.., a]) = world();
        let b = w
            .entities()
            .find(|(_, e)| e.name == "b")
            .map(|(id, _)| id)
            .unwrap();
        let mut lab = Lab::new();
        let part = |w: &World, id| {
            w.get(id).unwrap().as_model().unwrap().mesh.parts[0]
                .material
                .clone()
        };
        assert!(lab.apply(&mut w, &Edit::MaterialShininess(a, 0, 64)));
        assert!(lab.apply(&mut w, &Edit::MaterialBlend(a, 0, BlendMode::Add)));
        assert!(lab.apply(&mut w, &Edit::MaterialCulling(a, 0, false)));
        assert!(lab.apply(&mut w, &Edit::MaterialDepthWrite(a, 0, false)));
        assert!(lab.apply(&mut w, &Edit::MaterialLighting(a, 0, false)));
        assert!(lab.apply(
            &mut w,
            &Edit::MaterialColor(a, 0, Vec4::new(1.0, 0.5, 0.0, 1.0))
        ));
        let m = part(&w, a);
        assert_eq!(
            (m.shininess(), m.blend(), m.culling()),
            (64, BlendMode::Add, false)
        );
        assert_eq!((m.depth_write(), m.lighting()), (false, false));
        assert_eq!(m.color(), Vec4::new(1.0, 0.5, 0.0, 1.0));
        // The other model shared the mesh: it keeps its material.
        assert_eq!(part(&w, b).shininess(), Material::new().shininess());
        // Texture off, then on: the same texture is back.
        let texture = part(&w, a).texture().cloned();
        assert!(texture.is_some());
        assert!(lab.apply(&mut w, &Edit::MaterialTexture(a, 0, false)));
        assert!(part(&w, a).texture().is_none());
        assert!(lab.apply(&mut w, &Edit::MaterialTexture(a, 0, true)));
        assert_eq!(part(&w, a).texture().cloned(), texture);
    }

    #[test]
    fn the_panel_draws_only_when_shown_and_edits_nothing_by_itself() {
        let (mut w, _) = world();
        let mut lab = Lab::new();
        let ctx = egui::Context::default();
        let input = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                Pos2::ZERO,
                egui::vec2(800.0, 600.0),
            )),
            ..Default::default()
        };
        let mut hidden = ctx.run_ui(input(), |ui| {
            assert!(lab.ui(ui, &mut w).is_empty());
        });
        assert!(hidden.shapes.is_empty(), "a hidden panel draws nothing");
        hidden.textures_delta.clear();
        lab.toggle();
        lab.set_message(Some("a message".into()));
        for ms in [10.0, 12.0, 11.0] {
            lab.record_frame(ms);
        }
        // Two passes: the first lays out, the second draws what it laid out.
        let mut shapes = 0;
        for _ in 0..2 {
            let mut shown = ctx.run_ui(input(), |ui| {
                // Nothing clicked: no edit.
                assert!(lab.ui(ui, &mut w).is_empty());
            });
            shapes = shown.shapes.len();
            shown.textures_delta.clear();
        }
        assert!(shapes > 20, "the shown panel drew {shapes} shapes");
        // Its background is as tall as what it shows, down the left edge;
        // in a window too short for it, the window's height (it scrolls).
        let rect = lab.panel_rect().expect("the panel was shown");
        assert_eq!((rect.min, rect.width()), (Pos2::ZERO, 300.0));
        assert!(
            100.0 < rect.height() && rect.height() < 600.0,
            "the panel's background is {rect:?}"
        );
        let short = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                Pos2::ZERO,
                egui::vec2(800.0, 80.0),
            )),
            ..Default::default()
        };
        for _ in 0..2 {
            ctx.run_ui(short.clone(), |ui| {
                lab.ui(ui, &mut w);
            })
            .textures_delta
            .clear();
        }
        let rect = lab.panel_rect().expect("the panel was shown");
        assert_eq!((rect.min, rect.max.y), (Pos2::ZERO, 80.0));
        // The world is as it was: showing the panel edits nothing.
        assert_eq!(w.ambient(), World::new().ambient());
    }

    /// The panel is stale when a value it shows changes (through an edit
    /// or not) or a line of the lab's own does, and not when the world
    /// changes where the panel shows nothing of it; the panel built again
    /// is not stale.
    #[test]
    fn the_panel_is_stale_when_what_it_shows_changes_and_only_then() {
        let (mut w, [sun, bulb, a]) = world();
        let mut lab = Lab::new();
        lab.set_visible(true);
        // (The plot refreshes at every frame until it has two.)
        lab.record_frame(1.0);
        lab.record_frame(1.0);
        let ctx = egui::Context::default();
        let build = |lab: &mut Lab, w: &mut World| {
            let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
                lab.ui(ui, w);
            });
            out.textures_delta.clear();
        };
        assert!(lab.stale(&w), "a panel never built is stale");
        build(&mut lab, &mut w);
        assert!(!lab.stale(&w), "a panel just built is not");
        // The world moves where the panel shows nothing: a model's place.
        w.get_mut(a).unwrap().transform.position = Vec3::new(1.0, 2.0, 3.0);
        assert!(!lab.stale(&w), "a model moved is not shown");
        type Change = fn(&mut Lab, &mut World, [EntityId; 3]);
        let changes: [(&str, Change); 7] = [
            ("an edit's colour", |lab, w, [sun, ..]| {
                assert!(lab.apply(w, &Edit::LightColor(sun, Vec3::X)));
            }),
            ("a light moved", |_, w, [_, bulb, _]| {
                w.get_mut(bulb).unwrap().transform.position = Vec3::Y;
            }),
            ("a material's shininess", |lab, w, [.., a]| {
                assert!(lab.apply(w, &Edit::MaterialShininess(a, 0, 7)));
            }),
            ("the camera's fov", |lab, w, _| {
                assert!(lab.apply(w, &Edit::CameraFov(30.0)));
            }),
            ("the shadows", |_, w, _| w.set_shadows(!w.shadows())),
            ("a message", |lab, _, _| {
                lab.set_message(Some("saved".into()));
            }),
            ("the plot's refresh", |lab, _, _| {
                lab.record_frame(PLOT_REFRESH_MS);
            }),
        ];
        for (what, change) in changes {
            change(&mut lab, &mut w, [sun, bulb, a]);
            assert!(lab.stale(&w), "{what} leaves the panel as it was");
            build(&mut lab, &mut w);
            assert!(!lab.stale(&w), "{what}: the panel built again stays stale");
        }
        // The same message again, and a frame short of a refresh: nothing.
        lab.set_message(Some("saved".into()));
        lab.record_frame(1.0);
        assert!(
            !lab.stale(&w),
            "an unchanged message or plot makes it stale"
        );
    }
}
