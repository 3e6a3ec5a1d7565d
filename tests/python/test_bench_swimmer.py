# SPDX-License-Identifier: MIT
"""bench/swimmer_vs_mujoco.py (docs/envs.md, Against MuJoCo's Swimmer) runs and reports a row for
each engine and environment; its three-link swimmer model loads and swims."""
import os
import subprocess
import sys

import lighthill as lh

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.normpath(os.path.join(HERE, "..", "..", "bench"))


def test_swimmer3_swims():
    m = lh.Model.load(os.path.join(BENCH, "swimmer3.json"))
    assert (m.nmod, m.njnt, m.nmotor) == (2, 2, 2)
    assert lh.swim(m, duration=4).speed_mps > 0.1


def test_swimmer_vs_mujoco_quick():
    cli = os.environ.get("LIGHTHILL_CLI") or os.path.join(BENCH, "..", "build", "lighthill")
    exe = os.path.join(os.path.dirname(cli), "bench_mujoco_swimmer")
    p = subprocess.run([sys.executable, os.path.join(BENCH, "swimmer_vs_mujoco.py"), "--quick",
                        "--mujoco-bin", exe], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    rows = [ln.split("|")[1:-1] for ln in p.stdout.splitlines() if ln.startswith("| ")]
    names = [r[0].strip() for r in rows[1:]]
    want = ["lighthill swimmer3, bare Simulation.step(0.0005, 40)",
            "lighthill AmphiBot III dt 5e-3, VectorSwimEnv(4)", "lighthill swimmer3, SwimEnv",
            "lighthill swimmer3, VectorSwimEnv(1)", "lighthill swimmer3, VectorSwimEnv(4)",
            "lighthill AmphiBot III, VectorSwimEnv(4)"]
    assert all(w in names for w in want), names
    if os.path.isfile(exe):  # built where MuJoCo is found
        assert sum(n.startswith("MuJoCo 2.") for n in names) == 2, p.stdout
    for r in rows[1:]:
        assert all(float(v) > 0 for v in r[1:]), r
