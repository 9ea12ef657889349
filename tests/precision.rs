//! `--precision f64` on the command line: the library's f64 image, and AOVs refused with it.

use lumen_render::Precision;

use crate::util::{render, render_cli, root, scene, set_precision, tmp, world_of};

/// `--precision f64` on the command line writes the f64 image; AOVs are refused with it.
#[test]
fn cli_precision_f64() {
    let dir = tmp();
    let out = dir.path().join("wide.exr");
    let o = render_cli(&scene("spot.ron"), &out, &["--precision", "f64", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut world = world_of(&scene("spot.ron"));
    set_precision(&mut world, Precision::F64);
    let want = render(&mut world);
    let img = image::open(&out).unwrap().into_rgb32f();
    let got: Vec<f32> = img.into_raw();
    assert_eq!(got, want.to_rgb32f());

    let o = render_cli(
        &scene("spot.ron"),
        &dir.path().join("a.png"),
        &["--precision", "f64", "--aov", "diffuse"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--aov"));
    assert!(!dir.path().join("a.png").exists());

    let o = render_cli(
        &root().join("scenes/spot.ron"),
        &dir.path().join("b.png"),
        &["--precision", "f16"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("f64"));
}
