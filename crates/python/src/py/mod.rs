//! The Python module `lumen_rt._lumen` (feature `python`); `python/lumen_rt/__init__.py`
//! wraps it in the documented API.

mod edits;
mod errors;
mod inspect;
mod names;
mod page;
mod run;
mod session;
mod shown;
mod state;
mod values;

use pyo3::prelude::*;

/// The native half of `lumen_rt`.
#[pymodule]
fn _lumen(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<state::Session>()?;
    m.add_class::<shown::Feed>()?;
    m.add("SceneError", m.py().get_type::<errors::SceneError>())?;
    m.add_function(wrap_pyfunction!(edits::load, m)?)?;
    m.add_function(wrap_pyfunction!(edits::from_dict, m)?)?;
    m.add_function(wrap_pyfunction!(session::write_image, m)?)?;
    m.add_function(wrap_pyfunction!(page::page_files, m)?)?;
    names::add(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
