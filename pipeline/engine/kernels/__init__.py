"""numba kernels: contact forces, one step of each integrator, the stepping loop with its
observers (compression peaks and sampled probes).

Every kernel works on *bodies* 0..M-1 in the order strikers-then-chain
(body 0 = the last striker, body k-1 = striker 1, body k = chain grain 0), and on *internal
contacts* b = 0..M-2 between body b and body b+1.  The translation to the physics indexing of
``pipeline.scenes.model`` (grain g = body - k, contact j = b - k + 1) lives in ``pipeline.engine.chain``.

State array ``y`` has shape (5, M): row 0 displacement, row 1 velocity, row 2 acceleration,
rows 3 and 4 the third and fourth time derivatives (used by gear4 only).
"""
