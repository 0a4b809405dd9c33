"""The chatter steps' closed loops in parallel: independent runs of the same FMUs, one per
process (spawned, so no FMU state is inherited), results in task order: the same numbers
as when they run one after the other."""

import concurrent.futures
import multiprocessing
import os


def starmap(f, tasks):
    """[f(*t) for t in tasks], on up to one process per core. f: a module-level function."""
    tasks = list(tasks)
    if len(tasks) < 2:
        return [f(*t) for t in tasks]
    workers = min(len(tasks), os.cpu_count() or 1)
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as ex:
        return list(ex.map(f, *zip(*tasks)))
