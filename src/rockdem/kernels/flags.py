"""uint8 flag arrays read 8 flags at a time (the scans for the few flags set among tens of thousands).

A loop that tests one byte per iteration and then does real work on a hit (a crack record, a critical-step
update) is not vectorised by the compiler: some 30,000 joints cost about 15 us per scan. Read as uint64 words,
a word that is 0 clears 8 flags at once: about 1 us.
"""

import numpy as np

from .jit import njit


@njit(inline="always")
def byte_words(flags):
    """The first 8 (n // 8) bytes of the C-contiguous uint8 array ``flags`` as uint64 words (a view): word w is 0
    exactly when ``flags[8 w : 8 w + 8]`` are all 0; the caller scans the last n % 8 flags itself."""
    return flags[: 8 * (flags.shape[0] // 8)].view(np.uint64)
