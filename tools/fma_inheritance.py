"""numba compiles a kernel once per signature, with the fastmath flags of its first caller, and every
later caller (Python included) gets that code: why copwalk compiles every kernel with one flag set
(copwalk/core/jit.py).

    python tools/fma_inheritance.py

g(a, b, c) = a * b + c at a = 1 + 2^-30, b = 1 - 2^-30, c = -1: exactly -2^-60; unfused, a * b rounds
to 1 and the sum is 0; fused (FMA), -2^-60. The same g, called from an FMA-contracting kernel and from
an IEEE one, in both orders, each order in a fresh process (numba's cache off).
"""

from __future__ import annotations

import subprocess
import sys

WORKER = r"""
import sys
from numba import njit

@njit
def g(a, b, c):
    return a * b + c

@njit(fastmath={"contract"})
def from_contracting(a, b, c):
    return g(a, b, c)

@njit
def from_ieee(a, b, c):
    return g(a, b, c)

a, b, c = 1 + 2.0 ** -30, 1 - 2.0 ** -30, -1.0
first, second = (from_contracting, from_ieee) if sys.argv[1] == "contracting" else (from_ieee, from_contracting)
print(f"{sys.argv[1]} caller first: {first.__name__} {first(a, b, c):.3e}, then {second.__name__} "
      f"{second(a, b, c):.3e}, g from Python {g(a, b, c):.3e}")
"""


def main() -> None:
    for order in ("contracting", "ieee"):
        out = subprocess.run([sys.executable, "-c", WORKER, order], capture_output=True, text=True, check=True)
        print(out.stdout.strip())


if __name__ == "__main__":
    main()
