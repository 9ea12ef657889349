//! Scripts: loops and functions, parameters, error positions and the limits.

use std::path::Path;

use lumen_scene::format::Object;
use lumen_script::{run, run_with_limits, Limits, Params, ScriptError};

const CAMERA: &str =
    "camera(#{ eye: [0, 0, 5], look_at: [0, 0, 0], fov_y: 40, width: 8, height: 6 });\n";

fn script(body: &str, params: &[&str]) -> Result<lumen_scene::format::Scene, ScriptError> {
    run(
        &format!("{CAMERA}{body}"),
        Path::new("t.rhai"),
        &Params::parse(params).unwrap(),
        0,
    )
}

#[test]
fn a_loop_and_a_function_make_the_objects() {
    let scene = script(
        r#"material("m", #{ diffuse: [1, 1, 1] });
fn place(i) { [i * 2.0, i - 1, 0] }
for i in 0..5 { sphere(#{ center: place(i), radius: 0.5 + i / 10.0, material: "m" }); }
"#,
        &[],
    )
    .unwrap();
    assert_eq!(scene.objects.len(), 5);
    // i = 3: centre (6, 2, 0); radius 0.5 + 3 / 10.0 = 0.8.
    match &scene.objects[3] {
        Object::Sphere { center, radius, .. } => {
            assert_eq!(*center, (6.0, 2.0, 0.0));
            assert_eq!(*radius, 0.8);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn parameters_are_constants() {
    let body = r#"material("m", #{});
for i in 0..count { triangle(#{ a: [0, 0, 0], b: [size, 0, 0], c: [0, size, 0], material: "m", name: label }); }"#;
    let scene = script(body, &["count=3", "size=2.5", "label=tri"]).unwrap();
    assert_eq!(scene.objects.len(), 3);
    assert!(matches!(&scene.objects[0],
        Object::Triangle { b, name, .. } if *b == (2.5, 0.0, 0.0) && name.as_deref() == Some("tri")));
    // Constants cannot be assigned to.
    let e = script("count = 4;", &["count=3"]).unwrap_err();
    assert_eq!((e.line, e.column), (Some(2), Some(1)), "{e}");
    assert!(Params::parse(&["nothing"]).is_err());
    assert!(Params::parse(&["1x=2"]).is_err());
}

#[test]
fn frame_is_defined() {
    let source = format!("{CAMERA}material(\"m\", #{{}}); sphere(#{{ center: [frame, 0, 0], radius: 1, material: \"m\" }});");
    let scene = run(&source, Path::new("f.rhai"), &Params::default(), 7).unwrap();
    assert!(
        matches!(&scene.objects[0], Object::Sphere { center, .. } if *center == (7.0, 0.0, 0.0))
    );
}

#[test]
fn a_syntax_error_has_line_and_column() {
    let e = script("let a = 1;\nlet b = (a + ;\n", &[]).unwrap_err();
    assert_eq!((e.line, e.column), (Some(3), Some(14)), "{e}");
    assert!(e.to_string().starts_with("t.rhai:3:14: "), "{e}");
}

#[test]
fn a_bad_argument_names_the_key_and_the_call() {
    let e = script(
        "material(\"m\", #{});\nsphere(#{ center: [0, 0], radius: 1, material: \"m\" });",
        &[],
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.rhai:3:1: sphere: `center`: expected 3 items, got 2 numbers [x, y, z]"
    );
    let e = script(
        "sphere(#{ center: [0, 0, 0], radius: 1, material: \"m\", colour: 1 });",
        &[],
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "t.rhai:2:1: sphere: unknown key `colour`");
}

#[test]
fn no_camera_is_an_error() {
    let e = run(
        "ambient([0, 0, 0]);",
        Path::new("c.rhai"),
        &Params::default(),
        0,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("c.rhai: the script sets no camera"),
        "{e}"
    );
}

#[test]
fn the_limits_stop_runaway_scripts() {
    let endless = script("let i = 0;\nloop { i += 1; }", &[]).unwrap_err();
    assert!(
        endless
            .message
            .contains("stopped after 50000000 operations"),
        "{endless}"
    );
    assert_eq!(endless.line, Some(3), "{endless}");

    let limits = Limits {
        max_operations: 10_000,
        ..Limits::default()
    };
    let source = format!("{CAMERA}loop {{}}");
    let e =
        run_with_limits(&source, Path::new("l.rhai"), &Params::default(), 0, limits).unwrap_err();
    assert!(e.message.contains("after 10000 operations"), "{e}");

    let string = script("let s = \"x\";\nloop { s += s; }", &[]).unwrap_err();
    assert!(
        string.message.contains("exceeds the script's size limit"),
        "{string}"
    );
    let array = script("let a = [1];\nloop { a += a; }", &[]).unwrap_err();
    assert!(
        array.message.contains("exceeds the script's size limit"),
        "{array}"
    );
    let recursion = script("fn f(x) { f(x + 1) }\nf(0);", &[]).unwrap_err();
    assert!(recursion.message.contains("levels deep"), "{recursion}");

    let few = Limits {
        max_items: 10,
        ..Limits::default()
    };
    let source = format!("{CAMERA}material(\"m\", #{{}}); loop {{ plane(#{{ point: [0, 0, 0], normal: [0, 1, 0], material: \"m\" }}); }}");
    let e = run_with_limits(&source, Path::new("p.rhai"), &Params::default(), 0, few).unwrap_err();
    assert!(
        e.message
            .contains("more than 10 lights, objects and materials"),
        "{e}"
    );
}

#[test]
fn the_shipped_script_builds_and_checks() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/spheres.rhai");
    let scene = lumen_script::load(&path, &Params::parse(&["count=5"]).unwrap(), 0).unwrap();
    // Floor, centre sphere, and the ring.
    assert_eq!(scene.objects.len(), 2 + 5);
    let desc = lumen_scene::check(&scene, &path).unwrap();
    assert_eq!(desc.materials.len(), 2 + 5);
    let default = lumen_script::load(&path, &Params::default(), 0).unwrap();
    assert_eq!(default.objects.len(), 2 + 8);
}

#[test]
fn the_documented_example_is_the_shipped_script() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/scripting.md")).unwrap();
    let start = doc.rfind("```rhai\n").expect("a rhai block") + "```rhai\n".len();
    let end = start + doc[start..].find("```").expect("closed");
    let shipped = std::fs::read_to_string(root.join("scenes/spheres.rhai")).unwrap();
    assert_eq!(&doc[start..end], shipped);
}
