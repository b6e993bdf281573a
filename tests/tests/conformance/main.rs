//! farol's conformance tests, one test binary: each module below was a test
//! binary of its own, and is one file here (`cargo test -p
//! farol-conformance --test conformance MODULE::`). One binary compiles
//! and links what they share once. Apart, in binaries of their own: the
//! allocation count (`alloc.rs`, a counting global allocator) and the
//! window tests (`window_*.rs`, winit's event loop on the main thread).

mod backend_gl;
mod backend_wgpu;
mod blending;
mod combinations;
mod cross_backend;
mod cube_map;
mod debug_views;
mod depth_texture;
mod draw_states;
mod eye_space;
mod formula;
mod gltf;
mod hot_reload;
mod layers;
mod many_lights;
mod mutations;
mod particles;
mod practice7;
mod practice8;
mod practice9;
mod render_to_texture;
mod robustness;
mod samplers;
mod save_scene;
mod scenes;
mod shader_layout;
mod streaming;
mod uniform_arrays;
mod vertex_streams;
