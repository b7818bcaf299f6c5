"""Fault injection for files: damaged archives and CSV files are named as damaged.

Every damaged input raises exactly :class:`asm.persistence.FileFormatError` (never numpy's
pickle advice, ``BadZipFile``, ``EOFError`` or ``KeyError``) with a message that names the
file and says it is damaged, truncated or not an asm file; a tampered field is named. A
missing file raises :class:`FileNotFoundError`. The faults are seeded, so every case is the
same on every run.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import re
import shutil
import struct
import tracemalloc
import zipfile
import zlib

import numpy as np
import pytest
from _recordings import rewrite_archive

from asm import persistence
from asm.atomic import atomic_write
from asm.baselines import NearestDemoRegressor
from asm.data import MAX_METADATA_DEPTH, Demonstration, DemonstrationLibrary, _csv
from asm.lwr_rbf import LWRRBFRegressor
from asm.persistence import MAX_ARCHIVE_BYTES, MAX_JSON_DEPTH, FileFormatError
from asm.synthetic import make_insertion_like_library

_WORDS = ("damaged", "truncated", "not an asm")


def _assert_named(exc: BaseException, path, *fields: str) -> None:
    """The exact type, the file's name, a word saying what is wrong, and each field."""
    assert type(exc) is FileFormatError
    msg = str(exc)
    assert repr(str(path)) in msg, msg
    assert any(w in msg for w in _WORDS), msg
    for f in fields:
        assert repr(f) in msg or f in msg, (f, msg)
    assert "allow_pickle" not in msg and "pickled data" not in msg, msg
    assert not any(e in msg for e in ("BadZipFile", "EOFError", "KeyError")), msg


def _library() -> DemonstrationLibrary:
    rng = np.random.default_rng(7)
    demos = []
    for i, depth in enumerate((0.16, 0.14, 0.12)):
        t = np.linspace(0.0, 1.0 + 0.1 * i, 40)
        q = np.column_stack([np.sin(t), np.cos(t)])
        demos.append(
            Demonstration(
                t, q, rng.normal(size=(40, 6)), params={"depth": depth}, param_units={"depth": "m"}
            )
        )
    return DemonstrationLibrary(demos)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Saved asm files (library, two estimators) and their bytes."""
    folder = tmp_path_factory.mktemp("faults")
    X, y, _ = make_insertion_like_library(n_samples=60, random_state=0)
    lib = _library()
    objs = {
        "library": lib,
        "lwr": LWRRBFRegressor(n_basis=10).fit(X, y),
        "nearest": NearestDemoRegressor().fit(X, y),
    }
    out = {}
    for name, obj in objs.items():
        p = folder / f"{name}.npz"
        persistence.save(obj, p)
        out[name] = (obj, p, p.read_bytes())
    out["X"] = X
    return out


def _write(tmp_path, data: bytes, name: str = "bad.npz"):
    p = tmp_path / name
    p.write_bytes(data)
    return p


def _rewrite(src, dst, *, doc=None, arrays=None):
    """Re-save a copy of an archive with numpy (no checksum trailer) after editing it."""
    shutil.copyfile(src, dst)
    rewrite_archive(dst, doc, arrays)
    return dst


# ----------------------------------------------------------------------------- round trips


def test_round_trips_stay_exact(files, tmp_path):
    lib, p, _ = files["library"]
    back = DemonstrationLibrary.load(p)
    for a, b in zip(lib, back, strict=True):
        np.testing.assert_array_equal(a.t, b.t)
        np.testing.assert_array_equal(a.motion, b.motion)
        np.testing.assert_array_equal(a.wrench, b.wrench)
        assert a.params == b.params
    for name in ("lwr", "nearest"):
        model, path, _ = files[name]
        X = files["X"]
        np.testing.assert_array_equal(persistence.load(path).predict(X), model.predict(X))


def test_the_trailer_is_the_crc32_of_the_rest(files):
    raw = files["lwr"][2]
    assert raw[-18:-8] == b"asm-crc32:"
    assert int(raw[-8:], 16) == zlib.crc32(raw[:-8])


def test_an_archive_without_the_trailer_still_loads(files, tmp_path):
    model, path, _ = files["lwr"]
    legacy = _rewrite(path, tmp_path / "legacy.npz")
    assert legacy.read_bytes()[-2:] == b"\x00\x00"  # numpy's zip: no comment
    X = files["X"]
    np.testing.assert_array_equal(persistence.load(legacy).predict(X), model.predict(X))


# ----------------------------------------------------------------------------- missing


@pytest.mark.parametrize(
    "loader",
    [persistence.load, Demonstration.load, DemonstrationLibrary.load, Demonstration.from_csv],
    ids=["persistence", "demo", "library", "csv"],
)
def test_missing_file_is_file_not_found(tmp_path, loader):
    with pytest.raises(FileNotFoundError):
        loader(tmp_path / "nowhere.npz")


# ----------------------------------------------------------------------------- truncation


@pytest.mark.parametrize("frac", np.round(np.linspace(0.0, 0.995, 30), 4))
@pytest.mark.parametrize("name", ["library", "lwr"])
def test_truncated_archive(files, tmp_path, name, frac):
    raw = files[name][2]
    p = _write(tmp_path, raw[: int(frac * len(raw))])
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    _assert_named(info.value, p)


@pytest.mark.parametrize("cut", [1, 4, 8, 9, 17, 18, 19, 20, 22, 40, 41])
def test_truncated_in_the_last_bytes(files, tmp_path, cut):
    raw = files["library"][2]
    p = _write(tmp_path, raw[:-cut])
    with pytest.raises(FileFormatError) as info:
        DemonstrationLibrary.load(p)
    _assert_named(info.value, p)


def test_empty_file(tmp_path):
    p = _write(tmp_path, b"")
    with pytest.raises(FileFormatError, match="empty") as info:
        DemonstrationLibrary.load(p)
    _assert_named(info.value, p)


# ----------------------------------------------------------------------------- random bytes


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("prefix", [b"", b"PK\x03\x04"], ids=["raw", "zip-magic"])
def test_random_bytes(tmp_path, seed, prefix):
    rng = np.random.default_rng(seed)
    data = prefix + rng.integers(0, 256, size=int(rng.integers(1, 5000)), dtype=np.uint8).tobytes()
    p = _write(tmp_path, data)
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    _assert_named(info.value, p)


def test_a_plain_npy_or_pickle_is_not_an_asm_file(tmp_path):
    np.save(tmp_path / "a.npy", np.arange(3.0))
    p = tmp_path / "a.npy"
    with pytest.raises(FileFormatError, match=r"not an \.npz") as info:
        persistence.load(p)
    _assert_named(info.value, p)
    q = _write(tmp_path, b"\x80\x04\x95\x05\x00\x00\x00\x00\x00\x00\x00K\x01.", "p.npz")
    with pytest.raises(FileFormatError, match=r"not an \.npz") as info:
        persistence.load(q)
    _assert_named(info.value, q)


# ----------------------------------------------------------------------------- bit flips


def _flip_positions(n_bytes: int, seed: int, k: int) -> list[int]:
    rng = np.random.default_rng(seed)
    bits = rng.choice(n_bytes * 8, size=k, replace=False)
    return sorted(int(b) for b in bits)


@pytest.mark.parametrize("i", range(40))
@pytest.mark.parametrize("name", ["library", "nearest"])
def test_bit_flip_anywhere(files, tmp_path, name, i):
    raw = files[name][2]
    bit = _flip_positions(len(raw), seed=11, k=40)[i]
    data = bytearray(raw)
    data[bit // 8] ^= 1 << (bit % 8)
    p = _write(tmp_path, bytes(data))
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    _assert_named(info.value, p)


@pytest.mark.parametrize("offset", range(1, 41))
def test_bit_flip_in_the_end_record_and_trailer(files, tmp_path, offset):
    raw = bytearray(files["lwr"][2])
    raw[-offset] ^= 0x10
    p = _write(tmp_path, bytes(raw))
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    _assert_named(info.value, p)


def test_bit_flip_in_a_legacy_archive_is_caught_by_the_zip_crc(files, tmp_path):
    legacy = _rewrite(files["lwr"][1], tmp_path / "legacy.npz")
    data = bytearray(legacy.read_bytes())
    k = data.index(b"weights_.npy") + 200  # inside the array's bytes
    data[k] ^= 0x01
    p = _write(tmp_path, bytes(data))
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    _assert_named(info.value, p)


# ----------------------------------------------------------------------------- tampering


def _nan_first(key):
    def edit(a):
        a[key] = a[key].astype(np.float64)
        a[key].flat[0] = np.nan

    return edit


def _set_state(key, value):
    def edit(d):
        d["state"][key] = value

    return edit


def _reverse_s(a):
    a["s_"] = a["s_"].copy()
    a["s_"][5], a["s_"][6] = a["s_"][6], a["s_"][5]


def _flag_n_recordings(d):
    d["state"]["n_recordings_"] = True


TAMPERED = {
    "nan-weights": ("lwr", None, _nan_first("weights_"), "weights_"),
    "inf-supports": ("lwr", None, lambda a: a["supports_"].fill(np.inf), "supports_"),
    "nan-wrench": ("library", None, _nan_first("demo1/wrench"), "demo1/wrench"),
    "nan-time": ("library", None, _nan_first("demo0/t"), "demo0/t"),
    "time-back": (
        "library",
        None,
        lambda a: a["demo2/t"].__setitem__(3, a["demo2/t"][1]),
        "demo2/t",
    ),
    "s-not-monotonic": ("nearest", None, _reverse_s, "s_"),
    "complex-array": (
        "lwr",
        None,
        lambda a: a.__setitem__("weights_", a["weights_"] * 1j),
        "weights_",
    ),
    "string-array": ("lwr", None, lambda a: a.__setitem__("rhs_", np.array(["x"])), "rhs_"),
    "schema-true": ("lwr", lambda d: d.update(schema_version=True), None, "schema_version"),
    "schema-str": ("lwr", lambda d: d.update(schema_version="1"), None, "schema_version"),
    "schema-float": ("lwr", lambda d: d.update(schema_version=2.5), None, "schema_version"),
    "schema-2": ("lwr", lambda d: d.update(schema_version=2), None, "schema_version"),
    "data-schema-true": (
        "library",
        _set_state("data_schema_version", True),
        None,
        "data_schema_version",
    ),
    "demo-schema-str": (
        "library",
        lambda d: d["state"]["demos"][0].update(data_schema_version="1"),
        None,
        "data_schema_version",
    ),
    "n-recordings-bool": ("lwr", _flag_n_recordings, None, "n_recordings_"),
    "kind-list": (
        "library",
        lambda d: d["state"]["demos"][0].update(kind=["joint"]),
        None,
        "kind",
    ),
    "state-list": ("lwr", lambda d: d.update(state=[1]), None, "state"),
    "class-outside-asm": ("lwr", lambda d: d.update(module="os"), None, "not in asm"),
    "lacks-array": ("lwr", None, lambda a: a.pop("weights_"), "weights_"),
    "no-meta": ("lwr", None, None, "__meta__"),
}


@pytest.mark.parametrize("case", sorted(TAMPERED))
def test_tampered_archive_names_the_field(files, tmp_path, case):
    name, doc, arrays, field = TAMPERED[case]
    src = files[name][1]
    p = tmp_path / f"{case}.npz"
    if case == "no-meta":
        with np.load(src) as z:
            np.savez(p, **{k: z[k] for k in z.files if k != "__meta__"})
    else:
        _rewrite(src, p, doc=doc, arrays=arrays)
    with pytest.raises(FileFormatError) as info:
        persistence.load(p)
    _assert_named(info.value, p, field)


def test_nan_in_the_metadata_json_is_refused(files, tmp_path):
    src = files["lwr"][1]
    with np.load(src) as z:
        a = {k: z[k] for k in z.files}
    text = str(a.pop("__meta__")).replace('"n_basis": 10', '"n_basis": NaN')
    assert "NaN" in text
    p = tmp_path / "nan-meta.npz"
    np.savez(p, __meta__=np.array(text), **a)
    with pytest.raises(FileFormatError, match="NaN") as info:
        persistence.load(p)
    _assert_named(info.value, p, "__meta__")


def test_wrong_class_for_the_loader(files):
    path = files["lwr"][1]
    with pytest.raises(FileFormatError, match="holds a LWRRBFRegressor") as info:
        DemonstrationLibrary.load(path)
    _assert_named(info.value, path)


def test_the_message_does_not_stack_prefixes(files, tmp_path):
    p = _write(tmp_path, files["library"][2][:100])
    with pytest.raises(FileFormatError) as info:
        DemonstrationLibrary.load(p)
    msg = str(info.value)
    assert msg.count(repr(str(p))) == 1 and "path:" not in msg and "cannot read" not in msg


# ----------------------------------------------------------------------------- CSV


@pytest.fixture(scope="module")
def csv_file(tmp_path_factory):
    d = _library()[0]
    p = tmp_path_factory.mktemp("csv") / "demo.csv"
    d.to_csv(p)
    return d, p, p.read_text(encoding="utf-8")


def test_csv_header_carries_the_row_count_and_checksum(csv_file):
    d, _, text = csv_file
    lines = text.splitlines(keepends=True)
    head = json.loads(lines[0][len("# asm-demonstration ") :])
    assert head["n_rows"] == d.n_samples == len(lines) - 2
    assert head["crc32"] == f"{zlib.crc32(''.join(lines[2:]).encode()):08x}"


@pytest.mark.parametrize("keep", range(41))
def test_csv_truncated_at_a_line(csv_file, tmp_path, keep):
    _, _, text = csv_file
    p = tmp_path / "cut.csv"
    p.write_text("".join(text.splitlines(keepends=True)[:keep]), encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        Demonstration.from_csv(p)
    _assert_named(info.value, p)
    assert "truncated" in str(info.value)
    if keep >= 2:
        assert f"header says 40 rows, found {keep - 2}" in str(info.value)


@pytest.mark.parametrize("frac", np.round(np.linspace(0.3, 0.999, 12), 4))
def test_csv_truncated_inside_a_line(csv_file, tmp_path, frac):
    _, _, text = csv_file
    p = tmp_path / "cut.csv"
    p.write_text(text[: int(frac * len(text))], encoding="utf-8")
    with pytest.raises(FileFormatError, match="truncated") as info:
        Demonstration.from_csv(p)
    _assert_named(info.value, p)


def test_csv_with_a_changed_digit_fails_the_checksum(csv_file, tmp_path):
    _, _, text = csv_file
    lines = text.splitlines(keepends=True)
    lines[10] = lines[10].replace("1", "2", 1) if "1" in lines[10] else "9" + lines[10][1:]
    p = tmp_path / "edited.csv"
    p.write_text("".join(lines), encoding="utf-8")
    with pytest.raises(FileFormatError, match="CRC-32") as info:
        Demonstration.from_csv(p)
    _assert_named(info.value, p)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("n_rows", True),
        ("n_rows", "40"),
        ("n_rows", -1),
        ("n_rows", 10**400),
        ("n_rows", 1e300),
        ("crc32", 123),
        ("crc32", "xyz"),
        ("data_schema_version", True),
        ("data_schema_version", "1"),
    ],
)
def test_csv_header_fields_are_type_checked(csv_file, tmp_path, field, value):
    _, _, text = csv_file
    first, rest = text.split("\n", 1)
    head = json.loads(first[len("# asm-demonstration ") :])
    head[field] = value
    p = tmp_path / "typed.csv"
    p.write_text("# asm-demonstration " + json.dumps(head) + "\n" + rest, encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        Demonstration.from_csv(p)
    _assert_named(info.value, p, field)


def test_csv_round_trip_with_a_byte_order_mark(csv_file, tmp_path):
    d, _, text = csv_file
    p = tmp_path / "bom.csv"
    p.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    back = Demonstration.from_csv(p)
    np.testing.assert_array_equal(back.t, d.t)
    np.testing.assert_array_equal(back.motion, d.motion)
    np.testing.assert_array_equal(back.wrench, d.wrench)
    assert back.params == d.params


@pytest.mark.parametrize("bom", [b"", b"\xef\xbb\xbf"], ids=["plain", "bom"])
def test_csv_from_another_tool_loads(tmp_path, bom):
    p = tmp_path / "other.csv"
    p.write_bytes(bom + b"time,q0,Fx,Fy,Fz,Mx,My,Mz\n0,0.5,1,2,3,4,5,6\n0.5,0.25,1,2,3,4,5,7\n")
    d = Demonstration.from_csv(p, params={"depth": 0.1})
    np.testing.assert_array_equal(d.t, [0.0, 0.5])
    np.testing.assert_array_equal(d.motion[:, 0], [0.5, 0.25])
    np.testing.assert_array_equal(d.wrench[:, 5], [6.0, 7.0])


def test_csv_of_an_earlier_asm_without_count_and_checksum_loads(csv_file, tmp_path):
    d, _, text = csv_file
    first, rest = text.split("\n", 1)
    head = json.loads(first[len("# asm-demonstration ") :])
    del head["n_rows"], head["crc32"]
    p = tmp_path / "old.csv"
    p.write_text("# asm-demonstration " + json.dumps(head) + "\n" + rest, encoding="utf-8")
    np.testing.assert_array_equal(Demonstration.from_csv(p).wrench, d.wrench)


def test_csv_that_is_not_utf8(tmp_path):
    p = _write(tmp_path, b"t,q0\n\xff\xfe0,1\n", "latin.csv")
    with pytest.raises(FileFormatError, match="UTF-8") as info:
        Demonstration.from_csv(p)
    _assert_named(info.value, p)


# ----------------------------------------------------------------------------- written whole


class _FailingWriter:
    """A file proxy that writes ``budget`` bytes, then fails as a full disk does."""

    def __init__(self, fh, budget: int) -> None:
        self._fh, self._left = fh, budget

    def write(self, data):
        if len(data) > self._left:
            self._fh.write(data[: self._left])
            self._fh.flush()
            self._left = 0
            raise OSError(errno.ENOSPC, "No space left on device")
        self._left -= len(data)
        return self._fh.write(data)

    def writelines(self, lines):
        for line in lines:
            self.write(line)

    def __getattr__(self, name):
        return getattr(self._fh, name)


def _failing_atomic_write(budget: int):
    @contextlib.contextmanager
    def wrapper(path, mode="w", **kw):
        with atomic_write(path, mode, **kw) as fh:
            yield _FailingWriter(fh, budget)

    return wrapper


def _savers(files):
    lib = files["library"][0]
    return {
        "asm.save": (lambda p: persistence.save(files["lwr"][0], p), "model.npz", persistence),
        "Demonstration.save": (lambda p: lib[0].save(p), "demo.npz", persistence),
        "DemonstrationLibrary.save": (lambda p: lib.save(p), "lib.npz", persistence),
        "Demonstration.to_csv": (lambda p: lib[1].to_csv(p), "demo.csv", _csv),
    }


SAVERS = ["asm.save", "Demonstration.save", "DemonstrationLibrary.save", "Demonstration.to_csv"]


@pytest.mark.parametrize("frac", [0.0, 0.5, 0.99])
@pytest.mark.parametrize("saver", SAVERS)
def test_a_write_failing_midway_leaves_the_good_file_and_no_temporary(
    files, tmp_path, monkeypatch, saver, frac
):
    save, name, module = _savers(files)[saver]
    target = tmp_path / name
    save(target)
    good = target.read_bytes()
    lib = files["library"][0]
    redo = {  # other content: a successful write changes the file
        "asm.save": lambda p: persistence.save(files["nearest"][0], p),
        "Demonstration.save": lambda p: lib[2].save(p),
        "DemonstrationLibrary.save": lambda p: lib[:2].save(p),
        "Demonstration.to_csv": lambda p: lib[2].to_csv(p),
    }[saver]
    (tmp_path / "ref").mkdir()
    redo(tmp_path / "ref" / name)
    new = (tmp_path / "ref" / name).read_bytes()
    assert new != good
    monkeypatch.setattr(module, "atomic_write", _failing_atomic_write(int(frac * len(new))))
    with pytest.raises(OSError, match="No space left"):
        redo(target)
    assert target.read_bytes() == good
    names = sorted(f.name for f in tmp_path.iterdir())
    assert names == sorted([name, "ref"]), names  # no temporary file left behind
    monkeypatch.undo()
    redo(target)  # the same call succeeds once the disk has room, and replaces the file
    assert target.read_bytes() == new


def test_np_savez_raising_leaves_the_good_file(files, tmp_path, monkeypatch):
    target = tmp_path / "model.npz"
    persistence.save(files["lwr"][0], target)
    good = target.read_bytes()

    def broken(*args, **kwargs):
        raise MemoryError("simulated")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(MemoryError):
        persistence.save(files["nearest"][0], target)
    assert target.read_bytes() == good
    assert sorted(f.name for f in tmp_path.iterdir()) == ["model.npz"]


def test_an_interrupt_while_writing_a_csv_leaves_no_file(files, tmp_path, monkeypatch):
    target = tmp_path / "new.csv"

    class _Interrupting(_FailingWriter):
        def write(self, data):
            self._fh.write(data[:10])
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def wrapper(path, mode="w", **kw):
        with atomic_write(path, mode, **kw) as fh:
            yield _Interrupting(fh, 0)

    monkeypatch.setattr(_csv, "atomic_write", wrapper)
    with pytest.raises(KeyboardInterrupt):
        files["library"][0][0].to_csv(target)
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- JSON bounds


def _with_meta_text(src, dst, text: str):
    with np.load(src) as z:
        a = {k: z[k] for k in z.files if k != "__meta__"}
    np.savez(dst, __meta__=np.array(text), **a)
    return dst


@pytest.mark.parametrize("depth", [MAX_JSON_DEPTH + 1, 10_000, 300_000])
def test_deeply_nested_metadata_in_an_archive_is_refused(files, tmp_path, depth):
    src = files["library"][1]
    with np.load(src) as z:
        doc = json.loads(str(z["__meta__"]))
    text = json.dumps(doc).replace(
        '"metadata": {}', '"metadata": {"x": ' + "[" * depth + "]" * depth + "}", 1
    )
    assert text.count("[" * depth) == 1
    p = _with_meta_text(src, tmp_path / "deep.npz", text)
    for loader in (persistence.load, DemonstrationLibrary.load):
        with pytest.raises(FileFormatError, match=rf"nested {depth + 5} levels deep") as info:
            loader(p)
        _assert_named(info.value, p, "__meta__")
        assert f"at most {MAX_JSON_DEPTH}" in str(info.value)


def test_brackets_inside_strings_do_not_count_as_nesting(tmp_path):
    t = np.linspace(0.0, 1.0, 5)
    d = Demonstration(t, t, metadata={"note": "[{" * 10_000, "deep": [[[[1]]]]})
    back = Demonstration.load(d.save(tmp_path / "d.npz"))
    assert back.metadata == d.metadata
    assert Demonstration.from_csv(d.to_csv(tmp_path / "d.csv")).metadata == d.metadata


def test_metadata_at_the_depth_bound_round_trips_and_one_level_more_is_refused(tmp_path):
    t = np.linspace(0.0, 1.0, 5)

    def nested(levels):  # the outer dict is level 1
        value: object = 1
        for _ in range(levels - 1):
            value = [value]
        return {"x": value}

    d = Demonstration(t, t, metadata=nested(MAX_METADATA_DEPTH))
    assert Demonstration.load(d.save(tmp_path / "d.npz")).metadata == d.metadata
    lib = DemonstrationLibrary([d, d])
    assert DemonstrationLibrary.load(lib.save(tmp_path / "lib.npz"))[1].metadata == d.metadata
    assert Demonstration.from_csv(d.to_csv(tmp_path / "d.csv")).metadata == d.metadata
    with pytest.raises(ValueError, match=rf"^metadata: nested {MAX_METADATA_DEPTH + 1} levels"):
        Demonstration(t, t, metadata=nested(MAX_METADATA_DEPTH + 1))
    with pytest.raises(ValueError, match=r"^metadata: nested too deeply"):
        Demonstration(t, t, metadata=nested(100_000))


@pytest.mark.parametrize("depth", [MAX_JSON_DEPTH + 1, 200_000])
def test_deeply_nested_csv_header_is_refused(csv_file, tmp_path, depth):
    _, _, text = csv_file
    first, rest = text.split("\n", 1)
    deep = first.replace('"metadata": {}', '"metadata": {"x": ' + "[" * depth + "]" * depth + "}")
    assert deep != first
    p = tmp_path / "deep.csv"
    p.write_text(deep + "\n" + rest, encoding="utf-8")
    with pytest.raises(FileFormatError, match=rf"nested {depth + 2} levels deep") as info:
        Demonstration.from_csv(p)
    _assert_named(info.value, p)
    with pytest.raises(FileFormatError, match="nested"):
        DemonstrationLibrary.from_csv([p])


# ----------------------------------------------------------------------------- overflow


def test_a_number_beyond_the_float_range_in_an_archive_is_refused(files, tmp_path):
    src = files["lwr"][1]
    with np.load(src) as z:
        text = str(z["__meta__"])
    text = re.sub(r'"n_recordings_": \d+', '"n_recordings_": 1e999', text)
    assert "1e999" in text
    p = _with_meta_text(src, tmp_path / "big.npz", text)
    with pytest.raises(FileFormatError, match="1e999, which overflows a float") as info:
        persistence.load(p)
    _assert_named(info.value, p, "__meta__")


def test_a_huge_integer_count_in_an_archive_is_refused_by_name(files, tmp_path):
    p = _rewrite(files["lwr"][1], tmp_path / "n.npz", doc=_set_state("n_recordings_", 10**400))
    with pytest.raises(FileFormatError, match="an integer of 401 digits") as info:
        persistence.load(p)
    _assert_named(info.value, p, "n_recordings_")


def test_a_400_digit_task_parameter_is_refused_by_name(files, tmp_path, csv_file):
    def huge(d):
        d["state"]["demos"][1]["params"]["depth"] = 10**400

    p = _rewrite(files["library"][1], tmp_path / "lib.npz", doc=huge)
    with pytest.raises(FileFormatError, match="'depth' must be a finite number") as info:
        DemonstrationLibrary.load(p)
    _assert_named(info.value, p, "params")
    _, _, text = csv_file
    first, rest = text.split("\n", 1)
    head = json.loads(first[len("# asm-demonstration ") :])
    for value, match in ((10**400, "integer of 401 digits"), ("1e999", "overflows a float")):
        head["params"] = {"depth": 0.0}
        line = json.dumps(head).replace('"depth": 0.0', f'"depth": {value}')
        q = tmp_path / "huge.csv"
        q.write_text("# asm-demonstration " + line + "\n" + rest, encoding="utf-8")
        with pytest.raises(ValueError, match=match) as info:
            Demonstration.from_csv(q)
        assert repr(str(q)) in str(info.value)
    with pytest.raises(ValueError, match=r"^params: value of 'depth' must be a finite number"):
        Demonstration(np.arange(3.0), np.zeros(3), params={"depth": 10**400})


# ----------------------------------------------------------------------------- sizes


def _zip_bomb(path, n_bytes: int) -> None:
    """An asm archive plus a deflated member of ``n_bytes`` zero bytes (a consistent .npy)."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (n_bytes // 8,)}
    )
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as zf:
        zf.writestr("__meta__.npy", _npy_bytes(np.array('{"schema_version": 1}')))
        with zf.open("zeros.npy", "w", force_zip64=True) as fh:
            fh.write(header.getvalue())
            chunk = bytes(16 * 1024**2)
            left = n_bytes // 8 * 8
            while left:
                fh.write(chunk[: min(left, len(chunk))])
                left -= min(left, len(chunk))


def _npy_bytes(a) -> bytes:
    b = io.BytesIO()
    np.lib.format.write_array(b, a, allow_pickle=False)
    return b.getvalue()


def _peak_bytes(call) -> int:
    tracemalloc.start()
    try:
        call()
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return peak


def test_a_small_zip_bomb_is_refused_before_decompressing(tmp_path):
    p = tmp_path / "bomb.npz"
    _zip_bomb(p, MAX_ARCHIVE_BYTES + 8 * 1024**2)
    assert p.stat().st_size < 1024**2  # under 1 MB on disk

    def load():
        with pytest.raises(FileFormatError, match="too large to load") as info:
            persistence.load(p)
        assert repr(str(p)) in str(info.value) and "max_bytes" in str(info.value)

    assert _peak_bytes(load) < 32 * 1024**2  # a few MB, not the declared 520 MiB


def test_the_bound_can_be_raised_and_lowered_by_argument(files, tmp_path):
    model, path, raw = files["lwr"]
    with pytest.raises(FileFormatError, match=f"the file has {len(raw)} bytes"):
        persistence.load(path, max_bytes=len(raw) - 1)
    X = files["X"]
    np.testing.assert_array_equal(
        persistence.load(path, max_bytes=len(raw)).predict(X), model.predict(X)
    )
    bomb = tmp_path / "bomb.npz"
    _zip_bomb(bomb, 4 * 1024**2)
    with pytest.raises(FileFormatError, match="members declare at least"):
        persistence.load(bomb, max_bytes=2 * 1024**2)
    with pytest.raises(FileFormatError, match=r"not an asm archive|'class'|module"):
        persistence.load(bomb, max_bytes=8 * 1024**2)  # read, then refused for its content
    for bad, exc in ((0, ValueError), (-5, ValueError), (1.5, TypeError), (True, TypeError)):
        with pytest.raises(exc, match=r"^max_bytes"):
            persistence.load(path, max_bytes=bad)


def _rezip(src, dst, edit) -> None:
    """Copy the members of an archive, letting ``edit(name, bytes)`` change their bytes."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            zout.writestr(info.filename, edit(info.filename, zin.read(info)))


@pytest.mark.parametrize("shape", [(10**9,), (10**6, 10**6), (2**62, 4)])
def test_a_huge_shape_in_an_npy_header_is_refused_without_allocating(files, tmp_path, shape):
    src = files["lwr"][1]
    p = tmp_path / "shape.npz"

    def edit(name, data):
        if name != "weights_.npy":
            return data
        head = io.BytesIO()
        np.lib.format.write_array_header_1_0(
            head, {"descr": "<f8", "fortran_order": False, "shape": shape}
        )
        return head.getvalue() + data[len(head.getvalue()) :]

    _rezip(src, p, edit)

    def load():
        with pytest.raises(FileFormatError, match=r"'weights_\.npy' declares an array of") as info:
            persistence.load(p)
        _assert_named(info.value, p)

    assert _peak_bytes(load) < 16 * 1024**2


def test_a_member_declaring_a_huge_size_is_refused(files, tmp_path):
    raw = bytearray(files["nearest"][2])
    # the central directory's uncompressed-size field of the first member (offset 24)
    cd = raw.index(b"PK\x01\x02")
    raw[cd + 24 : cd + 28] = struct.pack("<I", 0xFFFFFFF0)
    data = bytes(raw[:-8]) + f"{zlib.crc32(bytes(raw[:-8])):08x}".encode()
    p = _write(tmp_path, data)
    with pytest.raises(FileFormatError, match="members declare at least") as info:
        persistence.load(p)
    assert repr(str(p)) in str(info.value)


def test_memory_error_while_decoding_is_named(files, monkeypatch):
    path = files["lwr"][1]

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(np, "load", no_memory)
    with pytest.raises(FileFormatError, match="do not fit in the memory") as info:
        persistence.load(path)
    assert repr(str(path)) in str(info.value)


# ----------------------------------------------------------------------------- arguments


@pytest.mark.parametrize("bad", [123, None, 1.5, ["a.npz"]])
def test_load_and_save_refuse_a_path_of_the_wrong_type_by_name(files, bad):
    for call in (
        lambda: persistence.load(bad),
        lambda: persistence.save(files["lwr"][0], bad),
        lambda: Demonstration.load(bad),
        lambda: files["library"][0].save(bad),
    ):
        with pytest.raises(TypeError, match=r"^path: expected a file name"):
            call()


def test_load_and_save_name_a_folder_and_a_missing_folder(files, tmp_path):
    with pytest.raises(IsADirectoryError, match=r"^path: .* is a folder"):
        persistence.load(tmp_path)
    with pytest.raises(IsADirectoryError, match=r"^path: .* is a folder"):
        DemonstrationLibrary.load(tmp_path)
    (tmp_path / "model.npz").mkdir()
    with pytest.raises(IsADirectoryError, match=r"^path: .*model\.npz' is a folder"):
        persistence.save(files["lwr"][0], tmp_path / "model")  # .npz appended
    with pytest.raises(FileNotFoundError, match=r"^path: the folder .* does not exist"):
        persistence.save(files["lwr"][0], tmp_path / "no" / "model.npz")
    assert [f.name for f in tmp_path.iterdir()] == ["model.npz"]


def test_a_csv_file_larger_than_the_bound_is_refused_before_reading(csv_file, tmp_path):
    d, path, text = csv_file
    size = len(text.encode("utf-8"))
    with pytest.raises(FileFormatError, match=f"too large to load: {size} bytes") as info:
        Demonstration.from_csv(path, max_bytes=size - 1)
    assert repr(str(path)) in str(info.value)
    np.testing.assert_array_equal(Demonstration.from_csv(path, max_bytes=size).t, d.t)
    with pytest.raises(FileFormatError, match="too large"):
        DemonstrationLibrary.from_csv([path], max_bytes=100)
    with pytest.raises(ValueError, match=r"^max_bytes"):
        Demonstration.from_csv(path, max_bytes=0)


def test_memory_error_while_reading_a_csv_is_named(csv_file, monkeypatch):
    _, path, _ = csv_file

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(_csv, "_read_csv", no_memory)
    with pytest.raises(FileFormatError, match="does not fit in memory") as info:
        Demonstration.from_csv(path)
    assert repr(str(path)) in str(info.value)


# ----------------------------------------------------------------------------- asm cv


@pytest.mark.parametrize("fault", ["deep CSV header", "deep archive", "1e999 in an archive"])
def test_asm_cv_names_a_hostile_library_in_one_line(files, tmp_path, capsys, fault):
    from sim.cli import main

    lib = files["library"][0]
    if fault == "deep CSV header":
        target = tmp_path / "csv"
        first = lib.to_csv(target)[0]
        head, rest = first.read_text(encoding="utf-8").split("\n", 1)
        deep = '"metadata": {"x": ' + "[" * 100_000 + "]" * 100_000 + "}"
        first.write_text(head.replace('"metadata": {}', deep) + "\n" + rest, encoding="utf-8")
        expected = "nested 100002 levels deep"
    else:
        src = files["library"][1]
        with np.load(src) as z:
            text = str(z["__meta__"])
        if fault == "deep archive":
            deep = '"metadata": {"x": ' + "[" * 100_000 + "]" * 100_000 + "}"
            text = text.replace('"metadata": {}', deep, 1)
            expected = "nested 100005 levels deep"
        else:
            text = text.replace('"depth": 0.14', '"depth": 1e999', 1)
            expected = "1e999, which overflows a float"
        target = _with_meta_text(src, tmp_path / "lib.npz", text)
    assert main(["cv", str(target)]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("member", ["junk", "notes.txt", "folder/"])
def test_a_member_that_is_not_an_array_is_named(files, tmp_path, member):
    src = files["lwr"][1]
    p = tmp_path / "extra.npz"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(p, "w") as zout:
        for info in zin.infolist():
            zout.writestr(info.filename, zin.read(info))
        zout.writestr(member, b"hello")
    with pytest.raises(FileFormatError, match="is not an array") as info:
        persistence.load(p)
    _assert_named(info.value, p, member)


# ----------------------------------------------------------------------------- CSV, any edit

CSV_ODD_CELLS = ["", "abc", "1e999", "-1e999", "nan", "inf", "1" * 400, "0x10", "1,2", '"', "#"]
CSV_ODD_JSON = [None, True, -1, 10**400, 1e300, "", "x", [], [1], {}, {"a": [1]}]


@pytest.mark.parametrize("seed", range(40))
def test_any_edit_of_a_csv_file_is_refused_by_file_or_loads_finite(csv_file, tmp_path, seed):
    """With the row count and checksum removed, every edit reaches the parser."""
    _, _, text = csv_file
    rng = np.random.default_rng(seed)
    first, header, *rows = text.split("\n")
    head = json.loads(first[len("# asm-demonstration ") :])
    del head["n_rows"], head["crc32"]
    if seed % 2:  # a header field
        keys = sorted(head)
        key = keys[int(rng.integers(len(keys)))]
        if key in ("params", "param_units", "metadata") and rng.random() < 0.5:
            head[key] = {"depth": CSV_ODD_JSON[int(rng.integers(len(CSV_ODD_JSON)))]}
        else:
            head[key] = CSV_ODD_JSON[int(rng.integers(len(CSV_ODD_JSON)))]
    else:  # a cell
        r = int(rng.integers(len(rows) - 1))
        cells = rows[r].split(",")
        cells[int(rng.integers(len(cells)))] = CSV_ODD_CELLS[int(rng.integers(len(CSV_ODD_CELLS)))]
        rows[r] = ",".join(cells)
    p = tmp_path / "edited.csv"
    line = "# asm-demonstration " + json.dumps(head)
    p.write_text("\n".join([line, header, *rows]), encoding="utf-8")
    try:
        d = Demonstration.from_csv(p)
    except ValueError as exc:  # FileFormatError or a content error, naming the file
        assert repr(str(p)) in str(exc), str(exc)
        return
    for a in (d.t, d.motion, d.wrench, d.velocities, d.accelerations, d.param_vector()):
        assert np.all(np.isfinite(a))


def test_saving_beside_a_folder_of_the_same_stem_appends_npz(files, tmp_path):
    (tmp_path / "model").mkdir()  # "model" is a folder; the archive is model.npz beside it
    persistence.save(files["lwr"][0], tmp_path / "model")
    assert (tmp_path / "model.npz").is_file()
    p = files["library"][0].save(tmp_path / "model")
    assert p == tmp_path / "model.npz" and len(DemonstrationLibrary.load(p)) == 3


_UNDER_A_LIMIT = """
import resource, sys
from asm import persistence
limit = int(sys.argv[2])
resource.setrlimit(resource.RLIMIT_DATA, (limit, resource.getrlimit(resource.RLIMIT_DATA)[1]))
try:
    persistence.load(sys.argv[1], max_bytes=2**40)  # the size bound raised: memory decides
except persistence.FileFormatError as exc:
    print("FileFormatError:", exc)
"""


def test_under_a_memory_limit_no_memory_error_escapes(tmp_path):
    """A real limit (RLIMIT_DATA 400 MiB) and an archive declaring 600 MiB, bound raised."""
    import subprocess
    import sys

    resource = pytest.importorskip("resource")
    if resource.getrlimit(resource.RLIMIT_DATA)[1] not in (resource.RLIM_INFINITY,):
        pytest.skip("RLIMIT_DATA already capped")
    p = tmp_path / "bomb.npz"
    _zip_bomb(p, 600 * 1024**2)
    out = subprocess.run(
        [sys.executable, "-c", _UNDER_A_LIMIT, str(p), str(400 * 1024**2)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "FileFormatError:" in out.stdout and "do not fit in the memory" in out.stdout
    assert repr(str(p)) in out.stdout
