//! What to fit: the free parameters (scenario key, bounds, start, scale;
//! their type is the `[calibration]` section's, in `options`), read from
//! the `KEY=LOWER:UPPER` form and checked against a scenario. Keys are scenario key
//! paths ([`crate::scenario::keys`]); a parameter is checked by setting it
//! through [`Scenario::with_values`] exactly as `--set` would.

use super::CalibrateError;
pub use super::options::{FitParameter, Scale};
use crate::scenario::Scenario;

/// Reads `KEY=LOWER:UPPER[:log|:linear][:START]`, several separated by `,`
/// (`friction.mu_v0=0.2:0.5,viscosity.mu0=10:1000:log:200`).
pub fn parse_fit_list(text: &str) -> Result<Vec<FitParameter>, CalibrateError> {
    text.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(parse_fit)
        .collect()
}

fn parse_fit(text: &str) -> Result<FitParameter, CalibrateError> {
    let bad = |why: &str| CalibrateError::FitSyntax {
        text: text.trim().to_string(),
        why: why.to_string(),
    };
    let (key, spec) = text
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=LOWER:UPPER[:log][:START]"))?;
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    if parts.len() < 2 {
        return Err(bad("expected two bounds LOWER:UPPER after `=`"));
    }
    let num = |s: &str, what: &str| {
        s.parse::<f64>()
            .map_err(|_| bad(&format!("the {what} `{s}` is not a number")))
    };
    let mut p = FitParameter {
        key: key.trim().to_string(),
        lower: num(parts[0], "lower bound")?,
        upper: num(parts[1], "upper bound")?,
        start: None,
        scale: Scale::Linear,
    };
    for extra in &parts[2..] {
        match *extra {
            "log" => p.scale = Scale::Log,
            "linear" | "lin" => p.scale = Scale::Linear,
            s => {
                if p.start.is_some() {
                    return Err(bad(&format!(
                        "`{s}`: after the bounds come at most a scale (log|linear) and a start value"
                    )));
                }
                p.start = Some(num(s, "start value (or scale log|linear)")?);
            }
        }
    }
    Ok(p)
}

/// Checks the parameters against the scenario: each key exists and holds a
/// real number, the bounds are finite and in order (lower > 0 for `log`),
/// the start is inside them, no key twice, and the scenario builds at the
/// start values.
pub fn validate(params: &[FitParameter], scenario: &Scenario) -> Result<(), CalibrateError> {
    if params.is_empty() {
        return Err(CalibrateError::NoParameters);
    }
    for (i, p) in params.iter().enumerate() {
        let invalid = |why: String| CalibrateError::Parameter {
            key: p.key.clone(),
            why,
        };
        if params[..i].iter().any(|q| q.key == p.key) {
            return Err(invalid("is given twice".into()));
        }
        if !(p.lower.is_finite() && p.upper.is_finite()) {
            return Err(invalid(format!(
                "bounds {}:{} must be finite numbers",
                p.lower, p.upper
            )));
        }
        if p.lower >= p.upper {
            return Err(invalid(format!(
                "bounds in the wrong order: lower {} must be below upper {}",
                p.lower, p.upper
            )));
        }
        if p.scale == Scale::Log && p.lower <= 0.0 {
            return Err(invalid(format!(
                "log scale needs bounds > 0, got lower {}",
                p.lower
            )));
        }
        if let Some(s) = p.start
            && !(s >= p.lower && s <= p.upper)
        {
            return Err(invalid(format!(
                "start {s} is outside the bounds [{}, {}]",
                p.lower, p.upper
            )));
        }
        match scenario.value_at(&p.key) {
            Some(toml::Value::Float(_)) => {}
            Some(toml::Value::Integer(_)) => {
                return Err(invalid(
                    "holds an integer; only real-valued parameters can be fitted".into(),
                ));
            }
            Some(v) => {
                return Err(invalid(format!(
                    "holds {} `{v}`, not a number; only real-valued parameters can be fitted",
                    v.type_str()
                )));
            }
            // not present: the parser says whether it is unknown
            None => {
                scenario
                    .with_values(&[(p.key.clone(), toml::Value::Float(p.start_value()))])
                    .map_err(|e| invalid(format!("is not a scenario key: {e}")))?;
                return Err(invalid(
                    "is not set in the scenario (an optional key); set it in the scenario file first"
                        .into(),
                ));
            }
        }
    }
    let start = with_params(scenario, params, &start_values(params))?;
    start
        .build("calibration start")
        .map_err(|e| CalibrateError::Parameter {
            key: params
                .iter()
                .map(|p| p.key.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            why: format!("the scenario is invalid at the start values: {e}"),
        })?;
    Ok(())
}

/// The start values of the first start.
pub(crate) fn start_values(params: &[FitParameter]) -> Vec<f64> {
    params.iter().map(FitParameter::start_value).collect()
}

/// The scenario with the parameters set to `values`.
pub(crate) fn with_params(
    scenario: &Scenario,
    params: &[FitParameter],
    values: &[f64],
) -> Result<Scenario, CalibrateError> {
    let kv: Vec<(String, toml::Value)> = params
        .iter()
        .zip(values)
        .map(|(p, v)| (p.key.clone(), toml::Value::Float(*v)))
        .collect();
    scenario
        .with_values(&kv)
        .map_err(|e| CalibrateError::Parameter {
            key: params
                .iter()
                .map(|p| p.key.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            why: e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_list_reads_bounds_scale_and_start() {
        let v = parse_fit_list("friction.mu_v0=0.2:0.5,viscosity.mu0=10:1000:log:200").unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(
            (v[0].lower, v[0].upper, v[0].scale),
            (0.2, 0.5, Scale::Linear)
        );
        assert_eq!(v[0].start, None);
        assert_eq!((v[1].scale, v[1].start), (Scale::Log, Some(200.0)));
        assert!((v[1].start_value() - 200.0).abs() < 1e-12);
        assert!((v[1].from_unit(0.5) - 100.0).abs() < 1e-9);
        assert!((v[1].to_unit(1000.0) - 1.0).abs() < 1e-12);
        for bad in [
            "friction.mu_v0",
            "friction.mu_v0=0.2",
            "friction.mu_v0=a:0.5",
            "friction.mu_v0=0.2:0.5:0.3:0.4",
        ] {
            assert!(parse_fit_list(bad).is_err(), "{bad} accepted");
        }
    }

    fn param(key: &str, lower: f64, upper: f64, start: Option<f64>) -> FitParameter {
        FitParameter {
            key: key.into(),
            lower,
            upper,
            start,
            scale: Scale::Linear,
        }
    }

    #[test]
    fn bad_parameters_are_named_with_what_is_wrong() {
        let sc = Scenario::default();
        let msg = |p: FitParameter| validate(&[p], &sc).unwrap_err().to_string();
        let m = msg(param("friction.mu_vv", 0.2, 0.5, None));
        assert!(m.contains("friction.mu_vv") && m.contains("mu_v0"), "{m}");
        let m = msg(param("friction.mu_v0", 0.5, 0.2, None));
        assert!(
            m.contains("friction.mu_v0") && m.contains("wrong order"),
            "{m}"
        );
        let m = msg(param("friction.mu_v0", 0.2, 0.5, Some(0.7)));
        assert!(m.contains("start 0.7") && m.contains("outside"), "{m}");
        let m = msg(param("column.layers", 5.0, 20.0, None));
        assert!(m.contains("integer"), "{m}");
        let m = msg(param("layer_damping.reference", 0.0, 1.0, None));
        assert!(m.contains("not a number"), "{m}");
        let m = msg(FitParameter {
            scale: Scale::Log,
            ..param("friction.gamma_v", 0.0, 2.0, None)
        });
        assert!(m.contains("log scale") && m.contains("> 0"), "{m}");
        let m = msg(param("friction.mu_v0", -0.5, 0.1, Some(-0.2)));
        assert!(m.contains("friction.mu_v0") && m.contains("invalid"), "{m}");
        assert!(validate(&[param("friction.mu_v0", 0.2, 0.5, None)], &sc).is_ok());
    }

    /// The unit box: `to_unit` and `from_unit` are inverse, the bounds map
    /// to 0 and 1, a linear parameter's coordinate is affine in the value
    /// and a log one's in its logarithm (the middle of [0.1, 10] is 1, the
    /// geometric mean), and the default start is that middle.
    #[test]
    fn the_unit_box_maps_bounds_and_middles_and_inverts() {
        let lin = FitParameter {
            key: "friction.mu_v0".into(),
            lower: 0.2,
            upper: 0.6,
            start: None,
            scale: Scale::Linear,
        };
        let log = FitParameter {
            lower: 0.1,
            upper: 10.0,
            scale: Scale::Log,
            ..lin.clone()
        };
        assert_eq!(lin.u_bounds(), (0.2, 0.6));
        assert_eq!(log.u_bounds(), (0.1f64.ln(), 10f64.ln()));
        for p in [&lin, &log] {
            assert!((p.from_unit(0.0) - p.lower).abs() < 1e-15 * p.upper);
            assert!((p.from_unit(1.0) - p.upper).abs() < 1e-14 * p.upper);
            assert!(p.to_unit(p.lower).abs() < 1e-15);
            assert!((p.to_unit(p.upper) - 1.0).abs() < 1e-15);
            for k in 0..=20 {
                let z = k as f64 / 20.0;
                assert!((p.to_unit(p.from_unit(z)) - z).abs() < 1e-14, "{z}");
            }
        }
        assert!((lin.from_unit(0.25) - 0.3).abs() < 1e-15);
        assert!((lin.start_value() - 0.4).abs() < 1e-15);
        assert!((log.from_unit(0.25) - 10f64.powf(-0.5)).abs() < 1e-15);
        assert!((log.start_value() - 1.0).abs() < 1e-15);
        assert!((log.to_unit(1.0) - 0.5).abs() < 1e-15);
        let given = FitParameter {
            start: Some(0.5),
            ..lin.clone()
        };
        assert_eq!(given.start_value(), 0.5);
        let starts = start_values(&[lin.clone(), given, log]);
        assert_eq!(starts[..2], [0.4, 0.5]);
        assert!((starts[2] - 1.0).abs() < 1e-15, "{starts:?}");
        assert_eq!(lin.short_name(), "mu_v0");
    }

    /// Every part of the `--fit` syntax: spaces, `lin`/`linear`, a start
    /// before or after the scale, an empty item, and each mistake named.
    #[test]
    fn fit_list_syntax_in_full() {
        let v =
            parse_fit_list(" friction.mu_v0 = 0.2 : 0.5 : lin ,, viscosity.mu0=10:1000:150:log,")
                .unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].key, "friction.mu_v0");
        assert_eq!(
            (v[0].lower, v[0].upper, v[0].scale, v[0].start),
            (0.2, 0.5, Scale::Linear, None)
        );
        assert_eq!((v[1].scale, v[1].start), (Scale::Log, Some(150.0)));
        let v = parse_fit_list("a.b=1:2:log:linear").unwrap();
        assert_eq!(v[0].scale, Scale::Linear);
        assert!(parse_fit_list("").unwrap().is_empty());
        let msg = |t: &str| parse_fit_list(t).unwrap_err().to_string();
        assert!(
            msg("a.b").contains("expected KEY=LOWER:UPPER"),
            "{}",
            msg("a.b")
        );
        assert!(msg("a.b=1").contains("two bounds"));
        assert!(msg("a.b=x:2").contains("the lower bound `x` is not a number"));
        assert!(msg("a.b=1:y").contains("the upper bound `y` is not a number"));
        assert!(msg("a.b=1:2:0.5:0.7").contains("at most a scale"));
        assert!(msg("a.b=1:2:cubic").contains("start value (or scale log|linear)"));
        assert!(msg("a.b=1:2:cubic").starts_with("fit `a.b=1:2:cubic`"));
    }

    /// `validate`: no parameters, a key twice, infinite bounds, equal
    /// bounds, a start at each bound (allowed) and just outside.
    #[test]
    fn validate_checks_every_rule_at_its_edge() {
        let sc = Scenario::default();
        let p = |lower: f64, upper: f64, start: Option<f64>| {
            param("friction.mu_v0", lower, upper, start)
        };
        assert!(matches!(
            validate(&[], &sc),
            Err(CalibrateError::NoParameters)
        ));
        let twice = validate(&[p(0.2, 0.5, None), p(0.2, 0.4, None)], &sc)
            .unwrap_err()
            .to_string();
        assert!(twice.contains("given twice"), "{twice}");
        for (lo, hi) in [
            (f64::NEG_INFINITY, 0.5),
            (0.2, f64::INFINITY),
            (f64::NAN, 0.5),
        ] {
            let m = validate(&[p(lo, hi, None)], &sc).unwrap_err().to_string();
            assert!(m.contains("must be finite"), "{m}");
        }
        let m = validate(&[p(0.3, 0.3, None)], &sc).unwrap_err().to_string();
        assert!(m.contains("wrong order"), "{m}");
        assert!(validate(&[p(0.2, 0.5, Some(0.2))], &sc).is_ok());
        assert!(validate(&[p(0.2, 0.5, Some(0.5))], &sc).is_ok());
        for s in [0.2 - 1e-9, 0.5 + 1e-9, f64::NAN] {
            let m = validate(&[p(0.2, 0.5, Some(s))], &sc)
                .unwrap_err()
                .to_string();
            assert!(m.contains("outside the bounds"), "{s}: {m}");
        }
        // with_params sets every value and leaves the rest of the scenario
        let ps = [p(0.2, 0.5, None), param("viscosity.mu0", 10.0, 500.0, None)];
        let sc2 = with_params(&sc, &ps, &[0.25, 123.0]).unwrap();
        assert_eq!((sc2.friction.mu_v0, sc2.viscosity.mu0), (0.25, 123.0));
        assert_eq!(sc2.friction.mu_v1, sc.friction.mu_v1);
    }
}
