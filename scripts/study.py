"""The main job. Until the controller FMUs exist it is a demonstration of the plant FMU
under fmpy: a scripted torque and the disturbance drive the spherical motor for 2 s; the
trace goes to results/plant_demo.csv and a plot to results/plant_demo.png."""

import csv
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "fmu-tests"))
from slave import Slave, vec  # noqa: E402

RESULTS = ROOT / "results"


def torque(t):
    # A slow sweep on each axis: enough to tumble the rotor through large angles.
    return [0.01 * math.sin(2 * math.pi * 0.5 * t), 0.004 * math.cos(2 * math.pi * 0.3 * t), 0.002]


def plant_demo(stop=2.0, step=1e-3):
    plant = Slave(ROOT / "target" / "fmu" / "SphericalMotor.fmu", name="plant")
    names = vec("q") + vec("dq") + vec("shaft") + vec("tau_dist") + ["energy"]
    try:
        plant.start({"disturbance_std": 0.05})
        tau = plant.vrs(vec("tau"))
        n = round(stop / step)
        rows = []
        for k in range(n + 1):
            t = k * step
            u = torque(t)
            rows.append([t] + u + list(plant.get(names)))
            if k < n:
                plant.fmu.setReal(tau, u)
                plant.fmu.doStep(t, step)
            if k % (n // 10) == 0:
                print(f"  plant demo: t = {t:.2f} s", flush=True)
    finally:
        plant.close()
    RESULTS.mkdir(exist_ok=True)
    header = ["time"] + vec("tau") + names
    with open(RESULTS / "plant_demo.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    a = np.array(rows)
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for i, axis in enumerate(["alpha", "beta", "gamma"]):
        ax[0].plot(a[:, 0], a[:, 4 + i], label=axis)
    ax[0].set_ylabel("q [rad]")
    ax[0].legend()
    for i, c in enumerate("xyz"):
        ax[1].plot(a[:, 0], a[:, 10 + i], label=f"shaft {c}")
    ax[1].set_ylabel("shaft direction")
    ax[1].legend()
    ax[2].plot(a[:, 0], a[:, -1])
    ax[2].set_ylabel("kinetic energy [J]")
    ax[2].set_xlabel("time [s]")
    fig.suptitle("SphericalMotor.fmu under fmpy: scripted torque + disturbance")
    fig.tight_layout()
    fig.savefig(RESULTS / "plant_demo.png", dpi=110)
    print(f"wrote {RESULTS / 'plant_demo.csv'} and {RESULTS / 'plant_demo.png'}")


if __name__ == "__main__":
    plant_demo()
