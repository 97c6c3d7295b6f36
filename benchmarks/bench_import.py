"""Peak memory and wall time of ``granshock import`` on synthetic LAMMPS dumps.

    python -m benchmarks.run import_memory
    python -m benchmarks.bench_import [--grains N --frames F] [--scaling-only]

The dump (written to $TMPDIR, deleted after each measurement) is a triangular
lattice of equal disks, every contact overlapped by 1e-3 d, with a piston of
two columns (type 2) moving at u_P, a far wall of two columns (type 3), and a
front running through it at 0.8 of the box per run: grains behind it move at
u_P (their velocity lines), grains ahead are at rest. A frame is made from two
pre-formatted copies of the atom lines (at rest and moving) and the piston's
lines written anew, so a 10^6-grain frame is written in well under a second.
Each import runs as its own process (the command as a user runs it, with its
analysis); its peak RSS is the kernel's ``ru_maxrss`` of that child (os.wait4).
Results: benchmarks/results/import_memory.json (CPU model and load average
with them, benchmarks.common.write).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.common import RESULTS, ROOT, write

DELTA = 1e-3  # [d] the lattice's overlap
U_P = 1e-3  # [d/t] the piston's speed
ROWS_PER_1000 = 0.2  # lattice rows per 1000 grains (10^6 grains: 200 rows, 5000 columns)
BOUND_BYTES = 2 * 1024**3  # the bound: 10^6 grains x 100 frames within 2 GB
# (grains, frames): frames at 10^5 (the moduli measured, --moduli auto), grains at 10
# frames (3 x 10^5 and 10^6: beyond auto's moduli)
SCALING = [(100_000, 10), (100_000, 40), (300_000, 10), (1_000_000, 10)]
FULL = (1_000_000, 100)
LINE_FORMAT = "%d %d %.12g %.12g %.6g %.6g %.3g"


def lattice(n: int) -> tuple[np.ndarray, int, int]:
    """Positions of about ``n`` disks (R = 1/2) in columns along y, every contact DELTA;
    (pos, columns, rows)."""
    rows = max(20, round(ROWS_PER_1000 * n / 1000))
    cols = max(8, n // rows)
    a = 1.0 - DELTA
    x = np.repeat(np.arange(cols) * a * math.sqrt(3.0) / 2.0 + 0.5, rows)
    y = (np.tile(np.arange(rows), cols) + 0.5 * np.repeat(np.arange(cols) % 2, rows)) * a
    return np.c_[x, y], cols, rows


def lines(ids, types, pos, vx) -> tuple[bytes, np.ndarray]:
    """The atom lines and the byte offset where each starts (and the end)."""
    buf = io.BytesIO()
    np.savetxt(buf, np.c_[ids, types, pos, vx, np.zeros(len(ids)), np.full(len(ids), 0.5)],
               fmt=LINE_FORMAT)
    data = buf.getvalue()
    ends = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == ord("\n")) + 1
    return data, np.r_[0, ends]


def write_dump(path: Path, n: int, frames: int) -> dict:
    """The synthetic dump at ``path``: its atoms, frames and bytes."""
    pos, cols, rows = lattice(n)
    types = np.ones(len(pos), dtype=np.int64)
    types[: 2 * rows] = 2
    types[-2 * rows:] = 3
    ids = np.arange(1, len(pos) + 1)
    ly = rows * (1.0 - DELTA)
    lx = float(pos[-1, 0] + 0.5)
    body = slice(2 * rows, len(pos))  # every atom but the piston, by increasing x
    rest, rest_at = lines(ids[body], types[body], pos[body], np.zeros(len(pos) - 2 * rows))
    moving, moving_at = lines(ids[body], types[body], pos[body],
                              np.full(len(pos) - 2 * rows, U_P))
    duration = 0.8 * lx / 0.2  # a front at ~0.2 d/t (c_L of such a lattice ~ 0.2)
    written = 0
    with open(path, "wb") as f:
        for k in range(frames):
            t = duration * k / max(frames - 1, 1)
            front = 0.8 * (len(pos) - 4 * rows) * k / max(frames - 1, 1)
            cut = int(front) // rows * rows  # whole columns behind the front move
            head = (f"ITEM: TIME\n{t!r}\nITEM: TIMESTEP\n{k * 1000}\nITEM: NUMBER OF ATOMS\n"
                    f"{len(pos)}\nITEM: BOX BOUNDS ff pp pp\n-2.0 {lx + 2.0!r}\n0.0 {ly!r}\n"
                    "-0.5 0.5\nITEM: ATOMS id type x y vx vy radius\n").encode()
            piston, _ = lines(ids[: 2 * rows], types[: 2 * rows],
                              pos[: 2 * rows] + np.array([U_P * t, 0.0]), np.full(2 * rows, U_P))
            for chunk in (head, piston, moving[: moving_at[cut]], rest[rest_at[cut]:]):
                f.write(chunk)
                written += len(chunk)
    return {"atoms": len(pos), "columns": cols, "rows": rows, "frames": frames,
            "bytes": written}


def measure(dump: Path, out: Path, threads: int = 1) -> dict:
    """Import ``dump`` in a child process: its peak RSS, wall time and summary."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": str(threads)}
    cmd = [sys.executable, "-m", "granshock_cli", "import", str(dump), "-o", str(out),
           "--piston-type", "2", "--wall-type", "3", "--json", "-q", "--force"]
    start = time.perf_counter()
    with tempfile.TemporaryFile() as stdout, tempfile.TemporaryFile() as stderr:
        proc = subprocess.Popen(cmd, env=env, stdout=stdout, stderr=stderr)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        stdout.seek(0)
        stderr.seek(0)
        text, err = stdout.read().decode(), stderr.read().decode()
    if proc.returncode != 0:
        raise RuntimeError(f"granshock import failed ({proc.returncode}): {err[-2000:]}")
    summary = json.loads(text)
    return {"peak_rss_bytes": usage.ru_maxrss * 1024, "wall_seconds": wall,
            "run_file_bytes": out.stat().st_size,
            "summary": {k: summary.get(k) for k in ("n_particles", "n_records", "v_S",
                                                    "delta0", "piston_speed")}}


def point(n: int, frames: int, directory: Path, log) -> dict:
    """Write, import and delete one synthetic dump."""
    dump, out = directory / f"synthetic_{n}_{frames}.dump", directory / "import.h5"
    free = shutil.disk_usage(directory).free
    need = 50 * n * frames  # ~45 bytes an atom line, and room to spare
    if need > 0.8 * free:
        raise RuntimeError(f"{directory}: {free / 1e9:.1f} GB free, the dump needs "
                           f"~{need / 1e9:.1f} GB")
    t = time.perf_counter()
    made = write_dump(dump, n, frames)
    made["write_seconds"] = time.perf_counter() - t
    try:
        got = measure(dump, out)
    finally:
        dump.unlink(missing_ok=True)
        out.unlink(missing_ok=True)
    log(f"N = {made['atoms']}, {frames} frames ({made['bytes'] / 1e9:.2f} GB): peak RSS "
        f"{got['peak_rss_bytes'] / 2**20:.0f} MiB, {got['wall_seconds']:.0f} s")
    return {**made, **got}


def run(log=print, full: tuple[int, int] | None = FULL, scaling=SCALING) -> dict:
    directory = Path(tempfile.mkdtemp(prefix="bench_import_"))
    try:
        points = [point(n, frames, directory, log) for n, frames in scaling]
        big = point(*full, directory, log) if full else None
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    previous = RESULTS / "import_memory.json"
    if big is None and previous.exists():  # --scaling-only keeps the last full-size point
        old = json.loads(previous.read_text())
        if old.get("full"):
            big = {**old["full"], "environment": old["full"].get("environment",
                                                                 old.get("environment"))}
    result = {"bound_bytes": BOUND_BYTES, "scaling": points, "full": big,
              "within_bound": None if big is None else big["peak_rss_bytes"] <= BOUND_BYTES}
    write("import_memory", result)
    return result


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grains", type=int, default=FULL[0])
    p.add_argument("--frames", type=int, default=FULL[1])
    p.add_argument("--scaling-only", action="store_true")
    a = p.parse_args(argv)
    run(full=None if a.scaling_only else (a.grains, a.frames))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
