"""The gradient bookkeeping of a training step with torch's arithmetic and less of its Python around it.

Both functions change nothing numeric; they exist because a gradient step of a small Q-network is bound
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
"""

from __future__ import annotations

from collections.abc import Sequence

import torch as th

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
