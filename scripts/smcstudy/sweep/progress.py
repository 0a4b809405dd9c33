"""The sweep's progress line while runs come in: runs done / total, runs per second and the
time left, redrawn in place at most twice a second on a terminal (stderr), and silent when
stderr is not one (a log or a pipe gets no frames)."""

import sys
import time


class Progress:
    def __init__(self, total, stream=None, every=0.5):
        self.total, self.done = total, 0
        self.stream = stream if stream is not None else sys.stderr
        self.on = self.stream.isatty()
        self.every, self.t0, self.shown = every, time.monotonic(), -1.0

    def line(self, now):
        rate = self.done / max(now - self.t0, 1e-9)
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        eta = f"{left:.0f} s left" if left != float("inf") else "time left unknown"
        return f"  runs {self.done}/{self.total}, {rate:.1f} runs/s, {eta}"

    def add(self, n):
        self.done += n
        now = time.monotonic()
        if self.on and (now - self.shown >= self.every or self.done >= self.total):
            self.shown = now
            self.stream.write("\r" + self.line(now).ljust(60))
            self.stream.flush()

    def close(self):
        if self.on and self.shown >= 0:
            self.stream.write("\n")
            self.stream.flush()
