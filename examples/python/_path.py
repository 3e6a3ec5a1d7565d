# SPDX-License-Identifier: MIT
"""Let the examples run from a source tree without installing: put ../../python on sys.path
when `import lighthill` would not work otherwise."""
import os
import sys

try:
    import lighthill  # noqa: F401  (installed, or on PYTHONPATH)
except ImportError:
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                    "python"))
