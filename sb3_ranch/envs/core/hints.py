"""The hint ladder: how much of the team's plan the env hands the robots (``role_hints``).

=============  =========================  =============================  ==================================
level          observation                scripted joint assignment in   shaped reward (``"shaped"``)
=============  =========================  =============================  ==================================
``direction``  paper layout + role        observation, shaped reward     role-target potential
               target + unit vector
``target``     paper layout + role        observation, shaped reward     role-target potential
               target
``paper``      paper layout               shaped reward only             role-target potential
``local``      entity slots + per target  nothing                        assignment-free (cover potential)
               distance and closer-
               teammate share
``none``       entity slots               nothing                        assignment-free (cover potential)
=============  =========================  =============================  ==================================

At the entity levels ``reward_mode="difference"`` makes each robot's cover potential its own share of the
team's (``core/coverage.py``, ``marginal_cover``).

``paper`` is the default: the layout the paper describes, which has no role features. The older flags
``obs_role_target`` / ``obs_role_direction`` are aliases of ``target`` / ``direction``: with
``role_hints="paper"`` they pick the level; with any other level they must agree with it.
"""

from __future__ import annotations

ROLE_HINTS = ("direction", "target", "paper", "local", "none")
#: the levels that observe entity slots and whose rewards use no joint assignment
ENTITY_LEVELS = ("local", "none")


def resolve_role_hints(role_hints: str, obs_role_target: bool, obs_role_direction: bool) -> str:
    """The level of ``role_hints`` and the alias flags (module docs).

    :param role_hints: one of :data:`ROLE_HINTS`
    :param obs_role_target: alias of ``role_hints="target"``
    :param obs_role_direction: with ``obs_role_target``, alias of ``role_hints="direction"``
    :raises ValueError: an unknown level, ``obs_role_direction`` without ``obs_role_target``, or flags that
        contradict an explicit level
    """
    if role_hints not in ROLE_HINTS:
        raise ValueError(f"role_hints must be one of {ROLE_HINTS}, got {role_hints!r}")
    if obs_role_direction and not obs_role_target:
        raise ValueError("obs_role_direction=True needs obs_role_target=True (it extends those features)")
    flagged = "direction" if obs_role_direction else "target" if obs_role_target else None
    if flagged is None or role_hints == flagged:
        return role_hints
    if role_hints == "paper":
        return flagged
    raise ValueError(
        f"role_hints={role_hints!r} contradicts obs_role_target={obs_role_target}, "
        f"obs_role_direction={obs_role_direction} (aliases of role_hints={flagged!r}); pass only role_hints"
    )
