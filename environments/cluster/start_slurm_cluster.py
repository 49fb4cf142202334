"""Start a dask-jobqueue SLURMCluster (config: environments/cluster/jobqueue.yaml) and write its
scheduler file, then keep it alive; submit studies with
``python -m pipeline submit STUDY.toml --store /shared/x.zarr --scheduler /shared/scheduler.json``.

Usage: python environments/cluster/start_slurm_cluster.py /shared/scheduler.json N_WORKERS
"""

import json
import sys
import time

from dask_jobqueue import SLURMCluster  # pip install dask-jobqueue

path, n = sys.argv[1], int(sys.argv[2])
cluster = SLURMCluster()  # reads jobqueue.slurm from the Dask config
cluster.scale(jobs=n)
with open(path, "w") as f:
    json.dump(cluster.scheduler_info, f)
print(f"scheduler {cluster.scheduler_address}; scheduler file {path}; Ctrl-C to stop", flush=True)
try:
    while True:
        time.sleep(60)
except KeyboardInterrupt:
    cluster.close()
