//! The Python module `tisphi._tisphi`: tisphi's library facade ([`tisphi::World`]) as a Python
//! class, its arrays as numpy arrays, its errors as Python exceptions (`ValueError` for a bad
//! call or scene, `tisphi.SimulationError` for a numerical failure, after which the state can
//! still be read). The package `tisphi` (python/tisphi) re-exports it with type stubs.

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tisphi::runner::{self, RunError, RunOptions};
use tisphi::scenes::{Scene, load_scene};
use tisphi::{World as Facade, WorldError};

create_exception!(
    _tisphi,
    SimulationError,
    PyRuntimeError,
    "The simulation failed numerically (a particle left the domain, a non-finite state); the \
     state of the failed step can still be read."
);

fn to_py(e: WorldError) -> PyErr {
    match e {
        WorldError::Simulation { .. } => SimulationError::new_err(e.to_string()),
        WorldError::Gpu(_) => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A simulation of granular ground, water and rigid bodies that a caller drives: build it from
/// a scene, command its bodies, `advance(dt)`, read back the ground's force on each body.
#[pyclass(module = "tisphi", unsendable)]
struct World {
    inner: Facade,
}

/// `KEY=VALUE` overrides from a dict `{"simulation.spacing": 0.004}` or a list of strings.
fn overrides(value: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(value) = value else {
        return Ok(Vec::new());
    };
    if let Ok(d) = value.cast::<PyDict>() {
        let mut out = Vec::new();
        for (k, v) in d.iter() {
            let v = v.str()?.to_string();
            let v = match v.as_str() {
                "True" => "true".to_string(),
                "False" => "false".to_string(),
                _ => v,
            };
            out.push(format!("{}={v}", k.extract::<String>()?));
        }
        return Ok(out);
    }
    value.extract::<Vec<String>>().map_err(|_| {
        PyValueError::new_err("overrides must be a dict {key: value} or a list of \"key=value\"")
    })
}

impl World {
    /// A body given by name or index.
    fn body_of(&self, body: &Bound<'_, PyAny>) -> PyResult<usize> {
        if let Ok(name) = body.extract::<String>() {
            return self.inner.body_index(&name).map_err(to_py);
        }
        let index: i64 = body
            .extract()
            .map_err(|_| PyValueError::new_err("a body is given by its name or its index"))?;
        let count = self.inner.body_names().len();
        if index < 0 || index as usize >= count {
            return Err(PyValueError::new_err(format!(
                "unknown body index {index} (the scene has {count} bodies)"
            )));
        }
        Ok(index as usize)
    }
}

/// Numbers from a Python sequence (a list, tuple or numpy array), `what` naming it in errors.
fn numbers(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    value
        .extract::<Vec<f64>>()
        .map_err(|_| PyValueError::new_err(format!("the {what} must be a sequence of numbers")))
}

#[pymethods]
impl World {
    /// Builds the scene in the TOML file `path`, with `overrides` (a dict of dotted keys, e.g.
    /// `{"simulation.spacing": 0.004}`).
    #[staticmethod]
    #[pyo3(signature = (path, overrides=None))]
    fn from_file(path: std::path::PathBuf, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let o = self::overrides(overrides)?;
        if !path.is_file() {
            return Err(PyFileNotFoundError::new_err(format!(
                "no scene file {}",
                path.display()
            )));
        }
        Ok(World {
            inner: Facade::from_file(&path, &o).map_err(to_py)?,
        })
    }

    /// Builds the scene given as TOML text, with `overrides`.
    #[staticmethod]
    #[pyo3(signature = (text, overrides=None))]
    fn from_toml(text: &str, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let o = self::overrides(overrides)?;
        Ok(World {
            inner: Facade::from_toml(text, &o).map_err(to_py)?,
        })
    }

    /// 2 (plane strain) or 3.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    /// The bodies' names, by index.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.inner.body_names()
    }

    /// Advances by exactly `dt` seconds (sub-steps of the stable time step, the last shortened
    /// to land on `time + dt`); the ground's force on each body is averaged over the interval.
    fn advance(&mut self, py: Python<'_>, dt: f64) -> PyResult<()> {
        let inner = &mut self.inner;
        py.detach(|| inner.advance(dt)).map_err(to_py)
    }

    /// A body's state and the ground's load on it, as a dict of numpy arrays: `position`,
    /// `orientation` (quaternion w, x, y, z), `velocity`, `angular_velocity`, `force` and
    /// `moment` (at the last sub-step), `mean_force` and `mean_moment` (averaged over the last
    /// `advance`), in SI units, three components each (z zero in 2D; per metre in 2D); and the
    /// body's `mass` (a float) and `inertia` (3 x 3, about the centre of mass, rest orientation).
    fn body<'py>(&self, py: Python<'py>, body: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let k = self.body_of(body)?;
        let r = self.inner.body(k).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("position", PyArray1::from_slice(py, &r.position))?;
        d.set_item("orientation", PyArray1::from_slice(py, &r.orientation))?;
        d.set_item("velocity", PyArray1::from_slice(py, &r.velocity))?;
        d.set_item(
            "angular_velocity",
            PyArray1::from_slice(py, &r.angular_velocity),
        )?;
        d.set_item("force", PyArray1::from_slice(py, &r.force))?;
        d.set_item("moment", PyArray1::from_slice(py, &r.moment))?;
        d.set_item("mean_force", PyArray1::from_slice(py, &r.mean_force))?;
        d.set_item("mean_moment", PyArray1::from_slice(py, &r.mean_moment))?;
        d.set_item("mass", r.mass)?;
        let inertia: Vec<Vec<f64>> = r.inertia.iter().map(|row| row.to_vec()).collect();
        d.set_item("inertia", PyArray2::from_vec2(py, &inertia)?)?;
        Ok(d)
    }

    /// Commands a body's velocity (`dimension` components, m/s) and angular velocity (three
    /// components, rad/s; in 2D only z) on its prescribed degrees of freedom, held until the
    /// next command; `nan` leaves a component as it is. A number on a free degree of freedom is
    /// a `ValueError`.
    #[pyo3(signature = (body, velocity, angular_velocity=None))]
    fn set_velocity(
        &mut self,
        body: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let k = self.body_of(body)?;
        let v = numbers(velocity, "velocity")?;
        let w = match angular_velocity {
            Some(w) => numbers(w, "angular velocity")?,
            None => vec![f64::NAN; 3],
        };
        self.inner.set_body_velocity(k, &v, &w).map_err(to_py)
    }

    /// Moves a fully prescribed body to `position` (`dimension` components, m) and
    /// `orientation` (quaternion w, x, y, z), its particles with it.
    fn set_pose(
        &mut self,
        body: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        orientation: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let k = self.body_of(body)?;
        let x = numbers(position, "position")?;
        let q = numbers(orientation, "orientation")?;
        self.inner.set_body_pose(k, &x, &q).map_err(to_py)
    }

    /// Applies an external force (`dimension` components, N; per metre in 2D) and moment (three
    /// components, N m) to a body's free degrees of freedom, held until changed.
    #[pyo3(signature = (body, force, moment=None))]
    fn set_load(
        &mut self,
        body: &Bound<'_, PyAny>,
        force: &Bound<'_, PyAny>,
        moment: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let k = self.body_of(body)?;
        let f = numbers(force, "force")?;
        let m = match moment {
            Some(m) => numbers(m, "moment")?,
            None => vec![0.0; 3],
        };
        self.inner.set_body_load(k, &f, &m).map_err(to_py)
    }

    /// Number of particles.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Positions, an `(n, dimension)` array, m.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = self.inner.dimension();
        PyArray1::from_slice(py, self.inner.positions()).reshape([self.inner.len(), d])
    }

    /// Velocities, an `(n, dimension)` array, m/s.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = self.inner.dimension();
        PyArray1::from_slice(py, self.inner.velocities()).reshape([self.inner.len(), d])
    }

    /// Cauchy stresses, an `(n, 3, 3)` array, Pa, negative in compression.
    fn stresses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        // The facade's tensors are column-major; a symmetric stress reads the same either way,
        // but the transpose is taken so that [i, a, b] is sigma_ab exactly.
        let flat = PyArray1::from_slice(py, self.inner.stresses());
        let columns = flat.reshape([self.inner.len(), 3, 3])?;
        Ok(columns
            .call_method1("transpose", ((0, 2, 1),))?
            .call_method0("copy")?
            .cast_into::<PyArray3<f64>>()?)
    }

    /// Densities, an `(n,)` array, kg/m^3.
    fn densities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.densities())
    }

    /// Kind codes, an `(n,)` array: 0 soil, 1 water, 2 wall, 3 rigid body.
    fn kinds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        let codes: Vec<u8> = self.inner.kinds().iter().map(|k| *k as u8).collect();
        PyArray1::from_vec(py, codes)
    }

    /// A stable identity per particle (kept through the reordering), an `(n,)` array.
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, self.inner.ids())
    }

    fn __repr__(&self) -> String {
        format!(
            "World({}D, {} particles, bodies {:?}, t = {} s)",
            self.inner.dimension(),
            self.inner.len(),
            self.inner.body_names(),
            self.inner.time()
        )
    }
}

/// The scene file `path` with `overrides`, read and validated, or a `ValueError` naming the
/// problem (`FileNotFoundError` where there is no file).
fn load(path: &std::path::Path, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Scene> {
    let o = self::overrides(overrides)?;
    if !path.is_file() {
        return Err(PyFileNotFoundError::new_err(format!(
            "no scene file {}",
            path.display()
        )));
    }
    load_scene(path, &o)
        .map_err(|e| PyValueError::new_err(format!("error in scene {}: {e}", path.display())))
}

/// Reads and validates the scene file `path` with `overrides` without building it: a dict of
/// its `name`, `dimension`, `end_time` (s), `bodies` (names) and `probes` (names). A bad scene
/// or override is a `ValueError` naming the key.
#[pyfunction]
#[pyo3(signature = (path, overrides=None))]
fn check_scene<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = load(&path, overrides)?;
    let d = PyDict::new(py);
    d.set_item("name", scene.simulation.name.clone().unwrap_or_default())?;
    d.set_item("dimension", scene.simulation.dimension)?;
    d.set_item("end_time", scene.simulation.end_time)?;
    let bodies: Vec<&str> = scene.bodies.iter().map(|b| b.name.as_str()).collect();
    d.set_item("bodies", bodies)?;
    let probes: Vec<&str> = scene.probes.iter().map(|p| p.name()).collect();
    d.set_item("probes", probes)?;
    Ok(d)
}

/// Runs the scene file `path` with `overrides` on the CPU as `tisphi run` does, writing its
/// outputs (frames, `bodies.csv`, `probes.csv`, `final.csv`, `run.json`, the checkpoint) into
/// the folder `out`, on `threads` worker threads (one by default: a study runs one case per
/// core). Returns the run's summary as a dict: `name`, `steps`, `time` and `wall_seconds` (s),
/// `particles` (counts by kind), `dt_range`, `final_probes`, `wall_collisions`, `escaped`. A
/// numerical failure raises `SimulationError`; what was written up to it is kept in `out`.
#[pyfunction]
#[pyo3(signature = (path, out, overrides=None, threads=1))]
fn run_scene<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    out: std::path::PathBuf,
    overrides: Option<&Bound<'py, PyAny>>,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = load(&path, overrides)?;
    if threads == 0 {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let options = RunOptions::new(out);
    let summary = py
        .detach(|| pool.install(|| runner::run_scene(&scene, &options)))
        .map_err(|e| match e {
            RunError::Simulation { .. } => SimulationError::new_err(e.to_string()),
            _ => PyRuntimeError::new_err(e.to_string()),
        })?;
    let d = PyDict::new(py);
    d.set_item("name", &summary.name)?;
    d.set_item("steps", summary.steps)?;
    d.set_item("time", summary.time)?;
    d.set_item("wall_seconds", summary.wall_seconds)?;
    let counts = PyDict::new(py);
    for (kind, n) in &summary.counts {
        counts.set_item(kind, n)?;
    }
    d.set_item("particles", counts)?;
    d.set_item("dt_range", [summary.dt_range.0, summary.dt_range.1])?;
    let probes = PyDict::new(py);
    for (name, v) in &summary.final_probes {
        probes.set_item(name, v)?;
    }
    d.set_item("final_probes", probes)?;
    d.set_item("wall_collisions", summary.wall_collisions)?;
    d.set_item("escaped", summary.escaped)?;
    Ok(d)
}

#[pymodule]
fn _tisphi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<World>()?;
    m.add_function(wrap_pyfunction!(check_scene, m)?)?;
    m.add_function(wrap_pyfunction!(run_scene, m)?)?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    Ok(())
}
