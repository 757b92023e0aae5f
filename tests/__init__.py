"""The test suite, a package so that its modules import shared helpers as ``tests.helpers``.

pytest (default import mode) then puts the repository root on ``sys.path``.
"""
