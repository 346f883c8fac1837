"""Scenes: the axis syntax, file + flag overrides, and every bad-input case of issue 2 §7."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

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
    assert s.outputs == ("regime", "growth_rate", "frequency", "normal_force_ratio")


def test_default_model_is_1d_and_static_has_no_sigma():
    assert build_scene(eps="0:1:3").model == "1d"
    s = build_scene(model="static", theta="10:80:8")
    assert s.fixed == {"mu0": 0.7}
    assert s.outputs == ("regime", "normal_force_ratio")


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
