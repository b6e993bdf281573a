//! The per-draw state the course keeps in statics, as a value passed down the draw.

use glam::{Mat4, Vec3};

use crate::shader::ShaderHandle;

pub use crate::light::ActiveLight;

/// What a draw needs to know beyond the material: the matrices, the active
/// lights and the ambient colour. [`crate::world::World::draw`] fills it (lights and ambient
/// once per frame, projection and view per camera, model per model) and hands it
/// to the [`crate::device::Device`]; the `Vec`s keep their capacity, so steady-state frames do
/// not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Projection matrix of the current camera.
    pub projection: Mat4,
    /// View matrix (inverse of the camera's transform).
    pub view: Mat4,
    /// Model matrix of the model being drawn.
    pub model: Mat4,
    /// This frame's lights, in the world's order: at most
    /// [`crate::uniforms::MAX_LIGHTS`] on the course's path, at most
    /// [`crate::clusters::MAX_CLUSTER_LIGHTS`] with the light buffer
    /// ([`State::grid`]).
    pub lights: Vec<ActiveLight>,
    /// World ambient colour.
    pub ambient: Vec3,
    /// Shader for materials without one of their own; `None`: the backend's built-in one.
    pub default_shader: Option<ShaderHandle>,
    /// The skinning matrices of the model being drawn, one per bone (at
    /// most [`crate::uniforms::MAX_BONES`] are written, to `animMatrices`);
    /// empty for a model without a skeleton.
    pub bone_matrices: Vec<Mat4>,
    /// Names the frame uniforms (view, lights, ambient) this state holds:
    /// [`crate::world::World::draw`] gives each camera's pass a serial no other pass
    /// has had, so that a backend may write them to a program once per pass
    /// instead of once per draw, and a material's once per pass (nothing in
    /// the world changes during a pass). 0 (a state made by hand): unknown,
    /// write everything every time.
    pub serial: u64,
    /// The shadow map this frame's camera passes read (Practice 8): set by
    /// [`crate::world::World::draw`] after its shadow pass when shadows are on and
    /// a directional light casts them; `None` otherwise.
    pub shadow: Option<crate::shadow::ShadowFrame>,
    /// The point light's cube shadow map this frame's camera passes read
    /// ([`crate::shadow::ShadowSettings::point_shadows`]); `None` otherwise.
    pub point_shadow: Option<crate::shadow::PointShadowFrame>,
    /// The camera pass's light buffer and cluster grid, when it draws with
    /// them ([`crate::clusters`]; [`crate::clusters::LightGrid::active`]).
    pub grid: crate::clusters::LightGrid,
    /// The debug view every part is drawn with instead of its shading
    /// ([`crate::world::World::set_debug_view`]); `None`: shaded.
    pub debug_view: Option<crate::program::DebugView>,
    /// The bone the bone-weight view shows (its index in the skeleton).
    pub debug_bone: u32,
}

impl State {
    /// A serial no state has had yet (never 0); see [`State::serial`].
    pub fn next_serial() -> u64 {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    }

    /// Whether a light the course's path writes (the first
    /// [`crate::uniforms::MAX_LIGHTS`]) has a range or a cone ([`crate::light::Light::shaped`]):
    /// without one, lit materials draw with the course's loop.
    pub fn shaped_lights(&self) -> bool {
        self.lights
            .iter()
            .take(crate::uniforms::MAX_LIGHTS)
            .any(|a| a.light.shaped())
    }

    /// Writes the uniforms that are the same for every draw of a camera's
    /// pass: `ambient`, `eyeToWorld` ([`State::eye_to_world`]), the shadow
    /// map's uniforms (`shadowMatrix`, `shadowLight` — −1 without shadows —,
    /// `shadowBias`, `shadowSlopeBias`, `shadowPcf`; [`State::shadow`]), the
    /// point light's cube (`pointShadowLight` — −1 without —,
    /// `pointShadowNear`, `pointShadowFar`, `pointShadowBias`;
    /// [`State::point_shadow`]), each of the first [`crate::uniforms::MAX_LIGHTS`]
    /// active lights in eye space through [`crate::light::Light::prepare`], and the
    /// light buffer's uniforms (`clusterLights` 0 without it; [`State::grid`]).
    /// (`numLights` is the material's to write: an unlit material draws
    /// with none.)
    pub fn prepare_frame<S: crate::shader::Shader + ?Sized>(&self, shader: &mut S) {
        shader.write_vec3(crate::uniforms::UniformId::AMBIENT, self.ambient);
        shader.write_mat3(
            crate::uniforms::UniformId::EYE_TO_WORLD,
            &self.eye_to_world(),
        );
        match &self.shadow {
            Some(s) => {
                shader.write_mat4(
                    crate::uniforms::UniformId::SHADOW_MATRIX,
                    &(s.world_to_map * self.view.inverse()),
                );
                shader.write_int(crate::uniforms::UniformId::SHADOW_LIGHT, s.light as i32);
                shader.write_float(crate::uniforms::UniformId::SHADOW_BIAS, s.settings.bias);
                shader.write_float(
                    crate::uniforms::UniformId::SHADOW_SLOPE_BIAS,
                    s.settings.slope_bias,
                );
                shader.write_int(
                    crate::uniforms::UniformId::SHADOW_PCF,
                    s.settings.pcf as i32,
                );
            }
            None => shader.write_int(crate::uniforms::UniformId::SHADOW_LIGHT, -1),
        }
        match &self.point_shadow {
            Some(p) => {
                shader.write_int(
                    crate::uniforms::UniformId::POINT_SHADOW_LIGHT,
                    p.light as i32,
                );
                shader.write_float(
                    crate::uniforms::UniformId::POINT_SHADOW_NEAR,
                    p.settings.point_near,
                );
                shader.write_float(
                    crate::uniforms::UniformId::POINT_SHADOW_FAR,
                    p.settings.point_far,
                );
                shader.write_float(
                    crate::uniforms::UniformId::POINT_SHADOW_BIAS,
                    p.settings.point_bias,
                );
                // PCF's radius is the directional map's, written above when
                // it is on; without it, here.
                if self.shadow.is_none() {
                    shader.write_int(
                        crate::uniforms::UniformId::SHADOW_PCF,
                        p.settings.pcf as i32,
                    );
                }
            }
            None => shader.write_int(crate::uniforms::UniformId::POINT_SHADOW_LIGHT, -1),
        }
        for (index, active) in self
            .lights
            .iter()
            .take(crate::uniforms::MAX_LIGHTS)
            .enumerate()
        {
            active
                .light
                .prepare(index, active.position, &self.view, shader);
        }
        if self.grid.active() {
            shader.write_mat4(
                crate::uniforms::UniformId::CLUSTER_PROJECTION,
                &self.grid.projection(),
            );
            shader.write_vec4(
                crate::uniforms::UniformId::CLUSTER_GRID,
                self.grid.grid_uniform(),
            );
            shader.write_vec4(
                crate::uniforms::UniformId::CLUSTER_DEPTH,
                self.grid.depth_uniform(),
            );
            shader.write_int(
                crate::uniforms::UniformId::CLUSTER_LIGHTS,
                self.grid.lights().len() as i32,
            );
        } else {
            shader.write_int(crate::uniforms::UniformId::CLUSTER_LIGHTS, 0);
        }
        // The debug program's view and the camera's near and far planes.
        if let Some(view) = self.debug_view {
            shader.write_int(crate::uniforms::UniformId::DEBUG_VIEW, view.number());
            let (near, far) = farol_formulas::transform::near_far(&self.projection);
            shader.write_vec4(
                crate::uniforms::UniformId::DEBUG_DEPTH,
                glam::Vec4::new(
                    near,
                    far,
                    self.debug_bone as f32,
                    self.shadow.map_or(0.0, |s| s.settings.size as f32),
                ),
            );
        }
        // The buffers' first record and word for this pass
        // (`clusterLightBase`, `clusterCellBase`) are the device's to say:
        // crate::groups::GroupKeys::write writes them after this group.
    }

    /// The matrix that turns eye-space directions into world space: the
    /// upper 3 × 3 of the inverse of [`State::view`] (for a camera without
    /// scale, its rotation). Cube maps are looked up in world space.
    pub fn eye_to_world(&self) -> glam::Mat3 {
        glam::Mat3::from_mat4(self.view).inverse()
    }

    /// The camera's world position: where the inverse of [`State::view`]
    /// takes the eye-space origin.
    pub fn eye_position(&self) -> Vec3 {
        self.view.inverse().w_axis.truncate()
    }
}

impl Default for State {
    fn default() -> Self {
        Self {
            projection: Mat4::IDENTITY,
            view: Mat4::IDENTITY,
            model: Mat4::IDENTITY,
            lights: Vec::with_capacity(crate::uniforms::MAX_LIGHTS),
            ambient: Vec3::ZERO,
            default_shader: None,
            bone_matrices: Vec::new(),
            serial: 0,
            shadow: None,
            point_shadow: None,
            grid: crate::clusters::LightGrid::default(),
            debug_view: None,
            debug_bone: 0,
        }
    }
}
