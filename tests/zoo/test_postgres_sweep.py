"""An optuna sweep shared by two worker processes through a real PostgreSQL server.

The test starts its own server (``initdb`` + ``pg_ctl``) in a temporary folder on a free port. PostgreSQL
refuses to run as root, so as root the server runs as an unprivileged user (``postgres`` if the Debian
package created it, else ``nobody``) through ``setpriv`` or ``runuser``. The test skips, saying why, only
when no server can be started here.
"""

from __future__ import annotations

import glob
import os
import pwd
import shutil
import socket
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest


def _pg_binary(name: str) -> str | None:
    found = shutil.which(name) or sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"))
    return found if isinstance(found, str) else (found[-1] if found else None)


def _as_unprivileged_user() -> tuple[list[str], pwd.struct_passwd | None]:
    """Command prefix that runs a program as an unprivileged user when we are root ([] otherwise)."""
    if os.geteuid() != 0:
        return [], None
    for name in ("postgres", "nobody"):
        try:
            user = pwd.getpwnam(name)
        except KeyError:
            continue
        if shutil.which("setpriv"):
            return [
                "setpriv",
                f"--reuid={user.pw_uid}",
                f"--regid={user.pw_gid}",
                "--clear-groups",
                "--",
            ], user
        if shutil.which("runuser"):
            return ["runuser", "-u", name, "--"], user
    pytest.skip("running as root, and neither setpriv nor runuser nor an unprivileged user is available")


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture(scope="module")
def postgres_url() -> Iterator[str]:
    initdb, pg_ctl = _pg_binary("initdb"), _pg_binary("pg_ctl")
    if initdb is None or pg_ctl is None:
        pytest.skip(
            "PostgreSQL server binaries (initdb, pg_ctl) not found; .ci/run installs Debian's postgresql"
        )
    prefix, user = _as_unprivileged_user()
    root = Path(tempfile.mkdtemp(prefix="sb3-ranch-pg-"))
    if user is not None:
        os.chown(root, user.pw_uid, user.pw_gid)
    data, port = root / "data", _free_port()
    env = {**os.environ, "LC_ALL": "C", "LANG": "C"}
    run = dict(env=env, capture_output=True, text=True, timeout=120, cwd=root)
    init = subprocess.run(
        [*prefix, initdb, "-D", str(data), "-U", "postgres", "--auth=trust", "--no-sync"], **run
    )
    if init.returncode != 0:
        shutil.rmtree(root, ignore_errors=True)
        pytest.skip(f"initdb failed, no PostgreSQL server can be started here: {init.stderr.strip()[-300:]}")
    options = f"-p {port} -k {root} -c listen_addresses=127.0.0.1 -c fsync=off"
    start = subprocess.run(
        [*prefix, pg_ctl, "-D", str(data), "-o", options, "-l", str(root / "log"), "-w", "start"], **run
    )
    if start.returncode != 0:
        log = (root / "log").read_text() if (root / "log").exists() else start.stderr
        shutil.rmtree(root, ignore_errors=True)
        pytest.skip(f"pg_ctl start failed, no PostgreSQL server can be started here: {log.strip()[-300:]}")
    try:
        yield f"postgresql+psycopg2://postgres@127.0.0.1:{port}/postgres"
    finally:
        subprocess.run([*prefix, pg_ctl, "-D", str(data), "-m", "immediate", "-w", "stop"], **run)
        shutil.rmtree(root, ignore_errors=True)


def _worker(url: str, study: str, seed: int, log_folder: Path) -> subprocess.Popen:
    argv = [
        sys.executable, "-m", "sb3_ranch.zoo", "optimize",
        "--algo", "ddqn", "--env", "RanchPatrol-v0",
        "-n", "1200", "--n-trials", "1", "--n-evaluations", "1", "--eval-episodes", "2",
        "--storage", url, "--study-name", study, "--sampler", "random", "--seed", str(seed),
        "--num-threads", "1", "-f", str(log_folder), "--verbose", "0",
    ]  # fmt: skip
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)


@pytest.mark.slow
def test_two_processes_share_one_study_on_postgresql(postgres_url, tmp_path):
    import optuna

    workers = [_worker(postgres_url, "ranch-sweep", seed, tmp_path / f"w{seed}") for seed in (1, 2)]
    try:
        outputs = [worker.communicate(timeout=480)[0] for worker in workers]
    finally:
        for worker in workers:  # only on a timeout are they still running
            worker.kill()
    for worker, output in zip(workers, outputs, strict=True):
        assert worker.returncode == 0, output[-3000:]
    study = optuna.load_study(study_name="ranch-sweep", storage=postgres_url)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 2
    assert all(t.value is not None for t in study.trials)
    assert len({tuple(sorted(t.params.items())) for t in study.trials}) == 2  # two different samples
    # the worker that finished last saw both trials: the study really was shared
    finished = [
        int(line.split(":")[1]) for out in outputs for line in out.splitlines() if "finished trials" in line
    ]
    assert sorted(finished) == [1, 2] or sorted(finished) == [2, 2], outputs
