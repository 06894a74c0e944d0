//! Rust errors → the Python exception hierarchy of `kinestat/errors.py`.
//!
//! The exception classes are defined in pure Python (so they can inherit from both `KinestatError` and
//! `ValueError`) and looked up by name when an error is raised; raising is the cold path, so the lookup is not
//! cached. Each Rust error enum has exactly one conversion here; the structured fields of a variant become
//! keyword arguments, hence attributes of the exception (`e.what`, `e.expected`, `e.found`, `e.cond`, ...).
//!
//! Binding code returns `PyResult` and converts with [`OrRaise::or_raise`]:
//!
//! ```text
//! let j = self.chain.jacobian(&q, &p).or_raise()?;
//! ```

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screw_core::ScrewError;

/// The Python exception classes of `kinestat.errors`, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorClass {
    /// `KinestatError`: the base class.
    Kinestat,
    /// `InvalidInputError` (also a `ValueError`).
    InvalidInput,
    /// `NonFiniteError` (an `InvalidInputError`).
    NonFinite,
    /// `DimensionError` (also a `ValueError`).
    Dimension,
    /// `DegenerateGeometryError` (also a `ValueError`).
    DegenerateGeometry,
    /// `SingularPostureError`.
    SingularPosture,
    /// `SingularMatrixError`.
    SingularMatrix,
    /// `UrdfError`.
    Urdf,
    /// `UrdfNumberError` (a `UrdfError` and an `InvalidInputError`): a malformed number in a URDF.
    UrdfNumber,
    /// `UrdfNonFiniteError` (a `UrdfNumberError` and a `NonFiniteError`): NaN/inf in a URDF.
    UrdfNonFinite,
    /// `ConvergenceError`.
    Convergence,
    /// `InternalError`.
    Internal,
}

impl ErrorClass {
    /// The class name in `kinestat.errors`.
    pub fn name(self) -> &'static str {
        match self {
            ErrorClass::Kinestat => "KinestatError",
            ErrorClass::InvalidInput => "InvalidInputError",
            ErrorClass::NonFinite => "NonFiniteError",
            ErrorClass::Dimension => "DimensionError",
            ErrorClass::DegenerateGeometry => "DegenerateGeometryError",
            ErrorClass::SingularPosture => "SingularPostureError",
            ErrorClass::SingularMatrix => "SingularMatrixError",
            ErrorClass::Urdf => "UrdfError",
            ErrorClass::UrdfNumber => "UrdfNumberError",
            ErrorClass::UrdfNonFinite => "UrdfNonFiniteError",
            ErrorClass::Convergence => "ConvergenceError",
            ErrorClass::Internal => "InternalError",
        }
    }
}

/// A structured field value of an error.
#[derive(Debug, Clone, PartialEq)]
pub enum Field {
    /// A string field.
    Str(String),
    /// An integer field (a length, an index).
    Int(i64),
    /// A float field (a condition number, a residual).
    Float(f64),
    /// An array shape; `None` is a free dimension. Becomes a tuple.
    Shape(Vec<Option<usize>>),
}

impl From<&str> for Field {
    fn from(s: &str) -> Self {
        Field::Str(s.to_owned())
    }
}
impl From<String> for Field {
    fn from(s: String) -> Self {
        Field::Str(s)
    }
}
impl From<usize> for Field {
    fn from(v: usize) -> Self {
        Field::Int(i64::try_from(v).unwrap_or(i64::MAX))
    }
}
impl From<f64> for Field {
    fn from(v: f64) -> Self {
        Field::Float(v)
    }
}

/// Build the Python exception `class(message, kind=kind, **fields)`.
///
/// Falls back to `ValueError` / `RuntimeError` if `kinestat.errors` cannot be imported (only possible when the
/// extension is loaded outside its package).
pub fn raise(class: ErrorClass, kind: &str, message: String, fields: &[(&str, Field)]) -> PyErr {
    Python::attach(|py| {
        let build = || -> PyResult<PyErr> {
            let cls = py.import("kinestat.errors")?.getattr(class.name())?;
            let kwargs = PyDict::new(py);
            kwargs.set_item("kind", kind)?;
            for (key, value) in fields {
                match value {
                    Field::Str(s) => kwargs.set_item(*key, s)?,
                    Field::Int(i) => kwargs.set_item(*key, *i)?,
                    Field::Float(x) => kwargs.set_item(*key, *x)?,
                    Field::Shape(dims) => kwargs
                        .set_item(*key, pyo3::types::PyTuple::new(py, dims.iter().copied())?)?,
                }
            }
            let exc = cls.call((message.clone(),), Some(&kwargs))?;
            Ok(PyErr::from_value(exc))
        };
        build().unwrap_or_else(|_| match class {
            ErrorClass::InvalidInput
            | ErrorClass::NonFinite
            | ErrorClass::Dimension
            | ErrorClass::DegenerateGeometry
            | ErrorClass::UrdfNumber
            | ErrorClass::UrdfNonFinite => PyValueError::new_err(message.clone()),
            _ => PyRuntimeError::new_err(message.clone()),
        })
    })
}

/// `InvalidInputError(message)` raised from the binding layer itself (bad option strings, wrong dtype ...).
pub fn invalid_input(what: &str, message: impl Into<String>) -> PyErr {
    raise(
        ErrorClass::InvalidInput,
        "InvalidInput",
        message.into(),
        &[("what", what.into())],
    )
}

/// `NonFiniteError` for the argument `what`.
pub fn non_finite(what: &str) -> PyErr {
    raise(
        ErrorClass::NonFinite,
        "NonFinite",
        format!("{what} is not finite (contains NaN or inf)"),
        &[("what", what.into())],
    )
}

/// `DimensionError` for the argument `what`: `expected` and `found` are shapes (`None` = any length).
pub fn dimension(what: &str, expected: &[Option<usize>], found: &[usize]) -> PyErr {
    let show = |dims: Vec<String>| {
        if dims.len() == 1 {
            format!("({},)", dims[0])
        } else {
            format!("({})", dims.join(", "))
        }
    };
    let e = show(
        expected
            .iter()
            .map(|d| d.map_or_else(|| "N".to_owned(), |v| v.to_string()))
            .collect(),
    );
    let f = show(found.iter().map(|d| d.to_string()).collect());
    raise(
        ErrorClass::Dimension,
        "DimensionMismatch",
        format!("{what}: expected shape {e}, found {f}"),
        &[
            ("what", what.into()),
            ("expected", Field::Shape(expected.to_vec())),
            (
                "found",
                Field::Shape(found.iter().map(|&d| Some(d)).collect()),
            ),
        ],
    )
}

/// `InternalError`: an invariant of kinestat failed (e.g. a worker thread panicked).
pub fn internal(message: impl Into<String>) -> PyErr {
    raise(ErrorClass::Internal, "Internal", message.into(), &[])
}

/// Run `f`, turning a Rust panic into `Err(message)` instead of letting it unwind into Python.
///
/// The library does not panic on user input (every refusal is a typed error), so a panic here is a bug; it
/// still must not reach Python as pyo3's `PanicException` (a `BaseException`). Safe to call without the GIL:
/// it touches no Python object. Convert the message with [`internal`] once the GIL is held.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic payload".to_owned());
        format!("internal error (a Rust panic, please report it): {what}")
    })
}

/// [`catch_panic`] for code that holds the GIL: the panic becomes `InternalError`.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_panic(f).map_err(internal)?
}

/// The `DimensionMismatch` variant every core error enum shares, as a `kinestat.DimensionError` with the fields
/// `what`, `expected`, `found`.
pub fn core_dimension_mismatch(msg: String, what: &str, expected: usize, found: usize) -> PyErr {
    raise(
        ErrorClass::Dimension,
        "DimensionMismatch",
        msg,
        &[
            ("what", what.into()),
            ("expected", expected.into()),
            ("found", found.into()),
        ],
    )
}

/// The `NonFinite` variant every core error enum shares, as a `kinestat.NonFiniteError` with the field `what`.
pub fn core_non_finite(msg: String, what: &str) -> PyErr {
    raise(
        ErrorClass::NonFinite,
        "NonFinite",
        msg,
        &[("what", what.into())],
    )
}

/// The conversion of `screw_core::ScrewError`.
pub fn screw_error(e: ScrewError) -> PyErr {
    let msg = e.to_string();
    match e {
        ScrewError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        ScrewError::NonFinite { what } => core_non_finite(msg, what),
        ScrewError::ZeroDirection { what } => raise(
            ErrorClass::DegenerateGeometry,
            "ZeroDirection",
            msg,
            &[("what", what.into())],
        ),
        ScrewError::EmptyChain => raise(ErrorClass::InvalidInput, "EmptyChain", msg, &[]),
        ScrewError::UrdfParse { message } => raise(
            ErrorClass::Urdf,
            "UrdfParse",
            msg,
            &[("message", message.into())],
        ),
        ScrewError::LinkNotFound { name } => raise(
            ErrorClass::Urdf,
            "LinkNotFound",
            msg,
            &[("name", name.into())],
        ),
        ScrewError::NoPath { base, tip } => raise(
            ErrorClass::Urdf,
            "NoPath",
            msg,
            &[("base", base.into()), ("tip", tip.into())],
        ),
        ScrewError::NotATree { link } => {
            raise(ErrorClass::Urdf, "NotATree", msg, &[("link", link.into())])
        }
        ScrewError::UnsupportedJoint { name, kind } => raise(
            ErrorClass::Urdf,
            "UnsupportedJoint",
            msg,
            &[("name", name.into()), ("joint_type", kind.into())],
        ),
        ScrewError::UrdfNumber {
            joint,
            attribute,
            value,
            problem,
        } => {
            let mut fields: Vec<(&str, Field)> = vec![
                ("joint", joint.into()),
                ("attribute", attribute.into()),
                ("value", value.into()),
            ];
            let class = match problem {
                screw_core::NumberProblem::Count { expected, found } => {
                    fields.push(("problem", "count".into()));
                    fields.push(("expected", expected.into()));
                    fields.push(("found", found.into()));
                    ErrorClass::UrdfNumber
                }
                screw_core::NumberProblem::NotANumber { token } => {
                    fields.push(("problem", "not_a_number".into()));
                    fields.push(("token", token.into()));
                    ErrorClass::UrdfNumber
                }
                screw_core::NumberProblem::NonFinite { token } => {
                    fields.push(("problem", "non_finite".into()));
                    fields.push(("token", token.into()));
                    ErrorClass::UrdfNonFinite
                }
                _ => ErrorClass::UrdfNumber,
            };
            raise(class, "UrdfNumber", msg, &fields)
        }
        ScrewError::MimicJoint { joint, mimics } => raise(
            ErrorClass::Urdf,
            "MimicJoint",
            msg,
            &[("joint", joint.into()), ("mimics", mimics.into())],
        ),
        ScrewError::InvalidLimits {
            joint,
            lower,
            upper,
        } => raise(
            ErrorClass::InvalidInput,
            "InvalidLimits",
            msg,
            &[
                ("joint", joint.into()),
                ("lower", lower.into()),
                ("upper", upper.into()),
            ],
        ),
        ScrewError::UnboundedJoint { joint } => raise(
            ErrorClass::InvalidInput,
            "UnboundedJoint",
            msg,
            &[("joint", joint.into())],
        ),
        // `ScrewError` is non-exhaustive: a variant added later still reaches Python as a KinestatError.
        _ => raise(ErrorClass::Kinestat, "ScrewError", msg, &[]),
    }
}

/// `.or_raise()` converts a Rust `Result` into a `PyResult` with the matching Python exception.
///
/// Implemented here for every error enum of the workspace; a binding module may implement it for its own.
pub trait OrRaise<T> {
    /// Convert the error, keep the value.
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaise<T> for Result<T, ScrewError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(screw_error)
    }
}
