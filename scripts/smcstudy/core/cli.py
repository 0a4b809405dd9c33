"""What the study side's command lines share."""

import argparse


class Parser(argparse.ArgumentParser):
    """Bad options end in one line on stderr (exit 2), before anything is written."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")
