//! Reading the script's maps and arrays into the format's numbers, with messages naming
//! the key.

use lumen_scene::format::{Matrix, Row, Transform, Triple};
use rhai::{Dynamic, Map};

/// The keys of one map, each taken at most once; [`Fields::finish`] refuses the rest.
pub(crate) struct Fields(Map);

impl Fields {
    pub(crate) fn new(map: Map) -> Self {
        Fields(map)
    }

    fn take(&mut self, key: &str) -> Option<Dynamic> {
        self.0.remove(key)
    }

    fn required(&mut self, key: &str) -> Result<Dynamic, String> {
        self.take(key).ok_or_else(|| format!("missing key `{key}`"))
    }

    pub(crate) fn triple(&mut self, key: &str) -> Result<Triple, String> {
        let v = self.required(key)?;
        triple(&v).map_err(|m| format!("`{key}`: {m}"))
    }

    pub(crate) fn triple_or(&mut self, key: &str, default: Triple) -> Result<Triple, String> {
        match self.take(key) {
            Some(v) => triple(&v).map_err(|m| format!("`{key}`: {m}")),
            None => Ok(default),
        }
    }

    pub(crate) fn number(&mut self, key: &str) -> Result<f64, String> {
        let v = self.required(key)?;
        number(&v).map_err(|m| format!("`{key}`: {m}"))
    }

    pub(crate) fn number_or(&mut self, key: &str, default: f64) -> Result<f64, String> {
        match self.take(key) {
            Some(v) => number(&v).map_err(|m| format!("`{key}`: {m}")),
            None => Ok(default),
        }
    }

    pub(crate) fn pixels(&mut self, key: &str) -> Result<u32, String> {
        let v = self.required(key)?;
        let n = if let Some(i) = v.clone().try_cast::<i64>() {
            Some(i)
        } else {
            v.clone()
                .try_cast::<f64>()
                .filter(|x| x.fract() == 0.0 && x.is_finite())
                .map(|x| x as i64)
        };
        match n {
            // Over-large counts saturate; validation reports them as too large.
            Some(n) if n >= 0 => Ok(u32::try_from(n).unwrap_or(u32::MAX)),
            _ => Err(format!(
                "`{key}`: expected a whole number of pixels, got {}",
                show(&v)
            )),
        }
    }

    pub(crate) fn string(&mut self, key: &str) -> Result<String, String> {
        let v = self.required(key)?;
        string(&v).map_err(|m| format!("`{key}`: {m}"))
    }

    pub(crate) fn string_opt(&mut self, key: &str) -> Result<Option<String>, String> {
        match self.take(key) {
            Some(v) => string(&v).map(Some).map_err(|m| format!("`{key}`: {m}")),
            None => Ok(None),
        }
    }

    pub(crate) fn matrix(&mut self, key: &str) -> Result<Option<Matrix>, String> {
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        let rows = list(&v, 3).map_err(|m| format!("`{key}`: {m} of rows [a, b, c, t]"))?;
        let mut out = [(0.0, 0.0, 0.0, 0.0); 3];
        for (slot, row) in out.iter_mut().zip(&rows) {
            let n = list(row, 4).map_err(|m| format!("`{key}`: each row: {m} numbers"))?;
            let x: Vec<f64> = n.iter().map(number).collect::<Result<_, _>>()?;
            let r: Row = (x[0], x[1], x[2], x[3]);
            *slot = r;
        }
        Ok(Some(Matrix(out)))
    }

    pub(crate) fn transform(&mut self, key: &str) -> Result<Transform, String> {
        let Some(v) = self.take(key) else {
            return Ok(Transform::default());
        };
        let map = v
            .try_cast::<Map>()
            .ok_or_else(|| format!("`{key}`: expected a map #{{ translate, rotate, scale }}"))?;
        let mut f = Fields::new(map);
        let t = Transform {
            translate: f.triple_or("translate", (0.0, 0.0, 0.0))?,
            rotate: f.triple_or("rotate", (0.0, 0.0, 0.0))?,
            scale: f.number_or("scale", 1.0)?,
        };
        f.finish().map_err(|m| format!("`{key}`: {m}"))?;
        Ok(t)
    }

    /// Refuses keys nobody took (a typo must not be silently ignored).
    pub(crate) fn finish(self) -> Result<(), String> {
        let mut keys: Vec<&str> = self.0.keys().map(|k| k.as_str()).collect();
        keys.sort_unstable();
        match keys.as_slice() {
            [] => Ok(()),
            [one] => Err(format!("unknown key `{one}`")),
            many => Err(format!("unknown keys `{}`", many.join("`, `"))),
        }
    }
}

fn list(v: &Dynamic, len: usize) -> Result<Vec<Dynamic>, String> {
    let array = v
        .clone()
        .try_cast::<rhai::Array>()
        .ok_or_else(|| format!("expected an array of {len}, got {}", show(v)))?;
    if array.len() != len {
        return Err(format!("expected {len} items, got {}", array.len()));
    }
    Ok(array)
}

/// `[x, y, z]` of numbers (integers allowed).
pub(crate) fn triple(v: &Dynamic) -> Result<Triple, String> {
    let items = list(v, 3).map_err(|m| format!("{m} numbers [x, y, z]"))?;
    Ok((number(&items[0])?, number(&items[1])?, number(&items[2])?))
}

fn number(v: &Dynamic) -> Result<f64, String> {
    if let Some(x) = v.clone().try_cast::<f64>() {
        Ok(x)
    } else if let Some(i) = v.clone().try_cast::<i64>() {
        Ok(i as f64)
    } else {
        Err(format!("expected a number, got {}", show(v)))
    }
}

fn string(v: &Dynamic) -> Result<String, String> {
    v.clone()
        .into_immutable_string()
        .map(|s| s.to_string())
        .map_err(|t| format!("expected a string, got a {t}"))
}

fn show(v: &Dynamic) -> String {
    let text = v.to_string();
    if text.len() > 40 {
        format!("a {}", v.type_name())
    } else {
        format!("{text} ({})", v.type_name())
    }
}
