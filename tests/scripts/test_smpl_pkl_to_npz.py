#!/usr/bin/env python3
"""Tests of scripts/smpl_pkl_to_npz.py on fake SMPL-style pickles.

Usage: test_smpl_pkl_to_npz.py path/to/smpl_pkl_to_npz.py

The pickles are built with stand-in classes registered in sys.modules under chumpy's and
scipy's module names, pickled with protocol 2 as the official files are, so the
converter sees the same class references and state layout (Ch: __dict__ with 'x';
csc/csr: data, indices, indptr, _shape; coo: row, col, data, _shape) without chumpy or
scipy installed. Exits non-zero if any test fails.
"""

import collections
import os
import pickle
import subprocess
import sys
import tempfile
import types
import unittest

import numpy as np

CONVERTER = None  # set from the command line


def register_module(name, **classes):
    """Creates module `name` (and its parents) in sys.modules holding `classes`."""
    parts = name.split(".")
    for depth in range(1, len(parts) + 1):
        sys.modules.setdefault(".".join(parts[:depth]), types.ModuleType(".".join(parts[:depth])))
    module = sys.modules[name]
    for class_name, cls in classes.items():
        cls.__module__ = name
        cls.__qualname__ = class_name
        cls.__name__ = class_name
        setattr(module, class_name, cls)
    return module


class FakeCh:
    """Pickles like chumpy.ch.Ch: its __dict__ minus the weak references."""

    def __init__(self, x):
        self.x = np.asarray(x, dtype=np.float64)
        self._dirty_vars = set()
        self._itr = None
        self._depends_on_deps = {}
        self._make_dense = False
        self._make_sparse = False


class FakeCompressed:
    """Pickles like scipy.sparse csc_matrix / csr_matrix (default object pickling)."""

    def __init__(self, dense, kind):
        dense = np.asarray(dense, dtype=np.float64)
        major = dense.T if kind == "csc" else dense  # csc compresses columns
        data, indices, indptr = [], [], [0]
        for line in major:
            nonzero = np.flatnonzero(line)
            indices.extend(nonzero)
            data.extend(line[nonzero])
            indptr.append(len(indices))
        self.data = np.array(data)
        self.indices = np.array(indices, dtype=np.int32)
        self.indptr = np.array(indptr, dtype=np.int32)
        self._shape = dense.shape
        self.maxprint = 50


class FakeCoo:
    def __init__(self, dense):
        dense = np.asarray(dense, dtype=np.float64)
        self.row, self.col = [np.asarray(a, dtype=np.int32) for a in np.nonzero(dense)]
        self.data = dense[self.row, self.col]
        self._shape = dense.shape
        self.maxprint = 50


def make_class(base, name):
    return type(name, (base,), {})


Ch = make_class(FakeCh, "Ch")
CscNew = make_class(FakeCompressed, "csc_matrix")
CscOld = make_class(FakeCompressed, "csc_matrix")
Csr = make_class(FakeCompressed, "csr_matrix")
Coo = make_class(FakeCoo, "coo_matrix")
register_module("chumpy.ch", Ch=Ch)
register_module("scipy.sparse._csc", csc_matrix=CscNew)
register_module("scipy.sparse.csc", csc_matrix=CscOld)
register_module("scipy.sparse._csr", csr_matrix=Csr)
register_module("scipy.sparse._coo", coo_matrix=Coo)


def random_model(num_vertices=8, num_joints=3, num_shapes=2, seed=0):
    """Plain arrays of a small SMPL-like model (kintree_table as SMPL's: uint32 root id)."""
    rng = np.random.default_rng(seed)
    weights = rng.random((num_vertices, num_joints))
    weights[weights < 0.3] = 0.0
    weights[:, 0] += 0.1
    weights /= weights.sum(axis=1, keepdims=True)
    regressor = rng.random((num_joints, num_vertices))
    regressor[regressor < 0.6] = 0.0
    regressor[:, 0] += 0.1
    regressor /= regressor.sum(axis=1, keepdims=True)
    parents = np.array([4294967295] + list(range(num_joints - 1)), dtype=np.uint32)
    return {
        "v_template": rng.standard_normal((num_vertices, 3)),
        "shapedirs": rng.standard_normal((num_vertices, 3, num_shapes)) * 0.01,
        "posedirs": rng.standard_normal((num_vertices, 3, 9 * (num_joints - 1))) * 0.01,
        "J_regressor": regressor,
        "weights": weights,
        "kintree_table": np.stack([parents, np.arange(num_joints, dtype=np.uint32)]),
        "f": rng.integers(0, num_vertices, size=(4, 3)).astype(np.uint32),
        "hands_components": rng.standard_normal((2, 6)),
    }


def smpl_style_content(model, sparse_class=CscNew):
    """The dict an official .pkl holds: chumpy shapedirs/weights, a sparse J_regressor."""
    content = dict(model)
    content["shapedirs"] = Ch(model["shapedirs"])
    content["weights"] = Ch(model["weights"])
    if sparse_class is Coo:
        content["J_regressor"] = Coo(model["J_regressor"])
    else:
        kind = "csr" if sparse_class is Csr else "csc"
        content["J_regressor"] = sparse_class(model["J_regressor"], kind)
    content["J_regressor_prior"] = CscNew(model["J_regressor"], "csc")
    content["bs_style"] = "lbs"
    content["bs_type"] = "lrotmin"
    content["pose_training_info"] = {"nSubjects_male": 10}
    return content


class ConverterTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.folder.cleanup()

    def path(self, name):
        return os.path.join(self.folder.name, name)

    def write_pickle(self, name, content):
        path = self.path(name)
        with open(path, "wb") as stream:
            pickle.dump(content, stream, protocol=2)
        return path

    def run_converter(self, *arguments):
        return subprocess.run([sys.executable, CONVERTER] + list(arguments),
                              capture_output=True, text=True, timeout=60)

    def convert(self, content, *options):
        source = self.write_pickle("model.pkl", content)
        target = self.path("model.npz")
        result = self.run_converter(source, "-o", target, *options)
        self.assertEqual(result.returncode, 0, result.stderr)
        with np.load(target) as archive:
            return {key: archive[key] for key in archive.files}

    def assert_converted(self, model, arrays, float_type=np.float64):
        for key in ("v_template", "shapedirs", "posedirs", "J_regressor", "weights"):
            self.assertEqual(arrays[key].dtype, float_type, key)
            np.testing.assert_array_equal(arrays[key], model[key].astype(float_type), err_msg=key)
        self.assertEqual(arrays["f"].dtype, np.int32)
        np.testing.assert_array_equal(arrays["f"], model["f"])
        self.assertEqual(arrays["kintree_table"].dtype, np.int64)
        num_joints = model["kintree_table"].shape[1]
        np.testing.assert_array_equal(arrays["kintree_table"],
                                      [[-1] + list(range(num_joints - 1)), list(range(num_joints))])

    def test_smpl_style_pickle_converts_exactly(self):
        model = random_model()
        arrays = self.convert(smpl_style_content(model))
        self.assert_converted(model, arrays)
        self.assertEqual(sorted(arrays), ["J_regressor", "f", "kintree_table", "posedirs", "shapedirs",
                                          "v_template", "weights"])
        self.assertEqual(os.listdir(self.folder.name).count("model.npz"), 1)
        self.assertEqual(sorted(os.listdir(self.folder.name)), ["model.npz", "model.pkl"])

    def test_float32_and_extra_arrays(self):
        model = random_model(seed=1)
        arrays = self.convert(smpl_style_content(model), "--float32", "--keep-extra")
        self.assert_converted(model, arrays, np.float32)
        np.testing.assert_array_equal(arrays["hands_components"], model["hands_components"].astype(np.float32))
        np.testing.assert_array_equal(arrays["J_regressor_prior"], model["J_regressor"].astype(np.float32))
        self.assertNotIn("bs_style", arrays)

    def test_other_sparse_layouts_and_old_scipy_module_names(self):
        for sparse_class in (CscOld, Csr, Coo):
            with self.subTest(sparse_class=sparse_class.__module__ + "." + sparse_class.__name__):
                model = random_model(num_vertices=11, num_joints=4, seed=2)
                self.assert_converted(model, self.convert(smpl_style_content(model, sparse_class)))

    def test_int64_kintree_with_minus_one_and_no_posedirs(self):
        model = random_model(seed=3)
        content = smpl_style_content(model)
        content["kintree_table"] = model["kintree_table"].astype(np.int64)
        content["kintree_table"][0, 0] = -1
        del content["posedirs"]
        arrays = self.convert(content)
        self.assertNotIn("posedirs", arrays)
        np.testing.assert_array_equal(arrays["kintree_table"][0], [-1, 0, 1])

    def assert_fails(self, source, *expected_messages):
        result = self.run_converter(source, "-o", self.path("out.npz"))
        self.assertNotEqual(result.returncode, 0)
        for message in expected_messages:
            self.assertIn(message, result.stderr)
        self.assertNotIn("Traceback", result.stderr)
        self.assertFalse(os.path.exists(self.path("out.npz")))

    def test_garbage_file_fails_with_a_message(self):
        source = self.path("garbage.pkl")
        with open(source, "wb") as stream:
            stream.write(b"this is not a pickle at all\x00\x01\x02")
        self.assert_fails(source, "garbage.pkl: not a Python pickle of an SMPL-family model")

    def test_missing_file_fails(self):
        self.assert_fails(self.path("absent.pkl"), "absent.pkl: cannot read")

    def test_pickle_of_something_else_fails(self):
        self.assert_fails(self.write_pickle("list.pkl", [1, 2, 3]), "holds a list, not the dict")
        content = smpl_style_content(random_model())
        del content["weights"]
        self.assert_fails(self.write_pickle("partial.pkl", content), "no weights, which a body model needs")

    def test_unexpected_classes_are_refused(self):
        content = {"v_template": collections.OrderedDict(a=1)}
        self.assert_fails(self.write_pickle("ordered.pkl", content),
                          "refers to collections.OrderedDict, which an SMPL-family model file does not contain")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: test_smpl_pkl_to_npz.py path/to/smpl_pkl_to_npz.py")
    CONVERTER = os.path.abspath(sys.argv.pop(1))
    program = unittest.main(exit=False, verbosity=2)
    result = program.result
    failed = len(result.failures) + len(result.errors)
    print("%d passed, %d failed" % (result.testsRun - failed, failed))
    sys.exit(0 if result.wasSuccessful() else 1)
