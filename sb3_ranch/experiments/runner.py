"""One run (train one row on one task with one seed, then evaluate it), and the grid of a preset.

A run's folder ``OUT/runs/<task>/<row>/seed_<s>/`` holds ``result.json`` (written atomically: a temporary
file then ``os.replace``), ``model.zip`` and any checkpoints; TensorBoard logs go to
``OUT/tensorboard/<task>_<row>_seed<s>_<n>/``. :func:`run_grid` skips every run whose ``result.json``
exists and was made from the same :class:`RunSpec`, hyperparameters and env kwargs, so an interrupted
``compare`` resumes where it stopped and an edited YAML file reruns what it changes.

Backends: ``local`` runs ``jobs`` worker processes (``spawn``, torch with one thread each; ``jobs=1`` runs
in this process); ``ray`` submits every run as a Ray task with ``num_cpus=1`` to ``ray.init(address)``
(``None``: a local Ray instance with ``jobs`` CPUs). Workers return their result to the driver, which
writes ``result.json``; a worker's model and TensorBoard files land on *its* filesystem under the same
path, so on a cluster point ``--out`` at a shared mount to collect them too.
"""

from __future__ import annotations

import itertools
import json
import os
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from sb3_ranch.experiments.presets import Preset
from sb3_ranch.experiments.training import RunSpec, execute_run, run_inputs, use_one_torch_thread

BACKENDS = ("local", "ray")


def _plain(mapping: Any) -> dict[str, Any]:
    """A deep plain-``dict`` copy (picklable, JSON-equal to what a result file stores)."""
    return json.loads(json.dumps(mapping, default=dict))


def grid_specs(preset: Preset) -> list[RunSpec]:
    """The preset's runs, seed by seed (an interrupted grid leaves whole seeds finished first)."""
    return [
        RunSpec(
            algorithm=algorithm,
            task=task,
            seed=seed,
            n_timesteps=preset.n_timesteps,
            eval_episodes=preset.eval_episodes,
            eval_freq=preset.eval_freq,
            curve_episodes=preset.curve_episodes,
            env_kwargs=_plain(preset.env_kwargs),
            hyperparameters=_plain(preset.overrides_for(algorithm)),
            checkpoint_freq=preset.checkpoint_freq,
        )
        for seed in preset.seeds
        for task in preset.tasks
        for algorithm in preset.algorithms
    ]


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON to ``path`` through a temporary file in the same folder and ``os.replace``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.", delete=False) as tmp:
        json.dump(data, tmp, indent=1, allow_nan=True)
        tmp.flush()
        os.fsync(tmp.fileno())
    os.replace(tmp.name, path)


def result_path(out: Path, spec: RunSpec) -> Path:
    """``OUT/runs/<task>/<row>/seed_<s>/result.json``."""
    return Path(out) / "runs" / spec.run_id / "result.json"


def load_finished(out: Path, spec: RunSpec, inputs: dict[str, Any] | None = None) -> dict[str, Any] | None:
    """The stored result of ``spec`` if it exists, parses and was made from an equal spec.

    :param inputs: the run's :func:`~sb3_ranch.experiments.training.run_inputs`; when given, the result
        must also have been made from the same resolved hyperparameters and env kwargs (an edited YAML
        file makes it stale).
    """
    path = result_path(out, spec)
    try:
        result = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if result.get("spec") != spec.to_dict():
        return None
    if inputs is not None and any(result.get(key) != value for key, value in inputs.items()):
        return None
    return result


def grid_inputs(specs: Sequence[RunSpec]) -> dict[str, dict[str, Any]]:
    """Per run id, the run's :func:`~sb3_ranch.experiments.training.run_inputs`: checks every run's
    hyperparameters and env kwargs, so a bad preset fails before any run starts."""
    return {spec.run_id: run_inputs(spec) for spec in specs}


def _worker(spec: RunSpec, out: str) -> dict[str, Any]:
    use_one_torch_thread()
    return execute_run(spec, out)


def _run_local(specs: Sequence[RunSpec], out: Path, jobs: int, on_result: Callable[[dict], None]) -> None:
    if jobs == 1:
        use_one_torch_thread()
        for spec in specs:
            on_result(execute_run(spec, out))
        return
    queue = iter(specs)
    with ProcessPoolExecutor(
        max_workers=jobs, mp_context=get_context("spawn"), initializer=use_one_torch_thread
    ) as pool:
        # At most `jobs` runs in flight: nothing waits in the pool's own queue, so after a Ctrl-C no worker
        # picks up another run (each saves its interrupted run's model, see callbacks).
        pending = {pool.submit(_worker, spec, str(out)) for spec in itertools.islice(queue, jobs)}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    on_result(future.result())
                    pending |= {pool.submit(_worker, spec, str(out)) for spec in itertools.islice(queue, 1)}
        except BaseException:
            for future in pending:
                future.cancel()
            raise


def _run_ray(
    specs: Sequence[RunSpec], out: Path, jobs: int, address: str | None, on_result: Callable[[dict], None]
) -> None:
    try:
        import ray
    except ImportError:
        raise ValueError("backend 'ray' needs Ray: pip install 'sb3-ranch[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        local = {"num_cpus": jobs, "include_dashboard": False} if address is None else {}
        try:
            ray.init(address=address, log_to_driver=False, **local)
        except (ConnectionError, RuntimeError) as error:  # a wrong or unreachable --address
            raise ValueError(f"address: cannot connect to Ray at {address!r}: {error}") from None
    try:
        remote = ray.remote(num_cpus=1)(_worker)
        pending = [remote.remote(spec, str(out)) for spec in specs]
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                on_result(ray.get(done[0]))
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started_here:
            ray.shutdown()


def run_grid(
    specs: Sequence[RunSpec],
    out: str | Path,
    jobs: int = 1,
    backend: str = "local",
    address: str | None = None,
    progress: bool = True,
    inputs: dict[str, dict[str, Any]] | None = None,
) -> list[dict[str, Any]]:
    """Run every spec not finished yet, writing each result atomically as it arrives.

    :param specs: the grid (e.g. :func:`grid_specs`).
    :param out: output folder.
    :param jobs: parallel runs (local worker processes, or the CPUs of a local Ray instance).
    :param backend: ``"local"`` or ``"ray"``.
    :param address: Ray cluster address (``None``: start a local instance); only with ``backend="ray"``.
    :param progress: show a progress bar with the grid's ETA.
    :param inputs: :func:`grid_inputs` of ``specs`` if the caller has them already (computed otherwise).
    :return: the results of all specs, in order.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")
    if not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    if address is not None and backend != "ray":
        raise ValueError("address is only used with backend 'ray'")
    out = Path(out)
    inputs = grid_inputs(specs) if inputs is None else inputs  # every run checked before any starts
    pending = [spec for spec in specs if load_finished(out, spec, inputs[spec.run_id]) is None]
    bar = tqdm(
        total=len(specs), initial=len(specs) - len(pending), desc="compare", unit="run", disable=not progress
    )
    by_id = {spec.run_id: spec for spec in pending}

    def on_result(result: dict[str, Any]) -> None:
        write_json_atomic(result_path(out, by_id[result["run_id"]]), result)
        bar.set_postfix_str(result["run_id"], refresh=False)
        bar.update(1)

    started = time.perf_counter()
    try:
        if backend == "local":
            _run_local(pending, out, jobs, on_result)
        else:
            _run_ray(pending, out, jobs, address, on_result)
    finally:
        bar.close()
    if pending and progress:
        elapsed = time.perf_counter() - started
        print(f"{len(pending)} run(s) in {elapsed:.1f} s; {len(specs) - len(pending)} reused from {out}")
    results = [load_finished(out, spec) for spec in specs]
    missing = [spec.run_id for spec, result in zip(specs, results, strict=True) if result is None]
    if missing:
        raise RuntimeError(f"runs without a result: {missing}")
    return results
