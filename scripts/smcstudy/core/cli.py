"""What the study side's command lines share."""

import argparse


class Parser(argparse.ArgumentParser):
    """Bad options end in one line on stderr (exit 2), before anything is written."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def whole_steps(total, step):
    """Whether `total` [s] is a whole number of steps of `step` [s] (to rounding)."""
    return abs(total / step - round(total / step)) <= 1e-9
