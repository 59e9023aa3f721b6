//! Parameters as the study uses them: a scenario key path and its domain
//! (explicit values, a range, or a distribution), checked against the base
//! scenario through [`Scenario::with_values`], and the map from a unit
//! coordinate u ∈ [0, 1) to a value (inverse transform sampling).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::StudyError;
use super::plan::{DesignKind, DistributionKind, ParameterSpec, Spacing};
use crate::scenario::{Scenario, ScenarioError};

/// Where a parameter's values come from.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Domain {
    /// Explicit values; lhs/sobol draw one of them with equal probability.
    Values {
        /// The values (numbers, or strings for a key that takes a word).
        values: Vec<toml::Value>,
    },
    /// `from`..`to`: `steps` points (grid), or uniform / log-uniform (lhs, sobol).
    Range {
        /// Range start.
        from: f64,
        /// Range end.
        to: f64,
        /// Number of grid points (grid designs).
        steps: Option<usize>,
        /// Log spacing (log-uniform draws in lhs and sobol designs).
        log: bool,
    },
    /// Uniform between `low` and `high`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Uniform in the logarithm between `low` and `high` (both > 0).
    LogUniform {
        /// Lower bound (> 0).
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal, optionally truncated to [low, high].
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Lower truncation, if any.
        low: Option<f64>,
        /// Upper truncation, if any.
        high: Option<f64>,
    },
}

/// A checked parameter.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Parameter {
    /// Scenario key path.
    pub key: String,
    /// Where its values come from.
    pub domain: Domain,
    /// The key holds an integer (e.g. `column.layers`): drawn values are rounded.
    pub integer: bool,
}

impl Parameter {
    /// The grid levels (grid designs only).
    pub fn levels(&self) -> Vec<toml::Value> {
        match &self.domain {
            Domain::Values { values } => values.clone(),
            Domain::Range {
                from,
                to,
                steps,
                log,
            } => {
                let n = steps.unwrap_or(1);
                (0..n)
                    .map(|i| {
                        let s = if n == 1 {
                            0.0
                        } else {
                            i as f64 / (n - 1) as f64
                        };
                        let x = if *log {
                            (from.ln() + s * (to.ln() - from.ln())).exp()
                        } else {
                            from + s * (to - from)
                        };
                        // the ends exactly as written
                        let x = if i == 0 {
                            *from
                        } else if i + 1 == n {
                            *to
                        } else {
                            x
                        };
                        self.number(x)
                    })
                    .collect()
            }
            _ => Vec::new(),
        }
    }

    /// The value at unit coordinate `u` ∈ [0, 1) (lhs and sobol designs).
    pub(crate) fn at_unit(&self, u: f64) -> toml::Value {
        let lin = |a: f64, b: f64| a + u * (b - a);
        let log = |a: f64, b: f64| (a.ln() + u * (b.ln() - a.ln())).exp();
        let x = match &self.domain {
            Domain::Values { values } => {
                let k = ((u * values.len() as f64) as usize).min(values.len() - 1);
                return values[k].clone();
            }
            Domain::Range {
                from,
                to,
                log: true,
                ..
            } => log(*from, *to),
            Domain::Range { from, to, .. } => lin(*from, *to),
            Domain::Uniform { low, high } => lin(*low, *high),
            Domain::LogUniform { low, high } => log(*low, *high),
            Domain::Normal {
                mean,
                sd,
                low,
                high,
            } => {
                let (pa, pb) = truncation(*mean, *sd, *low, *high);
                let p = (pa + u * (pb - pa)).clamp(1e-300, 1.0 - 1e-16);
                mean + sd * normal_quantile(p)
            }
        };
        self.number(x)
    }

    fn number(&self, x: f64) -> toml::Value {
        if self.integer {
            toml::Value::Integer(x.round() as i64)
        } else {
            toml::Value::Float(x)
        }
    }

    /// The value as a number for the analysis: itself, or for a word its
    /// position in `values`.
    pub fn numeric(&self, v: &toml::Value) -> f64 {
        match v {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => match &self.domain {
                Domain::Values { values } => values
                    .iter()
                    .position(|w| w == other)
                    .map_or(f64::NAN, |k| k as f64),
                _ => f64::NAN,
            },
        }
    }
}

/// Φ(a), Φ(b) of the truncation bounds (0, 1 without them).
fn truncation(mean: f64, sd: f64, low: Option<f64>, high: Option<f64>) -> (f64, f64) {
    let cdf = |x: f64| 0.5 * libm::erfc(-(x - mean) / (sd * std::f64::consts::SQRT_2));
    (low.map_or(0.0, cdf), high.map_or(1.0, cdf))
}

/// Standard normal quantile Φ⁻¹(p): Acklam's rational approximation
/// (relative error 1.2e-9) refined by one Halley step on Φ computed with
/// `erfc`, which brings it to full double precision.
pub(crate) fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.38357751867269e+02,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    let e = 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

/// Why a `[[parameter]]` of a study cannot be used: the field at fault and
/// what would be valid ([`StudyError::Parameter`] adds the file and the
/// key).
#[derive(Debug, Error)]
pub enum ParameterError {
    /// Not exactly one domain given: none, or more than one of `values`, a
    /// range (`from`, `to`, `steps`) and a `distribution`.
    #[error(
        "give exactly one of `values = [...]`, a range (`from`, `to`, `steps`) or a `distribution`"
    )]
    NotOneDomain,
    /// A field given that the chosen domain does not use (`spacing` without
    /// a range; `low`, `high` without a distribution; `mean`, `sd` without
    /// a normal one); carries the field's name.
    #[error("`{0}` does not apply to this parameter's domain")]
    DoesNotApply(&'static str),
    /// A grid design with a parameter given as a `distribution`: a grid
    /// needs a finite list of points (a range without `steps` is
    /// [`ParameterError::NoSteps`]).
    #[error("a grid design needs `values = [...]` or `from`, `to` and `steps`")]
    NotAGridDomain,
    /// The key does not exist in the base scenario or does not take this
    /// kind of value (one of the parameter's values is set on the base as a
    /// probe); the scenario's error is the source.
    #[error("cannot be set in the base scenario: {0}")]
    NotSettable(#[source] Box<ScenarioError>),
    /// `values = []`.
    #[error("`values` is empty")]
    NoValues,
    /// `values` mixes numbers with words (strings, booleans), or holds
    /// another kind of TOML value.
    #[error("`values` must be all numbers or all words (strings, booleans)")]
    MixedValues,
    /// `values` holds a NaN or an infinite number; carries that value.
    #[error("`values` holds {0}; values must be finite")]
    NotFiniteValue(toml::Value),
    /// A range with `from` or `to` missing (`steps` or one bound given).
    #[error("a range needs both `from` and `to`")]
    NoRangeBounds,
    /// A range bound is NaN or infinite.
    #[error("range {from} to {to}: bounds must be finite")]
    NotFiniteRange {
        /// The range start, in the key's unit.
        from: f64,
        /// The range end, in the key's unit.
        to: f64,
    },
    /// `spacing = "log"` with `from` ≤ 0; carries `from` (in the key's unit).
    #[error("log spacing needs from > 0, got from = {0}")]
    LogRangeFrom(f64),
    /// A range with `from` > `to`.
    #[error("range bounds in the wrong order: from = {from} > to = {to}")]
    RangeOrder {
        /// The range start, in the key's unit.
        from: f64,
        /// The range end, in the key's unit.
        to: f64,
    },
    /// A range of a grid design without `steps`.
    #[error("a grid range needs `steps` (the number of points)")]
    NoSteps,
    /// A range of a grid design with `steps = 0`.
    #[error("empty range: steps = 0")]
    ZeroSteps,
    /// A range of a grid design with `from` = `to` and more than one step
    /// (the same point repeated).
    #[error("empty range: from = to = {from} with steps = {steps}; use values = [{from}]")]
    EmptyGridRange {
        /// The range's one value (`from` = `to`), in the key's unit.
        from: f64,
        /// The steps given (> 1).
        steps: usize,
    },
    /// `steps` given for an lhs or sobol design, which samples the range.
    #[error("`steps` is for grid designs; lhs and sobol draw from the whole range")]
    StepsNotForSampling,
    /// A range of an lhs or sobol design with `from` = `to`; carries that
    /// value (in the key's unit).
    #[error("empty range: from = to = {0}")]
    EmptyRange(f64),
    /// A uniform or log_uniform distribution without `low` or `high`.
    #[error("this distribution needs `low` and `high`")]
    NoBounds,
    /// A uniform or log_uniform bound is NaN or infinite.
    #[error("bounds {low}, {high} must be finite")]
    NotFiniteBounds {
        /// The lower bound, in the key's unit.
        low: f64,
        /// The upper bound, in the key's unit.
        high: f64,
    },
    /// A uniform or log_uniform distribution with `low` ≥ `high`.
    #[error("bounds in the wrong order: low = {low} must be < high = {high}")]
    BoundsOrder {
        /// The lower bound, in the key's unit.
        low: f64,
        /// The upper bound, in the key's unit.
        high: f64,
    },
    /// A log_uniform distribution with `low` ≤ 0; carries `low` (in the
    /// key's unit).
    #[error("log_uniform needs low > 0, got low = {0}")]
    LogUniformLow(f64),
    /// A normal distribution without `mean` or `sd`.
    #[error("normal needs `mean` and `sd`")]
    NoMeanSd,
    /// A normal distribution whose mean is not finite or whose standard
    /// deviation is not finite and > 0.
    #[error("normal needs a finite mean and sd > 0, got mean = {mean}, sd = {sd}")]
    BadNormal {
        /// The mean, in the key's unit.
        mean: f64,
        /// The standard deviation, in the key's unit.
        sd: f64,
    },
    /// A truncated normal distribution with `low` ≥ `high`.
    #[error("truncation bounds in the wrong order: low = {low} must be < high = {high}")]
    TruncationOrder {
        /// The lower truncation bound, in the key's unit.
        low: f64,
        /// The upper truncation bound, in the key's unit.
        high: f64,
    },
    /// A truncation of a normal distribution that keeps a probability
    /// below 1e-12 (the bounds lie far in one tail): nothing can be drawn.
    #[error("the truncation [{low:?}, {high:?}] holds no probability of normal({mean}, {sd})")]
    EmptyTruncation {
        /// The lower truncation bound, in the key's unit (`None`: none).
        low: Option<f64>,
        /// The upper truncation bound, in the key's unit (`None`: none).
        high: Option<f64>,
        /// The mean, in the key's unit.
        mean: f64,
        /// The standard deviation, in the key's unit.
        sd: f64,
    },
}

/// Checks a `[[parameter]]` against the base scenario and the design.
pub fn resolve(
    spec: &ParameterSpec,
    base: &Scenario,
    kind: DesignKind,
    file: &str,
) -> Result<Parameter, StudyError> {
    resolve_spec(spec, base, kind).map_err(|error| StudyError::Parameter {
        file: file.to_string(),
        key: spec.key.clone(),
        error,
    })
}

fn resolve_spec(
    spec: &ParameterSpec,
    base: &Scenario,
    kind: DesignKind,
) -> Result<Parameter, ParameterError> {
    let integer = matches!(base.value_at(&spec.key), Some(toml::Value::Integer(_)));
    let has_range = spec.from.is_some() || spec.to.is_some() || spec.steps.is_some();
    let given = [
        spec.values.is_some(),
        has_range,
        spec.distribution.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(ParameterError::NotOneDomain);
    }
    let domain = if let Some(values) = &spec.values {
        values_domain(values)?
    } else if has_range {
        range_domain(spec, kind)?
    } else {
        distribution_domain(spec)?
    };
    if let Some(f) = extra_fields(spec, &domain) {
        return Err(ParameterError::DoesNotApply(f));
    }
    if kind == DesignKind::Grid
        && !matches!(
            domain,
            Domain::Values { .. } | Domain::Range { steps: Some(_), .. }
        )
    {
        return Err(ParameterError::NotAGridDomain);
    }
    let p = Parameter {
        key: spec.key.clone(),
        domain,
        integer,
    };
    // the key must exist and take this kind of value: set it once on the base
    let probe = match &p.domain {
        Domain::Values { values } => values[0].clone(),
        _ => p.at_unit(0.5),
    };
    base.with_values(&[(p.key.clone(), probe)])
        .map_err(|e| ParameterError::NotSettable(Box::new(e)))?;
    Ok(p)
}

fn values_domain(values: &[toml::Value]) -> Result<Domain, ParameterError> {
    if values.is_empty() {
        return Err(ParameterError::NoValues);
    }
    let numeric = |v: &toml::Value| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_));
    let all_num = values.iter().all(numeric);
    let all_word = values
        .iter()
        .all(|v| matches!(v, toml::Value::String(_) | toml::Value::Boolean(_)));
    if !(all_num || all_word) {
        return Err(ParameterError::MixedValues);
    }
    if let Some(v) = values
        .iter()
        .find(|v| matches!(v, toml::Value::Float(x) if !x.is_finite()))
    {
        return Err(ParameterError::NotFiniteValue(v.clone()));
    }
    Ok(Domain::Values {
        values: values.to_vec(),
    })
}

fn range_domain(spec: &ParameterSpec, kind: DesignKind) -> Result<Domain, ParameterError> {
    let (Some(from), Some(to)) = (spec.from, spec.to) else {
        return Err(ParameterError::NoRangeBounds);
    };
    if !(from.is_finite() && to.is_finite()) {
        return Err(ParameterError::NotFiniteRange { from, to });
    }
    let log = spec.spacing == Some(Spacing::Log);
    if log && from <= 0.0 {
        return Err(ParameterError::LogRangeFrom(from));
    }
    if from > to {
        return Err(ParameterError::RangeOrder { from, to });
    }
    match (kind, spec.steps) {
        (DesignKind::Grid, None) => return Err(ParameterError::NoSteps),
        (DesignKind::Grid, Some(0)) => return Err(ParameterError::ZeroSteps),
        (DesignKind::Grid, Some(steps)) if steps > 1 && from == to => {
            return Err(ParameterError::EmptyGridRange { from, steps });
        }
        (DesignKind::Grid, _) => {}
        (_, Some(_)) => return Err(ParameterError::StepsNotForSampling),
        (_, None) if from == to => return Err(ParameterError::EmptyRange(from)),
        _ => {}
    }
    Ok(Domain::Range {
        from,
        to,
        steps: spec.steps,
        log,
    })
}

fn distribution_domain(spec: &ParameterSpec) -> Result<Domain, ParameterError> {
    let bounds = |log: bool| -> Result<(f64, f64), ParameterError> {
        let (Some(low), Some(high)) = (spec.low, spec.high) else {
            return Err(ParameterError::NoBounds);
        };
        if !(low.is_finite() && high.is_finite()) {
            return Err(ParameterError::NotFiniteBounds { low, high });
        }
        if low >= high {
            return Err(ParameterError::BoundsOrder { low, high });
        }
        if log && low <= 0.0 {
            return Err(ParameterError::LogUniformLow(low));
        }
        Ok((low, high))
    };
    match spec.distribution.expect("checked by the caller") {
        DistributionKind::Uniform => bounds(false).map(|(low, high)| Domain::Uniform { low, high }),
        DistributionKind::LogUniform => {
            bounds(true).map(|(low, high)| Domain::LogUniform { low, high })
        }
        DistributionKind::Normal => {
            let (Some(mean), Some(sd)) = (spec.mean, spec.sd) else {
                return Err(ParameterError::NoMeanSd);
            };
            if !(mean.is_finite() && sd.is_finite() && sd > 0.0) {
                return Err(ParameterError::BadNormal { mean, sd });
            }
            if let (Some(low), Some(high)) = (spec.low, spec.high)
                && low >= high
            {
                return Err(ParameterError::TruncationOrder { low, high });
            }
            let (pa, pb) = truncation(mean, sd, spec.low, spec.high);
            if pb - pa < 1e-12 {
                return Err(ParameterError::EmptyTruncation {
                    low: spec.low,
                    high: spec.high,
                    mean,
                    sd,
                });
            }
            Ok(Domain::Normal {
                mean,
                sd,
                low: spec.low,
                high: spec.high,
            })
        }
    }
}

/// A field given that the domain does not use.
fn extra_fields(spec: &ParameterSpec, d: &Domain) -> Option<&'static str> {
    let range_ok = matches!(d, Domain::Range { .. });
    let bounds_ok = matches!(
        d,
        Domain::Uniform { .. } | Domain::LogUniform { .. } | Domain::Normal { .. }
    );
    let normal_ok = matches!(d, Domain::Normal { .. });
    [
        (spec.spacing.is_some() && !range_ok, "spacing"),
        (spec.low.is_some() && !bounds_ok, "low"),
        (spec.high.is_some() && !bounds_ok, "high"),
        (spec.mean.is_some() && !normal_ok, "mean"),
        (spec.sd.is_some() && !normal_ok, "sd"),
    ]
    .into_iter()
    .find(|(bad, _)| *bad)
    .map(|(_, f)| f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantile_is_exact_to_double_precision() {
        assert_eq!(normal_quantile(0.5), 0.0);
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-14);
        assert!((normal_quantile(0.841_344_746_068_542_9) - 1.0).abs() < 1e-13);
        assert!((normal_quantile(1e-10) + 6.361_340_902_404_056).abs() < 1e-11);
        for k in 1..1000 {
            let p = k as f64 / 1000.0;
            let x = normal_quantile(p);
            let back = 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2);
            assert!((back - p).abs() < 1e-15, "p = {p}");
        }
    }

    fn spec(key: &str) -> ParameterSpec {
        ParameterSpec {
            key: key.into(),
            ..ParameterSpec::default()
        }
    }

    /// The study's error names the file and the key, and keeps the typed
    /// parameter error as its source (with the scenario's error below it
    /// where the key cannot be set).
    #[test]
    fn a_bad_parameter_is_a_typed_error_below_the_studys() {
        let base = Scenario::default();
        let mut s = spec("friction.mu_v0");
        (s.from, s.to) = (Some(0.4), Some(0.3));
        let e = resolve(&s, &base, DesignKind::Lhs, "s.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "study s.toml: parameter friction.mu_v0: range bounds in the wrong order: from = 0.4 > to = 0.3"
        );
        let source = std::error::Error::source(&e).expect("the parameter's error");
        assert!(
            matches!(
                source.downcast_ref::<ParameterError>(),
                Some(&ParameterError::RangeOrder { from: 0.4, to: 0.3 })
            ),
            "{source:?}"
        );
        let mut s = spec("friction.no_such_key");
        s.values = Some(vec![toml::Value::Float(0.3)]);
        let e = resolve(&s, &base, DesignKind::Grid, "s.toml").unwrap_err();
        let StudyError::Parameter { key, error, .. } = &e else {
            panic!("{e:?}");
        };
        assert_eq!(key, "friction.no_such_key");
        let ParameterError::NotSettable(scenario) = error else {
            panic!("{error:?}");
        };
        assert!(
            e.to_string().starts_with(
                "study s.toml: parameter friction.no_such_key: cannot be set in the base scenario: "
            ) && e.to_string().ends_with(&scenario.to_string()),
            "{e}"
        );
        // the scenario's error is the source, boxed (it is large)
        let cause = std::error::Error::source(error).expect("the scenario's error");
        assert!(cause.is::<Box<ScenarioError>>(), "{cause:?}");
        assert_eq!(cause.to_string(), scenario.to_string());
    }

    #[test]
    fn bad_parameters_are_named() {
        let base = Scenario::default();
        let check = |s: ParameterSpec, kind, want: &[&str]| {
            let e = resolve(&s, &base, kind, "s.toml").unwrap_err().to_string();
            for w in want {
                assert!(e.contains(w), "{e} lacks {w}");
            }
        };
        let mut s = spec("column.nosuch");
        s.values = Some(vec![toml::Value::Float(1.0)]);
        check(s, DesignKind::Grid, &["column.nosuch", "nosuch"]);
        let mut s = spec("column.height_initial");
        s.from = Some(0.05);
        s.to = Some(0.02);
        s.steps = Some(3);
        check(
            s,
            DesignKind::Grid,
            &["column.height_initial", "wrong order"],
        );
        let mut s = spec("column.height_initial");
        s.from = Some(0.05);
        s.to = Some(0.06);
        s.steps = Some(0);
        check(s, DesignKind::Grid, &["empty range"]);
        let mut s = spec("column.height_initial");
        s.values = Some(vec![]);
        check(s, DesignKind::Grid, &["empty"]);
        let mut s = spec("friction.mu_v0");
        s.distribution = Some(DistributionKind::Uniform);
        s.low = Some(0.4);
        s.high = Some(0.3);
        check(s, DesignKind::Sobol, &["friction.mu_v0", "wrong order"]);
        let mut s = spec("friction.mu_v0");
        s.distribution = Some(DistributionKind::Uniform);
        s.low = Some(0.3);
        s.high = Some(0.4);
        check(s.clone(), DesignKind::Grid, &["grid design needs"]);
        s.mean = Some(1.0);
        check(s, DesignKind::Sobol, &["`mean`"]);
        // a truncation far in one tail holds no probability (Φ = 1 at both
        // bounds to double precision); one a little way out is fine
        let mut s = spec("friction.mu_v0");
        s.distribution = Some(DistributionKind::Normal);
        s.mean = Some(0.3);
        s.sd = Some(0.01);
        s.low = Some(0.8);
        s.high = Some(0.9);
        check(
            s.clone(),
            DesignKind::Sobol,
            &[
                "friction.mu_v0",
                "holds no probability",
                "normal(0.3, 0.01)",
            ],
        );
        s.low = Some(0.33);
        s.high = Some(0.35);
        assert!(resolve(&s, &base, DesignKind::Sobol, "s.toml").is_ok());
    }

    /// Kolmogorov–Smirnov statistic sup |F_n − F| of a sample against `cdf`.
    fn ks(mut x: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
        x.sort_by(f64::total_cmp);
        let n = x.len() as f64;
        x.iter()
            .enumerate()
            .map(|(i, &v)| {
                let f = cdf(v);
                (f - i as f64 / n).max((i + 1) as f64 / n - f)
            })
            .fold(0.0, f64::max)
    }

    /// `n` seeded independent draws of `p`: the inverse transform of uniform u.
    fn draws(p: &Parameter, n: usize, seed: u64) -> Vec<f64> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n)
            .map(|_| p.numeric(&p.at_unit(rng.random::<f64>())))
            .collect()
    }

    /// Φ of the standard normal, by `erf` (the code under test uses `erfc`
    /// and a rational quantile).
    fn phi(z: f64) -> f64 {
        0.5 * (1.0 + libm::erf(z / std::f64::consts::SQRT_2))
    }

    fn drawn(s: ParameterSpec) -> Parameter {
        resolve(&s, &Scenario::default(), DesignKind::Lhs, "s.toml").unwrap()
    }

    fn distribution(kind: DistributionKind, low: Option<f64>, high: Option<f64>) -> ParameterSpec {
        ParameterSpec {
            distribution: Some(kind),
            low,
            high,
            ..spec("friction.mu_v0")
        }
    }

    /// Every distribution a study parameter can take matches its CDF: the
    /// Kolmogorov–Smirnov statistic of 4000 seeded draws lies below the
    /// critical value at α = 0.001, 1.949/√n = 0.031 (Smirnov's asymptotic
    /// law); a wrong inverse transform (a log-uniform drawn uniformly on
    /// [1, 100], a truncation at the wrong Φ) gives 0.1 to 0.5. The CDFs are
    /// written here from their definitions.
    #[test]
    fn each_distribution_matches_its_cdf() {
        let n = 4000;
        let crit = 1.949 / (n as f64).sqrt();
        let normal = |mean: f64, sd: f64, low: Option<f64>, high: Option<f64>| {
            let s = ParameterSpec {
                mean: Some(mean),
                sd: Some(sd),
                ..distribution(DistributionKind::Normal, low, high)
            };
            let (a, b) = (
                low.map_or(0.0, |l| phi((l - mean) / sd)),
                high.map_or(1.0, |h| phi((h - mean) / sd)),
            );
            let cdf = move |x: f64| ((phi((x - mean) / sd) - a) / (b - a)).clamp(0.0, 1.0);
            (drawn(s), Box::new(cdf) as Box<dyn Fn(f64) -> f64>)
        };
        let uniform = |low: f64, high: f64| -> Box<dyn Fn(f64) -> f64> {
            Box::new(move |x: f64| ((x - low) / (high - low)).clamp(0.0, 1.0))
        };
        let log_uniform = |low: f64, high: f64| -> Box<dyn Fn(f64) -> f64> {
            Box::new(move |x: f64| ((x / low).ln() / (high / low).ln()).clamp(0.0, 1.0))
        };
        let range = |from: f64, to: f64, log: bool| ParameterSpec {
            from: Some(from),
            to: Some(to),
            spacing: log.then_some(Spacing::Log),
            ..spec("friction.mu_v0")
        };
        type Cdf = Box<dyn Fn(f64) -> f64>;
        let cases: Vec<(&str, Parameter, Cdf)> = vec![
            (
                "uniform [-3, 5]",
                drawn(distribution(
                    DistributionKind::Uniform,
                    Some(-3.0),
                    Some(5.0),
                )),
                uniform(-3.0, 5.0),
            ),
            (
                "log_uniform [1, 100]",
                drawn(distribution(
                    DistributionKind::LogUniform,
                    Some(1.0),
                    Some(100.0),
                )),
                log_uniform(1.0, 100.0),
            ),
            (
                "range 2 to 4",
                drawn(range(2.0, 4.0, false)),
                uniform(2.0, 4.0),
            ),
            (
                "log range 1e-3 to 10",
                drawn(range(1e-3, 10.0, true)),
                log_uniform(1e-3, 10.0),
            ),
            {
                let (p, c) = normal(2.0, 0.5, None, None);
                ("normal(2, 0.5)", p, c)
            },
            {
                let (p, c) = normal(0.0, 1.0, Some(-0.5), Some(2.0));
                ("normal(0, 1) on [-0.5, 2]", p, c)
            },
            {
                let (p, c) = normal(1.0, 2.0, Some(2.5), None);
                ("normal(1, 2) above 2.5", p, c)
            },
            {
                let (p, c) = normal(0.0, 1.0, None, Some(-1.0));
                ("normal(0, 1) below -1", p, c)
            },
        ];
        for (seed, (what, p, cdf)) in cases.into_iter().enumerate() {
            let x = draws(&p, n, seed as u64 + 1);
            let d = ks(x.clone(), &cdf);
            assert!(d < crit, "{what}: KS statistic {d:.4} ≥ {crit:.4}");
            // the support: no draw outside the bounds
            assert!(x.iter().all(|v| cdf(*v) >= 0.0 && cdf(*v) <= 1.0), "{what}");
            if let Domain::Normal {
                low: Some(l),
                high: Some(h),
                ..
            } = p.domain
            {
                assert!(x.iter().all(|v| (l..=h).contains(v)), "{what}");
            }
        }
        // the statistic itself: a uniform sample against a log-uniform CDF
        let wrong = draws(
            &drawn(distribution(
                DistributionKind::Uniform,
                Some(1.0),
                Some(100.0),
            )),
            n,
            1,
        );
        assert!(ks(wrong, log_uniform(1.0, 100.0)) > 0.3);
    }

    /// The median of a log-uniform distribution (and of a log-spaced range)
    /// is the geometric mean of its bounds, not their mean.
    #[test]
    fn the_log_uniform_median_is_the_geometric_mean_of_the_bounds() {
        for (low, high) in [(1.0f64, 100.0), (1e-3, 10.0), (200.0, 5000.0)] {
            let g = (low * high).sqrt();
            let p = drawn(distribution(
                DistributionKind::LogUniform,
                Some(low),
                Some(high),
            ));
            let m = p.numeric(&p.at_unit(0.5));
            assert!(
                (m - g).abs() < 1e-12 * g,
                "[{low}, {high}]: median {m}, √(ab) = {g}"
            );
            let r = drawn(ParameterSpec {
                from: Some(low),
                to: Some(high),
                spacing: Some(Spacing::Log),
                ..spec("friction.mu_v0")
            });
            let m = r.numeric(&r.at_unit(0.5));
            assert!((m - g).abs() < 1e-12 * g, "log range [{low}, {high}]: {m}");
            // and the sample median of seeded draws is near it (±4 standard
            // errors of a median: 4·√(π/2)·σ_u/√n in u, mapped to the value)
            let mut x = draws(&p, 4001, 7);
            x.sort_by(f64::total_cmp);
            let u_med = (x[2000] / low).ln() / (high / low).ln();
            assert!((u_med - 0.5).abs() < 4.0 * 0.5 / 4001f64.sqrt(), "{u_med}");
        }
    }

    /// A `values` domain (and an integer key) draws each of its values with
    /// its probability: 1/m each for m values; for an integer key on
    /// [3, 12], rounding gives the end values half the weight of the others.
    #[test]
    fn discrete_draws_have_their_probabilities() {
        let n = 9000;
        let count = |x: &[f64], v: f64| x.iter().filter(|y| **y == v).count() as f64;
        let within = |got: f64, p: f64, what: &str| {
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            assert!(
                (got - n as f64 * p).abs() < 4.0 * sd,
                "{what}: {got} draws, expected {} ± {:.0}",
                n as f64 * p,
                4.0 * sd
            );
        };
        let words = drawn(ParameterSpec {
            values: Some(
                ["ground", "drum"]
                    .map(|w| toml::Value::String(w.into()))
                    .to_vec(),
            ),
            ..spec("layer_damping.reference")
        });
        let x = draws(&words, n, 3);
        within(count(&x, 0.0), 0.5, "ground");
        within(count(&x, 1.0), 0.5, "drum");
        let three = drawn(ParameterSpec {
            values: Some([0.2, 0.3, 0.4].map(toml::Value::Float).to_vec()),
            ..spec("friction.mu_v0")
        });
        let x = draws(&three, n, 4);
        for v in [0.2, 0.3, 0.4] {
            within(count(&x, v), 1.0 / 3.0, &format!("value {v}"));
        }
        let layers = drawn(ParameterSpec {
            distribution: Some(DistributionKind::Uniform),
            low: Some(3.0),
            high: Some(12.0),
            ..spec("column.layers")
        });
        let x = draws(&layers, n, 5);
        for v in 3..=12 {
            let p = if v == 3 || v == 12 {
                0.5 / 9.0
            } else {
                1.0 / 9.0
            };
            within(count(&x, v as f64), p, &format!("{v} layers"));
        }
    }

    #[test]
    fn integer_keys_are_rounded_and_signals_accept_numbers() {
        let base = Scenario::default();
        let mut s = spec("column.layers");
        s.distribution = Some(DistributionKind::Uniform);
        s.low = Some(3.0);
        s.high = Some(12.0);
        let p = resolve(&s, &base, DesignKind::Lhs, "s").unwrap();
        assert!(p.integer);
        assert_eq!(p.at_unit(0.5), toml::Value::Integer(8));
        let mut s = spec("drive.drum_speed");
        s.from = Some(10.0);
        s.to = Some(20.0);
        s.steps = Some(3);
        let p = resolve(&s, &base, DesignKind::Grid, "s").unwrap();
        assert_eq!(
            p.levels(),
            [10.0, 15.0, 20.0].map(toml::Value::Float).to_vec()
        );
    }
}
