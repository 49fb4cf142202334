"""Speed of a study run: python benchmarks/study.py [STUDY.toml] [--workers 2] [--set section.key=value ...]

Runs the study twice on a LocalCluster of ``--workers`` single-threaded workers, into two fresh
temporary stores: first with an empty hydrodynamics cache (cold, unless --hydro-cache points at a
warm one), then with the cache the first run filled; each once (a cold run takes minutes), so its
figures are single runs, not medians. Prints ONE JSON line:

  wall_s_cold, wall_s_cached   wall time of submit (store allocation + tasks + aggregation) [s]
  task_compute_s               sum over tasks of their compute time in the cached run [s]
  overhead                     wall_s_cached * workers / task_compute_s - 1
  worker_rss_start_mb          resident memory of a worker before any task (the baseline) [MB]
  worker_peak_rss_mb           largest peak resident memory of a worker over both runs (the cold
                               run's panel solves included) [MB]; worker_peak_ratio = peak / start
  store_mb, store_kb_per_case  the cached run's Zarr store on disk [MB], and that over the
                               floating load cases [kB] (onshore cases, spectra, indicators in it)

``--set`` overrides study fields (e.g. ``--set hydrodynamics.mesh_size=4.0`` for a quicker cold
run; the cached run's wall time does not depend on the mesh, only on the number of tasks).
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
from _timing import machine  # noqa: E402

from pipeline.commands.submit import dask_client  # noqa: E402
from pipeline.schedule import run_study  # noqa: E402
from pipeline.store import create_store  # noqa: E402
from pipeline.study import study_from_dict  # noqa: E402


def _override(raw: dict, items: list[str]) -> dict:
    for item in items:
        key, value = item.split("=", 1)
        section, name = key.split(".", 1)
        raw.setdefault(section, {})[name] = tomllib.loads(f"v = {value}")["v"]
    return raw


def _peak_rss_mb() -> float:
    """Peak resident memory of this process [MB] (Linux reports ru_maxrss in kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _current_rss_mb() -> float:
    """Resident memory of this process now [MB] (/proc, Linux)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def _disk_mb(path: Path) -> float:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) / 2**20


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", nargs="?", default=str(ROOT / "workflows" / "ci.toml"))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    p.add_argument("--hydro-cache", default=None, help="hydrodynamics cache to use (default: a new empty one)")
    args = p.parse_args(argv)
    study = study_from_dict(_override(tomllib.loads(Path(args.study).read_text()), args.set), args.study)
    tmp = Path(tempfile.mkdtemp(prefix="fowt-bench-"))
    cache = args.hydro_cache or str(tmp / "hydro")
    quiet = lambda *a, **k: None  # noqa: E731
    out = {"study": study.name, "workers": args.workers, "designs": len(study.designs),
           "cases": len(study.designs) * study.case_probability().size}
    try:
        with dask_client(args.workers) as client:
            start = max(client.run(_current_rss_mb).values())
            runs = []
            for label in ("cold", "cached"):
                store = tmp / f"{label}.zarr"
                t0 = time.perf_counter()
                create_store(store, study)
                s = run_study(client, study, store, cache_dir=cache, progress=False, log=quiet)
                runs.append((time.perf_counter() - t0, s))
            peak = max(client.run(_peak_rss_mb).values())
        store_mb = _disk_mb(tmp / "cached.zarr")
        (cold, s_cold), (cached, s_cached) = runs
        out.update(wall_s_cold=round(cold, 3), wall_s_cached=round(cached, 3),
                   task_compute_s=round(s_cached.task_compute_s, 3),
                   overhead=round(cached * args.workers / s_cached.task_compute_s - 1, 4),
                   hydro_solves_cold=s_cold.hydro_solved, hydro_solves_cached=s_cached.hydro_solved,
                   cases_done=s_cached.cases_done, cases_failed=s_cached.cases_failed,
                   worker_rss_start_mb=round(start, 1), worker_peak_rss_mb=round(peak, 1),
                   worker_peak_ratio=round(peak / start, 2), store_mb=round(store_mb, 2),
                   store_kb_per_case=round(store_mb * 1024 / out["cases"], 1))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    out["machine"] = machine()
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
