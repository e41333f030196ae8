"""Scale-out on dask.distributed: a Monte Carlo of critical speeds gets the serial result."""

import sys

import cloudpickle
import numpy as np
from dask.distributed import Client, LocalCluster

import ctc_dynamics as ctc

# ±5 % uniform tolerances on the caravan's mass, inertia and geometry and the tyre stiffnesses.
TOLERANCES = {"mc": 0.05, "Ic": 0.05, "h": 0.05, "f": 0.05, "C1": 0.05, "C2": 0.05, "C3": 0.05}


def parameter_sets(n, seed):
    base = ctc.params("pacejka_stm")
    rng = np.random.default_rng(seed)
    return [
        {k: float(base[k] * (1 + rng.uniform(-t, t))) for k, t in TOLERANCES.items()}
        for _ in range(n)
    ]


def critical_speed(overrides):
    c = ctc.critical("pacejka_stm", set=overrides, range=(1.0, 100.0))["critical"]
    return None if c is None else c["speed"]


def test_monte_carlo_on_dask_equals_serial():
    # The workers cannot import this test module: its functions travel by value.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    sets = parameter_sets(2000, seed=20261216)
    serial = [critical_speed(s) for s in sets]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        with Client(cluster) as client:
            futures = client.map(critical_speed, sets, pure=False)
            distributed = client.gather(futures)
    assert distributed == serial
    assert all(v is not None for v in serial)
    assert np.std(serial) > 0
