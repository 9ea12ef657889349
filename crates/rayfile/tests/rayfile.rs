//! The `.ray` reader, tested from the format's description: every directive, nested groups
//! with all three transforms, 2002 matrices, includes and cycles, every unsupported feature.

use std::path::Path;

use glam::{DAffine3, DVec3};
use lumen_rayfile::{load, parse, Options, RayScene};
use lumen_scene::format::{Light, Object};
use lumen_testkit_base::course_scenes;

const HEAD: &str = "#version HMCCS155FALL2005
#camera 0 0 0  0 0 -1  0 1 0  30
#material -n m -- 0 0 0  1 1 1  0 0 0  0 0 0  0 0  1
";

fn ray(body: &str) -> RayScene {
    match parse(
        &format!("{HEAD}{body}"),
        Path::new("t.ray"),
        Options::default(),
    ) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

fn err(body: &str) -> String {
    parse(
        &format!("{HEAD}{body}"),
        Path::new("t.ray"),
        Options::default(),
    )
    .unwrap_err()
    .to_string()
}

fn close(a: (f64, f64, f64), b: (f64, f64, f64)) -> bool {
    (a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5 && (a.2 - b.2).abs() < 1e-5
}

#[test]
fn every_directive_reads_as_the_description_says() {
    let text = "/* a scene */ #version HMCCS155FALL2002
// comments anywhere
#background 0.1 0.2 0.3
#ambient 0.4 0.5 0.6
#camera 1 2 3   0 0 -2   0 1 0   22.5 // position facing up half-angle
#light_dir -n sun -- 1 1 1   0 -1 0
#light_point -n lamp -- 0.5 0.5 0.5   1 2 3   -1 0.5 -2
#light_point -- 1 1 1   0 0 0   0 0 0
#light_spot -n spot -- 1 0 0   0 5 0   0 -1 0   1 0 0.1   30 0.5
#material -n shiny -- 0.1 0.2 0.3  0.4 0.5 0.6  0.7 0.8 0.9  0.01 0.02 0.03  2.5 0.25  1
#material -n dull -- 0 0 0  1 1 1  0 0 0  0 0 0  -1 -0.5  1
#sphere -n ball -m shiny -- 1 2 3  0.5
#triangle -n tri -m dull -- 0 0 0  1 0 0  0 1 0
#sphere -m dull 0 0 0 2
#rayfile_end
#sphere -m nothing -- this is never read
";
    let r = parse(text, Path::new("all.ray"), Options::default()).unwrap();
    let s = &r.scene;
    assert!(r.unsupported.is_empty(), "{:?}", r.unsupported);
    assert_eq!(s.background, (0.1, 0.2, 0.3));
    assert_eq!(s.ambient, (0.4, 0.5, 0.6));
    assert_eq!(s.camera.eye, (1.0, 2.0, 3.0));
    assert_eq!(s.camera.look_at, (1.0, 2.0, 1.0));
    assert_eq!(s.camera.up, (0.0, 1.0, 0.0));
    assert_eq!(s.camera.fov_y, 45.0);
    assert_eq!((s.camera.width, s.camera.height), (640, 480));
    assert_eq!(
        s.lights[0],
        Light::Directional {
            name: Some("sun".into()),
            direction: (0.0, -1.0, 0.0),
            color: (1.0, 1.0, 1.0)
        }
    );
    // Negative coefficients read as 0; all zero as constant 1.
    assert!(
        matches!(&s.lights[1], Light::Point { attenuation, position, .. }
        if *attenuation == (0.0, 0.5, 0.0) && *position == (1.0, 2.0, 3.0))
    );
    assert!(
        matches!(&s.lights[2], Light::Point { attenuation, name: None, .. } if *attenuation == (1.0, 0.0, 0.0))
    );
    assert_eq!(
        s.lights[3],
        Light::Spot {
            name: Some("spot".into()),
            position: (0.0, 5.0, 0.0),
            direction: (0.0, -1.0, 0.0),
            color: (1.0, 0.0, 0.0),
            attenuation: (1.0, 0.0, 0.1),
            cutoff: 30.0,
            drop_off: 0.5,
        }
    );
    let (name, shiny) = &s.materials.0[0];
    assert_eq!(name, "shiny");
    assert_eq!(shiny.ambient, (0.1, 0.2, 0.3));
    assert_eq!(shiny.diffuse, (0.4, 0.5, 0.6));
    assert_eq!(shiny.specular, (0.7, 0.8, 0.9));
    assert_eq!(shiny.emission, (0.01, 0.02, 0.03));
    assert_eq!(shiny.k_spec, 1.0, "kspec is clamped to 0..1");
    assert_eq!(shiny.k_trans, 0.25);
    let dull = &s.materials.0[1].1;
    assert_eq!((dull.k_spec, dull.k_trans), (0.0, 0.0));
    assert_eq!(
        s.objects[0],
        Object::Sphere {
            name: Some("ball".into()),
            center: (1.0, 2.0, 3.0),
            radius: 0.5,
            material: "shiny".into(),
            matrix: None
        }
    );
    assert_eq!(
        s.objects[1],
        Object::Triangle {
            name: Some("tri".into()),
            a: (0.0, 0.0, 0.0),
            b: (1.0, 0.0, 0.0),
            c: (0.0, 1.0, 0.0),
            material: "dull".into(),
            matrix: None
        }
    );
    // Flags and `--` may be left out.
    assert!(matches!(&s.objects[2], Object::Sphere { radius, .. } if *radius == 2.0));
    assert_eq!(s.objects.len(), 3, "nothing after #rayfile_end");
    lumen_scene::check(s, Path::new("all.ray")).unwrap();
}

#[test]
fn groups_2005_multiply_left_to_right_and_nest() {
    // Outer: translate (0, 0, -10), then rotate 90° about z (axis not unit); inner: scale
    // (2, 1, 1). A point p goes to T · R · S · p: the scale acts first.
    let r = ray("#group_begin -n outer --
#translate 0 0 -10
#rotate 90 0 0 3
#group_begin -n inner --
#scale 2 1 1
#triangle -m m -- 1 0 0  0 1 0  0 0 1
#group_end
#triangle -m m -- 1 0 0  0 1 0  0 0 1
#group_end
#triangle -m m -- 1 0 0  0 1 0  0 0 1
");
    let Object::Triangle { a, b, c, .. } = &r.scene.objects[0] else {
        panic!()
    };
    // a: S(1,0,0) = (2,0,0); Rz90 → (0,2,0); T → (0,2,-10).
    assert!(close(*a, (0.0, 2.0, -10.0)), "{a:?}");
    // b: S(0,1,0) = (0,1,0); Rz90 → (-1,0,0); T → (-1,0,-10).
    assert!(close(*b, (-1.0, 0.0, -10.0)), "{b:?}");
    assert!(close(*c, (0.0, 0.0, -9.0)), "{c:?}");
    // Outside the inner group: no scale.
    let Object::Triangle { a, .. } = &r.scene.objects[1] else {
        panic!()
    };
    assert!(close(*a, (0.0, 1.0, -10.0)), "{a:?}");
    // Outside both: untouched.
    let Object::Triangle { a, .. } = &r.scene.objects[2] else {
        panic!()
    };
    assert_eq!(*a, (1.0, 0.0, 0.0));
}

#[test]
fn spheres_keep_a_matrix_only_when_they_become_ellipsoids() {
    let r = ray("#group_begin --
#translate 1 2 3
#rotate 30 1 1 0
#scale 2 2 2
#sphere -m m -- 0 1 0 0.5
#group_end
#group_begin --
#translate 0 0 -5
#scale 2 1 1
#sphere -m m -- 0 0 0 1
#group_end
");
    // A similarity: centre moved, radius scaled, no matrix.
    let Object::Sphere {
        center,
        radius,
        matrix,
        ..
    } = &r.scene.objects[0]
    else {
        panic!()
    };
    let m = DAffine3::from_translation(DVec3::new(1.0, 2.0, 3.0))
        * DAffine3::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 30f64.to_radians())
        * DAffine3::from_scale(DVec3::splat(2.0));
    let want = m.transform_point3(DVec3::Y);
    assert!(close(*center, (want.x, want.y, want.z)), "{center:?}");
    assert!((radius - 1.0).abs() < 1e-6);
    assert_eq!(*matrix, None);
    // Non-uniform: the sphere keeps its own centre and radius and gets the matrix.
    let Object::Sphere {
        center,
        radius,
        matrix,
        ..
    } = &r.scene.objects[1]
    else {
        panic!()
    };
    assert_eq!((*center, *radius), ((0.0, 0.0, 0.0), 1.0));
    assert_eq!(
        matrix.unwrap().0,
        [
            (2.0, 0.0, 0.0, 0.0),
            (0.0, 1.0, 0.0, 0.0),
            (0.0, 0.0, 1.0, -5.0)
        ]
    );
}

#[test]
fn groups_2002_read_a_4x4_matrix_row_by_row() {
    let text = "#version HMCCS155FALL2002
#camera 0 0 0  0 0 -1  0 1 0  30
#material -n m -- 0 0 0  1 1 1  0 0 0  0 0 0  0 0  1
#group_begin -n g --
  1 0 0 1
  0 1 0 2
  0 0 1 3
  0 0 0 1
#group_begin --
  0 -1 0 0
  1  0 0 0
  0  0 1 0
  0  0 0 1
#triangle -m m -- 1 0 0  0 1 0  0 0 1
#group_end
#group_end
";
    let r = parse(text, Path::new("m.ray"), Options::default()).unwrap();
    let Object::Triangle { a, b, .. } = &r.scene.objects[0] else {
        panic!()
    };
    // Inner: (1,0,0) → (0,1,0); outer adds (1,2,3).
    assert_eq!(*a, (1.0, 3.0, 3.0));
    assert_eq!(*b, (0.0, 2.0, 3.0));
    let bad = text.replace("  0 0 0 1\n#group_begin", "  0 0 1 1\n#group_begin");
    let e = parse(&bad, Path::new("m.ray"), Options::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("m.ray:5:3: #group_begin \"g\": the last row"),
        "{e}"
    );
}

#[test]
fn every_unsupported_feature_is_reported_and_the_rest_renders() {
    let r = ray(
        "#material -n tex -t wood.bmp -- 0 0 0  1 1 1  0 0 0  0 0 0  0 0  1
#material -n bump -u rock.bmp -- 0 0 0  1 1 1  0 0 0  0 0 0  0 0  1
#material -n glass -- 0 0 0  1 1 1  0 0 0  0 0 0  0 0.5  1.5
#sphere -n s -m m -t -- 0 0 -5 1
#triangle -n t -m m -t -- 0 0 0  0 0   1 0 0  1 0   0 1 0  0 1
#sphere -n u -m m -u 1 -- 0 0 -5 1
#box -n b -m m -u 1 -- 0 0 0  1 2 3
#cone -n c -m m -t -c -- 0 0 0  1 3
#cylinder -n y -m m -- 0 0 0  1 3
#torus -n o -m m -- 0 0 0  2 0.5
#macro_thing 1 2 3
#sphere -m m -- 0 0 -5 1s.0
",
    );
    let got: Vec<String> = r.unsupported.iter().map(|u| u.to_string()).collect();
    let want = [
        "t.ray:4:18: #material \"tex\": texture maps are outside lumen's model (the material's own colours are used)",
        "t.ray:5:19: #material \"bump\": bump maps are outside lumen's model (ignored)",
        "t.ray:6:1: #material \"glass\": refraction (index 1.5) is outside lumen's model: light passes straight through",
        "t.ray:7:19: #sphere \"s\": texture coordinates (-t) are outside lumen's model (rendered untextured)",
        "t.ray:8:21: #triangle \"t\": texture coordinates (-t) are outside lumen's model (rendered untextured)",
        "t.ray:9:19: #sphere \"u\": bump maps (-u) are outside lumen's model (ignored)",
        "t.ray:10:1: #box \"b\": boxes are outside lumen's model (skipped)",
        "t.ray:11:1: #cone \"c\": cones are outside lumen's model (skipped)",
        "t.ray:12:1: #cylinder \"y\": cylinders are outside lumen's model (skipped)",
        "t.ray:13:1: #torus \"o\": tori are outside lumen's model (skipped)",
        "t.ray:14:1: #macro_thing: unknown directive (skipped)",
        "t.ray:15:24: #sphere: \"1s.0\" is not a number, read as 1 (as the course's reader does)",
    ];
    assert_eq!(got, want);
    // The textured triangle's vertices skip its texture coordinates.
    assert!(matches!(&r.scene.objects[1], Object::Triangle { b, .. } if *b == (1.0, 0.0, 0.0)));
    assert_eq!(r.scene.objects.len(), 4);
    assert!(matches!(&r.scene.objects[3], Object::Sphere { radius, .. } if *radius == 1.0));
    assert_eq!(r.scene.materials.0[3].1.k_trans, 0.5);
    // --strict: the first one is an error.
    let e = parse(
        &format!("{HEAD}#box -n b -m m -- 0 0 0 1 1 1"),
        Path::new("t.ray"),
        Options { strict: true },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.ray:4:1: #box \"b\": boxes are outside lumen's model (skipped) (--strict)"
    );
}

#[test]
fn errors_carry_file_line_and_column() {
    assert_eq!(
        err("#sphere -m m -- 0 0 1"),
        "t.ray:4:17: #sphere: expected 4 numbers (centre, radius), got 3"
    );
    assert_eq!(
        err("#sphere -m m -- 0 0 x 1"),
        "t.ray:4:21: #sphere: expected a number, got \"x\""
    );
    assert_eq!(
        err("#sphere -m gold -- 0 0 0 1"),
        "t.ray:4:1: #sphere: material \"gold\" is not defined"
    );
    assert_eq!(
        err("#sphere -- 0 0 0 1"),
        "t.ray:4:1: #sphere: needs a material (-m NAME)"
    );
    assert_eq!(
        err("#group_end"),
        "t.ray:4:1: #group_end without a #group_begin"
    );
    assert_eq!(
        err("\n#group_begin --\n"),
        "t.ray:5:1: this #group_begin has no #group_end"
    );
    assert_eq!(
        err("#group_begin --\n#scale 1 0 1\n#group_end"),
        "t.ray:5:8: #scale: the transform is not invertible (determinant 0): a zero scale?"
    );
    assert_eq!(
        err("#rotate 10 0 0 0"),
        "t.ray:4:9: #rotate: the axis must not be zero"
    );
    assert_eq!(err("/* open"), "t.ray:4:1: this /* comment is never closed");
    let e = parse("1 2 3", Path::new("n.ray"), Options::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "n.ray:1:1: expected a directive (#...), got \"1\""
    );
    let e = parse(
        "#camera 0 0 0 0 0 -1 0 1 0 30",
        Path::new("v.ray"),
        Options::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "v.ray:1:1: the file must start with #version HMCCS155FALL2002 or HMCCS155FALL2005"
    );
    let e = parse(
        "#version HMCCS155FALL2005\n#background 0 0 0",
        Path::new("c.ray"),
        Options::default(),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "c.ray: the file has no #camera");
}

#[test]
fn includes_are_relative_to_the_including_file_and_cycles_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("parts");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(
        dir.path().join("main.ray"),
        format!("{HEAD}#group_begin --\n#translate 0 0 -5\n#rayfile_include -n ball -f parts/ball.ray\n#group_end\n"),
    )
    .unwrap();
    std::fs::write(
        sub.join("ball.ray"),
        "#version HMCCS155FALL2005\n#sphere -n inner -m m -- 1 0 0 1\n#rayfile_include -f more.ray\n",
    )
    .unwrap();
    std::fs::write(
        sub.join("more.ray"),
        "#version HMCCS155FALL2002\n#triangle -m m -- 0 0 0 1 0 0 0 1 0\n",
    )
    .unwrap();
    let r = load(&dir.path().join("main.ray"), Options::default()).unwrap();
    assert_eq!(r.scene.objects.len(), 2);
    // The include sits under the including group's transform.
    assert!(
        matches!(&r.scene.objects[0], Object::Sphere { center, name, .. }
        if *center == (1.0, 0.0, -5.0) && name.as_deref() == Some("inner"))
    );
    assert!(matches!(&r.scene.objects[1], Object::Triangle { b, .. } if *b == (1.0, 0.0, -5.0)));
    // Every file read, for watchers: the scene, then its includes in reading order.
    assert_eq!(
        r.files,
        [
            dir.path().join("main.ray"),
            dir.path().join("parts/ball.ray"),
            sub.join("more.ray"),
        ]
    );

    // more.ray includes ball.ray again: a cycle.
    std::fs::write(
        sub.join("more.ray"),
        "#version HMCCS155FALL2005\n#rayfile_include -f ball.ray\n",
    )
    .unwrap();
    let e = load(&dir.path().join("main.ray"), Options::default()).unwrap_err();
    assert!(
        e.to_string()
            .ends_with("more.ray:2:1: include cycle: main.ray -> ball.ray -> more.ray -> ball.ray"),
        "{e}"
    );
    // A file including itself.
    std::fs::write(
        sub.join("more.ray"),
        "#version HMCCS155FALL2005\n#rayfile_include -f more.ray\n",
    )
    .unwrap();
    assert!(load(&dir.path().join("main.ray"), Options::default())
        .unwrap_err()
        .message
        .contains("include cycle"));
    // A missing include names the including line.
    std::fs::remove_file(sub.join("more.ray")).unwrap();
    let e = load(&dir.path().join("main.ray"), Options::default()).unwrap_err();
    assert!(e.to_string().contains("ball.ray:3:1: cannot read"), "{e}");
}

#[test]
fn every_course_scene_loads_and_checks() {
    let Some(dir) = course_scenes() else { return };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ray"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "{}", files.len());
    for path in &files {
        let r = load(path, Options::default()).unwrap_or_else(|e| panic!("{e}"));
        lumen_scene::check(&r.scene, path).unwrap_or_else(|e| panic!("{e}"));
        let name = path.file_name().unwrap().to_string_lossy();
        let reported = |word: &str| r.unsupported.iter().any(|u| u.feature.contains(word));
        if name.starts_with("test_box") {
            assert!(reported("boxes"), "{name}");
        }
        if name.starts_with("test_torus") {
            assert!(reported("tori"), "{name}");
        }
        if name == "4.groups.ray" || name == "3.xfm.ray" {
            assert!(
                r.scene.objects.iter().any(|o| o.matrix().is_some()),
                "{name}: an ellipsoid"
            );
        }
    }
}

/// An include that names a FIFO is refused instead of blocking forever on open.
#[cfg(unix)]
#[test]
fn an_include_of_a_fifo_is_refused_not_waited_on() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.ray");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.map(|s| s.success()).unwrap_or(false) {
        eprintln!("skipped: mkfifo not available");
        return;
    }
    let main = dir.path().join("main.ray");
    std::fs::write(
        &main,
        "#version HMCCS155FALL2005\n#rayfile_include -n inc -f pipe.ray\n",
    )
    .unwrap();
    let err = lumen_rayfile::load(&main, lumen_rayfile::Options::default())
        .map(|_| ())
        .unwrap_err();
    assert!(err.to_string().contains("not a regular file"), "{err}");
}
