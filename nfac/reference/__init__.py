"""Reference implementations of NFAC and CACLA: one seed, one world, one file per algorithm.

They are a readable specification of what the engine computes and a test oracle for it
(tests/test_reference.py), not the engine: straight-line code over plain torch and numpy, one
world stepped one step at a time, written to be read in one sitting rather than to be fast.
Each module's ``train(cfg)`` returns the per-episode rows the engine (``nfac.engine.population``)
returns for the seed ``cfg.seed``; its docstring says which config switches it covers.
"""
