"""Where a batch's jobs run: this process, local worker processes, or a Dask cluster.

Every engine is an :class:`~feasplan.batch.engines.base.Engine`: it takes
:class:`~feasplan.batch.jobs.Job`\\ s and yields
:class:`~feasplan.batch.jobs.JobResult`\\ s as they finish (any order); the batch
(:mod:`feasplan.batch.run`) writes the files. Timeouts, a dead worker's retry and stopping on
an interrupt mean the same on each:

- :class:`~feasplan.batch.engines.local.InProcess` — this process (the Python API's
  ``workers=0``); a timeout interrupts Python code only.
- :class:`~feasplan.batch.engines.local.LocalPool` — worker processes on this machine; a problem
  past its timeout has its worker killed (even inside ipopt or CVODES) and replaced.
- :class:`~feasplan.batch.engines.dask.DaskEngine` — chunks of jobs on a ``dask.distributed``
  cluster; each Dask worker plans through its own one-process :class:`LocalPool`, so the
  timeout and the retry behave as locally.
"""
