//! Prints what farol makes of a glTF file: `cargo run -p farol-gltf --example gltf_info FILE`.
fn main() {
    for arg in std::env::args().skip(1) {
        match farol_gltf::load(std::path::Path::new(&arg), None) {
            Ok(i) => {
                println!(
                    "{arg}: {} parts, {} vertices",
                    i.mesh.parts.len(),
                    i.mesh.vertex_count()
                );
                for l in i.mapping.iter().chain(&i.warnings) {
                    println!("  {l}");
                }
            }
            Err(e) => println!("{e}"),
        }
    }
}
