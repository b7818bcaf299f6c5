"""Files saved by the estimators' first state format still load and predict the same.

``tests/data/saved_v0`` holds the five sensory models saved by the code before they shared
one base (its README says how they were made): the loaded models must predict exactly what
the models predicted when they were saved, and carry the fitted attributes of the one base.
"""

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from asm import load, save

DATA = Path(__file__).parent / "data" / "saved_v0"
NAMES = ["lwr", "lwr_profile", "nearest", "stored", "hmm_gmr", "interp_gmr"]
QUERY = np.column_stack([np.full(11, 0.10), np.linspace(0, 1, 11)])


# the first format lost the GMR models' feature names, so a named query warns (scikit-learn)
@pytest.mark.filterwarnings("ignore:X has feature names")
@pytest.mark.parametrize("name", NAMES)
def test_a_file_of_the_first_format_loads_and_predicts_the_same(name, tmp_path):
    est = load(DATA / f"{name}.npz")
    expected = np.load(DATA / f"{name}_expected.npy")
    q = pa.table({"depth_m": QUERY[:, 0], "s": QUERY[:, 1]})
    np.testing.assert_array_equal(est.predict(q), expected)
    assert (est.n_features_in_, est.n_params_, est.n_outputs_, est.n_recordings_) == (2, 1, 3, 4)
    # saved again, it is written in the current format and loads back the same
    save(est, tmp_path / "again.npz")
    np.testing.assert_array_equal(load(tmp_path / "again.npz").predict(q), expected)


@pytest.mark.parametrize("name", ["lwr", "lwr_profile", "nearest", "stored"])
def test_the_profile_models_kept_their_feature_names_then_too(name):
    assert load(DATA / f"{name}.npz").feature_names_in_.tolist() == ["depth_m", "s"]


def test_an_old_lwr_file_has_no_spread_and_says_so():
    est = load(DATA / "lwr.npz")
    with pytest.raises(ValueError, match="saved before the spread was stored"):
        est.predict(QUERY, return_std=True)
    assert est.profile([0.1])(0.5).shape == (3,)


def test_an_old_gmr_file_still_has_its_spread():
    est = load(DATA / "interp_gmr.npz")
    mean, std = est.predict(QUERY, return_std=True)
    # (the mean of mean_std, the same mixture to rounding)
    np.testing.assert_allclose(mean, np.load(DATA / "interp_gmr_expected.npy"), rtol=1e-12)
    assert np.all(std > 0)
