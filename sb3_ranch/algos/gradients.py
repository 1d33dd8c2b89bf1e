"""The gradient bookkeeping of a training step with torch's arithmetic and less of its Python around it.

The three functions change nothing numeric; they exist because a gradient step of a small Q-network is bound
by the number of small torch calls as much as by their arithmetic (docs/benchmarks.md, issue 10).

``Optimizer.zero_grad`` (``set_to_none=True``) opens a profiler ``record_function`` around its walk of the
parameter groups; :func:`zero_grad` sets the same ``.grad`` attributes to ``None`` without it (about 30 us
less per gradient step inside the training loop), and calls an optimizer's own ``zero_grad`` if its class
overrides torch's.

``torch.nn.utils.clip_grad_norm_`` groups the gradients by device and dtype, wraps three functions in
``no_grad`` and multiplies every gradient by the clip coefficient even when that is 1 (to avoid a device
sync on accelerators). For the one CPU group of a small Q-network that Python is most of its ~55 us per
gradient step. :func:`clip_grad_norm` runs the same tensor operations in the same order (per-tensor norms
by ``torch._foreach_norm``, their norm, ``max_norm / (total + 1e-6)`` clamped at 1, a ``_foreach_mul_``), so
the gradients come out bit-identical, and skips the multiplication when the clamped coefficient is exactly
1 on the CPU (``g * 1.0 == g`` bit for bit, and reading the coefficient there costs no sync). Anything else
(several devices or dtypes, tensor subclasses, a device without foreach kernels) goes to torch's own function.

``Optimizer.step`` of torch's fused Adam (``fused=True``, the tuned files' choice) spends ~100 of its ~145 us
per gradient step in Python: a profiler ``record_function``, the hook walk, ``_init_group``'s per-parameter
checks, the grouping by device and dtype. The arithmetic is two calls, ``_foreach_add_`` on the step counters
and one ``_fused_adam_``; :func:`optimizer_step` makes those two calls with the same tensors and arguments
(bit-identical parameters and state) when nothing else could happen in ``step``, and calls
``optimizer.step()`` otherwise: another optimizer class, several parameter groups, hooks, AMSGrad and the
other options the plain fused kernel call does not cover, an AMP grad scale, a parameter without gradient or
state (the first step initialises the state through torch), a non-CPU device, or a running torch profiler
(which then sees torch's ``Optimizer.step`` annotation as usual).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch as th
import torch.optim.optimizer as torch_optimizer

#: what torch adds to the total norm before dividing (``torch.nn.utils.clip_grad``)
NORM_EPS = 1e-6


def zero_grad(optimizer: th.optim.Optimizer) -> None:
    """``optimizer.zero_grad()`` with torch's default ``set_to_none=True``: every ``.grad`` of its parameter
    groups becomes ``None``, so the next backward pass writes fresh gradients.

    :param optimizer: the optimizer (a class that overrides ``zero_grad`` gets its own method called).
    """
    if type(optimizer).zero_grad is not th.optim.Optimizer.zero_grad:
        optimizer.zero_grad()
        return
    for group in optimizer.param_groups:
        for param in group["params"]:
            param.grad = None


def clip_grad_norm(parameters: Sequence[th.Tensor], max_norm: float) -> None:
    """``torch.nn.utils.clip_grad_norm_(parameters, max_norm)`` (2-norm over all gradients), in place.

    :param parameters: the parameters whose ``.grad`` is clipped (those without a gradient are skipped).
    :param max_norm: largest total 2-norm the gradients may keep.
    """
    grads = [p.grad for p in parameters if p.grad is not None]
    if not grads:
        return
    device, dtype = grads[0].device, grads[0].dtype
    if device.type not in ("cpu", "cuda") or any(
        type(g) is not th.Tensor or g.device != device or g.dtype != dtype for g in grads
    ):
        th.nn.utils.clip_grad_norm_(parameters, max_norm)
        return
    with th.no_grad():
        total_norm = th.linalg.vector_norm(th.stack(th._foreach_norm(grads, 2.0)), 2.0)
        coefficient = th.clamp(float(max_norm) / (total_norm + NORM_EPS), max=1.0)
        if device.type == "cpu" and coefficient.item() == 1.0:
            return
        th._foreach_mul_(grads, coefficient)


#: the options of torch's Adam that the direct fused call below does not pass on (all must be off)
_ADAM_OPTIONS_OFF = ("amsgrad", "maximize", "capturable", "differentiable", "decoupled_weight_decay")


def optimizer_step(optimizer: th.optim.Optimizer) -> None:
    """``optimizer.step()``; for torch's fused Adam on the CPU, its two kernel calls without its Python.

    :param optimizer: the optimizer of the network being trained.
    """
    tensors = _fused_adam_tensors(optimizer)
    if tensors is None:
        optimizer.step()
        return
    group = optimizer.param_groups[0]
    params, grads, exp_avgs, exp_avg_sqs, steps = tensors
    beta1, beta2 = group["betas"]
    with th.no_grad():  # Adam.step runs without autograd (differentiable=False): in-place on leaves
        th._foreach_add_(steps, 1)
        th._fused_adam_(
            params, grads, exp_avgs, exp_avg_sqs, [], steps,
            amsgrad=False, lr=group["lr"], beta1=beta1, beta2=beta2, weight_decay=group["weight_decay"],
            eps=group["eps"], maximize=False, grad_scale=None, found_inf=None,
        )  # fmt: skip


def _fused_adam_tensors(optimizer: th.optim.Optimizer) -> tuple[list[th.Tensor], ...] | None:
    """``(params, grads, exp_avgs, exp_avg_sqs, steps)`` when ``optimizer.step()`` would do nothing but
    ``_fused_adam``'s two calls on them (see the module docstring), else ``None``."""
    if type(optimizer) is not th.optim.Adam or len(optimizer.param_groups) != 1:
        return None
    if th.autograd._profiler_enabled():  # the profiler then sees Optimizer.step's annotation
        return None
    hooks = (
        getattr(torch_optimizer, "_global_optimizer_pre_hooks", None),
        getattr(torch_optimizer, "_global_optimizer_post_hooks", None),
        optimizer._optimizer_step_pre_hooks,
        optimizer._optimizer_step_post_hooks,
    )
    if any(h is None or len(h) > 0 for h in hooks):  # a hook, or a torch without these registries
        return None
    if any(getattr(optimizer, amp, None) is not None for amp in ("grad_scale", "found_inf")):
        return None
    group = optimizer.param_groups[0]
    if not group.get("fused") or any(group.get(option, False) for option in _ADAM_OPTIONS_OFF):
        return None
    if isinstance(group["lr"], th.Tensor) or any(isinstance(beta, th.Tensor) for beta in group["betas"]):
        return None
    params, state = group["params"], optimizer.state
    grads, exp_avgs, exp_avg_sqs, steps = [], [], [], []
    dtype = params[0].dtype if params else None
    for param in params:
        grad, param_state = param.grad, state.get(param)
        if grad is None or not param_state or type(param) is not th.nn.Parameter:
            return None
        if type(grad) is not th.Tensor:
            return None
        if param.device.type != "cpu" or param.dtype != dtype or grad.dtype != dtype or grad.is_sparse:
            return None
        grads.append(grad)
        exp_avgs.append(param_state["exp_avg"])
        exp_avg_sqs.append(param_state["exp_avg_sq"])
        steps.append(param_state["step"])
    return (params, grads, exp_avgs, exp_avg_sqs, steps) if params else None
