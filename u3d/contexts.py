"""The arithmetic-coder contexts of a resolution update (ECMA-363 clause 9.6.1.3), and its symbols.

Numbers are the reference implementation's. Each line names the field of clause 9.6.1.3.4 the
context codes; ``STATIC_FULL + r`` (a static model of r symbols, r the current resolution)
codes the split position index and a third position given globally.

| field (9.6.1.3.4.x)                                  | context                        |
|------------------------------------------------------|--------------------------------|
| split position index                                 | STATIC_FULL + resolution       |
| new diffuse colour count / signs / R, G, B, A        | 99 / 100 / 60..63 (memory order) |
| new specular colour count                            | 101                            |
| new texcoord count / signs / U, V, S, T              | 123 / 103 / 33..36             |
| new face count; shading id                           | 1; 65                          |
| orientation; third position type; local third index  | 2; 3; 4                        |
| third position index (global)                        | STATIC_FULL + resolution       |
| stay or move, per prediction 0..4                    | 15..19                         |
| moved face's diffuse colour: keep/change, index type, new, local, global | 104, 105, 106, 107, 108 |
| moved face's texcoord: keep/change, index type, new, local, global     | 114, 115, 116, 117, 118 |
| new face's diffuse colours: duplicate flags, index type, local, global | 56, 55, 119, 120        |
| new face's texcoords: duplicate flags, index type, local, global       | 39, 29, 121, 122        |
| position difference signs / X, Y, Z                  | 20 / 21..23                    |

The per-attribute contexts are grouped in :data:`COLOUR` and :data:`TEXCOORD` (one
:class:`AttributeContexts` each), so that one kernel step codes either attribute.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

CTX_NEW_FACES = 1
CTX_ORIENTATION = 2
CTX_THIRD_TYPE = 3
CTX_LOCAL_THIRD = 4
CTX_STAY_MOVE = 15  # + prediction 0..4
CTX_POS_SIGNS = 20
CTX_POS_X = 21  # .. 23
CTX_SHADING = 65
CTX_NEW_SPECULAR = 101

AttributeContexts = namedtuple("AttributeContexts", [
    "new_count",  # how many values the update adds
    "signs", "first",  # the sign bits of a new value's difference, its first component (then + 1 ...)
    "keep_change", "change_type", "change_new", "change_local", "change_global",  # a moved face's split corner
    "duplicate", "index_type", "local", "global_",  # a new face's corners
])
COLOUR = AttributeContexts(99, 100, 60, 104, 105, 106, 107, 108, 56, 55, 119, 120)
TEXCOORD = AttributeContexts(123, 103, 33, 114, 115, 116, 117, 118, 39, 29, 121, 122)

# symbols
CHANGE, KEEP = 1, 2  # a moved face's split-corner attribute
INDEX_NEW, INDEX_LOCAL, INDEX_GLOBAL = 1, 2, 3  # an attribute index: among the new, the local set, or any
DUPLICATE_BIT = (1, 2, 4)  # a new face's split, new, third corner repeats the previous new face's
LEFT, RIGHT = 1, 2  # orientation: (split, new, third) or (new, split, third)
LOCAL, GLOBAL = 1, 2  # third position index: in the local position set, or any position
STAY, MOVE = 0, 1
PREDICT_NONE, PREDICT_MOVE, PREDICT_STAY, PREDICT_MOVE2, PREDICT_STAY2 = 0, 1, 2, 3, 4

# The reference decoder keeps a colour as B, G, R, A in memory and codes the progressive colour
# differences channel by channel in that order (the base mesh stores R, G, B, A): memory channel
# c is RGBA channel MEMORY_ORDER[c].
MEMORY_ORDER = np.array([2, 1, 0, 3], np.int64)

_ADAPTIVE = (CTX_NEW_FACES, CTX_ORIENTATION, CTX_THIRD_TYPE, CTX_LOCAL_THIRD, 15, 16, 17, 18, 19,
             CTX_POS_SIGNS, 21, 22, 23, CTX_SHADING, COLOUR.new_count, CTX_NEW_SPECULAR, TEXCOORD.new_count,
             COLOUR.signs, 60, 61, 62, 63, COLOUR.keep_change, COLOUR.change_type, COLOUR.change_new,
             COLOUR.change_local, COLOUR.change_global, COLOUR.duplicate, COLOUR.index_type, COLOUR.local,
             COLOUR.global_, TEXCOORD.signs, 33, 34, 35, 36, TEXCOORD.keep_change, TEXCOORD.change_type,
             TEXCOORD.change_new, TEXCOORD.change_local, TEXCOORD.change_global, TEXCOORD.duplicate,
             TEXCOORD.index_type, TEXCOORD.local, TEXCOORD.global_)
SLOT = np.zeros(128, dtype=np.int64)  # context -> row of the histogram array (0: static/plain)
for _i, _c in enumerate(_ADAPTIVE):
    SLOT[_c] = _i + 1
N_SLOTS = len(_ADAPTIVE) + 1
