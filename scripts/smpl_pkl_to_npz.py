#!/usr/bin/env python3
"""Convert an official SMPL-family model .pkl (SMPL, SMPL-H, SMPL-X, MANO) to the .npz
layout that humanfit loads (bodymodel/include/humanfit/bodymodel/model_io.h):

  v_template (V,3), shapedirs (V,3,K), posedirs (V,3,9(J-1)), J_regressor (J,V) dense,
  weights (V,J), kintree_table (2,J) int64 with -1 as the root's parent, f (F,3) int32

The official files are Python 2 pickles that hold chumpy.ch.Ch objects and
scipy.sparse matrices. This script needs only numpy: chumpy and scipy classes are
unpickled into small stand-ins that keep their pickled state (a Ch pickles its
__dict__, whose 'x' is the array; a csc/csr matrix pickles data, indices, indptr and
_shape; a coo matrix row, col, data and _shape) and turn it into numpy arrays.

Usage: smpl_pkl_to_npz.py in.pkl -o out.npz [--float32] [--keep-extra]
"""

import argparse
import os
import pickle
import sys
import tempfile

import numpy as np

REQUIRED_KEYS = ("v_template", "shapedirs", "J_regressor", "weights", "kintree_table", "f")
OPTIONAL_KEYS = ("posedirs",)


class ConversionError(Exception):
    """A problem with the input file, reported without a traceback."""


class ChumpyStandIn:
    """Stands in for any chumpy class; a plain Ch keeps its value in state['x']."""

    def __setstate__(self, state):
        self.state = state

    def to_array(self):
        state = getattr(self, "state", None)
        if not isinstance(state, dict) or "x" not in state:
            raise ConversionError(
                "a chumpy object of class %s holds no stored array ('x'); only plain "
                "chumpy.Ch values can be converted without chumpy" % type(self).chumpy_name)
        return np.asarray(state["x"])


class SparseStandIn:
    """Stands in for scipy.sparse csc/csr/coo matrices and densifies them."""

    def __setstate__(self, state):
        self.state = state

    def to_array(self):
        state = self.state
        kind = type(self).sparse_kind
        try:
            shape = tuple(int(n) for n in state["_shape" if "_shape" in state else "shape"])
            data = np.asarray(state["data"])
            dense = np.zeros(shape, dtype=data.dtype if data.dtype.kind == "f" else np.float64)
            if kind == "coo":
                np.add.at(dense, (np.asarray(state["row"]), np.asarray(state["col"])), data)
                return dense
            indices = np.asarray(state["indices"])
            indptr = np.asarray(state["indptr"])
        except (KeyError, TypeError, ValueError) as error:
            raise ConversionError("a scipy.sparse %s_matrix with unexpected state: %s" % (kind, error))
        # csc: indptr runs over columns and indices are rows; csr the other way round.
        outer = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
        rows, columns = (indices, outer) if kind == "csc" else (outer, indices)
        np.add.at(dense, (rows, columns), data)
        return dense


# Functions that pickles of plain data call: old-style object reconstruction, and
# _codecs.encode, which protocol 2 pickles written by Python 3 use for bytes.
_SAFE_FUNCTIONS = {("copy_reg", "_reconstructor"), ("copyreg", "_reconstructor"), ("_codecs", "encode")}
_SAFE_BUILTINS = {"set", "frozenset", "object", "slice", "complex", "bytearray", "list", "dict", "tuple"}


class ModelUnpickler(pickle.Unpickler):
    """Resolves chumpy and scipy.sparse classes to stand-ins, numpy to numpy, and refuses
    anything else (a model file has no other classes, and unpickling arbitrary classes
    could run code)."""

    def find_class(self, module, name):
        if module == "chumpy" or module.startswith("chumpy."):
            return type(name, (ChumpyStandIn,), {"chumpy_name": module + "." + name})
        if module.startswith("scipy.sparse"):
            for kind in ("csc", "csr", "coo"):
                if name == kind + "_matrix" or name == kind + "_array":
                    return type(name, (SparseStandIn,), {"sparse_kind": kind})
            raise ConversionError("unsupported scipy.sparse class %s.%s (supported: csc, csr, coo)"
                                  % (module, name))
        if module == "numpy" or module.startswith("numpy."):
            return super().find_class(module, name)
        if (module, name) in _SAFE_FUNCTIONS:
            return super().find_class(module, name)
        if module in ("__builtin__", "builtins") and name in _SAFE_BUILTINS:
            return super().find_class(module, name)
        raise ConversionError("the pickle refers to %s.%s, which an SMPL-family model file does not "
                              "contain" % (module, name))


def as_array(value, key):
    """A numpy array from an ndarray, a chumpy stand-in or a sparse stand-in."""
    if isinstance(value, (ChumpyStandIn, SparseStandIn)):
        return value.to_array()
    if isinstance(value, np.ndarray):
        return value
    raise ConversionError("'%s' is a %s, not an array" % (key, type(value).__name__))


def load_model_pickle(path):
    try:
        with open(path, "rb") as stream:
            content = ModelUnpickler(stream, encoding="latin1").load()
    except ConversionError as error:
        raise ConversionError("%s: %s" % (path, error))
    except OSError as error:
        raise ConversionError("%s: cannot read: %s" % (path, error.strerror))
    except Exception as error:  # pickle raises many kinds on garbage
        raise ConversionError("%s: not a Python pickle of an SMPL-family model (%s: %s)"
                              % (path, type(error).__name__, error))
    if not isinstance(content, dict):
        raise ConversionError("%s: the pickle holds a %s, not the dict of arrays of an SMPL-family "
                              "model" % (path, type(content).__name__))
    return content


def convert(content, path, float_type, keep_extra):
    """The arrays to write, keyed as in the .npz layout."""
    missing = [key for key in REQUIRED_KEYS if key not in content]
    if missing:
        raise ConversionError("%s: no %s, which a body model needs; the pickle holds: %s"
                              % (path, ", ".join(missing), ", ".join(sorted(map(str, content)))))
    arrays = {}
    for key in REQUIRED_KEYS + OPTIONAL_KEYS:
        if key in content:
            try:
                arrays[key] = as_array(content[key], key)
            except ConversionError as error:
                raise ConversionError("%s: %s" % (path, error))

    for key in ("v_template", "shapedirs", "posedirs", "J_regressor", "weights"):
        if key in arrays:
            arrays[key] = np.ascontiguousarray(arrays[key], dtype=float_type)
    if arrays["v_template"].ndim != 2 or arrays["v_template"].shape[1] != 3:
        raise ConversionError("%s: v_template has shape %s; expected (V, 3)" % (path, arrays["v_template"].shape))

    faces = np.asarray(arrays["f"])
    if faces.size and (faces.min() < 0 or faces.max() > np.iinfo(np.int32).max):
        raise ConversionError("%s: f holds vertex indices outside 0..2^31-1" % path)
    arrays["f"] = faces.astype(np.int32)

    # Row 1 holds joint ids and row 0 each joint's parent id; a parent id that is no
    # joint's id (SMPL: 4294967295 in a uint32 table) marks the root: write it as -1.
    kintree = np.asarray(arrays["kintree_table"]).astype(np.int64)
    if kintree.ndim != 2 or kintree.shape[0] != 2:
        raise ConversionError("%s: kintree_table has shape %s; expected (2, J)" % (path, kintree.shape))
    kintree[0, ~np.isin(kintree[0], kintree[1])] = -1
    arrays["kintree_table"] = kintree

    if keep_extra:
        for key, value in content.items():
            if key in arrays or not isinstance(key, str):
                continue
            try:
                extra = as_array(value, key)
            except ConversionError:
                continue  # strings and other non-array entries
            if extra.dtype.kind == "f":
                extra = extra.astype(float_type)
            if extra.dtype.kind in "biuf":
                arrays[key] = extra
    return arrays


def write_npz_atomically(path, arrays):
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(handle, "wb") as stream:
            np.savez_compressed(stream, **arrays)
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Convert an SMPL/SMPL-H/SMPL-X/MANO .pkl to humanfit's .npz model layout "
                    "(needs only numpy).")
    parser.add_argument("input", help="the official model .pkl")
    parser.add_argument("-o", "--output", required=True, help="the .npz to write")
    parser.add_argument("--float32", action="store_true", help="write floats as float32 (default float64)")
    parser.add_argument("--keep-extra", action="store_true",
                        help="also copy the pickle's other numeric arrays (e.g. hands_components)")
    options = parser.parse_args(argv)
    float_type = np.float32 if options.float32 else np.float64
    try:
        content = load_model_pickle(options.input)
        arrays = convert(content, options.input, float_type, options.keep_extra)
        write_npz_atomically(options.output, arrays)
    except ConversionError as error:
        print("smpl_pkl_to_npz: error: %s" % error, file=sys.stderr)
        return 1
    except OSError as error:
        print("smpl_pkl_to_npz: error: cannot write %s: %s" % (options.output, error.strerror), file=sys.stderr)
        return 1
    shapes = ", ".join("%s %s" % (key, "x".join(map(str, value.shape))) for key, value in sorted(arrays.items()))
    print("wrote %s: %s" % (options.output, shapes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
