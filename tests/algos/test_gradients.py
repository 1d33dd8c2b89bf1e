"""``clip_grad_norm`` changes gradients exactly as ``torch.nn.utils.clip_grad_norm_`` does, bit for bit, and
``zero_grad`` as ``Optimizer.zero_grad``, ``optimizer_step`` as ``Optimizer.step``."""

import pytest
import torch as th

from sb3_ranch.algos.gradients import _fused_adam_tensors, clip_grad_norm, optimizer_step, zero_grad


def _parameters(scale: float, dtypes=(th.float32,)) -> list[th.nn.Parameter]:
    generator = th.Generator().manual_seed(0)
    shapes = [(64, 40), (64,), (64, 64), (64,), (5, 64), (5,)]
    params = []
    for k, shape in enumerate(shapes):
        dtype = dtypes[k % len(dtypes)]
        param = th.nn.Parameter(th.randn(shape, generator=generator, dtype=dtype))
        param.grad = scale * th.randn(shape, generator=generator, dtype=dtype)
        params.append(param)
    return params


@pytest.mark.parametrize("scale", [1e-3, 0.1, 1.0, 30.0])
@pytest.mark.parametrize("max_norm", [0.5, 10.0, float("inf")])
@pytest.mark.parametrize("dtypes", [(th.float32,), (th.float64,), (th.float32, th.float64)])
def test_clipping_equals_torchs_bit_for_bit(scale, max_norm, dtypes):
    mine, theirs = _parameters(scale, dtypes), _parameters(scale, dtypes)
    mine.append(th.nn.Parameter(th.zeros(3)))  # no gradient: skipped by both
    theirs.append(th.nn.Parameter(th.zeros(3)))
    clip_grad_norm(mine, max_norm)
    th.nn.utils.clip_grad_norm_(theirs, max_norm)
    for a, b in zip(mine, theirs, strict=True):
        assert (a.grad is None) == (b.grad is None)
        if a.grad is not None:
            assert a.grad.dtype == b.grad.dtype and th.equal(a.grad, b.grad)


def test_large_gradients_are_scaled_down_and_small_ones_kept():
    params = _parameters(30.0)
    before = [p.grad.clone() for p in params]
    clip_grad_norm(params, 10.0)
    total = th.linalg.vector_norm(th.stack([th.linalg.vector_norm(p.grad) for p in params]))
    assert total == pytest.approx(10.0, rel=1e-5)
    params = _parameters(1e-3)
    before = [p.grad.clone() for p in params]
    clip_grad_norm(params, 10.0)
    assert all(th.equal(p.grad, b) for p, b in zip(params, before, strict=True))


def test_no_gradients_is_a_no_op():
    params = [th.nn.Parameter(th.ones(2))]
    clip_grad_norm(params, 1.0)
    assert params[0].grad is None


def test_zero_grad_is_optimizers_zero_grad():
    params = _parameters(1.0)
    zero_grad(th.optim.Adam(params))
    assert all(p.grad is None for p in params)
    params = _parameters(1.0)
    th.optim.Adam(params).zero_grad()
    assert all(p.grad is None for p in params)


class KeepingAdam(th.optim.Adam):
    def zero_grad(self, set_to_none: bool = True) -> None:
        super().zero_grad(set_to_none=False)  # an override: gradients zeroed in place, not dropped


def test_an_overriding_optimizers_own_zero_grad_runs():
    params = _parameters(1.0)
    zero_grad(KeepingAdam(params))
    assert all(p.grad is not None and not p.grad.any() for p in params)


def _adam_run(step_fn, options: dict, dtypes=(th.float32,), steps: int = 30) -> tuple[list, dict, list]:
    """Parameters, state and the per-step path after ``steps`` Adam steps on seeded gradients."""
    params = _parameters(1.0, dtypes)
    optimizer = th.optim.Adam(params, lr=0.01, **options)
    generator = th.Generator().manual_seed(1)
    direct = []
    for _ in range(steps):
        for param in params:
            param.grad = th.randn(param.shape, generator=generator, dtype=param.dtype)
        direct.append(_fused_adam_tensors(optimizer) is not None)
        step_fn(optimizer)
    return [p.detach().clone() for p in params], optimizer.state_dict(), direct


def _assert_same_run(mine: tuple, theirs: tuple) -> None:
    for a, b in zip(mine[0], theirs[0], strict=True):
        assert th.equal(a, b)
    for key, state in mine[1]["state"].items():
        for name, value in state.items():
            assert th.equal(value, theirs[1]["state"][key][name]), name


@pytest.mark.parametrize("weight_decay", [0.0, 0.01])
@pytest.mark.parametrize("dtype", [th.float32, th.float64])
def test_direct_fused_adam_step_equals_optimizer_step_bit_for_bit(weight_decay, dtype):
    options = {"fused": True, "weight_decay": weight_decay, "betas": (0.8, 0.99), "eps": 1e-6}
    mine = _adam_run(optimizer_step, options, (dtype,))
    theirs = _adam_run(lambda optimizer: optimizer.step(), options, (dtype,))
    _assert_same_run(mine, theirs)
    assert mine[2] == [False] + [True] * 29  # torch's own step creates the state, then the direct call


@pytest.mark.parametrize(
    "options", [{"fused": False}, {"fused": True, "amsgrad": True}, {"fused": True, "maximize": True}, {}]
)
def test_other_adam_options_take_torchs_step(options):
    mine = _adam_run(optimizer_step, options)
    theirs = _adam_run(lambda optimizer: optimizer.step(), options)
    _assert_same_run(mine, theirs)
    assert not any(mine[2])


def test_mixed_dtypes_a_missing_gradient_and_other_optimizers_take_torchs_step():
    assert not any(_adam_run(optimizer_step, {"fused": True}, (th.float32, th.float64))[2])
    params = _parameters(1.0)
    optimizer = th.optim.Adam(params, fused=True)
    optimizer.step()  # state for all
    params[1].grad = None
    assert _fused_adam_tensors(optimizer) is None
    sgd = th.optim.SGD(params, lr=0.1)
    assert _fused_adam_tensors(sgd) is None


def test_hooks_and_the_profiler_see_torchs_step():
    params = _parameters(1.0)
    optimizer = th.optim.Adam(params, fused=True)
    optimizer.step()
    calls = []
    handle = optimizer.register_step_post_hook(lambda *args: calls.append("post"))
    optimizer_step(optimizer)
    assert calls == ["post"]
    handle.remove()
    assert _fused_adam_tensors(optimizer) is not None
    with th.autograd.profiler.profile() as profile:
        optimizer_step(optimizer)
    assert any("Optimizer.step#Adam.step" in event.name for event in profile.function_events)
