"""What a stack of template glyphs is, whatever the weights: computed once, kept with the database.

Synthesis and estimation read three facts of every (character, variant)
stack that do not depend on the blend weights:

* ``turns`` — the signed turning angle at every point of every member's skin
  (fairing compares a blend's turning with its templates', point by point);
* ``glyph_turning`` — every member's total turning (the turning limit and the
  blob measure);
* ``noise`` — how well the other templates predict each one's glyph
  (:func:`~fontsession.engine.blending.estimate.letter_noise`, which weighs
  several examples).

Each is computed when first needed and kept in the stack's :attr:`facts`.
:func:`compute` gives all three at once and :func:`encode` / :func:`decode`
store them, so the template cache can keep them beside the conversions: a
process then starts with them, instead of spending its first generation on
them (about 0.3 s, a letter's noise 10 ms more).  :func:`digest` names the
stack's content, so stored facts are only ever used for the stack they were
computed from.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np

#: Bump when what a fact means or how it is computed changes: stored facts of other versions
#: are then never read.
VERSION = "stack-facts-1"

_ARRAYS = ("turns", "glyph_turning")


def digest(stack) -> str:
    """SHA-256 of everything the facts are computed from: the members' skins, who they are,
    and which member stands in for each template that lacks the variant."""
    h = hashlib.sha256()
    h.update(json.dumps([stack.char, stack.variant, int(stack.n_templates), list(stack.skins.shape)]).encode())
    h.update(np.ascontiguousarray(stack.members, dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(stack.substitutes(), dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(stack.skins, dtype=np.float64).tobytes())
    return h.hexdigest()


def compute(stack, model) -> dict:
    """All facts of ``stack`` (whose skeleton model is ``model``), kept in ``stack.facts`` too."""
    from fontsession.engine.blending.blobs import member_turning
    from fontsession.engine.blending.estimate import letter_noise
    from fontsession.engine.blending.fairing import member_signed_turns
    from fontsession.engine.conversion.correspondence import layout

    member_signed_turns(stack, tuple(layout(model).face_sizes()))
    member_turning(stack, model, range(len(stack.members)))
    letter_noise(stack)
    return {k: stack.facts[k] for k in (*_ARRAYS, "noise")}


def prime(stack, facts: dict) -> None:
    """Give ``stack`` facts computed before (checked for shape, so a mismatch is never used)."""
    k, n = stack.skins.shape[:2]
    if facts["turns"].shape != (k, n) or facts["glyph_turning"].shape != (k,):
        raise ValueError(f"stack facts of {stack.char!r}/{stack.variant} do not fit its {k} × {n} skins")
    stack.facts.update(facts)


def encode(facts: dict) -> bytes:
    """A JSON header line (the noise, the arrays' shapes), then the float64 arrays."""
    arrays = [np.ascontiguousarray(facts[k], dtype=np.float64) for k in _ARRAYS]
    head = {"noise": float(facts["noise"]), "shapes": [list(a.shape) for a in arrays]}
    return json.dumps(head).encode() + b"\n" + b"".join(a.tobytes() for a in arrays)


def decode(data: bytes) -> dict:
    head, _, body = bytes(data).partition(b"\n")
    meta = json.loads(head)
    out, at = {"noise": float(meta["noise"])}, 0
    for name, shape in zip(_ARRAYS, meta["shapes"]):
        size = int(np.prod(shape)) * 8
        out[name] = np.frombuffer(body, dtype=np.float64, count=size // 8, offset=at).reshape(shape).copy()
        at += size
    if at != len(body):
        raise ValueError("stack facts: payload length does not match its header")
    return out
