"""Batch throughput: runs per hour of N one-second grid-fault variants of the MW drive train, and the
scaling from 1 to 2 local Dask workers.

    python -m benchmarks.batch [--n 8] [--repeat 1] [--out DIR]

Each row is models/cases/seed_grid_fault.yaml (1 s, 2 kHz output) on models/mw_three_stage_drivetrain.yaml
with every bearing's radial stiffness scaled by one of N factors spread geometrically over 0.5 ... 2
(``bearings.*.radial``). The batch runs twice, on a local cluster of 1 and of 2 single-threaded worker
processes (mjdrive.batch.local_cluster), each warmed up first (mjdrive imported in every worker), so
runs/hour is the steady throughput from the first submission to the last index write; the cluster
start-up is printed apart. Target: efficiency >= 0.85 from 1 to 2 workers.

Two efficiencies are printed, because the machine is shared (the load average is printed with every
figure; `uptime`'s 1-minute value, at the start and end of each batch):

- **wall**: (runs/h with 2) / (2 x runs/h with 1), what a user sees on this machine as it is;
- **CPU**: the same ratio for a machine whose cores are free, from CPU times: with 1 worker a batch takes
  R1 + W1 (the rows' CPU, ``cpu_s`` of the index, plus the worker process's CPU outside the rows:
  receiving tasks, pickling results, heartbeats), the client and scheduler running beside it on the other
  core; with 2 workers on 2 cores (R2 + W2 + C2) / 2, the client and scheduler's CPU C2 (file and index
  writing, scheduling) taking its share of the same two cores. CPU efficiency = (R1 + W1) / (R2 + W2 + C2).
  It counts every CPU second mjdrive and Dask spend (a row that gets slower beside another row, e.g.
  memory bandwidth, raises R2) but not the waiting for a core that other processes cause.

The worker processes run with one BLAS/OpenMP thread each (local_cluster sets OMP_NUM_THREADS,
OPENBLAS_NUM_THREADS, MKL_NUM_THREADS = 1; the benchmark prints what threadpoolctl finds in a worker).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mjdrive.batch import local_cluster, run_batch

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "mw_three_stage_drivetrain.yaml"
CASE = ROOT / "models" / "cases" / "seed_grid_fault.yaml"


def write_batch(folder: Path, n: int) -> Path:
    factors = [float(f"{f:.4g}") for f in np.geomspace(0.5, 2.0, n)]
    path = folder / "grid_fault_bearings.yaml"
    path.write_text(f"name: grid_fault_bearings\nruns:\n  - name: gf\n    model: {MODEL}\n    case: {CASE}\n"
                    f"    parameters:\n      bearings.*.radial: {factors}\n")
    return path


def _warm(client) -> dict:
    """Import the row code in every worker (the first task would otherwise pay for it); the BLAS threads
    each worker's linear algebra uses (threadpoolctl)."""
    def imp():
        from threadpoolctl import threadpool_info

        import mjdrive.batch.worker  # noqa: F401

        return sorted({(i["internal_api"], i["num_threads"]) for i in threadpool_info()})

    return client.run(imp)


def _worker_cpu(client) -> float:
    """The summed CPU time [s] of the worker processes so far (all their threads)."""
    return float(sum(client.run(time.process_time).values()))


def measure(batch: Path, out: Path, workers: int) -> dict:
    from distributed import Client

    t0 = time.perf_counter()
    with local_cluster(workers) as cluster, Client(cluster) as client:
        blas = _warm(client)
        start_s = time.perf_counter() - t0
        load0 = os.getloadavg()[0]
        w0, c0, t1 = _worker_cpu(client), time.process_time(), time.perf_counter()
        res = run_batch(batch, out, executor=client)
        wall, client_cpu = time.perf_counter() - t1, time.process_time() - c0
        worker_cpu = _worker_cpu(client) - w0
    idx = res.index
    if res.failed:
        raise SystemExit(f"{workers} worker(s): rows failed: {res.failed}")
    n, rows_cpu = len(idx), float(idx["cpu_s"].sum())
    return {"workers": workers, "n": n, "wall_s": wall, "runs_per_h": n / wall * 3600.0, "start_s": start_s,
            "cpu_per_run": rows_cpu / n, "wall_per_run": float(idx["wall_s"].mean()), "rows_cpu": rows_cpu,
            "worker_other_cpu": worker_cpu - rows_cpu, "client_cpu": client_cpu, "row_cpus": list(idx["cpu_s"]),
            "overhead_s": wall - float(idx["wall_s"].sum()) / workers, "load": (load0, os.getloadavg()[0]),
            "blas": blas}


def report(res: list[dict]) -> tuple[float, float]:
    """Print the table and both efficiencies (module docstring); returns (wall, CPU) efficiency."""
    print(f"{'workers':>7s} {'runs/h':>8s} {'batch wall s':>12s} {'CPU s/run':>10s} {'wall s/run':>10s} "
          f"{'worker+ s':>9s} {'client s':>8s} {'overhead s':>10s} {'start-up s':>10s} {'load avg':>11s}")
    for r in res:
        print(f"{r['workers']:7d} {r['runs_per_h']:8.1f} {r['wall_s']:12.2f} {r['cpu_per_run']:10.3f} "
              f"{r['wall_per_run']:10.2f} {r['worker_other_cpu']:9.2f} {r['client_cpu']:8.2f} {r['overhead_s']:10.2f} "
              f"{r['start_s']:10.2f} {r['load'][0]:5.2f}-{r['load'][1]:<5.2f}")
    for r in res:
        print(f"  {r['workers']} worker(s): CPU s of each row {', '.join(f'{c:.3f}' for c in r['row_cpus'])}; "
              f"BLAS threads per worker {sorted(set(map(str, r['blas'].values())))}")
    one, two = res
    eff_wall = two["runs_per_h"] / (2.0 * one["runs_per_h"])
    eff_cpu = (one["rows_cpu"] + one["worker_other_cpu"]) / (two["rows_cpu"] + two["worker_other_cpu"] + two["client_cpu"])
    print(f"efficiency 1 -> 2 workers, wall time: {eff_wall:.3f} (target >= 0.85: {'met' if eff_wall >= 0.85 else 'missed'}; "
          f"load average {one['load'][0]:.2f} ... {two['load'][1]:.2f}); wall per run x{two['wall_per_run'] / one['wall_per_run']:.3f}")
    print(f"efficiency 1 -> 2 workers, CPU time: {eff_cpu:.3f} (target >= 0.85: {'met' if eff_cpu >= 0.85 else 'missed'}): "
          f"(R1 + W1) / (R2 + W2 + C2) = ({one['rows_cpu']:.2f} + {one['worker_other_cpu']:.2f}) / "
          f"({two['rows_cpu']:.2f} + {two['worker_other_cpu']:.2f} + {two['client_cpu']:.2f}) s; "
          f"CPU per run x{two['cpu_per_run'] / one['cpu_per_run']:.3f} with 2 workers")
    return eff_wall, eff_cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=8, help="number of variants (bearing-stiffness factors)")
    ap.add_argument("--out", type=Path, default=None, help="folder for the batch folders (default: a temporary one)")
    ap.add_argument("--repeat", type=int, default=1, help="pairs of batches (1 then 2 workers, alternating: a change "
                    "of the machine's load between the two shows as a spread of the pairs)")
    a = ap.parse_args(argv)
    folder = a.out or Path(tempfile.mkdtemp(prefix="mjdrive_batch_bench_"))
    folder.mkdir(parents=True, exist_ok=True)
    batch = write_batch(folder, a.n)
    print(f"{a.n} one-second grid-fault runs of {MODEL.name} (bearings.*.radial x 0.5 ... 2); "
          f"{os.cpu_count()} cores; batch folders in {folder}")
    effs = []
    for k in range(a.repeat):
        res = [measure(batch, folder / f"pair{k}_workers_{w}", w) for w in (1, 2)]
        effs.append(report(res))
    if a.repeat > 1:
        wall, cpu = (sorted(e[i] for e in effs) for i in (0, 1))
        print(f"{a.repeat} pairs: wall-time efficiency {wall[0]:.3f} ... {wall[-1]:.3f} (median {float(np.median(wall)):.3f}), "
              f"CPU-time efficiency {cpu[0]:.3f} ... {cpu[-1]:.3f} (median {float(np.median(cpu)):.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
