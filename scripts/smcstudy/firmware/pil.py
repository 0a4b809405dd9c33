"""Processor in the loop: the plant FMU on the host, the law as firmware on the emulated
board, in lock-step through two FIFOs the firmware opens by semihosting. Each step the host
writes the plant's outputs at t_k, waits for the firmware's torque, sets it on the plant and
steps the plant: the study's Gauss-Seidel loop with the controller FMU replaced by the board
(docs/firmware.md). The same program runs on a real board with the FIFOs swapped for a
serial line."""

import os
import pathlib
import subprocess
import tempfile

import numpy as np

from smcstudy.core import cosim
from smcstudy.core.slave import Slave
from smcstudy.firmware import board, record, replayfile


def _read(f, n):
    """Exactly n bytes from the FIFO, or an error naming how many came."""
    out = b""
    while len(out) < n:
        chunk = f.read(n - len(out))
        if not chunk:
            raise RuntimeError(f"the firmware stopped answering after {len(out)} of {n} bytes")
        out += chunk
    return out


def closed_loop(controller, scenario, steps=record.STEPS, where="m4"):
    """The loop over `steps` steps with the law on `where` ("m4": the board under qemu, or
    "host"): q, dq at t_0..t_{steps-1} and the torque the firmware gave at each."""
    t, h = cosim.communication_points(steps, cosim.STEP)
    plant = Slave(cosim.fmu("SphericalMotor"), name="plant").start(cosim.SCENARIOS[scenario])
    p_out, p_in = plant.vrs(cosim.Q + cosim.DQ), plant.vrs(cosim.TAU)
    rows = np.empty((steps, 12))
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        for name in ("in.fifo", "out.fifo"):
            os.mkfifo(d / name)
        args = ["in.fifo", "out.fifo"]
        cmd = [str(board.HOST)] + args if where == "host" else board.qemu(board.M4, args)
        proc = subprocess.Popen(cmd, cwd=d, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)
        try:
            with open(d / "in.fifo", "wb", buffering=0) as to_fw:
                to_fw.write(replayfile.header(controller, replayfile.parameters(controller), steps))
                with open(d / "out.fifo", "rb", buffering=0) as from_fw:
                    for k in range(steps):
                        y = list(plant.get_real(p_out))
                        to_fw.write(replayfile.record(t[k], h[k], y[:3], y[3:6]))
                        tau, _ = replayfile.outputs(_read(from_fw, 8 * replayfile.OUTPUT))
                        rows[k, :6], rows[k, 6:9] = y, tau[0]
                        plant.set_real(p_in, list(tau[0]))
                        plant.fmu.doStep(t[k], h[k])
            proc.wait(timeout=board.TIMEOUT)
        finally:
            if proc.poll() is None:
                proc.kill()
            plant.close()
        if proc.returncode != 0:
            raise RuntimeError(f"the firmware failed ({proc.returncode}): {proc.stderr.read().decode().strip()}")
    return {"q": rows[:, :3], "dq": rows[:, 3:6], "tau": rows[:, 6:9]}
