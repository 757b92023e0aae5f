"""FANN 2.2.0 in double precision (``libdoublefann``, Debian's ``libfann-dev``) through ctypes:
the library the original NFAC code trained with, set up as the engine's ``rprop=fann`` fits it.

A ``Net`` is a FANN network of ``inputs -> hidden -> 1`` with the engine's units: hidden units
``FANN_SIGMOID_SYMMETRIC`` at steepness 0.5 (tanh(x / 2)), the output ``FANN_LINEAR`` (a critic)
or ``FANN_SIGMOID_SYMMETRIC`` at steepness 1 (tanh, an actor), trained by ``FANN_TRAIN_RPROP``
with FANN's own defaults for its constants. Its weights are read and written in the engine's
flat layout (``nfac.engine.nets.MLP.unpack``: W1 [in, H], b1 [H], W2 [H], b2), so one parameter
vector starts both. ``train_epoch`` is one ``fann_train_epoch``: FANN's own C loop over the
samples, then one Rprop step; there is no stopping rule (the caller counts epochs). ``train`` runs
many such epochs in FANN's C loop (``fann_train_on_data``), for timing without ctypes calls.

Used by ``tests/test_fann_oracle.py`` (the engine's fits against FANN's, weight for weight) and
``benchmarks/bench_fann.py`` (their speed). ``load()`` returns None where the library is absent.
"""

from __future__ import annotations

import ctypes
import ctypes.util

import numpy as np

LINEAR, SIGMOID_SYMMETRIC = 0, 5  # enum fann_activationfunc_enum
TRAIN_RPROP = 2  # enum fann_train_enum
ERRORFUNC = {"squared": 0, "tanh": 1}  # FANN_ERRORFUNC_LINEAR, FANN_ERRORFUNC_TANH
HIDDEN_STEEPNESS = 0.5  # tanh(x / 2): the engine's hidden unit without LeCun's option


class Connection(ctypes.Structure):  # struct fann_connection, fann_type = double
    _fields_ = [
        ("from_neuron", ctypes.c_uint),
        ("to_neuron", ctypes.c_uint),
        ("weight", ctypes.c_double),
    ]


_LIB: list = []


def load() -> ctypes.CDLL | None:
    """libdoublefann, with the signatures used here; None where it is not installed."""
    if not _LIB:
        name = ctypes.util.find_library("doublefann")
        lib = ctypes.CDLL(name) if name else None
        if lib is not None:
            ann, data, uint, dbl = ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_double
            sigs = {
                "fann_create_standard_array": (ann, [uint, ctypes.POINTER(uint)]),
                "fann_destroy": (None, [ann]),
                "fann_set_training_algorithm": (None, [ann, ctypes.c_int]),
                "fann_set_train_error_function": (None, [ann, ctypes.c_int]),
                "fann_set_activation_function_hidden": (None, [ann, ctypes.c_int]),
                "fann_set_activation_function_output": (None, [ann, ctypes.c_int]),
                "fann_set_activation_steepness_hidden": (None, [ann, dbl]),
                "fann_set_activation_steepness_output": (None, [ann, dbl]),
                "fann_get_total_connections": (uint, [ann]),
                "fann_get_connection_array": (None, [ann, ctypes.POINTER(Connection)]),
                "fann_set_weight_array": (None, [ann, ctypes.POINTER(Connection), uint]),
                "fann_train_epoch": (ctypes.c_float, [ann, data]),
                "fann_train_on_data": (None, [ann, data, uint, uint, ctypes.c_float]),
                "fann_run": (ctypes.POINTER(dbl), [ann, ctypes.POINTER(dbl)]),
                "fann_create_train": (data, [uint, uint, uint]),
                "fann_destroy_train": (None, [data]),
            }
            for fn, (restype, argtypes) in sigs.items():
                getattr(lib, fn).restype, getattr(lib, fn).argtypes = restype, argtypes
        _LIB.append(lib)
    return _LIB[0]


class TrainData(ctypes.Structure):  # struct fann_train_data (fann_train.h), fann_type = double
    _fields_ = [
        ("errno_f", ctypes.c_int),
        ("error_log", ctypes.c_void_p),
        ("errstr", ctypes.c_char_p),
        ("num_data", ctypes.c_uint),
        ("num_input", ctypes.c_uint),
        ("num_output", ctypes.c_uint),
        ("input", ctypes.POINTER(ctypes.POINTER(ctypes.c_double))),
        ("output", ctypes.POINTER(ctypes.POINTER(ctypes.c_double))),
    ]


class Data:
    """A ``fann_train_data`` holding ``x [N, in]`` and targets ``y [N]`` (FANN's own arrays)."""

    def __init__(self, x: np.ndarray, y: np.ndarray):
        self.lib = load()
        n, ni = x.shape
        self.ptr = self.lib.fann_create_train(n, ni, 1)
        data = ctypes.cast(self.ptr, ctypes.POINTER(TrainData)).contents
        for t in range(n):
            for i in range(ni):
                data.input[t][i] = float(x[t, i])
            data.output[t][0] = float(y[t])

    def __del__(self):
        self.lib.fann_destroy_train(self.ptr)


class Net:
    """A FANN network ``inputs -> hidden -> 1`` set up as the engine's fit (module docstring)."""

    def __init__(self, inputs: int, hidden: int, squash_output: bool, error: str = "squared"):
        self.lib, self.inputs, self.hidden = load(), inputs, hidden
        layers = (ctypes.c_uint * 3)(inputs, hidden, 1)
        self.ptr = self.lib.fann_create_standard_array(3, layers)
        lib, ann = self.lib, self.ptr
        lib.fann_set_training_algorithm(ann, TRAIN_RPROP)
        lib.fann_set_train_error_function(ann, ERRORFUNC[error])
        lib.fann_set_activation_function_hidden(ann, SIGMOID_SYMMETRIC)
        lib.fann_set_activation_steepness_hidden(ann, HIDDEN_STEEPNESS)
        lib.fann_set_activation_function_output(ann, SIGMOID_SYMMETRIC if squash_output else LINEAR)
        lib.fann_set_activation_steepness_output(ann, 1.0)
        self.size = lib.fann_get_total_connections(ann)
        assert self.size == (inputs + 1) * hidden + hidden + 1
        self._connections = (Connection * self.size)()
        lib.fann_get_connection_array(ann, self._connections)
        # neurons are numbered layer by layer, each layer's bias neuron last: inputs 0..in-1,
        # bias in; hidden in+1..in+H, bias in+H+1; the output in+H+2. The engine's position
        # of each connection's weight:
        self._position = np.array(
            [self._flat(c.from_neuron, c.to_neuron) for c in self._connections]
        )
        assert sorted(self._position) == list(range(self.size))

    def _flat(self, source: int, target: int) -> int:
        ni, nh = self.inputs, self.hidden
        if target <= ni + nh:  # into hidden unit j, from input i or the bias
            j = target - ni - 1
            return source * nh + j if source < ni else ni * nh + j
        return (ni + 1) * nh + source - ni - 1  # into the output: from hidden j, or the bias

    @property
    def weights(self) -> np.ndarray:
        """The weights in the engine's flat layout."""
        self.lib.fann_get_connection_array(self.ptr, self._connections)
        out = np.empty(self.size)
        out[self._position] = [c.weight for c in self._connections]
        return out

    @weights.setter
    def weights(self, theta: np.ndarray) -> None:
        for c, m in zip(self._connections, self._position, strict=True):
            c.weight = float(theta[m])
        self.lib.fann_set_weight_array(self.ptr, self._connections, self.size)

    def train_epoch(self, data: Data) -> float:
        """One ``fann_train_epoch``: FANN's MSE (a float) of the epoch, after its Rprop step."""
        return self.lib.fann_train_epoch(self.ptr, data.ptr)

    def train(self, data: Data, epochs: int) -> None:
        """``epochs`` epochs in FANN's own C loop (``fann_train_on_data``: ``fann_train_epoch``
        until the MSE is 0, which it never is here, with no reports)."""
        self.lib.fann_train_on_data(self.ptr, data.ptr, epochs, 0, 0.0)

    def run(self, x: np.ndarray) -> np.ndarray:
        """The outputs on ``x [N, in]`` (``fann_run``)."""
        row = (ctypes.c_double * self.inputs)()
        out = np.empty(len(x))
        for t, xt in enumerate(x):
            row[:] = [float(v) for v in xt]
            out[t] = self.lib.fann_run(self.ptr, row)[0]
        return out

    def __del__(self):
        self.lib.fann_destroy(self.ptr)
