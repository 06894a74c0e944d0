//! Bindings of `isocomp::sweep`: the workspace-study metrics over many postures (rayon, GIL released), one
//! numpy array per wanted metric. The Python layer (`kinestat/sweep.py`) streams chunks through it and builds
//! the `xarray.Dataset`.

use crate::convert::with_rows;
use crate::errors::{catch_panic, internal, invalid_input, OrRaise};
use crate::screw::PySerialChain;
use crate::synthesis::Spec;
use isocomp::sweep::{Metric, Sweep, SweepOutputs};
use nalgebra::Point3;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The metric names, in output order (`isocomp::sweep::Metric::ALL`).
fn metric_names() -> Vec<&'static str> {
    Metric::ALL.iter().map(|m| m.name()).collect()
}

/// The sweep kernel (`isocomp::sweep::Sweep`): an arm, `k_p`, the target and the synthesis parameters,
/// validated once; then `run(Q, metrics)` over any number of postures.
#[pyclass(name = "SweepKernel", module = "kinestat._native", frozen)]
pub struct PySweepKernel {
    inner: Sweep,
    /// `(cd, cr, kind, arrangement, max_cond)` for the repr.
    summary: (f64, f64, &'static str, &'static str, f64),
}

#[pymethods]
impl PySweepKernel {
    #[new]
    #[pyo3(signature = (arm, kp, cd, cr, kind="local", arrangement="parallel", tool_point=None,
                        max_cond=1e4, wrench=None, wrench_point=None, twist_axis_offset=None,
                        reproducible=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm: &Bound<'_, PySerialChain>,
        kp: &Bound<'_, PyAny>,
        cd: f64,
        cr: f64,
        kind: &str,
        arrangement: &str,
        tool_point: Option<&Bound<'_, PyAny>>,
        max_cond: f64,
        wrench: Option<&Bound<'_, PyAny>>,
        wrench_point: Option<&Bound<'_, PyAny>>,
        twist_axis_offset: Option<&Bound<'_, PyAny>>,
        reproducible: bool,
    ) -> PyResult<Self> {
        // The arguments of `synthesize`; a sweep's task wrench is fixed in the base frame (referred to
        // `wrench_point`, default the origin): the screw targets then differ from posture to posture only
        // through the tool point.
        let spec = Spec::parse(
            arm,
            kp,
            cd,
            cr,
            kind,
            arrangement,
            wrench,
            twist_axis_offset,
            wrench_point,
            tool_point,
            max_cond,
            false,
        )?;
        let inner = Sweep::new(
            spec.chain(),
            &spec.kp,
            &spec.target_at(Point3::origin()),
            spec.arrangement,
            &spec.params,
        )
        .or_raise()?
        .reproducible(reproducible);
        let (kind, arrangement) = (spec.kind.name(), spec.arrangement.name());
        Ok(Self {
            inner,
            summary: (cd, cr, kind, arrangement, max_cond),
        })
    }

    /// The number of joints (postures are `(N, dof)`).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Whether the 6-joint results are the single call's bits on every CPU, whatever the chunking.
    #[getter]
    fn reproducible(&self) -> bool {
        self.inner.is_reproducible()
    }

    /// Every metric name, in output order.
    #[staticmethod]
    fn metric_names() -> Vec<&'static str> {
        metric_names()
    }

    /// The metrics named in `metrics` (all by default) of the postures `Q (N, dof)`, rayon with the GIL
    /// released: a dict of `(N,)` arrays, float64 (`feasible`: bool), NaN for the synthesis metrics of refused
    /// postures.
    #[pyo3(signature = (qs, metrics=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        metrics: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let wanted: Vec<Metric> = match metrics {
            None => Metric::ALL.to_vec(),
            Some(names) => names
                .iter()
                .map(|n| {
                    Metric::from_name(n).ok_or_else(|| {
                        invalid_input(
                            "metrics",
                            format!("unknown metric {n:?}: expected any of {:?}", metric_names()),
                        )
                    })
                })
                .collect::<PyResult<_>>()?,
        };
        let want = |m: Metric| wanted.contains(&m);
        let dof = self.inner.dof();
        with_rows(
            qs,
            "Q",
            dof,
            |count, flat| -> PyResult<Bound<'py, PyDict>> {
                let float = |m: Metric| -> Option<Bound<'py, PyArray1<f64>>> {
                    want(m).then(|| PyArray1::<f64>::zeros(py, count, false))
                };
                let [cond, smin, manip, margin, kc, angle] = [
                    Metric::Cond,
                    Metric::SigmaMin,
                    Metric::Manipulability,
                    Metric::StabilityMargin,
                    Metric::KcMax,
                    Metric::PassiveAngle,
                ]
                .map(float);
                let feasible =
                    want(Metric::Feasible).then(|| PyArray1::<bool>::zeros(py, count, false));
                {
                    let mut rw = [&cond, &smin, &manip, &margin, &kc, &angle]
                        .map(|a| a.as_ref().map(|a| a.readwrite()));
                    let mut rw_feasible = feasible.as_ref().map(|a| a.readwrite());
                    let mut slices: Vec<&mut [f64]> = Vec::with_capacity(6);
                    for r in rw.iter_mut() {
                        slices.push(match r {
                            Some(r) => r.as_slice_mut().map_err(|e| internal(e.to_string()))?,
                            None => &mut [],
                        });
                    }
                    let feasible_slice: &mut [bool] = match rw_feasible.as_mut() {
                        Some(r) => r.as_slice_mut().map_err(|e| internal(e.to_string()))?,
                        None => &mut [],
                    };
                    let [s_cond, s_smin, s_manip, s_margin, s_kc, s_angle]: [&mut [f64]; 6] =
                        slices
                            .try_into()
                            .map_err(|_| internal("six sweep outputs"))?;
                    let out = SweepOutputs {
                        cond: s_cond,
                        sigma_min: s_smin,
                        manipulability: s_manip,
                        feasible: feasible_slice,
                        stability_margin: s_margin,
                        kc_max: s_kc,
                        passive_angle: s_angle,
                    };
                    let inner = &self.inner;
                    py.detach(|| catch_panic(|| inner.run_into(flat, out)))
                        .map_err(internal)?
                        .or_raise()?;
                }
                let d = PyDict::new(py);
                for m in Metric::ALL {
                    let arr = match m {
                        Metric::Cond => cond.as_ref(),
                        Metric::SigmaMin => smin.as_ref(),
                        Metric::Manipulability => manip.as_ref(),
                        Metric::StabilityMargin => margin.as_ref(),
                        Metric::KcMax => kc.as_ref(),
                        Metric::PassiveAngle => angle.as_ref(),
                        Metric::Feasible => {
                            if let Some(f) = &feasible {
                                d.set_item(m.name(), f)?;
                            }
                            continue;
                        }
                    };
                    if let Some(a) = arr {
                        d.set_item(m.name(), a)?;
                    }
                }
                Ok(d)
            },
        )?
    }

    fn __repr__(&self) -> String {
        let (cd, cr, kind, arrangement, max_cond) = self.summary;
        format!(
            "SweepKernel(dof={}, cd={cd:?}, cr={cr:?}, kind='{kind}', arrangement='{arrangement}', \
             max_cond={max_cond:?}, reproducible={})",
            self.inner.dof(),
            if self.inner.is_reproducible() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// Add the sweep kernel to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySweepKernel>()?;
    Ok(())
}
