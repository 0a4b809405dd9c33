"""The controller gains the sweep varies, and the FMU variables each one sets (shared by
the client and the workers, so it imports nothing)."""

GAINS = ["K", "phi", "Ka", "Kb", "Kf", "Ge", "k1", "k2"]
SCALAR = {"Ge"}  # one value for all axes; the others are set on each axis [1..3]


def variables(gain):
    """The controller variables a gain sets."""
    return [gain] if gain in SCALAR else [f"{gain}[{i}]" for i in (1, 2, 3)]
