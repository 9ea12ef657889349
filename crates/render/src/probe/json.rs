//! The probe of one pixel as JSON: what `lumen probe --json` prints, `/api/probe` serves and
//! the Python package's `Scene.probe` parses, written in one place so all three are the same
//! bytes.

use std::fmt::Write as _;

use crate::{LightProbe, Probe, RenderGeometry, RenderLights};
use bevy_ecs::world::World;
use glam::Vec3;
use lumen_scene::Label;
use lumen_shading::{Light, Material};

/// The name of light `index` (its `name:` in the scene, or `L<index>`).
pub fn light_name(world: &World, index: usize) -> String {
    world
        .get_resource::<RenderLights>()
        .and_then(|l| l.entities.get(index).copied())
        .and_then(|e| world.get::<Label>(e))
        .map(|l| l.0.clone())
        .unwrap_or_else(|| format!("L{index}"))
}

/// The name of object `index` (its `name:` in the scene, or `object <index>`).
pub fn object_name(world: &World, index: u32) -> String {
    world
        .get_resource::<RenderGeometry>()
        .and_then(|g| g.objects.get(index as usize).copied())
        .and_then(|e| world.get::<Label>(e))
        .map(|l| l.0.clone())
        .unwrap_or_else(|| format!("object {index}"))
}

fn v3(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

/// A world-space f64 vector as a JSON array.
fn d3(v: glam::DVec3) -> String {
    let n = |x: f64| {
        if x.is_finite() {
            format!("{x}")
        } else {
            format!("\"{x}\"")
        }
    };
    format!("[{}, {}, {}]", n(v.x), n(v.y), n(v.z))
}

/// A JSON number; non-finite values (which JSON lacks) become strings.
fn num(x: f32) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        format!("\"{x}\"")
    }
}

fn json_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The probe as JSON (one object; vectors as `[x, y, z]`); `lights` is the render's light list.
pub fn probe_json(world: &World, lights: &[Light], p: &Probe) -> String {
    let mut s = String::from("{\n");
    let _ = writeln!(s, "  \"pixel\": [{}, {}],", p.pixel.0, p.pixel.1);
    let _ = writeln!(
        s,
        "  \"ray\": {{ \"origin\": {}, \"direction\": {} }},",
        d3(p.origin),
        v3(p.ray.dir)
    );
    s.push_str(&hit_json(world, p));
    if let Some(m) = &p.material {
        s.push_str(&material_json(m));
    }
    s.push_str("  \"lights\": [");
    for (k, l) in p.lights.iter().enumerate() {
        s.push_str(if k == 0 { "\n" } else { ",\n" });
        s.push_str(&light_json(world, lights, l));
    }
    s.push_str(if p.lights.is_empty() {
        "],\n"
    } else {
        "\n  ],\n"
    });
    s.push_str(&terms_json(p));
    s.push('}');
    s
}

/// The `"hit"` line: the object, `P`, `n`, whether it was flipped, `v`; or `null`.
fn hit_json(world: &World, p: &Probe) -> String {
    let t = &p.trace;
    match (t.hit, t.object) {
        (Some(hit), Some(o)) => format!(
            "  \"hit\": {{ \"t\": {}, \"object\": {}, \"object_index\": {o}, \"P\": {}, \"n\": {}, \"flipped\": {}, \"v\": {} }},\n",
            num(hit.t),
            json_str(&object_name(world, o)),
            d3(p.point.unwrap_or(hit.point.as_dvec3())),
            v3(t.normal),
            t.flipped,
            v3(p.ray.dir)
        ),
        _ => "  \"hit\": null,\n".into(),
    }
}

fn material_json(m: &Material) -> String {
    format!(
        "  \"material\": {{ \"emission\": {}, \"ambient\": {}, \"diffuse\": {}, \"specular\": {}, \"k_spec\": {}, \"k_trans\": {} }},\n",
        v3(m.emission), v3(m.ambient), v3(m.diffuse), v3(m.specular), num(m.k_spec), num(m.k_trans)
    )
}

/// One light's object in the `"lights"` array (no line end).
fn light_json(world: &World, lights: &[Light], l: &LightProbe) -> String {
    let e = &l.eval;
    let kind = lights.get(e.light).map_or("unknown", Light::kind_name);
    let mut s = format!(
        "    {{ \"index\": {}, \"name\": {}, \"kind\": \"{kind}\"",
        e.light,
        json_str(&light_name(world, e.light)),
    );
    if let Some(smp) = e.sample {
        let d = if smp.distance.is_finite() {
            num(smp.distance)
        } else {
            "null".into()
        };
        let _ = write!(
            s,
            ", \"ld\": {}, \"dr\": {}, \"d\": {d}, \"A\": {}, \"SP\": {}, \"shadow_ray\": {}, \"occluded\": {}, \"occluder\": {}, \"occluder_index\": {}, \"occluder_point\": {}, \"R_D\": {}, \"R_S\": {}, \"R_T\": {}",
            v3(smp.ld),
            v3(e.dr),
            num(smp.attenuation),
            num(smp.spot),
            e.shadow_ray,
            e.occluded,
            l.occluder.map_or("null".into(), |o| json_str(&object_name(world, o.object))),
            l.occluder.map_or("null".into(), |o| o.object.to_string()),
            l.occluder.map_or("null".into(), |o| d3(o.point)),
            v3(e.terms.diffuse),
            v3(e.terms.specular),
            v3(e.terms.transmission)
        );
    } else {
        s.push_str(", \"at_point\": true");
    }
    s.push_str(" }");
    s
}

/// The `"terms"` and `"value"` lines.
fn terms_json(p: &Probe) -> String {
    let t = &p.trace;
    format!(
        "  \"terms\": {{ \"emission\": {}, \"ambient\": {}, \"diffuse\": {}, \"specular\": {}, \"transmission\": {} }},\n  \"value\": {}\n",
        v3(t.terms.emission),
        v3(t.terms.ambient),
        v3(t.terms.diffuse),
        v3(t.terms.specular),
        v3(t.terms.transmission),
        v3(t.value)
    )
}
