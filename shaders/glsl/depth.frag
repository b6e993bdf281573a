#version 330 core
// farol's depth-only program, fragment stage: no colour output; the depth
// test and depth writes do the work (farol_core::program::DEPTH_ONLY).

void main() {
}
