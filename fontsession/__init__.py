"""fontsession: generate a whole font from a few key characters.

An implementation of Suveeranont & Igarashi, *Example-Based Automatic Font
Generation* (Smart Graphics 2010), and what its authors wished for.
"""

__version__ = "0.1.0"

import os as _os

# The engine's matrices are small (tens of columns): OpenBLAS's threads only
# contend with each other, and on a busy two-core machine they made loading
# the templates and estimating the weights 5–10× slower.  One thread each,
# unless the user says otherwise (set before numpy is first imported).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")
