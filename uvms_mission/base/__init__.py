"""The base every layer stands on.

Kernels compiled on demand (``jit``: content keys, the private cache folder), Ctrl-C held while
numba compiles (``interrupts``), the array type aliases (``arrays``), files written whole
(``files``) and names re-exported on first use (``exports``). It imports nothing of the package
but ``errors`` and ``version``.
"""
