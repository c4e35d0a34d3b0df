"""When two crossing states are the same (crossing-states.md §3)."""

from __future__ import annotations

from knotasp.notation import State

IDENTITIES = ("labels", "relabel", "shape")
COUNTS = ("pairs", "typed")

Key = tuple[tuple[int, str, int], ...]


def _key(state: State) -> Key:
    return tuple((p.label, p.part, p.sign) for p in state.passages)


def identity_key(state: State, identity: str) -> Key:
    """A value equal for exactly the states that ``identity`` calls the same."""
    if identity == "labels":
        return _key(state)
    if identity == "relabel":
        return _key(state.relabelled())
    if identity == "shape":
        forms = (state, state.reversed(), state.turned_over(), state.reversed().turned_over())
        return min(_key(form.relabelled()) for form in forms)
    raise ValueError(f"unknown identity {identity!r}; choose one of {', '.join(IDENTITIES)}")
