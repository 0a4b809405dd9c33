"""Gain values as short decimals, computed in decimal arithmetic.

A gain point is a run's name and a row's key: it must be the same number on every machine.
NumPy's geomspace and power go through SIMD code paths chosen by the CPU, and their last
bits differ between CPUs; Python's decimal module is software arithmetic, exactly rounded,
the same everywhere. Every value is then rounded to DIGITS significant digits, the digits
the tables print, so a gain reads as what it is (0.0669, not 0.06694329500821695)."""

from decimal import Context, Decimal

DIGITS = 3
_CTX = Context(prec=40)


def _dec(x):
    return Decimal(repr(float(x)))


def short(d, digits=DIGITS):
    """Decimal or float `d` rounded to `digits` significant digits, as a float."""
    return float(format(_CTX.plus(_dec(d) if not isinstance(d, Decimal) else d), f".{digits - 1}e"))


def logspace(low, high, points):
    """`points` values log-spaced from low to high (ends included), each short()."""
    lo, hi = _CTX.log10(_dec(low)), _CTX.log10(_dec(high))
    if points == 1:
        return [short(low)]
    step = _CTX.divide(_CTX.subtract(hi, lo), Decimal(points - 1))
    return [short(_CTX.power(Decimal(10), _CTX.add(lo, _CTX.multiply(step, Decimal(k)))))
            for k in range(points)]


def geometric_mean(a, b):
    """sqrt(a b), short(): the log-space midpoint of two gains."""
    return short(_CTX.sqrt(_CTX.multiply(_dec(a), _dec(b))))


def beyond(edge, inner):
    """edge^2 / inner, short(): one step past `edge`, as far in log as `inner` is inside it."""
    return short(_CTX.divide(_CTX.multiply(_dec(edge), _dec(edge)), _dec(inner)))
