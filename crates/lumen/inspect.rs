//! `lumen debug` (vector overlays), `lumen probe` (one pixel in full) and the AOV files of
//! `lumen render --aov`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use bevy_ecs::world::World;
use lumen_render::aov::{render_aovs, Aov};
use lumen_render::output::{self, OutputFormat};
use lumen_render::overlay::{draw_overlay, OverlayOptions};
use lumen_render::probe::json::{light_name, object_name};
use lumen_render::{Frame, LayerName, Probe, RenderLights, RenderOptions, SceneView};
use lumen_shading::Light;

use crate::CliError;

/// The render data of a world the schedule has run on.
pub fn view(world: &World) -> Result<SceneView<'_>, CliError> {
    lumen_render::view(world).ok_or(CliError::NoRenderData)
}

/// Parses `X,Y` into a pixel.
pub fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("{s:?}: expected X,Y (column,row)"))?;
    let n = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|e| format!("{s:?}: {t:?} is not a pixel index: {e}"))
    };
    Ok((n(x)?, n(y)?))
}

/// Resolves `--lights` entries (indices or names) to light indices.
pub fn select_lights(world: &World, wanted: &[String]) -> Result<Vec<usize>, CliError> {
    let count = world
        .get_resource::<RenderLights>()
        .map_or(0, |l| l.lights.len());
    wanted
        .iter()
        .map(|w| {
            if let Ok(i) = w.parse::<usize>() {
                return (i < count)
                    .then_some(i)
                    .ok_or(CliError::NoLight { index: i, count });
            }
            (0..count)
                .find(|&i| light_name(world, i) == *w)
                .ok_or_else(|| CliError::NoLightNamed(w.clone()))
        })
        .collect()
}

/// Writes the debug view of `world` (already rendered into `frame`) to `out`.
pub fn write_debug(
    world: &World,
    frame: &Frame,
    options: &OverlayOptions,
    out: &Path,
) -> Result<(), CliError> {
    let view = view(world)?;
    let rgb = draw_overlay(&view, frame, options)?;
    let format = OutputFormat::from_path(out)?;
    if format != OutputFormat::Png {
        return Err(CliError::DebugNotPng(out.to_path_buf()));
    }
    let bytes = output::encode_rgb8(frame.width, frame.height, rgb).map_err(|source| {
        output::OutputError::Encode {
            path: out.to_path_buf(),
            source,
        }
    })?;
    output::write_atomically(out, &bytes)?;
    Ok(())
}

/// `OUT.png` with an AOV name inserted: `OUT.diffuse.png`, `OUT.diffuse.L1.exr`.
pub fn aov_path(out: &Path, name: &str, ext: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}.{name}.{ext}"))
}

/// Renders the requested AOVs: per image its name (`diffuse`, `diffuse.L1`), its values
/// (for EXR) and its picture (for PNG).
pub fn aov_images(
    world: &World,
    aovs: &[Aov],
    per_light: bool,
    options: &RenderOptions,
) -> Result<Vec<(String, Frame, Frame)>, CliError> {
    let view = view(world)?;
    let set = render_aovs(&view, options, per_light);
    Ok(LayerName::requested(aovs, per_light, set.light_count)
        .into_iter()
        .filter_map(|name| Some((name.to_string(), set.layer(name)?, set.layer_preview(name)?)))
        .collect())
}

/// Writes AOV images next to `out`: `OUT.NAME.exr` (values) and `OUT.NAME.png` (picture).
pub fn write_aovs(images: &[(String, Frame, Frame)], out: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut written = Vec::new();
    for (name, values, preview) in images {
        let exr = aov_path(out, name, "exr");
        let png = aov_path(out, name, "png");
        output::write(values, &exr)?;
        output::write(preview, &png)?;
        written.extend([exr, png]);
    }
    Ok(written)
}

/// The probe as text for people.
pub fn probe_text(world: &World, lights: &[Light], p: &Probe) -> String {
    let t = &p.trace;
    let mut s = String::new();
    let _ = writeln!(s, "pixel ({}, {})", p.pixel.0, p.pixel.1);
    let _ = writeln!(s, "ray   origin {}  direction v = {}", p.origin, p.ray.dir);
    let (Some(hit), Some(o)) = (t.hit, t.object) else {
        let _ = writeln!(s, "miss: background {}", t.value);
        return s;
    };
    let _ = writeln!(s, "hit   {} at t = {}", object_name(world, o), hit.t);
    let _ = writeln!(s, "      P = {}", p.point.unwrap_or(hit.point.as_dvec3()));
    let flipped = if t.flipped {
        " (flipped to face the ray: back side)"
    } else {
        ""
    };
    let _ = writeln!(s, "      n = {}{flipped}", t.normal);
    if let Some(m) = &p.material {
        let _ = writeln!(
            s,
            "      material: me {} ma {} md {} ms {} k_spec {} k_trans {}",
            m.emission, m.ambient, m.diffuse, m.specular, m.k_spec, m.k_trans
        );
    }
    for l in &p.lights {
        let e = &l.eval;
        let _ = write!(
            s,
            "light {} ({}, {})",
            e.light,
            light_name(world, e.light),
            lights[e.light].kind_name()
        );
        let Some(smp) = e.sample else {
            let _ = writeln!(s, ": exactly at P, contributes nothing");
            continue;
        };
        let status = match (e.shadow_ray, e.occluded) {
            (false, _) => "cannot contribute here: no shadow ray".to_string(),
            (true, false) => "visible".to_string(),
            (true, true) => match l.occluder {
                Some(o) => format!(
                    "occluded by {} at {}",
                    object_name(world, o.object),
                    o.point
                ),
                None => "occluded by an object".to_string(),
            },
        };
        let _ = writeln!(s, ": {status}");
        let _ = writeln!(
            s,
            "      ld = {}  dr = {}  d = {}",
            smp.ld, e.dr, smp.distance
        );
        let _ = writeln!(s, "      A = {}  SP = {}", smp.attenuation, smp.spot);
        let _ = writeln!(
            s,
            "      R_D = {}  R_S = {}  R_T = {}",
            e.terms.diffuse, e.terms.specular, e.terms.transmission
        );
    }
    let _ = writeln!(s, "terms emission {}", t.terms.emission);
    let _ = writeln!(s, "      ambient {}", t.terms.ambient);
    let _ = writeln!(s, "      diffuse {} (after 1 - k_trans)", t.terms.diffuse);
    let _ = writeln!(s, "      specular {}", t.terms.specular);
    let _ = writeln!(s, "      transmission {}", t.terms.transmission);
    let _ = writeln!(s, "value {}", t.value);
    s
}
