"""Scenes: the axis syntax, file + flag overrides, and every bad-input case of issue 2 §7."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sprag_atlas.errors import InputError
from sprag_atlas.scenes import (
    DEFAULTS,
    PARAMETERS,
    Scene,
    build_scene,
    check_point,
    load_scene,
    parse_values,
    scene_from_toml,
)

SWEEPS = Path(__file__).resolve().parents[1] / "sweeps"


def write(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ----------------------------------------------------------------- the axis syntax
def test_number_is_scalar():
    values, scalar = parse_values("eps", "0.25")
    assert scalar and values.tolist() == [0.25]


def test_list():
    values, scalar = parse_values("eps", "1, -2,3.5")
    assert not scalar and values.tolist() == [1.0, -2.0, 3.5]


def test_trailing_comma_makes_a_one_point_list():
    values, scalar = parse_values("beta", "-1,")
    assert not scalar and values.tolist() == [-1.0]


def test_inclusive_range_is_linspace():
    values, scalar = parse_values("eps", "-3:1:5")
    assert not scalar
    assert values.tolist() == [-3.0, -2.0, -1.0, 0.0, 1.0]  # both ends included


def test_log_range():
    values, _ = parse_values("sigma", "log:0.01:100:5")
    np.testing.assert_allclose(values, [0.01, 0.1, 1.0, 10.0, 100.0], rtol=1e-14)


def test_native_toml_values_and_strings_agree(tmp_path):
    text = """
model = "1d"
[axes]
eps = "0:1:3"
sigma = [0.1, 0.2]
[fixed]
beta = -1
"""
    a = load_scene(write(tmp_path, text))
    b = build_scene(model="1d", eps="0:1:3", sigma="0.1,0.2", beta="-1")
    assert a.dims == b.dims == ("eps", "sigma")
    for name in a.dims:
        assert np.array_equal(a.axes[name], b.axes[name])
    assert a.fixed == b.fixed


def test_number_under_axes_is_a_one_point_axis(tmp_path):
    s = load_scene(write(tmp_path, "model='1d'\n[axes]\neps = 0.5\nsigma = '0.1,1'\n"))
    assert s.dims == ("eps", "sigma") and s.shape == (1, 2)


# ---------------------------------------------------------------- defaults, order
def test_defaults_when_flags_alone():
    s = build_scene(model="2d", sigma="0.1,1", eps="0:1:3")
    # documented fixed order eps|theta, mu0, sigma, beta, gamma
    assert s.dims == ("eps", "sigma")
    assert s.fixed == {"mu0": DEFAULTS["mu0"], "beta": DEFAULTS["beta"], "gamma": DEFAULTS["gamma"]}
    assert DEFAULTS["mu0"] == 0.7  # the paper's example throughout Figs. 5-12
    assert s.outputs == ("regime", "stability", "growth_rate", "frequency", "normal_force_ratio")


def test_default_model_is_1d_and_static_has_no_sigma():
    assert build_scene(eps="0:1:3").model == "1d"
    s = build_scene(model="static", theta="10:80:8")
    assert s.fixed == {"mu0": 0.7}
    assert s.outputs == ("regime", "stability", "normal_force_ratio")


def test_file_order_is_kept_and_new_axes_go_after(tmp_path):
    p = write(
        tmp_path,
        "model='1d'\n[axes]\nsigma='0.1,1'\neps='0:1:3'\n[fixed]\nmu0=0.5\n",
    )
    s = build_scene(p, beta="-1,0", mu0="0.6,0.7")
    assert s.dims == ("sigma", "eps", "mu0", "beta")


def test_flags_override_the_file(tmp_path):
    p = write(
        tmp_path,
        "name='x'\nmodel='1d'\noutputs=['regime']\n[axes]\neps='0:1:3'\nsigma='0.1,1'\n[fixed]\nbeta=-1\n",
    )
    s = build_scene(p, sigma="0.5", beta="-2,-1", outputs="growth_rate")
    assert s.dims == ("eps", "beta")  # sigma became fixed, beta an axis
    assert s.fixed["sigma"] == 0.5
    assert s.axes["beta"].tolist() == [-2.0, -1.0]
    assert s.outputs == ("growth_rate",)
    assert s.name == "x"


def test_theta_flag_replaces_the_files_eps(tmp_path):
    p = write(tmp_path, "model='1d'\n[axes]\neps='0:1:3'\nsigma='0.1,1'\n")
    s = build_scene(p, theta="10,20")
    assert "eps" not in s.axes and s.axes["theta"].tolist() == [10.0, 20.0]
    assert s.geometry == "theta"


def test_model_flag_overrides(tmp_path):
    p = write(tmp_path, "model='1d'\n[axes]\neps='0:1:3'\n")
    assert build_scene(p, model="2d").fixed["gamma"] == 1.0


def test_outputs_are_canonical_and_deduplicated():
    s = build_scene(eps="0:1:3", outputs="normal_force_ratio,regime,regime")
    assert s.outputs == ("regime", "normal_force_ratio")


def test_to_toml_round_trip():
    s = build_scene(
        model="2d", eps="-3:1:7", sigma="log:0.01:10:5", gamma=[0.4, 1.0], beta=-0.25,
        outputs="regime,eigenvalues", title="t", name="n",
    )
    r = scene_from_toml(s.to_toml())
    assert isinstance(r, Scene)
    assert (r.model, r.dims, r.fixed, r.outputs, r.title, r.name) == (
        s.model, s.dims, s.fixed, s.outputs, s.title, s.name,
    )
    for name in s.dims:
        assert np.array_equal(r.axes[name], s.axes[name])  # bit for bit
    assert 'sigma = "log:0.01:10:5"' in s.to_toml()  # ranges stay short


def test_axes_are_read_only():
    s = build_scene(eps="0:1:3")
    with pytest.raises(ValueError):
        s.axes["eps"][0] = 5.0


@pytest.mark.parametrize("path", sorted(SWEEPS.glob("example_*.toml")), ids=lambda p: p.name)
def test_example_scenes_load(path):
    s = load_scene(path)
    assert s.n_points > 0 and s.title


# ------------------------------------------------------------------- bad input §7
BAD_FLAGS = [
    # (overrides, field, words in the message)
    (dict(eps="0:1:3", sigma="0"), "sigma", "must be > 0, got 0"),
    (dict(eps="0:1:3", sigma="-1"), "sigma", "must be > 0, got -1"),
    (dict(eps="0:1:3", sigma="1,-0.5"), "sigma", "must be > 0, got -0.5"),
    (dict(model="2d", eps="0:1:3", gamma="0"), "gamma", "must be > 0"),
    (dict(model="2d", eps="0:1:3", gamma="-2"), "gamma", "must be > 0"),
    (dict(eps="0:1:3", mu0="0"), "mu0", "must be > 0"),
    (dict(eps="0:1:3", mu0="-0.7"), "mu0", "must be > 0"),
    (dict(eps="nan,1"), "eps", "finite"),
    (dict(eps="0:1:3", beta="inf"), "beta", "finite"),
    (dict(eps="0:1:3", sigma="-inf"), "sigma", "finite"),
    (dict(eps="0:inf:3"), "eps", "finite"),
    # numpy arrays are checked whole, and the first bad value is named
    (dict(eps="0:1:3", sigma=np.array([1.0, 0.5, -0.25, -3.0])), "sigma", "must be > 0, got -0.25"),
    (dict(eps=np.array([0.0, np.nan])), "eps", "finite"),
    (dict(theta=np.array([10, 20, 180])), "theta", "(0, 180)"),
    (dict(eps=np.array([], dtype=float)), "eps", "empty list"),
    (dict(eps=np.array([True, False])), "eps", "must be numbers"),
    (dict(theta="0:90:3"), "theta", "(0, 180)"),
    (dict(theta="10,180"), "theta", "(0, 180)"),
    (dict(theta="-5,10"), "theta", "(0, 180)"),
    (dict(eps="0:1:3", theta="10,20"), "eps", "not both"),
    (dict(eps=""), "eps", "empty value"),
    (dict(eps="0:1:0"), "eps", "empty range"),
    (dict(eps="0:1:-3"), "eps", "empty range"),
    (dict(eps="0:1"), "eps", "malformed range"),
    (dict(eps="0:1:3:4"), "eps", "malformed range"),
    (dict(eps="0::3"), "eps", "malformed range"),
    (dict(eps="0:1:2.5"), "eps", "not an integer"),
    (dict(eps="a:b:3"), "eps", "cannot read 'a'"),
    (dict(eps="1,,2"), "eps", "malformed list"),
    (dict(eps="1,x"), "eps", "cannot read 'x'"),
    (dict(eps="abc"), "eps", "cannot read 'abc'"),
    (dict(eps="0:1:1"), "eps", "start == stop"),
    (dict(sigma="log:0:1:3", eps="0"), "sigma", "log range ends must be > 0"),
    (dict(sigma="log:1:2", eps="0"), "sigma", "log:start:stop:num"),
    (dict(eps="0:1:3", outputs="regime,foo"), "outputs", "unknown output 'foo'; allowed: regime"),
    (dict(eps="0:1:3", outputs=""), "outputs", "no outputs"),
    (dict(model="static", eps="0:1:3", outputs="growth_rate"), "outputs", "static model gives no"),
    (dict(model="1d", eps="0:1:3", gamma="1"), "gamma", "the 1d model has no contact stiffness"),
    (dict(model="static", eps="0:1:3", sigma="1"), "sigma", "static model has no"),
    (dict(model="3d", eps="0:1:3"), "model", "unknown model '3d'; allowed: static, 1d, 2d"),
    (dict(sigma="0.1,1"), "eps", "geometry is missing"),
    (dict(eps="0.5", sigma="0.3"), "axes", "nothing is swept"),
]


@pytest.mark.parametrize("overrides,field,words", BAD_FLAGS)
def test_bad_flags(overrides, field, words):
    with pytest.raises(InputError) as info:
        build_scene(**overrides)
    assert info.value.field == field
    assert words in info.value.message
    assert str(info.value).startswith(f"{field}: ")
    assert "\n" not in str(info.value)


def test_unknown_parameter_override():
    with pytest.raises(InputError) as info:
        build_scene(eps="0:1:3", foo="1")
    assert info.value.field == "foo"


BAD_FILES = [
    ("model='1d'\n[axes]\nfoo='1,2'\n", "axes",
     "unknown axis 'foo'; allowed: eps, theta, mu0, sigma, beta, gamma"),
    ("model='1d'\n[axes]\neps='0:1:3'\n[fixed]\nbar=1\n", "fixed", "unknown parameter 'bar'"),
    ("model='1d'\nspeed=3\n[axes]\neps='0:1:3'\n", "scene", "unknown key 'speed'"),
    ("model='1d'\n[axes]\neps='0:1:3'\ntheta='10,20'\n", "eps", "not both"),
    ("model='1d'\n[axes]\neps='0:1:3'\n[fixed]\ntheta=20\n", "eps", "not both"),
    ("model='1d'\n[axes]\neps='0:1:3'\n[fixed]\nsigma=[1,2]\n", "sigma", "one number"),
    ("model='1d'\n[axes]\neps='0:1:3'\n[fixed]\nsigma='0.1:1:3'\n", "sigma", "one number"),
    ("model='1d'\n[axes]\neps='0:1:3'\nsigma=0.3\n[fixed]\nsigma=0.3\n", "sigma", "both as an axis"),
    ("model='1d'\n[axes]\neps=[]\n", "eps", "empty list"),
    ("model='1d'\n[axes]\neps=['a']\n", "eps", "must be numbers"),
    ("model='1d'\n[axes]\neps=true\n", "eps", "expected"),
    ("model=1\n[axes]\neps='0:1:3'\n", "model", "must be a string"),
    ("model='1d'\naxes=3\n", "axes", "must be a table"),
    ("model='1d'\n[axes]\neps='0:1:3'\nsigma=-2\n", "sigma", "must be > 0, got -2"),
    ("model='1d'\n[axes]\neps='0:1:3'\ngamma=1\n", "gamma", "no contact stiffness"),
    ("model='1d'\noutputs=['x']\n[axes]\neps='0:1:3'\n", "outputs", "unknown output 'x'"),
    ("model = \n", "scene", "not valid TOML"),
    ("[axes\neps=1", "scene", "not valid TOML"),
]


@pytest.mark.parametrize("text,field,words", BAD_FILES)
def test_bad_files(tmp_path, text, field, words):
    with pytest.raises(InputError) as info:
        load_scene(write(tmp_path, text))
    assert info.value.field == field
    assert words in info.value.message


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(InputError) as info:
        load_scene(tmp_path / "nope.toml")
    assert info.value.field == "scene" and "no such file" in info.value.message
    with pytest.raises(InputError) as info:
        load_scene(tmp_path)  # a directory
    assert info.value.field == "scene"
    p = tmp_path / "binary.toml"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputError) as info:
        load_scene(p)
    assert info.value.field == "scene"


# ------------------------------------------------------------------------- points
def test_check_point_fills_defaults():
    assert check_point("2d", {"eps": "0.5"}) == {
        "eps": 0.5, "mu0": 0.7, "sigma": 0.3, "beta": 0.0, "gamma": 1.0,
    }
    assert check_point("static", {"theta": 30.0}) == {"theta": 30.0, "mu0": 0.7}


@pytest.mark.parametrize(
    "model,params,field",
    [
        ("1d", {"eps": "0:1:3"}, "eps"),
        ("1d", {"eps": 0.5, "theta": 20}, "eps"),
        ("1d", {}, "eps"),
        ("1d", {"eps": 0.5, "gamma": 1}, "gamma"),
        ("1d", {"eps": 0.5, "sigma": -1}, "sigma"),
        ("1d", {"theta": 180}, "theta"),
        ("1d", {"eps": math.nan}, "eps"),
        ("4d", {"eps": 0.5}, "model"),
    ],
)
def test_check_point_rejects(model, params, field):
    with pytest.raises(InputError) as info:
        check_point(model, params)
    assert info.value.field == field


def test_parameters_order_is_documented():
    assert PARAMETERS == ("eps", "theta", "mu0", "sigma", "beta", "gamma")


def test_geometry_flag_takes_the_place_of_the_files_geometry_axis(tmp_path):
    p = write(tmp_path, "model='1d'\n[axes]\neps='0:1:3'\nsigma='0.1,1'\nbeta='-1,0'\n")
    assert build_scene(p, eps="0:2:5", beta=-1.0).dims == ("eps", "sigma")
    assert build_scene(p, theta="10,20").dims == ("theta", "sigma", "beta")


# ------------------------------------------- issue 10 §4 and §6: sizes and extreme text
@pytest.fixture
def no_axis_built(monkeypatch):
    """Fail the test if any range is materialised (np.linspace / np.logspace)."""

    def refuse(*args, **kwargs):
        raise AssertionError("an axis was built before the grid's size was checked")

    monkeypatch.setattr(np, "linspace", refuse)
    monkeypatch.setattr(np, "logspace", refuse)


def test_n_points_is_an_exact_integer():
    # 10^7 x 10^7 x 10^7 overflowed int64 before (3875820019684212736); axes as
    # zero-memory views, since only their lengths matter here
    axis = np.broadcast_to(np.float64(0.0), (10**7,))
    scene = Scene(model="1d", axes={"eps": axis, "sigma": axis, "beta": axis},
                  fixed={"mu0": 0.7}, outputs=("regime",))
    assert scene.n_points == 10**21 and type(scene.n_points) is int


def test_a_huge_range_is_refused_before_it_is_built(no_axis_built):
    # before: np.linspace(0, 1, 10**12) tried to allocate 7.3 TiB
    with pytest.raises(InputError) as exc:
        build_scene(model="1d", eps="0:1:1000000000000")
    assert exc.value.field == "max_points"
    msg = exc.value.message
    assert "the grid has 1000000000000 points (eps 1000000000000)" in msg
    assert "more than --max-points 2000000000" in msg and "pass --max-points 1000000000000" in msg
    assert "\n" not in msg


def test_the_grid_product_is_checked_before_any_axis_is_built(no_axis_built):
    # before: three 10^4-point axes were built and a 10^12-point scene returned
    with pytest.raises(InputError) as exc:
        build_scene(model="1d", eps="0:1:10000", sigma="log:0.1:1:10000", beta="0:1:10000")
    assert exc.value.field == "max_points"
    assert "the grid has 1000000000000 points (eps 10000 x sigma 10000 x beta 10000)" in exc.value.message


def test_a_grid_beyond_int64_cannot_be_allowed(no_axis_built):
    with pytest.raises(InputError) as exc:
        build_scene(model="1d", eps="0:1:10000000", sigma="1:2:10000000", beta="0:1:10000000",
                    max_points=None)
    assert exc.value.field == "max_points"
    assert "1000000000000000000000 points" in exc.value.message
    assert "no --max-points can run it" in exc.value.message
    with pytest.raises(InputError, match="no --max-points can run it"):
        parse_values("eps", "0:1:99999999999999999999999")


def test_max_points_is_a_limit_that_can_be_raised_or_lifted():
    flags = dict(model="1d", eps="0:1:3", sigma="1,2")
    assert build_scene(**flags, max_points=6).n_points == 6
    with pytest.raises(InputError, match=r"the grid has 6 points \(eps 3 x sigma 2\), more than "
                                         r"--max-points 5; pass --max-points 6 to run it \(under 1 s, 162 B of output\)"):
        build_scene(**flags, max_points=5)
    assert build_scene(**flags, max_points=None).n_points == 6
    for bad in (0, -1, 2.5, True, "10"):
        with pytest.raises(InputError) as exc:
            build_scene(**flags, max_points=bad)
        assert exc.value.field == "max_points"


def test_a_scene_file_past_max_points_is_refused(tmp_path, no_axis_built):
    path = write(tmp_path, 'model = "1d"\n[axes]\neps = "-3:1:100000"\nsigma = "log:0.01:10:100000"\n')
    for load in (load_scene, build_scene):
        with pytest.raises(InputError) as exc:
            load(path)
        assert exc.value.field == "max_points"
        assert "10000000000 points (eps 100000 x sigma 100000)" in exc.value.message
    with pytest.raises(InputError, match="max_points"):
        scene_from_toml(path.read_text())


def test_a_range_under_fixed_is_not_built_to_be_refused(tmp_path, no_axis_built):
    path = write(tmp_path, '[axes]\neps = "0,1"\n[fixed]\nsigma = "0:1:1000000000000"\n')
    with pytest.raises(InputError, match="a fixed value must be one number"):
        load_scene(path)


def test_a_point_refuses_a_huge_range_without_building_it(no_axis_built):
    with pytest.raises(InputError, match="a point takes one number"):
        check_point("1d", {"eps": "0:1:1000000000000"})


def test_an_overflowing_span_gives_finite_exact_values():
    # before: four RuntimeWarnings and [nan, nan, nan, nan, 1e308]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        values, scalar = parse_values("eps", "-1e308:1e308:5")
        top, _ = parse_values("eps", "-1.7976931348623157e308:1.7976931348623157e308:3")
    assert values.tolist() == [-1e308, -5e307, 0.0, 5e307, 1e308] and not scalar
    assert top.tolist() == [-1.7976931348623157e308, 0.0, 1.7976931348623157e308]


def test_an_overflowing_log_range_is_one_error():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as exc:
            parse_values("sigma", "log:1:1.7976931348623157e308:3")
    assert exc.value.field == "sigma" and "overflows float64" in exc.value.message


@pytest.mark.parametrize("text", ["inf", "-inf", "nan", "1e400", "0:1e400:3", "1,nan,2",
                                  "log:nan:1:3", "-1e309:0:4"])
def test_non_finite_numbers_are_refused_in_parsing(text):
    with pytest.raises(InputError) as exc:
        parse_values("beta", text)
    assert exc.value.field == "beta" and "finite" in exc.value.message
    assert "nan" not in exc.value.message.replace("'nan'", "").replace("nan,", "")


@pytest.mark.parametrize("value", [math.inf, math.nan, [1.0, math.inf], 10**400, np.float32("inf"),
                                   np.array([1.0, np.inf])])
def test_non_finite_numbers_are_refused_from_python_and_toml(value):
    with pytest.raises(InputError) as exc:
        parse_values("beta", value)
    assert exc.value.field == "beta" and "finite" in exc.value.message


def test_non_finite_toml_floats_are_refused(tmp_path):
    path = write(tmp_path, '[axes]\neps = [0.0, inf]\n')
    with pytest.raises(InputError) as exc:
        load_scene(path)
    assert exc.value.field == "eps" and "finite" in exc.value.message


@pytest.mark.parametrize("text, words", [
    ("0:1:0", "must be >= 1, got '0'"),
    ("0:1:-3", "must be >= 1, got '-3'"),
    ("0:1:1e3", "'1e3' is not an integer"),
    ("0:1:" + "9" * 5000, "is not an integer"),  # beyond Python's int-from-text limit
    ("0:1:99999999999999999999999", "no --max-points can run it"),
    ("0:1:1001", "more than max_points 1000; pass --max-points 1001"),
])
def test_bad_counts_are_one_line(text, words):
    with pytest.raises(InputError) as exc:
        parse_values("eps", text, max_points=1000)
    assert words in exc.value.message and "\n" not in exc.value.message
    assert len(exc.value.message) < 200


def test_a_huge_list_parses_and_is_counted():
    text = ",".join(["0.5"] * 200_000)
    values, _ = parse_values("eps", text)
    assert values.size == 200_000
    with pytest.raises(InputError) as exc:
        parse_values("eps", text, max_points=1000)
    assert "the eps axis has 200000 points, more than max_points 1000" in exc.value.message
    with pytest.raises(InputError) as exc:
        parse_values("eps", text + ",x")
    assert len(exc.value.message) < 200  # the value is quoted cut short


# Any text either parses to finite values within the range's ends, or is refused with
# a one-line InputError naming the field: never a warning, never another exception.
_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10**30, max_value=10**30).map(str),
    st.sampled_from(["1e308", "-1e308", "1.7976931348623157e308", "5e-324", "1e-320", "0", "-0",
                     "1e400", "inf", "nan", "1_000", "0x10", "", " ", "1e3", "+2", "--1"]),
)
_COUNTS = st.one_of(st.integers(min_value=-5, max_value=60).map(str),
                    st.sampled_from(["0", "1e3", "2.5", "99999999999999999999999", "10**3", ""]))
_TEXTS = st.one_of(
    st.text(max_size=30),
    st.text(alphabet="0123456789.,:-+eElog infa", max_size=30),
    _NUMBERS,
    st.lists(_NUMBERS, min_size=1, max_size=6).map(",".join),
    st.tuples(_NUMBERS, _NUMBERS, _COUNTS).map(":".join),
    st.tuples(_NUMBERS, _NUMBERS, _COUNTS).map(lambda t: "log:" + ":".join(t)),
)


@settings(max_examples=600, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(_TEXTS)
def test_any_axis_text_parses_to_finite_values_or_one_error(text):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            values, scalar = parse_values("eps", text, max_points=100)
        except InputError as exc:
            assert exc.field in ("eps", "max_points")
            assert exc.message and "\n" not in exc.message and len(exc.message) < 300
            return
    assert values.dtype == np.float64 and 1 <= values.size <= 100
    assert np.isfinite(values).all()
    if ":" in text:
        lo, hi = sorted(float(p) for p in text.split(":")[-3:-1])
        if text.strip().lower().startswith("log"):
            # logspace is 10**linspace(log10 ...): a few ulps off, more for subnormal ends
            slack = 1e-12 if lo > 1e-300 else 0.5
            assert (values > 0).all()
            assert lo * (1 - slack) <= values.min() and values.max() <= hi * (1 + slack)
        else:
            assert values[0] == float(text.split(":")[0]) and lo <= values.min()
            assert values.max() <= hi
    assert scalar == (":" not in text and "," not in text)


# ------------------------------------------------------------- one format, two kinds
def test_a_simulation_scene_is_a_scene_of_kind_simulation(tmp_path):
    from sprag_atlas.scenes import load_simulation_scene

    root = Path(__file__).resolve().parents[1] / "sweeps"
    # the paper's run scenes say their kind; sweep refuses them naming the command that runs them
    with pytest.raises(InputError) as err:
        build_scene(root / "fig15.toml")
    assert err.value.field == "scene" and "sprag-atlas simulate" in err.value.message
    # and simulate refuses an atlas scene that says its kind
    atlas = tmp_path / "atlas.toml"
    atlas.write_text('kind = "atlas"\nmodel = "1d"\n[axes]\neps = "0:1:3"\n')
    with pytest.raises(InputError) as err:
        load_simulation_scene(atlas)
    assert err.value.field == "scene" and "sprag-atlas sweep" in err.value.message
    # a key of the other kind is named as such
    atlas.write_text('model = "1d"\n[axes]\neps = "0:1:3"\n[law]\nalpha = 3.0\n')
    with pytest.raises(InputError) as err:
        build_scene(atlas)
    assert "'law' belongs in a simulation scene" in err.value.message
    for bad, field in (('kind = "movie"\n', "kind"), ('kind = "simulation"\noutputs = ["regime"]\n', "scene")):
        atlas.write_text(bad + '[fixed]\neps = 0.5\n')
        with pytest.raises(InputError) as err:
            load_simulation_scene(atlas)
        assert err.value.field == field
    # the shared tables are checked by the same code: the same message for the same mistake
    for text in ('[axes]\neps = "0:1:3"\n[fixed]\nbogus = 1\n', '[axes]\neps = "0:1:3"\nfixed = 3\n'):
        atlas.write_text(text)
        with pytest.raises(InputError) as atlas_err:
            build_scene(atlas)
        with pytest.raises(InputError) as run_err:
            load_simulation_scene(atlas)
        assert (atlas_err.value.field, atlas_err.value.message) == (run_err.value.field, run_err.value.message)
