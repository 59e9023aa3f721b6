//! The virtual tire test (docs/model.md §19) from Python: the library's
//! [`slushsim::tiretest::run`] and [`slushsim::tiretest::merge`], the
//! functions `slushsim tire-test` calls, into the same directory and files.
//! The runs release the GIL.

use std::path::PathBuf;

use pyo3::prelude::*;
use slushsim::study::{Quiet, Shard, StudyError};
use slushsim::tire::read_tir;
use slushsim::tiretest::{self, TireTestError, TireTestOptions, TireTestOutcome};

use crate::convert::to_py_via_json;
use crate::pipeline::{Failure, chain};
use crate::scenario::PyScenario;

fn failure(e: TireTestError) -> Failure {
    match &e {
        TireTestError::Spec(_)
        | TireTestError::Scenario(_)
        | TireTestError::DifferentTest { .. } => Failure::Scenario(chain(&e)),
        TireTestError::Study(StudyError::Io { .. })
        | TireTestError::Io { .. }
        | TireTestError::Figures(_) => Failure::Io(chain(&e)),
        TireTestError::Study(StudyError::Shard { .. }) => Failure::Scenario(chain(&e)),
        _ => Failure::Run(chain(&e)),
    }
}

/// Runs (or, with `merge`, merges the shards of) the virtual test of
/// `scenario` into `out`, as `slushsim tire-test` does; `shard` is (K, N).
/// Returns the result as a dict (tire_test.json), or None after a shard.
#[pyfunction]
#[pyo3(signature = (scenario, name, out, shard=None, threads=None, figures=true, compare=None, merge=false))]
#[allow(clippy::too_many_arguments)]
pub fn tire_test_run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    name: &str,
    out: PathBuf,
    shard: Option<(usize, usize)>,
    threads: Option<usize>,
    figures: bool,
    compare: Option<PathBuf>,
    merge: bool,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let sc = scenario.inner.clone();
    let outcome = py
        .detach(|| -> Result<TireTestOutcome, Failure> {
            let shard = shard
                .map(|(k, n)| Shard::new(k, n))
                .transpose()
                .map_err(|e| Failure::Scenario(chain(&e)))?;
            let compared = match &compare {
                None => None,
                Some(p) => {
                    let label = p.display().to_string();
                    let text = std::fs::read_to_string(p)
                        .map_err(|e| Failure::Io(format!("cannot read compare {label}: {e}")))?;
                    let t = read_tir(&text, &label).map_err(|e| {
                        Failure::Scenario(format!("compare {label}: {}", chain(&e)))
                    })?;
                    let short = p
                        .file_name()
                        .map(|n| n.to_string_lossy().to_string())
                        .unwrap_or(label);
                    Some((short, t.tire))
                }
            };
            let opts = TireTestOptions {
                out: &out,
                shard,
                threads,
                figures,
                compare: compared.as_ref().map(|(l, t)| (l.as_str(), t)),
            };
            if merge {
                tiretest::merge(&sc, name, &opts)
            } else {
                tiretest::run(&sc, name, &opts, &Quiet)
            }
            .map_err(failure)
        })
        .map_err(Failure::into_py)?;
    match outcome {
        TireTestOutcome::Shard(_) => Ok(None),
        TireTestOutcome::Complete { result, .. } => to_py_via_json(py, &*result).map(Some),
    }
}
