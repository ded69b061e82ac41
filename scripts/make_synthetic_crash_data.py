"""Write the synthetic barrier-test data shipped in src/escs/data/.

No public Toyota Yaris FE data can be shipped, so `escs` ships made-up data
with known parameters instead: the lumped-parameter model with failure point,
m x'' = -(f_p + k x), with the paper's Table 2-3 values (1247 kg, 15.6464 m/s,
k = 894.3 kN/m, f_p = 14.10 kN), sampled at 20 kHz with Gaussian noise of
0.5 m/s^2 on the acceleration (seed 2026). Two files hold the same samples:

- synthetic-barrier-pulse.csv: time [s], acceleration [m/s^2] (to 10 % past the peak);
- synthetic-barrier-force-deformation.csv: deformation [m], force [N] = -m a,
  up to peak deformation.

    python scripts/make_synthetic_crash_data.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from escs._io import write_csv
from escs.analysis.crashtest import synthetic_pulse

MASS, SPEED = 1247.0, 15.6464
OUT = Path(__file__).resolve().parents[1] / "src" / "escs" / "data"


def main() -> None:
    """Write both CSV files."""
    time, acceleration, deformation = synthetic_pulse(
        mass=MASS, speed=SPEED, noise=0.5, sample_rate=20e3, seed=2026
    )
    write_csv(
        OUT / "synthetic-barrier-pulse.csv",
        ["time", "acceleration"],
        ([f"{t:.6f}", f"{a:.6f}"] for t, a in zip(time, acceleration, strict=True)),
    )
    peak = int(np.argmax(deformation))
    write_csv(
        OUT / "synthetic-barrier-force-deformation.csv",
        ["deformation", "force"],
        (
            [f"{d:.8f}", f"{-MASS * a:.3f}"]
            for d, a in zip(deformation[: peak + 1], acceleration[: peak + 1], strict=True)
        ),
    )


if __name__ == "__main__":
    main()
