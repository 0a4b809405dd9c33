"""The drive's variants: the Actuator parameters a gain sweep or a container may set away
from their start values (docs/spec.md section 6), and how a variant is named in file names
and sentences. One place, so a sweep's folder, its container and its report agree."""

# mu first: the sweeps that set mu alone keep the names (and ids) they had before delay.
SETTABLE = ("mu", "delay")


def overrides(options):
    """{name: value} of the SETTABLE names an argparse namespace sets (not None)."""
    return {k: getattr(options, k) for k in SETTABLE if getattr(options, k, None) is not None}


def checked(actuator):
    """`actuator` in SETTABLE's order; a name outside SETTABLE is an error, not ignored."""
    unknown = sorted(set(actuator) - set(SETTABLE))
    if unknown:
        raise ValueError(f"the Actuator's {', '.join(unknown)}: a drive sets only {', '.join(SETTABLE)}")
    return {k: actuator[k] for k in SETTABLE if k in actuator}


def tag(actuator, sep="_"):
    """'_mu10ms', '_delay1ms', ...: empty at the defaults."""
    return "".join(f"{sep}{k}{actuator[k] * 1e3:g}ms" for k in SETTABLE if k in actuator)


def phrase(actuator):
    """'mu = 10 ms', 'delay = 1 ms', ...: empty at the defaults."""
    return ", ".join(f"{k} = {actuator[k] * 1e3:g} ms" for k in SETTABLE if k in actuator)
