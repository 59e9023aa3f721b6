"""Measurements: import with mapping, from arrays, derived quantities,
filter, Magic Formula fit and driven runs, equal to `slushsim measure` and
`slushsim run --drive`."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import slushsim
from slushsim import Measurement, MeasurementError


@pytest.fixture(scope="module")
def synth(tmp_path_factory, slushsim_cli) -> Path:
    p = tmp_path_factory.mktemp("m") / "synth.csv"
    slushsim_cli("measure", "synth", "--out", p)
    return p


SMALL = """t,F_z,F_x,omega_T,omega_dr
0.000,4000,100,44.4,7.0
0.001,4010,110,44.5,7.0
0.002,3990,120,44.6,7.0
0.003,4000,125,44.7,7.0
"""


def test_synthetic_csv_is_the_cli_file(synth: Path):
    assert slushsim.synthetic_csv() == synth.read_text()
    m = slushsim.synthetic_measurement()
    assert m.synthetic and len(m) == 14001
    ch = Measurement.from_csv(synth).channels()
    for k, v in m.channels().items():
        assert np.array_equal(v, ch[k]), k


def test_column_and_unit_mapping_gives_the_si_measurement(tmp_path: Path):
    si = Measurement.from_csv(SMALL)
    mapped = tmp_path / "bench.csv"
    rows = ["time_ms,Fz,Fx,n_wheel,v_drum"]
    for line in SMALL.splitlines()[1:]:
        t, fz, fx, wt, wd = map(float, line.split(","))
        rows.append(f"{t * 1000},{fz / 1000},{fx},{wt * 60 / (2 * math.pi)!r},{wd * 1.9 * 3.6!r}")
    mapped.write_text("\n".join(rows) + "\n")
    m = Measurement.from_csv(
        mapped,
        columns={"t": "time_ms", "F_z": "Fz", "F_x": "Fx", "omega_T": "n_wheel", "V_dr": "v_drum"},
        units={"t": "ms", "F_z": "kN", "omega_T": "rpm", "V_dr": "km/h"},
    )
    assert m.source == str(mapped)
    a, b = m.channels(), si.channels()
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-12, err_msg=k)


def test_arrays_give_the_measurement_the_csv_gives():
    csv = Measurement.from_csv(SMALL).channels()
    table = np.loadtxt(SMALL.splitlines()[1:], delimiter=",")
    m = Measurement.from_arrays(
        t=table[:, 0], F_z=table[:, 1], F_x=table[:, 2], omega_T=table[:, 3], omega_dr=table[:, 4]
    )
    for k, v in m.channels().items():
        assert v.dtype == np.float64 and v.shape == (4,)
        assert np.array_equal(v, csv[k]), k
    v = Measurement.from_arrays(t=[0, 1, 2], F_z=[4000] * 3, F_x=[1, 2, 3], V_T=[13, 13.5, 14], V_dr=[13.3] * 3)
    assert v.channels()["V_T"].tolist() == [13.0, 13.5, 14.0]


@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda s: s.replace("4010", "nan"), ["line 3", "F_z", "not finite"]),
        (lambda s: s.replace("0.002,", "0.001,"), ["line 4", "does not increase", "duplicate"]),
        # the library names the scenario key, the command line adds its flag
        (lambda s: s.replace("F_x", "Fx"), ["missing column `F_x`", "with --column CHANNEL=NAME"]),
        (lambda s: s.replace("120", "abc"), ["line 4", "`abc` is not a number"]),
        (lambda s: s.splitlines()[0] + "\n", ["no data rows"]),
    ],
)
def test_bad_files_raise_measurement_error_with_the_cli_message(tmp_path: Path, slushsim_cli, edit, words):
    p = tmp_path / "bad.csv"
    p.write_text(edit(SMALL))
    cli_message = slushsim_cli.error("measure", "analyze", p, "--out", tmp_path / "o")
    with pytest.raises(MeasurementError) as e:
        Measurement.from_csv(p)
    assert isinstance(e.value, ValueError)
    # the same message, its hint in the keyword argument instead of the flag
    assert str(e.value) == cli_message.replace("--column CHANNEL=NAME", 'columns={"CHANNEL": "NAME"}')
    for w in words:
        assert w in cli_message, cli_message


def test_hints_name_the_keyword_argument_not_a_flag():
    semicolons = SMALL.replace(",", ";")
    # a semicolon file read at commas: the header hint names delimiter=
    with pytest.raises(MeasurementError) as e:
        Measurement.from_csv(semicolons, delimiter=",")
    m = str(e.value)
    assert m.endswith('holds `;`: give delimiter=";"'), m
    assert 'columns={"CHANNEL": "NAME"}' in m, m
    # a decimal comma read with decimal points: decimal_comma=True
    with pytest.raises(MeasurementError) as e:
        Measurement.from_csv(semicolons.replace(";120;", ";1,5;"), decimal_comma=False)
    m = str(e.value)
    assert "`1,5` is not a number (a decimal comma? give decimal_comma=True)" in m, m
    # a comma delimiter cannot have decimal commas: the other delimiters
    with pytest.raises(MeasurementError) as e:
        Measurement.from_csv(SMALL, decimal_comma=True)
    assert str(e.value).endswith('(give delimiter=";" or delimiter="\\t")'), str(e.value)
    # kN read as N: the warnings name units=
    with pytest.warns(slushsim.MeasurementWarning) as got:
        m = Measurement.from_csv(SMALL.replace(",4000,", ",4,").replace(",4010,", ",4,").replace(",3990,", ",4,"))
    assert any(w.endswith('if F_z is in kN, give units={"F_z": "kN"}') for w in m.warnings), m.warnings
    # raised as it is kept, one Python warning per import warning
    assert [str(w.message) for w in got] == m.warnings
    assert issubclass(slushsim.MeasurementWarning, slushsim.SlushsimWarning)
    for text in [*m.warnings, str(e.value)]:
        assert "--" not in text and "[measurement]" not in text, text
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Measurement.from_csv(SMALL).warnings == []


def test_bad_mapping_and_arrays_raise_measurement_error():
    with pytest.raises(MeasurementError, match="unknown channel `Fz`"):
        Measurement.from_csv(SMALL, columns={"Fz": "F_z"})
    with pytest.raises(MeasurementError, match="unit `mph` is not allowed"):
        Measurement.from_csv(SMALL, units={"omega_dr": "mph"})
    ok = dict(t=[0.0, 0.1, 0.2], F_z=[4e3] * 3, F_x=[1.0] * 3, V_T=[13.0] * 3, V_dr=[13.3] * 3)
    for change, words in [
        ({"F_x": [1.0, np.nan, 1.0]}, ["sample 1", "F_x", "not finite"]),
        ({"t": [0.0, 0.2, 0.1]}, ["sample 2", "does not increase"]),
        ({"F_z": [4e3, 0.0, 4e3]}, ["sample 1", "F_z", "> 0"]),
        ({"V_T": [13.0, 13.0]}, ["V_T", "2 samples"]),
        ({"omega_T": [1.0] * 3}, ["omega_T or V_T"]),
        ({"t": [0.0], "F_z": [4e3], "F_x": [1.0], "V_T": [1.0], "V_dr": [1.0]}, ["at least 2 samples"]),
    ]:
        with pytest.raises(MeasurementError) as e:
            Measurement.from_arrays(**{**ok, **change}, name="bench")
        for w in ["bench", *words]:
            assert w in str(e.value), str(e.value)


def test_analyze_equals_measure_analyze(tmp_path: Path, slushsim_cli, synth: Path):
    slushsim_cli("measure", "analyze", synth, "--out", tmp_path / "cli", "--cutoff", "20")
    an = Measurement.from_csv(synth).analyze(cutoff_hz=20.0)
    an.save(tmp_path / "py")
    for f in ["derived.csv", "measurement.json", "longitudinal.tir"]:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert an.summary == json.loads((tmp_path / "cli" / "measurement.json").read_text())
    assert an.summary["magic_formula"]["warnings"] == []
    assert an.summary["peak_force_coefficient"] == pytest.approx(0.30, abs=0.01)
    assert set(an.raw) == {"t", "F_z", "F_x", "R_dyn", "V_dr", "V_T", "S_x", "mu_x", "F_n"}
    assert an.filtered is not None and an.filtered["mu_x"].shape == (14001,)
    # the low-pass takes the noise out: the filtered mu_x is smoother
    assert np.std(np.diff(an.filtered["mu_x"])) < 0.1 * np.std(np.diff(an.raw["mu_x"]))
    assert Measurement.from_csv(synth).analyze().filtered is None
    df = an.to_pandas()
    assert list(df.columns) == (tmp_path / "cli" / "derived.csv").read_text().splitlines()[1].split(",")
    with pytest.raises(MeasurementError, match="print_area"):
        Measurement.from_csv(synth).analyze(print_area=0.0)


def test_fit_equals_measure_fit(tmp_path: Path, slushsim_cli, synth: Path):
    slushsim_cli("measure", "fit", synth, "--cutoff", "20", "--out", tmp_path / "cli")
    f = Measurement.from_csv(synth).fit(cutoff_hz=20.0, out=tmp_path / "py")
    for name in ["fit.json", "longitudinal.tir"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert f["tir"] == (tmp_path / "cli" / "longitudinal.tir").read_text()
    f.pop("tir")
    assert f == json.loads((tmp_path / "cli" / "fit.json").read_text())
    # the synthetic test's truth: B = 14, C = 1.65, D = 0.30
    c = f["coefficients"]
    assert c["b"] == pytest.approx(14.0, rel=0.05) and c["d"] == pytest.approx(0.30, rel=0.02)


def test_fit_magic_formula_recovers_exact_coefficients():
    s = np.linspace(0.0, 0.3, 200)
    b, c, d, e = 12.0, 1.6, 0.35, 0.1
    bs = b * s
    mu = d * np.sin(c * np.arctan(bs - e * (bs - np.arctan(bs))))
    f = slushsim.fit_magic_formula(s, mu)
    got = f["coefficients"]
    for k, v in {"b": b, "c": c, "d": d, "e": e}.items():
        assert got[k] == pytest.approx(v, rel=1e-6), k
    assert f["rms"] < 1e-9
    with pytest.raises(MeasurementError, match="at least"):
        slushsim.fit_magic_formula([0.1], [0.2])
    with pytest.raises(MeasurementError, match="slip has 2 points, mu has 1"):
        slushsim.fit_magic_formula([0.1, 0.2], [0.2])


def test_a_driven_run_equals_run_drive(tmp_path: Path, slushsim_cli, synth: Path):
    slushsim_cli("run", "--drive", synth, "--cutoff", "20", "--out", tmp_path / "cli", "-q", "--no-figures")
    r = slushsim.run(drive=synth, cutoff_hz=20.0)
    r.save(tmp_path / "py", figures=False)
    cli_csv = (tmp_path / "cli" / "timeseries.csv").read_bytes()
    assert (tmp_path / "py" / "timeseries.csv").read_bytes() == cli_csv
    cli_sum = json.loads((tmp_path / "cli" / "summary.json").read_text())
    py_sum = r.summary
    for s in (cli_sum, py_sum):
        s.pop("solve_wall_s")
    assert py_sum == cli_sum
    assert "mu_x_measured" in r.columns and r["mu_x_measured"].shape == (len(r),)
    # a Measurement object drives the same run
    m = Measurement.from_csv(synth)
    r2 = slushsim.run(drive=m, cutoff_hz=20.0)
    assert r2.to_csv().encode() == cli_csv
    assert r2.summary["measurement"] == cli_sum["measurement"]


def test_a_scenario_measurement_is_read_relative_to_the_scenario_file(tmp_path: Path, slushsim_cli, synth: Path):
    d = tmp_path / "case"
    d.mkdir()
    (d / "test.csv").write_text(synth.read_text())
    (d / "s.toml").write_text('[measurement]\nfile = "test.csv"\ncutoff_hz = 20.0\n')
    slushsim_cli("run", d / "s.toml", "--out", tmp_path / "cli", "-q", "--no-figures")
    r = slushsim.run(slushsim.Scenario.from_toml(d / "s.toml"))
    assert r.to_csv() == (tmp_path / "cli" / "timeseries.csv").read_text()
    bad = slushsim.reference_scenario()
    bad["measurement"] = {"file": str(tmp_path / "missing.csv")}
    with pytest.raises(MeasurementError, match="missing.csv"):
        slushsim.run(bad)
