"""Saved and loaded states: every class round-trips, saving writes only what loading accepts,
and a loaded state is held to the bounds of a fitted one.

Three promises, for every class :func:`asm.save` supports:

- a fitted object saved and loaded answers exactly as before (predictions, rollouts);
- a hyper-parameter set to NaN, infinity or another value the loader refuses after ``fit`` is
  refused by :func:`asm.save` with a ``ValueError`` naming it, and nothing is written (a file
  already at the target is kept);
- an archive edited to hold values no fit produces (a mixture mean of 1e300, a DMP goal of
  1e307, a kernel radius or distance scale fit would not compute) is refused on loading with
  a :class:`~asm.persistence.FileFormatError` naming the file and the field, instead of
  loading and predicting NaN later.
"""

from __future__ import annotations

import shutil
import warnings

import numpy as np
import pytest
from _recordings import rewrite_archive

from asm import persistence
from asm.baselines import NearestDemoRegressor, StoredProfileRegressor
from asm.checks import MAGNITUDE_MAX, WEIGHT_MAX
from asm.data import Demonstration, DemonstrationLibrary
from asm.dmp import DMP, VALUE_MAX, CartesianDMP
from asm.generalization import MovementGeneralizer
from asm.hmm_gmr import HMMGMRRegressor
from asm.ilc import IterativeOffsetLearner
from asm.interpolated_gmr import InterpolatedGMRRegressor
from asm.lwr_rbf import LWRRBFRegressor
from asm.persistence import FileFormatError
from asm.skill import Skill
from asm.synthetic import make_insertion_like_library

DEPTHS = [0.16, 0.12, 0.08]


def _quiet(call):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return call()


@pytest.fixture(scope="module")
def table():
    X, y, _ = make_insertion_like_library(DEPTHS, n_samples=40)
    return X, y


def _cartesian_dmps():
    t = np.linspace(0.0, 1.0, 60)
    out = []
    for h in DEPTHS:
        half = 0.5 * (0.3 + h) * t
        pose = np.column_stack(
            [h * t, np.sin(t), 0 * t + h, np.cos(half), np.sin(half), 0 * t, 0 * t]
        )
        out.append(CartesianDMP(n_basis=8).fit(t, pose))
    return out


@pytest.fixture(scope="module")
def objects(table):
    """One fitted object of every class that asm.save supports."""
    X, y = table
    t = np.linspace(0.0, 1.0, 60)
    dmps = [DMP(n_basis=8).fit(t, np.column_stack([h * t**2, np.sin(t) + h])) for h in DEPTHS]
    lwr = LWRRBFRegressor(n_basis=10).fit(X, y)
    rng = np.random.default_rng(3)
    demos = [
        Demonstration(t, np.column_stack([t, h * t]), rng.normal(size=(60, 6)), params={"d": h})
        for h in DEPTHS
    ]
    ilc = IterativeOffsetLearner(n_basis=10, n_dims=2)
    ilc.update(np.linspace(0.0, 1.0, 30), np.ones((30, 2)) * 0.01)
    return {
        "lwr": lwr,
        "lwr-profile": LWRRBFRegressor(n_basis=10, solver="profile").fit(X, y),
        "nearest": NearestDemoRegressor(param_scale=0.5).fit(X, y),
        "stored": StoredProfileRegressor(n_grid=21).fit(X, y),
        "hmm-gmr": _quiet(
            lambda: HMMGMRRegressor(n_states=3, n_iter=8, random_state=0).fit(X[:, -1:], y)
        ),
        "interp-gmr": _quiet(
            lambda: InterpolatedGMRRegressor(n_states=3, n_iter=8, random_state=0).fit(X, y)
        ),
        "dmp": dmps[0],
        "cartesian-dmp": _cartesian_dmps()[0],
        "generalizer": MovementGeneralizer().fit(dmps, DEPTHS),
        "cartesian-generalizer": MovementGeneralizer().fit(_cartesian_dmps(), DEPTHS),
        "skill": Skill(dmps[1], lwr, [0.12]),
        "demonstration": demos[0],
        "library": DemonstrationLibrary(demos),
        "ilc": ilc,
    }


def _answers(obj, X):
    """What an object answers, as arrays to compare exactly."""
    if isinstance(obj, HMMGMRRegressor):
        mean, std = obj.predict(X[:, -1:], return_std=True)
        return [mean, std]
    if hasattr(obj, "predict"):
        return [obj.predict(X)]
    if isinstance(obj, DMP | CartesianDMP):
        return list(obj.rollout())
    if isinstance(obj, MovementGeneralizer):
        g = obj.generalize([0.1])
        return [obj.predict_vector([0.1]), g.start_, *g.rollout()]
    if isinstance(obj, Skill):
        return [obj.expected_wrench(np.linspace(0.0, 1.0, 11)), *obj.dmp.rollout()]
    if isinstance(obj, Demonstration):
        return [obj.t, obj.motion, obj.wrench, obj.param_vector()]
    if isinstance(obj, DemonstrationLibrary):
        return [*obj.to_table(), obj.params_array()]
    if isinstance(obj, IterativeOffsetLearner):
        return [obj.weights_, obj(np.linspace(0.0, 1.0, 7))]
    raise AssertionError(type(obj))


OBJECTS = [
    "lwr",
    "lwr-profile",
    "nearest",
    "stored",
    "hmm-gmr",
    "interp-gmr",
    "dmp",
    "cartesian-dmp",
    "generalizer",
    "cartesian-generalizer",
    "skill",
    "demonstration",
    "library",
    "ilc",
]


@pytest.mark.parametrize("name", OBJECTS)
def test_every_saved_class_round_trips_exactly(objects, table, tmp_path, name):
    X, _ = table
    obj = objects[name]
    path = tmp_path / f"{name}.npz"
    persistence.save(obj, path)
    back = persistence.load(path)
    assert type(back) is type(obj)
    for a, b in zip(_answers(obj, X), _answers(back, X), strict=True):
        np.testing.assert_array_equal(b, a)
    persistence.save(back, tmp_path / "again.npz")  # what was loaded saves again, the same
    assert (tmp_path / "again.npz").read_bytes() == path.read_bytes()


# ------------------------------------------------------------------ saving never writes
# what loading refuses

BAD_AFTER_FIT = [
    ("lwr", "alpha_x", np.inf),
    ("lwr", "alpha_x", np.nan),
    ("lwr", "rcond", np.inf),
    ("lwr", "overlap", np.nan),
    ("lwr", "gap_ridge", np.inf),
    ("lwr", "bandwidth", np.inf),
    ("lwr", "bandwidth", 0.5),  # finite, but not the radius the model was fitted with
    ("lwr", "n_basis", 20),  # the weights were fitted for 10 basis functions
    ("nearest", "param_scale", np.nan),
    ("nearest", "param_scale", 2.0),
    ("stored", "n_grid", 0),
    ("hmm-gmr", "tol", np.inf),
    ("hmm-gmr", "tol", np.nan),
    ("hmm-gmr", "reg_covar", np.inf),
    ("hmm-gmr", "reg_covar", 5.0),
    ("hmm-gmr", "n_states", 7),
    ("interp-gmr", "power", np.inf),
    ("interp-gmr", "tol", -np.inf),
    ("interp-gmr", "out_of_range", "wrap"),
    ("dmp", "alpha_z", np.inf),
    ("dmp", "alpha_x", np.nan),
    ("cartesian-dmp", "alpha_z", -1.0),
    ("generalizer", "bandwidth", np.inf),
    ("generalizer", "degree", 4),
]


@pytest.mark.parametrize(
    ("name", "param", "value"), BAD_AFTER_FIT, ids=[f"{n}-{p}={v!r}" for n, p, v in BAD_AFTER_FIT]
)
def test_save_refuses_a_state_the_loader_refuses_and_writes_nothing(
    objects, tmp_path, name, param, value
):
    obj = objects[name]
    target = tmp_path / "model.npz"
    persistence.save(obj, target)
    good = target.read_bytes()
    bad = _copy_with(obj, param, value)
    with pytest.raises(ValueError, match=r"^obj: ") as info:
        persistence.save(bad, target)
    assert param in str(info.value), str(info.value)
    assert "Infinity" not in str(info.value)
    assert target.read_bytes() == good
    assert [f.name for f in tmp_path.iterdir()] == ["model.npz"]
    with pytest.raises(ValueError, match=r"^obj: "):
        persistence.save(bad, tmp_path / "new.npz")
    assert not (tmp_path / "new.npz").exists()


def _copy_with(obj, param, value):
    import copy

    new = copy.deepcopy(obj)
    if hasattr(new, "set_params"):
        new.set_params(**{param: value})
    else:
        setattr(new, param, value)
    return new


def test_a_non_finite_hyper_parameter_is_named_with_its_path(objects, tmp_path):
    bad = _copy_with(objects["hmm-gmr"], "tol", np.inf)
    with pytest.raises(ValueError, match=r"state field 'state/params/tol' is inf"):
        persistence.save(bad, tmp_path / "m.npz")
    bad = _copy_with(objects["interp-gmr"], "reg_covar", np.nan)
    with pytest.raises(ValueError, match=r"'state/params/reg_covar' is nan"):
        persistence.save(bad, tmp_path / "m.npz")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ loaded states are
# validated as strictly as fitted ones


def _set(key, value, index=None):
    def edit(a):
        arr = a[key].astype(np.float64).copy()
        if index is None:
            arr.flat[0] = value
        else:
            arr[index] = value
        a[key] = arr

    return edit


def _meta(path, value):
    def edit(d):
        node = d["state"]
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value

    return edit


def _duplicate_condition(a):
    c = a["conditions"].copy()
    c[1] = c[0]
    a["conditions"] = c


TAMPERED = {
    # the cases: a mixture mean of 1e300 predicted NaN, a DMP goal of 1e307 stepped
    # to NaN
    "hmm means 1e300": ("hmm-gmr", _set("means", 1e300, (1, 1)), None, "means"),
    "hmm progress mean 1e300": ("hmm-gmr", _set("means", 1e300, (0, 0)), None, "means"),
    "hmm covariance 1e308": ("hmm-gmr", _set("covars", 1e308, (0, 1, 1)), None, "covars"),
    "hmm tiny progress variance": (
        "hmm-gmr",
        lambda a: a.__setitem__("covars", _tiny_progress_variance(a["covars"])),
        None,
        "predicts NaN or inf",
    ),
    "hmm n_recordings 1e300": ("hmm-gmr", None, _meta(["n_recordings"], 1e300), "n_recordings"),
    "hmm n_iter -1": ("hmm-gmr", None, _meta(["n_iter"], -1), "n_iter"),
    "hmm converged 'yes'": ("hmm-gmr", None, _meta(["converged"], "yes"), "converged"),
    "interp sub-model means": ("interp-gmr", _set("model1/means", 1e300, (0, 2)), None, "means"),
    "interp duplicate condition": ("interp-gmr", _duplicate_condition, None, "conditions"),
    "interp conditions 1e200": (
        "interp-gmr",
        _set("conditions", 1e200, (2, 0)),
        None,
        "conditions",
    ),
    "interp models not a list": ("interp-gmr", None, _meta(["models"], {"a": 1}), "models"),
    "dmp goal 1e307": ("dmp", _set("goal", 1e307), None, "goal"),
    "dmp start -1e200": ("dmp", _set("start", -1e200), None, "start"),
    # fit and reset bound positions by VALUE_MAX (1e9); a loaded goal is held to the same
    "dmp goal beyond VALUE_MAX": ("dmp", _set("goal", 2 * VALUE_MAX), None, "goal"),
    "cartesian start beyond VALUE_MAX": ("cartesian-dmp", _set("start", -2e9), None, "start"),
    "generalizer goal beyond VALUE_MAX": (
        "generalizer",
        lambda a: _set("vectors_", 2 * VALUE_MAX, (1, a["vectors_"].shape[1] - 2))(a),
        None,
        "vectors_",
    ),
    "dmp weights 1e250": ("dmp", _set("weights", 1e250), None, "weights"),
    "dmp times after tau": (
        "dmp",
        lambda a: a.__setitem__("times", a["times"] * 3.0),
        None,
        "times",
    ),
    "cartesian goal 1e307": ("cartesian-dmp", _set("goal", 1e307), None, "goal"),
    "lwr weights 1e250": ("lwr", _set("weights_", 1e250), None, "weights_"),
    "lwr supports 1e200": ("lwr", _set("supports_", 1e200), None, "supports_"),
    "lwr radius not fit's": ("lwr", _set("bandwidth_finite", 1.0), None, "bandwidth_finite"),
    "lwr rmse negative": ("lwr", _set("encoding_rmse_", -1.0), None, "encoding_rmse_"),
    "lwr gram 1e250": ("lwr-profile", _set("gram_", 1e250), None, "gram_"),
    "lwr n_basis 10**9": ("lwr", None, _meta(["params", "n_basis"], 10**9), "n_basis"),
    "nearest y 1e300": ("nearest", _set("y_", 1e300), None, "y_"),
    "nearest scale not fit's": ("nearest", _set("scale_", 7.0), None, "scale_"),
    "nearest scale 1e300": ("nearest", _set("scale_", 1e300), None, "scale_"),
    "stored profile 1e300": ("stored", _set("profile_", -1e300), None, "profile_"),
    "generalizer goal 1e300": (
        "generalizer",
        lambda a: _set("vectors_", 1e300, (0, a["vectors_"].shape[1] - 1))(a),
        None,
        "vectors_",
    ),
    "generalizer start 1e300": ("generalizer", _set("starts_", 1e300), None, "starts_"),
    "generalizer supports 1e200": ("generalizer", _set("supports_", 1e200), None, "supports_"),
    "generalizer radius not fit's": (
        "generalizer",
        _set("bandwidth_finite", 0.5),
        None,
        "bandwidth_finite",
    ),
    "generalizer template goal": ("generalizer", _set("template/goal", 1e307), None, "goal"),
    "skill dmp goal 1e307": ("skill", _set("dmp/goal", 1e307), None, "goal"),
    "cartesian generalizer goal quaternion": (
        "cartesian-generalizer",
        lambda a: a.__setitem__("vectors_", _scale_last(a["vectors_"], 4, 2.0)),
        None,
        "goal quaternions",
    ),
    "cartesian generalizer start quaternion": (
        "cartesian-generalizer",
        lambda a: a.__setitem__("starts_", _scale_last(a["starts_"], 4, 0.5)),
        None,
        "start quaternions",
    ),
    "interp sub-model width": (
        "interp-gmr",
        None,
        _meta(["models", 1, "n_features_in"], 3),
        "n_features_in",
    ),
    "skill model weights": ("skill", _set("model/weights_", 1e250), None, "weights_"),
}


def _scale_last(a, k, factor):
    a = a.astype(np.float64).copy()
    a[:, -k:] *= factor
    return a


def _tiny_progress_variance(c):
    c = c.astype(np.float64).copy()
    c[:, 0, :] = 0.0
    c[:, :, 0] = 0.0
    c[:, 0, 0] = 1e-320  # subnormal: 1 / variance overflows
    return c


@pytest.mark.parametrize("case", sorted(TAMPERED))
def test_a_state_no_fit_produces_is_refused_on_loading(objects, tmp_path, case):
    name, arrays, doc, field = TAMPERED[case]
    src = tmp_path / "src.npz"
    persistence.save(objects[name], src)
    p = tmp_path / "edited.npz"
    shutil.copyfile(src, p)
    rewrite_archive(p, doc, arrays)
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    msg = str(info.value)
    assert repr(str(p)) in msg and "damaged or not an asm file" in msg, msg
    assert field in msg, msg


def test_the_bounds_are_those_fit_respects(objects, table):
    """Every fitted object's state lies inside the bounds the loader applies."""
    X, y = table
    for name in ("lwr", "lwr-profile", "nearest", "stored", "hmm-gmr", "interp-gmr"):
        arrays, _ = objects[name]._get_state()
        for k, a in arrays.items():
            bound = MAGNITUDE_MAX**2 if k.endswith("covars") else WEIGHT_MAX
            assert np.max(np.abs(a)) <= bound, (name, k)
    with pytest.raises(ValueError, match=r"^y: expected values of magnitude <= 1e\+150"):
        LWRRBFRegressor(n_basis=10).fit(X, y * 1e149)
    with pytest.raises(ValueError, match=r"^X: expected values of magnitude <= 1e\+150"):
        X2 = X.copy()
        X2[:, 0] *= 1e160
        NearestDemoRegressor().fit(X2, y)


def test_save_refuses_a_state_larger_than_max_bytes(objects, tmp_path):
    lib = objects["library"]
    with pytest.raises(ValueError, match=r"^obj: .* would not load back.*max_bytes=1000"):
        persistence.save(lib, tmp_path / "lib.npz", max_bytes=1000)
    with pytest.raises(ValueError, match="max_bytes=1000"):
        lib.save(tmp_path / "lib.npz", max_bytes=1000)
    assert list(tmp_path.iterdir()) == []
    p = lib.save(tmp_path / "lib.npz")
    size = p.stat().st_size
    assert len(DemonstrationLibrary.load(p, max_bytes=size)) == len(lib)
    with pytest.raises(FileFormatError, match="too large"):
        DemonstrationLibrary.load(p, max_bytes=size - 1)


# ------------------------------------------------------------------ any edit of any field:
# a FileFormatError or a working object, nothing else

JSON_ODD = [None, True, -1, 0, 2**31, 10**30, 1e300, -1e-300, "", "x", [], [1], {}, {"a": 1}]


def _paths(node, prefix=()):
    """Every (path, value) below ``node`` (a JSON document)."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _replace(doc, path, value):
    node = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value


def _edit_array(a, rng):
    kind = int(rng.integers(8))
    if kind == 0:
        return a.ravel()
    if kind == 1:
        return a[..., :1] if a.ndim else a.reshape(1)
    if kind == 2:
        return np.zeros((0,) * max(a.ndim, 1))
    if kind == 3:
        return a.astype(np.int8)
    if kind == 4:
        return a.astype(bool)
    if kind == 5:
        return a[None]
    if kind == 6:
        return np.full_like(a, 1e308, dtype=np.float64)
    return -np.abs(a.astype(np.float64)) - 1.0


@pytest.mark.filterwarnings("error::RuntimeWarning")  # no overflow on the way to a refusal
@pytest.mark.parametrize("seed", range(24))
@pytest.mark.parametrize("name", OBJECTS)
def test_any_edit_of_a_saved_state_is_refused_or_loads_a_working_object(
    objects, table, tmp_path, name, seed
):
    X, _ = table
    rng = np.random.default_rng(seed)
    src = tmp_path / "src.npz"
    persistence.save(objects[name], src)
    with np.load(src) as z:
        names = [k for k in z.files if k != "__meta__"]
    p = tmp_path / "edited.npz"
    shutil.copyfile(src, p)

    def edit_doc(doc):
        paths = [q for q, _ in _paths(doc["state"], ("state",))]
        for _ in range(int(rng.integers(1, 3))):
            path = paths[int(rng.integers(len(paths)))]
            if len(path) > 1:
                _replace(doc, path, JSON_ODD[int(rng.integers(len(JSON_ODD)))])
            paths = [q for q, _ in _paths(doc["state"], ("state",))]

    def edit_arrays(arrays):
        key = names[int(rng.integers(len(names)))]
        if rng.random() < 0.2:
            arrays.pop(key)
        else:
            arrays[key] = _edit_array(arrays[key], rng)

    if seed % 2:
        rewrite_archive(p, edit_doc, None)
    else:
        rewrite_archive(p, None, edit_arrays)
    try:
        back = persistence.load(p)
    except FileFormatError as exc:
        assert repr(str(p)) in str(exc)
        return
    with np.errstate(all="ignore"):
        for a in _answers(back, X):  # what loads, works: finite answers
            if a is not None:  # (a recording whose wrench was removed has none)
                assert np.all(np.isfinite(np.asarray(a, dtype=np.float64))), name
