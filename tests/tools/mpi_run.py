"""Running a built program under mpirun on this one machine, as the distributed tests do:
oversubscribed (more ranks than cores), ranks not bound to a core, allowed as root (CI
containers), and without cross-memory attach (which containers forbid)."""
import os
import subprocess

MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_mpi_yield_when_idle": "1",
    "OMPI_MCA_btl_vader_single_copy_mechanism": "none",
}


def mpirun_command(ranks: int, program, *args) -> list:
    return ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), str(program), *map(str, args)]


def mpi_env() -> dict:
    return {**os.environ, **MPI_ENV}


def mpirun(ranks: int, program, *args, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(mpirun_command(ranks, program, *args), capture_output=True, text=True, timeout=timeout,
                          env=mpi_env())
