"""The replay file examples/c/replay.c reads, and the outputs it writes: little-endian
doubles, a header with the law and its parameters by FMU name (module docstring of
replay.c)."""

import struct

import numpy as np

from smcstudy.core import cosim, models

# The C API's law numbers (SMC_LAW_* in laws-c/include/smc_laws.h): the packaging order.
LAW_NUMBER = {name: k + 1 for k, name in enumerate(models.CONTROLLERS)}
NAME_BYTES = 32
RECORD = 8  # t, h, q[3], dq[3]
OUTPUT = 6  # tau[3], S[3]


def parameters(controller, overrides=None):
    """Every parameter of the controller FMU by name with the value the loop runs it at: its
    start value unless `overrides` sets it (the loop's controller parameters)."""
    from fmpy import read_model_description
    md = read_model_description(str(cosim.ROOT / "modelDescription" / f"{controller}.xml"))
    start = cosim.start_values(controller)
    names = [v.name for v in md.modelVariables if v.causality == "parameter"]
    return [(n, float((overrides or {}).get(n, start[n]))) for n in names]


def header(controller, params, steps):
    """The header bytes: magic, law, the parameters, the number of steps."""
    out = [b"SMCR", struct.pack("<ii", LAW_NUMBER[controller], len(params))]
    for name, value in params:
        raw = name.encode()
        if len(raw) >= NAME_BYTES:
            raise ValueError(f"parameter name {name!r} is longer than {NAME_BYTES - 1} bytes")
        out.append(raw.ljust(NAME_BYTES, b"\0") + struct.pack("<d", value))
    out.append(struct.pack("<i", steps))
    return b"".join(out)


def records(t, h, q, dq):
    """One record per step: t, h, q[3], dq[3] (arrays with one row per step)."""
    rows = np.column_stack([t, h, q, dq]).astype("<f8")
    assert rows.shape[1] == RECORD
    return rows.tobytes()


def record(t, h, q, dq):
    """One step's record."""
    return np.array([t, h, *q, *dq], dtype="<f8").tobytes()


def outputs(raw):
    """tau and S, one row per step, from the bytes replay.c wrote."""
    a = np.frombuffer(raw, dtype="<f8")
    if a.size % OUTPUT:
        raise ValueError(f"{a.size} doubles are not whole steps of {OUTPUT}")
    a = a.reshape(-1, OUTPUT)
    return a[:, :3], a[:, 3:]
