//! Converts a glTF file to a RON scene: `cargo run -p lumen-gltf --example gltf2ron -- in.glb out.ron`.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args_os().skip(1).map(PathBuf::from);
    let (Some(input), Some(output)) = (args.next(), args.next()) else {
        return Err("usage: gltf2ron IN.glb OUT.ron".into());
    };
    let gltf = lumen_gltf::load(&input, &lumen_gltf::Options::default())?;
    for report in &gltf.reports {
        eprintln!("warning: {report}");
    }
    lumen_scene::check(&gltf.scene, &input)?;
    lumen_scene::save(&gltf.scene, &output)?;
    Ok(())
}
