"""The drive's variants: the Actuator parameters a gain sweep or a container may set away
from their start values (docs/spec.md section 6), and how a variant is named in file names
and sentences. One place, so a sweep's folder, its container and its report agree."""

# mu first: the sweeps that set mu alone keep the names (and ids) they had before delay.
SETTABLE = ("mu", "delay")


def overrides(values):
    """{name: value} of the SETTABLE names set (not None) in `values` (a dict or a namespace)."""
    get = values.get if isinstance(values, dict) else lambda k: getattr(values, k, None)
    return {k: get(k) for k in SETTABLE if get(k) is not None}


def tag(actuator, sep="_"):
    """'_mu10ms', '_delay1ms', ...: empty at the defaults."""
    return "".join(f"{sep}{k}{actuator[k] * 1e3:g}ms" for k in SETTABLE if k in actuator)


def phrase(actuator):
    """'mu = 10 ms', 'delay = 1 ms', ...: empty at the defaults."""
    return ", ".join(f"{k} = {actuator[k] * 1e3:g} ms" for k in SETTABLE if k in actuator)
